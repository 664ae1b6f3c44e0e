#include <usbl/core/errors.hpp>
#include <usbl/core/output_checks.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <stdexcept>

namespace usbl::core {

void check_output_file(const std::string& option, const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  if (path.empty()) return;
  if (fs::is_directory(path)) throw UsageError(option + " " + path.string() + ": is a folder, expected a file name");
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(folder)) {
    throw std::runtime_error(option + " " + path.string() + ": folder " + folder.string() + " does not exist");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw std::runtime_error(option + " " + path.string() + ": folder " + folder.string() + " is not writable");
  }
}

void check_output_folder(const std::string& option, const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  if (path.empty()) return;
  if (fs::exists(path) && !fs::is_directory(path)) throw UsageError(option + " " + path.string() + ": is a file");
  if (!fs::is_directory(path)) return check_output_file(option, path);  // the folder it is created in
  if (::access(path.c_str(), W_OK) != 0) throw std::runtime_error(option + " " + path.string() + ": not writable");
}

std::string input_arguments(const std::vector<std::string>& arguments) {
  static const std::array<std::string, 8> input_options{"--config",   "--wav",    "--nav", "--fixes",
                                                        "--scenario", "--design", "--in",  "--truth"};
  std::string inputs;
  bool input_option = false;
  for (const auto& word : arguments) {
    if (word.rfind('-', 0) == 0) {
      const std::string name = word.substr(0, word.find('='));
      input_option = std::find(input_options.begin(), input_options.end(), name) != input_options.end();
      if (input_option && name != word) inputs += (inputs.empty() ? "" : ", ") + word.substr(name.size() + 1);
    } else if (input_option) {
      inputs += (inputs.empty() ? "" : ", ") + word;
    }
  }
  return inputs;
}

}  // namespace usbl::core
