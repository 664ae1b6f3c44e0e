// `usbl plan`: what each candidate calibration pattern will give, before anyone sails it.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/calibration/planner.hpp>
#include <usbl/core/atomic_file.hpp>
#include <usbl/core/json.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/gnuplot_figure.hpp>
#include <usbl/io/plan_file.hpp>

#include <filesystem>
#include <iostream>
#include <memory>

namespace usbl::app {
namespace {

struct PlanOptions {
  std::string config_path, plan_path, out_dir;
};

int run_plan(const PlanOptions& o) {
  if (!o.out_dir.empty()) check_output_folder("--out", o.out_dir);
  const auto config = io::load_system_config(o.config_path, console().key_policy());
  const auto plan_file = io::read_plan_file(o.plan_path, console().key_policy());
  for (const auto& w : config.warnings) std::cerr << "usbl plan: warning: " << w << "\n";
  for (const auto& w : plan_file.warnings) std::cerr << "usbl plan: warning: " << w << "\n";
  const auto plan = calibration::SurveyPlanner(config, plan_file).process();
  std::cout << calibration::survey_plan_table_text(plan);
  if (o.out_dir.empty()) return 0;
  const std::filesystem::path dir(o.out_dir);
  std::filesystem::create_directories(dir);
  core::OutputSet outputs;
  outputs.add(dir / "plan.json").write(core::json_text(calibration::survey_plan_json(plan)));
  outputs.add(dir / "plan.csv").write(calibration::survey_plan_csv_text(plan));
  outputs.commit();
  if (!console().quiet) std::cerr << "usbl plan: wrote " << (dir / "plan.json").string() << ", plan.csv\n";
  const auto png = dir / "plan_sigmas.png";
  if (const auto error = io::render_png(calibration::survey_plan_plot(plan), png)) {
    std::cerr << "usbl plan: plot " << png.string() << " missing: " << *error << "\n";
    return 1;
  }
  if (!console().quiet) std::cerr << "usbl plan: wrote " << png.string() << "\n";
  return 0;
}

}  // namespace

void register_plan(CLI::App& app, Action& action) {
  auto options = std::make_shared<PlanOptions>();
  auto* sub = app.add_subcommand("plan",
                                 "Compare candidate calibration patterns before sailing: each angle's "
                                 "predicted sigma, correlations, fixes lost near the array plane, refraction");
  sub->add_option("--config", options->config_path, "system configuration (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--track", options->plan_path, "plan file with the candidate patterns (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", options->out_dir, "also write plan.json, plan.csv and plan_sigmas.png into this folder");
  add_console_flags(sub, false, true);
  sub->callback([options, &action] { action = [options] { return run_plan(*options); }; });
}

}  // namespace usbl::app
