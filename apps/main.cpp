// The `usbl` program: the only place that parses arguments or prints.
// Exit status: 0 done, 2 the command line is wrong, 1 an input file or the data is.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/core/messages.hpp>
#include <usbl/core/output_checks.hpp>
#include <usbl/core/suggest.hpp>

#include <algorithm>
#include <exception>
#include <iostream>
#include <map>
#include <new>
#include <string>
#include <vector>

namespace {

const std::map<std::string, std::string>& examples() {
  static const std::map<std::string, std::string> table{
      {"process", "usbl process --config system.yaml --wav rec.wav --nav nav.csv --out fixes.csv"},
      {"calibrate",
       "usbl calibrate --config system.yaml --wav rec.wav --nav nav.csv --out calibration/\n"
       "  usbl calibrate --config system.yaml --fixes fixes.csv --nav nav.csv --report calib.json "
       "--write-config calibrated.yaml"},
      {"simulate", "usbl simulate --scenario scenarios/paper_section_v.yaml --out sim/"},
      {"validate", "usbl validate --scenario scenarios/paper_section_v.yaml --out validation/"},
      {"influence", "usbl influence --horizontal-distance 1000 --depth 100"},
      {"soundspeed", "usbl soundspeed --temperature-c 10 --salinity-ppt 35 --depth-m 100"},
      {"geometry", "usbl geometry --design design.yaml --out study/"},
      {"plan", "usbl plan --config system.yaml --track plan.yaml --out plan/"},
  };
  return table;
}

/// Help without CLI11's type strings: "(default X)" or "REQUIRED", and an example per sub-command.
void tidy_help(CLI::App& app) {
  app.get_formatter()->column_width(34);
  for (auto* sub : app.get_subcommands({})) {
    const auto example = examples().find(sub->get_name());
    if (example != examples().end()) sub->footer("Example:\n  " + example->second + "\n");
    for (auto* option : sub->get_options()) {
      if (option->get_type_name().empty() || option->get_name() == "--help") continue;  // flags
      const std::string fallback = option->get_default_str();
      option->option_text(option->get_required() ? "REQUIRED"
                          : fallback.empty()     ? "(optional)"
                                                 : "(default " + fallback + ")");
    }
  }
}

/// "; did you mean '--nav'?" for the first argument of the chosen sub-command that names no option.
std::string option_hint(const CLI::App* sub, int argc, char** argv) {
  if (sub == nullptr) return "";
  std::vector<std::string> names;
  for (const auto* option : sub->get_options()) {
    for (const auto& name : option->get_lnames()) names.push_back("--" + name);
  }
  for (int i = 2; i < argc; ++i) {
    const std::string word = std::string(argv[i]).substr(0, std::string(argv[i]).find('='));
    if (word.rfind("--", 0) == 0 && std::find(names.begin(), names.end(), word) == names.end()) {
      return usbl::core::did_you_mean(word, names);
    }
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"usbl: open USBL acoustic positioning - process recordings, calibrate installation angles"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "usbl 0.1.0");
  usbl::app::Action action;
  usbl::app::register_influence(app, action);
  usbl::app::register_process(app, action);
  usbl::app::register_calibrate(app, action);
  usbl::app::register_simulate(app, action);
  usbl::app::register_validate(app, action);
  usbl::app::register_soundspeed(app, action);
  usbl::app::register_geometry(app, action);
  usbl::app::register_export(app, action);
  usbl::app::register_import(app, action);
  usbl::app::register_plan(app, action);
  tidy_help(app);
  const CLI::App* chosen = nullptr;
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    std::string list;
    for (const auto* sub : app.get_subcommands({})) {
      if (sub->get_name() == argv[1]) chosen = sub;
      names.push_back(sub->get_name());
      list += (list.empty() ? "" : ", ") + sub->get_name();
    }
    if (chosen == nullptr) {
      std::cerr << "usbl: unknown sub-command '" << argv[1] << "'" << usbl::core::did_you_mean(argv[1], names)
                << " (choose from: " << list << ")\n";
      return 2;
    }
  }
  const std::string where = chosen ? "usbl " + chosen->get_name() : std::string("usbl");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::cout << "usbl 0.1.0\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    // One line, naming the fault; CLI11's multi-line help is only printed on --help.
    std::cerr << where << ": " << e.what() << option_hint(chosen, argc, argv) << " (see '" << where << " --help')\n";
    return 2;
  }
  if (!action) return 2;  // every sub-command sets it; a build without one must not crash
  try {
    return action();
  } catch (const usbl::app::UsageError& e) {
    std::cerr << where << ": " << e.what() << " (see '" << where << " --help')\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // The stack is unwound, so the run's buffers are free again; still, a second failure must
    // not leave the user with nothing.
    try {
      const std::string inputs =
          usbl::core::input_arguments(std::vector<std::string>(argv + std::min(argc, 2), argv + argc));
      const bool has_limit = chosen != nullptr && chosen->get_option_no_throw("--max-memory") != nullptr;
      std::cerr << where << ": out of memory while processing "
                << usbl::core::printable(inputs.empty() ? "the inputs" : inputs, usbl::core::max_message_length)
                << "; reduce the recordings, processing.fft_size or the ping count"
                << (has_limit ? ", or set --max-memory to the memory actually free" : "") << "\n";
    } catch (...) {
      std::cerr << where << ": out of memory\n";
    }
    return 1;
  } catch (const std::exception& e) {
    std::cerr << where << ": " << usbl::core::printable(e.what(), usbl::core::max_message_length) << "\n";
    return 1;
  }
}
