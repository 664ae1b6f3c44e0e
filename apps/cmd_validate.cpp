// `usbl validate`: simulate -> process -> calibrate -> compare against the truth, with a
// report (markdown + JSON) and the paper's Fig. 22-24 as PNG plots.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/core/atomic_file.hpp>
#include <usbl/core/json.hpp>
#include <usbl/io/gnuplot_figure.hpp>
#include <usbl/simulation/validation_run.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace usbl::app {
namespace {

struct ValidateOptions {
  std::string scenario_path;
  std::string out_dir;
  bool keep_recording = true;
};

int run_validate(const ValidateOptions& o) {
  const bool terminal = console().show_progress();
  const auto say = [terminal](const std::string& text) {
    if (console().quiet) return;
    if (terminal) std::cerr << "\r" << std::string(60, ' ') << "\r";
    std::cerr << "usbl validate: " << text << "\n";
  };
  simulation::ValidationRequest request{o.scenario_path, o.out_dir, nullptr, say};
  if (terminal) {
    request.progress = [](const std::string& stage, double fraction) {
      std::fprintf(stderr, "\rusbl validate: %s %5.1f %%", stage.c_str(), 100.0 * fraction);
      std::fflush(stderr);
    };
  }
  auto run = simulation::run_validation(request);
  const std::filesystem::path dir(o.out_dir);
  const auto started = std::chrono::steady_clock::now();
  for (auto& figure : run.figures) {
    if (const auto error = io::render_png(figure.spec, dir / figure.file)) {
      run.missing.push_back("plot " + figure.file + ": " + *error);
    } else {
      figure.drawn = true;
      if (console().verbose) say("wrote " + (dir / figure.file).string());
    }
  }
  run.seconds["plots"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  {
    core::AtomicOutputFile file(dir / "report.md");
    file.stream() << simulation::validation_report_markdown(run);
    file.commit();
  }
  core::write_json_file(dir / "report.json", simulation::validation_report_json(run));
  if (!o.keep_recording) std::filesystem::remove(run.files.recording);
  say("wrote " + (dir / "report.md").string() + " and report.json" +
      (run.missing.empty() ? "" : " (" + std::to_string(run.missing.size()) + " items missing, see the report)"));
  return run.missing.empty() ? 0 : 1;
}

}  // namespace

void register_validate(CLI::App& app, Action& action) {
  auto options = std::make_shared<ValidateOptions>();
  auto* sub = app.add_subcommand("validate",
                                 "Simulate a scenario, process and calibrate it like field data, and report every "
                                 "stage against the truth (report.md, report.json, paper Fig. 22-24 as PNG)");
  sub->add_option("--scenario", options->scenario_path, "scenario YAML file")->required();
  sub->add_option("--out", options->out_dir, "output folder (created if needed)")->required();
  sub->add_flag("!--drop-recording", options->keep_recording,
                "delete simulated/recording.wav at the end (it is the large file)");
  add_console_flags(sub, true, false);
  sub->callback([options, &action] { action = [options] { return run_validate(*options); }; });
}

}  // namespace usbl::app
