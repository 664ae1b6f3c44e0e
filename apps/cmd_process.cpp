// `usbl process`: a recording becomes one fix per ping and transponder (issue 3,
// docs/front-end.md). Errors are one line on stderr naming the file; progress is shown only
// when stderr is a terminal.
#include "commands.hpp"

#include <usbl/dsp/wav_io.hpp>
#include <usbl/positioning/config.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/ping_processor.hpp>

#include <unistd.h>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace usbl::app {
namespace {

struct ProcessOptions {
  std::string config_path;
  std::string wav_path;
  std::string nav_path;
  std::string out_path;
};

int run_process(const ProcessOptions& o) {
  const char* const name = "usbl process: ";
  try {
    const positioning::SystemConfig config = positioning::load_system_config(o.config_path);
    for (const auto& warning : config.warnings) std::cerr << name << "warning: " << warning << "\n";
    std::optional<positioning::Navigation> navigation;
    if (!o.nav_path.empty()) navigation = positioning::read_navigation_csv(o.nav_path);
    dsp::WavReader reader(o.wav_path);
    const bool show_progress = ::isatty(::fileno(stderr)) != 0;
    int last_percent = -1;
    auto progress = [&](double fraction) {
      const int percent = static_cast<int>(fraction * 100.0);
      if (!show_progress || percent == last_percent) return;
      last_percent = percent;
      std::cerr << "\r" << name << o.wav_path << " " << percent << "%" << std::flush;
    };
    std::vector<positioning::Fix> fixes;
    try {
      fixes = positioning::process_recording(config, reader, navigation ? &*navigation : nullptr, progress);
    } catch (const std::invalid_argument& e) {
      // Settings that only fail against this recording (rate, length): name both files.
      throw std::runtime_error(o.config_path + " with " + o.wav_path + ": " + e.what());
    }
    if (show_progress) std::cerr << "\n";
    positioning::write_fixes_csv(o.out_path, fixes);
    std::map<std::string, int> counts;
    for (const auto& f : fixes) ++counts[std::string(positioning::to_string(f.status))];
    std::cerr << name << "wrote " << fixes.size() << " fixes to " << o.out_path << " (";
    bool first = true;
    for (const auto& [status, count] : counts) {
      std::cerr << (first ? "" : ", ") << count << " " << status;
      first = false;
    }
    std::cerr << ")\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << name << e.what() << "\n";
    return 1;
  }
}

}  // namespace

void register_process(CLI::App& app, Action& action) {
  auto options = std::make_shared<ProcessOptions>();
  auto* sub = app.add_subcommand("process", "Turn a multichannel recording into one fix per ping and transponder");
  sub->add_option("--config", options->config_path, "system configuration (YAML)")->required();
  sub->add_option("--wav", options->wav_path, "recording, one channel per array element (any libsndfile format)")
      ->required();
  sub->add_option("--nav", options->nav_path, "navigation CSV: adds east_m,north_m,up_m to every fix");
  sub->add_option("--out", options->out_path, "fixes CSV to write (atomically)")->required();
  sub->callback([options, &action] { action = [options] { return run_process(*options); }; });
}

}  // namespace usbl::app
