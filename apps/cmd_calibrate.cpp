// `usbl calibrate`: installation angles from fixes, navigation and surveyed transponders.
// All three estimators run; --method chooses the one whose angles are reported at the top
// level and written with --write-config; the others appear side by side.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/calibration/calibration_summary.hpp>
#include <usbl/simulation/calibration_job.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

namespace usbl::app {
namespace {

int run_calibrate(simulation::CalibrationJobRequest& r) {
  simulation::plan_calibration_outputs(r);
  if (!r.wav_path.empty() && console().show_progress()) {
    r.progress = [](int pass, double fraction) {
      std::fprintf(stderr, "\rusbl calibrate: pass %d: processing %5.1f %%", pass, 100.0 * fraction);
      std::fflush(stderr);
    };
  }
  const auto job = simulation::run_calibration_job(r);
  if (r.progress) std::fprintf(stderr, "\n");
  print_warnings("calibrate", job.warnings);
  if (!console().quiet) std::cout << job.passes_text;
  if (!job.error.empty()) {
    std::cerr << "usbl calibrate: " << job.error << "\n";
    return 1;
  }
  for (const auto& note : job.notes) {
    if (!console().quiet) std::cerr << "usbl calibrate: note: " << note << "\n";
  }
  simulation::write_calibration_outputs(r, job);
  const int plot_status =
      r.plot_dir.empty()
          ? 0
          : render_figures("calibrate", r.plot_dir, calibration::calibration_figures(job.run), console().verbose);
  if (!console().quiet) {
    std::cout << calibration::calibration_summary_text(job.run, job.truth) << "wrote " << r.report_path
              << (r.write_config_path.empty() ? std::string() : ", " + r.write_config_path)
              << (r.plot_dir.empty() ? std::string() : ", plots in " + r.plot_dir) << "\n";
  }
  return plot_status;
}

}  // namespace

void register_calibrate(CLI::App& app, Action& action) {
  auto o = std::make_shared<simulation::CalibrationJobRequest>();
  auto* sub = app.add_subcommand("calibrate", "Installation angles of the array from fixes, navigation and "
                                              "surveyed transponders (paper Section IV; closed form; least squares)");
  sub->add_option("--config", o->config_path, "system configuration (YAML)")->required();
  auto* fixes = sub->add_option("--fixes", o->fixes_path, "fixes CSV from `usbl process`");
  auto* wav = sub->add_option("--wav", o->wav_path,
                              "instead of --fixes: one recording, processed and calibrated in --passes passes, "
                              "each reprocessing with the previous pass's installation (docs/calibration.md)");
  fixes->excludes(wav);
  sub->add_option("--out", o->out_dir,
                  "with --wav: folder for fixes_pass<N>.csv, calibration.json, calibrated.yaml and plots/");
  sub->add_option("--passes", o->passes, "with --wav: passes over the recording")
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  sub->add_option("--truth", o->truth_path, "truth.json of a simulation: the summary shows each method's error");
  sub->add_flag("--overwrite-config", o->overwrite_config, "let --write-config replace the input configuration");
  sub->add_option("--nav", o->nav_path, "navigation CSV")->required();
  sub->add_option("--method", o->values.method,
                  "estimator reported at the top level and written by --write-config; all: the three side by "
                  "side, lsq at the top level and in --write-config")
      ->check(CLI::IsMember({"paper", "wahba", "lsq", "all"}))
      ->capture_default_str();
  sub->add_option("--report", o->report_path, "calibration report (JSON); with --wav default <out>/calibration.json");
  sub->add_option("--write-config", o->write_config_path, "write the configuration with the new installation");
  sub->add_option("--residuals", o->residuals_path, "per-fix residuals and horizontal errors (CSV)");
  sub->add_option("--plot", o->plot_dir, "draw Fig. 22-24 of this run as PNG files into this folder");
  sub->add_flag("--estimate-transponder", o->values.estimate_transponder,
                "lsq: estimate surveyed transponder positions too (unsurveyed ones always are)");
  sub->add_flag("--estimate-range-scale", o->values.estimate_range_scale,
                "lsq: estimate a slant-range (sound-speed) scale");
  sub->add_flag("--estimate-lever-arm", o->values.estimate_lever_arm, "lsq: estimate the horizontal lever arm");
  sub->add_option("--loss", o->values.loss, "lsq robust loss")
      ->check(CLI::IsMember({"huber", "cauchy", "none"}))
      ->capture_default_str();
  sub->add_option("--reject", o->values.rejection_sigmas, "lsq: reject fixes beyond this many robust sigmas")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--direction-sigma", o->values.direction_sigma,
                  "1-sigma of each direction cosine (with --direction-noise snr: of fixes without snr_db)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--direction-noise", o->values.direction_noise,
                  "lsq weights: snr = each fix's cosine sigma from its snr_db (phase noise 1/sqrt(2 SNR) per "
                  "element on the configured array), fixed = --direction-sigma for every fix")
      ->check(CLI::IsMember({"snr", "fixed"}))
      ->capture_default_str();
  sub->add_option("--direction-sigma-floor", o->values.direction_sigma_floor,
                  "with --direction-noise snr: added in quadrature to each fix's sigma (errors that are not noise)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  auto no_estimate_noise = std::make_shared<bool>(false);
  sub->add_flag("--no-estimate-noise", *no_estimate_noise,
                "lsq: take --direction-sigma (or the SNR's), --range-sigma and --rtk-*-sigma as the noise; by default "
                "they are the starting values of its estimate from the residuals (variance components)");
  sub->add_option("--range-sigma", o->values.range_sigma_m, "1-sigma of the slant range (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--rtk-horizontal-sigma", o->values.rtk_horizontal_sigma_m,
                  "1-sigma of the vessel position per horizontal axis (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--rtk-vertical-sigma", o->values.rtk_vertical_sigma_m, "1-sigma of the vessel height (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--rtk-correlation-time", o->values.rtk_correlation_time_s,
                  "correlation time of the navigation records' position errors (s; 0: independent from record to "
                  "record; fixes between the same two records always share theirs)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--max-nav-gap", o->max_nav_gap_s, "skip fixes in navigation gaps longer than this (s; 0: no limit; default: the configuration's "
                  "processing.max_nav_gap_s, 2 s unless set)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--min-fixes", o->values.min_fixes, "fewest usable fixes")
      ->check(CLI::Range(2, 100000000))
      ->capture_default_str();
  add_console_flags(sub, true, true);
  sub->callback([o, no_estimate_noise, &action] {
    if (o->fixes_path.empty() && o->wav_path.empty()) throw CLI::RequiredError("--fixes or --wav");
    o->values.estimate_noise = !*no_estimate_noise;
    o->key_policy = console().key_policy();
    action = [o] { return run_calibrate(*o); };
  });
}

}  // namespace usbl::app
