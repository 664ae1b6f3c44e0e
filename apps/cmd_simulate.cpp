// `usbl simulate`: a scenario with known truth becomes the files a real system records.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/simulation/outputs.hpp>
#include <usbl/simulation/scenario.hpp>
#include <usbl/simulation/simulator.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

namespace usbl::app {
namespace {

struct SimulateOptions {
  std::string scenario_path;
  std::string out_dir;
};

int run_simulate(const SimulateOptions& o) {
  auto scenario = simulation::load_scenario(o.scenario_path);
  print_warnings("simulate", scenario.warnings);
  const auto started = std::chrono::steady_clock::now();
  const simulation::ScenarioSimulator simulator(std::move(scenario));
  print_warnings("simulate", simulator.warnings());
  const bool terminal = console().show_progress();
  std::function<void(double)> progress;
  if (terminal) {
    progress = [](double fraction) {
      std::fprintf(stderr, "\rusbl simulate: recording %5.1f %%", 100.0 * fraction);
      std::fflush(stderr);
    };
  }
  const auto files = simulation::write_simulation(simulator, o.out_dir, progress);
  if (terminal) std::fprintf(stderr, "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (console().verbose) {
    for (const auto& file : {files.recording, files.navigation, files.navigation_true, files.system, files.ping_times,
                             files.truth_csv, files.truth_json, files.profile}) {
      if (!file.empty()) std::cerr << "usbl simulate: wrote " << file.string() << "\n";
    }
  }
  if (console().quiet) return 0;
  std::cerr << "usbl simulate: " << simulator.truth().size() << " replies, " << simulator.channel_count()
            << " channels, " << simulator.duration_s() << " s of recording written to " << o.out_dir << " in "
            << seconds << " s";
  if (const auto& sv = simulator.scenario().sound_velocity) {
    std::cerr << "; eigenrays through a " << sv->profile.points().size() << "-point sound-velocity profile (array "
              << simulator.mean_array_depth_m() << " m deep on average), svp.csv";
  }
  std::cerr << "\n";
  return 0;
}

}  // namespace

void register_simulate(CLI::App& app, Action& action) {
  auto options = std::make_shared<SimulateOptions>();
  auto* sub = app.add_subcommand("simulate",
                                 "Simulate a survey from a scenario: recording.wav, nav.csv, system.yaml (installation "
                                 "angles zero), truth.csv and truth.json (docs/simulator.md)");
  sub->add_option("--scenario", options->scenario_path, "scenario YAML file")->required();
  sub->add_option("--out", options->out_dir, "output folder (created if needed)")->required();
  add_console_flags(sub, true, false);
  sub->callback([options, &action] { action = [options] { return run_simulate(*options); }; });
}

}  // namespace usbl::app
