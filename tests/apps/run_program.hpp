#pragma once
// Runs the `usbl` executable and captures exit status, stdout and stderr.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace usbl::test {

struct ProgramResult {
  int exit_status = -1;
  std::string out;
  std::string err;
};

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

/// \brief Run `usbl <arguments>` (arguments already shell-quoted where needed).
inline ProgramResult run_usbl(const std::string& arguments) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const auto tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto out_path = dir / ("usbl_out_" + tag), err_path = dir / ("usbl_err_" + tag);
  const std::string command = std::string(USBL_EXECUTABLE) + " " + arguments + " >" + out_path.string() + " 2>" +
                              err_path.string() + " </dev/null";
  const int raw = std::system(command.c_str());
  ProgramResult result;
  result.exit_status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  result.out = read_file(out_path);
  result.err = read_file(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

inline int line_count(const std::string& text) {
  int lines = 0;
  for (const char c : text) lines += (c == '\n');
  return lines;
}

}  // namespace usbl::test
