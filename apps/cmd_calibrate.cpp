// `usbl calibrate`: installation angles from fixes, navigation and surveyed transponders.
// All three estimators run; --method chooses the one whose angles are reported at the top
// level and written with --write-config; the others appear side by side.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/calibration/calibration_run.hpp>
#include <usbl/calibration/calibration_summary.hpp>
#include <usbl/core/atomic_file.hpp>
#include <usbl/core/json.hpp>
#include <usbl/core/input_file.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/config_edit.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/io/survey_navigation.hpp>
#include <usbl/calibration/fix_checks.hpp>
#include <usbl/io/gnuplot_figure.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/io/truth_file.hpp>
#include <usbl/simulation/calibration_survey.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace usbl::app {
namespace {

struct CalibrateOptions {
  std::string config_path;
  std::string fixes_path;
  std::vector<std::string> wav_paths;  ///< one recording: calibrate in passes from it
  std::string out_dir;
  std::string truth_path;
  int passes = 2;
  bool overwrite_config = false;
  bool no_estimate_noise = false;  ///< the given sigmas are the noise, not priors
  std::string nav_path;
  calibration::CalibrationOptionValues v;  ///< the estimator settings
  double max_nav_gap_s = -1.0;             ///< < 0: the configuration's processing.max_nav_gap_s
  std::string report_path;
  std::string write_config_path;
  std::string residuals_path;
  std::string plot_dir;
};

calibration::CalibrationRequest request_from(const CalibrateOptions& o) {
  auto values = o.v;
  if (o.max_nav_gap_s >= 0.0) values.max_nav_gap_s = o.max_nav_gap_s;
  return calibration::request_from_options(values);
}

int draw_plots(const std::filesystem::path& dir, const calibration::CalibrationRun& run) {
  std::filesystem::create_directories(dir);
  int failures = 0;
  for (const auto& figure : calibration::calibration_figures(run)) {
    const auto png = dir / figure.file;
    if (const auto error = io::render_png(figure.spec, png)) {
      std::cerr << "usbl calibrate: plot " << png.string() << " missing: " << *error << "\n";
      ++failures;
    } else if (console().verbose) {
      std::cerr << "usbl calibrate: wrote " << png.string() << "\n";
    }
  }
  return failures == 0 ? 0 : 1;
}

/// The message of a run without a result, naming the file the user has to look at.
std::string failure_text(const CalibrateOptions& o, const calibration::CalibrationRun& run) {
  return calibration::run_failure_message(run, o.config_path, o.fixes_path.empty() ? o.wav_paths.front() : o.fixes_path,
                                          o.nav_path);
}

void print_notes(const CalibrateOptions& o, const calibration::CalibrationRun& run) {
  if (console().quiet) return;
  if (!run.observations.message.empty()) std::cerr << "usbl calibrate: note: " << run.observations.message << "\n";
  const double s0 = run.lsq.posterior_variance_factor;
  if ((o.v.method == "lsq" || o.v.method == "all") && (s0 > 2.0 || s0 < 0.5)) {
    std::cerr << "usbl calibrate: note: posterior variance factor " << s0 << ": the residuals are " << std::sqrt(s0)
              << " times the assumed noise ("
              << (o.v.direction_noise == "snr" ? "SNR and --direction-sigma-floor" : "--direction-sigma")
              << ", --range-sigma, --rtk-*-sigma); the sigmas are "
                 "rescaled, but check the noise model\n";
  }
  const auto& chosen = run.chosen();
  if (!chosen.message.empty()) std::cerr << "usbl calibrate: note: " << o.v.method << ": " << chosen.message << "\n";
}

/// The user's configuration with the new installation: comments and layout kept.
std::string written_config(const CalibrateOptions& o, const calibration::CalibrationRun& run) {
  namespace fs = std::filesystem;
  const std::string inputs =
      (o.fixes_path.empty() ? "recording " + o.wav_paths.front() + " (" + std::to_string(o.passes) + " passes)"
                            : "fixes " + o.fixes_path) +
      ", navigation " + o.nav_path + ", configuration " + o.config_path;
  auto edit = calibration::installation_config_edit(run, o.v.estimate_lever_arm, inputs);
  edit.source_dir = fs::absolute(o.config_path).parent_path();
  edit.target_dir = fs::absolute(o.write_config_path).parent_path();
  return io::edit_system_config_text(core::read_text_input(o.config_path), o.config_path, edit);
}

/// Every output is named and checked before the (possibly long) work starts.
void check_outputs(CalibrateOptions& o) {
  namespace fs = std::filesystem;
  if (!o.wav_paths.empty()) {
    if (o.out_dir.empty()) throw UsageError("--wav needs --out DIR for the fixes of each pass");
    check_output_folder("--out", o.out_dir);
    const fs::path dir(o.out_dir);
    if (o.report_path.empty()) o.report_path = (dir / "calibration.json").string();
    if (o.write_config_path.empty()) o.write_config_path = (dir / "calibrated.yaml").string();
    if (o.plot_dir.empty()) o.plot_dir = (dir / "plots").string();
    if (!fs::exists(dir)) fs::create_directory(dir);
  } else if (o.report_path.empty()) {
    throw UsageError("--report is required with --fixes");
  }
  check_output_file("--report", o.report_path);
  check_output_file("--residuals", o.residuals_path);
  check_output_file("--write-config", o.write_config_path);
  check_output_folder("--plot", o.plot_dir);
  std::error_code ec;
  if (!o.write_config_path.empty() && !o.overwrite_config && fs::equivalent(o.config_path, o.write_config_path, ec)) {
    throw UsageError("--write-config " + o.write_config_path +
                     " is the input configuration; give another name or "
                     "--overwrite-config");
  }
}

/// The runs of a recording (two passes), or the one run of a fixes file.
calibration::CalibrationRun calibrate(const CalibrateOptions& o, const io::SystemConfig& config,
                                      const positioning::Navigation& navigation) {
  if (o.wav_paths.empty()) {
    return calibration::run_calibration(config, navigation, io::read_fixes_csv(o.fixes_path), request_from(o));
  }
  simulation::SurveyRequest request;
  request.calibration = request_from(o);
  request.passes = o.passes;
  if (console().show_progress()) {
    request.progress = [](int pass, double fraction) {
      std::fprintf(stderr, "\rusbl calibrate: pass %d: processing %5.1f %%", pass, 100.0 * fraction);
      std::fflush(stderr);
    };
  }
  auto survey = simulation::run_calibration_survey(config, o.wav_paths.front(), navigation, request);
  if (request.progress) std::fprintf(stderr, "\n");
  const std::filesystem::path dir(o.out_dir);
  std::vector<std::string> files;
  for (std::size_t k = 0; k < survey.passes.size(); ++k) {
    files.push_back((dir / ("fixes_pass" + std::to_string(k + 1) + ".csv")).string());
    io::write_fixes_csv(files.back(), survey.passes[k].fixes);
  }
  if (!console().quiet) std::cout << simulation::survey_passes_text(survey, files);
  return std::move(survey.passes.back().run);
}

int run_calibrate(CalibrateOptions& o) {
  check_outputs(o);
  // --overwrite-config asks for the configuration to be replaced: it is then no protected input.
  std::vector<core::NamedPath> inputs{{"--nav", o.nav_path}};
  if (!o.overwrite_config) inputs.emplace_back("--config", o.config_path);
  if (!o.fixes_path.empty()) inputs.emplace_back("--fixes", o.fixes_path);
  for (const auto& wav : o.wav_paths) inputs.emplace_back("--wav", wav);
  core::check_output_paths(
      inputs, {{"--report", o.report_path}, {"--residuals", o.residuals_path}, {"--write-config", o.write_config_path}});
  const auto config = io::load_system_config(o.config_path, console().key_policy());
  if (!console().quiet) {
    for (const auto& warning : config.warnings) std::cerr << "usbl calibrate: warning: " << warning << "\n";
  }
  std::optional<positioning::InstallationAngles> truth;
  if (!o.truth_path.empty()) truth = io::read_truth_installation(o.truth_path).angles;
  // Survey navigation (geodetic, UTC, NMEA) as `usbl process` reads it.
  const auto navigation = io::read_survey_navigation(o.nav_path, io::NavigationContext::from_config(config)).navigation;
  const auto run = calibrate(o, config, navigation);
  if (run.status != calibration::CalibrationRunStatus::ok) {
    std::cerr << "usbl calibrate: " << failure_text(o, run) << "\n";
    return 1;
  }
  if (const auto bad = run.chosen().sigma ? calibration::unusable_angle_sigmas(*run.chosen().sigma) : std::nullopt) {
    std::cerr << "usbl calibrate: " << (o.fixes_path.empty() ? o.wav_paths.front() : o.fixes_path) << ": method "
              << o.v.method << ": " << *bad << "\n";
    return 1;
  }
  print_notes(o, run);
  // Everything is prepared before anything is committed: no partial outputs on error.
  core::AtomicOutputFile report(o.report_path);
  report.write(core::json_text(calibration::calibration_report_json(run)));
  std::unique_ptr<core::AtomicOutputFile> residuals;
  if (!o.residuals_path.empty()) {
    residuals = std::make_unique<core::AtomicOutputFile>(o.residuals_path);
    residuals->write(calibration::calibration_residuals_csv(run));
  }
  std::unique_ptr<core::AtomicOutputFile> new_config;
  if (!o.write_config_path.empty()) {
    new_config = std::make_unique<core::AtomicOutputFile>(o.write_config_path);
    new_config->write(written_config(o, run));
  }
  core::commit_together({&report, residuals.get(), new_config.get()});
  const int plot_status = o.plot_dir.empty() ? 0 : draw_plots(o.plot_dir, run);
  if (!console().quiet) {
    std::cout << calibration::calibration_summary_text(run, truth) << "wrote " << o.report_path
              << (new_config ? ", " + o.write_config_path : std::string())
              << (o.plot_dir.empty() ? std::string() : ", plots in " + o.plot_dir) << "\n";
  }
  return plot_status;
}

}  // namespace

void register_calibrate(CLI::App& app, Action& action) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* sub = app.add_subcommand("calibrate", "Installation angles of the array from fixes, navigation and "
                                              "surveyed transponders (paper Section IV; closed form; least squares)");
  sub->add_option("--config", o->config_path, "system configuration (YAML)")->required();
  auto* fixes = sub->add_option("--fixes", o->fixes_path, "fixes CSV from `usbl process`");
  auto* wav = sub->add_option("--wav", o->wav_paths,
                              "instead of --fixes: one recording, processed and calibrated in --passes passes, "
                              "each reprocessing with the previous pass's installation (docs/calibration.md)")
                  ->expected(1);
  fixes->excludes(wav);
  sub->add_option("--out", o->out_dir,
                  "with --wav: folder for fixes_pass<N>.csv, calibration.json, calibrated.yaml and plots/");
  sub->add_option("--passes", o->passes, "with --wav: passes over the recording")
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  sub->add_option("--truth", o->truth_path, "truth.json of a simulation: the summary shows each method's error");
  sub->add_flag("--overwrite-config", o->overwrite_config, "let --write-config replace the input configuration");
  sub->add_option("--nav", o->nav_path, "navigation CSV")->required();
  sub->add_option("--method", o->v.method,
                  "estimator reported at the top level and written by --write-config; all: the three side by "
                  "side, lsq at the top level and in --write-config")
      ->check(CLI::IsMember({"paper", "wahba", "lsq", "all"}))
      ->capture_default_str();
  sub->add_option("--report", o->report_path, "calibration report (JSON); with --wav default <out>/calibration.json");
  sub->add_option("--write-config", o->write_config_path, "write the configuration with the new installation");
  sub->add_option("--residuals", o->residuals_path, "per-fix residuals and horizontal errors (CSV)");
  sub->add_option("--plot", o->plot_dir, "draw Fig. 22-24 of this run as PNG files into this folder");
  sub->add_flag("--estimate-transponder", o->v.estimate_transponder,
                "lsq: estimate surveyed transponder positions too (unsurveyed ones always are)");
  sub->add_flag("--estimate-range-scale", o->v.estimate_range_scale, "lsq: estimate a slant-range (sound-speed) scale");
  sub->add_flag("--estimate-lever-arm", o->v.estimate_lever_arm, "lsq: estimate the horizontal lever arm");
  sub->add_option("--loss", o->v.loss, "lsq robust loss")->check(CLI::IsMember({"huber", "cauchy", "none"}))->capture_default_str();
  sub->add_option("--reject", o->v.rejection_sigmas, "lsq: reject fixes beyond this many robust sigmas")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--direction-sigma", o->v.direction_sigma,
                  "1-sigma of each direction cosine (with --direction-noise snr: of fixes without snr_db)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--direction-noise", o->v.direction_noise,
                  "lsq weights: snr = each fix's cosine sigma from its snr_db (phase noise 1/sqrt(2 SNR) per "
                  "element on the configured array), fixed = --direction-sigma for every fix")
      ->check(CLI::IsMember({"snr", "fixed"}))
      ->capture_default_str();
  sub->add_option("--direction-sigma-floor", o->v.direction_sigma_floor,
                  "with --direction-noise snr: added in quadrature to each fix's sigma (errors that are not noise)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--no-estimate-noise", o->no_estimate_noise,
                "lsq: take --direction-sigma (or the SNR's), --range-sigma and --rtk-*-sigma as the noise; by default "
                "they are the starting values of its estimate from the residuals (variance components)");
  sub->add_option("--range-sigma", o->v.range_sigma_m, "1-sigma of the slant range (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--rtk-horizontal-sigma", o->v.rtk_horizontal_sigma_m, "1-sigma of the vessel position per horizontal axis (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--rtk-vertical-sigma", o->v.rtk_vertical_sigma_m, "1-sigma of the vessel height (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--rtk-correlation-time", o->v.rtk_correlation_time_s,
                  "correlation time of the navigation records' position errors (s; 0: independent from record to "
                  "record; fixes between the same two records always share theirs)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--max-nav-gap", o->max_nav_gap_s, "skip fixes in navigation gaps longer than this (s; 0: no limit; default: the configuration's "
                  "processing.max_nav_gap_s, 2 s unless set)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--min-fixes", o->v.min_fixes, "fewest usable fixes")->check(CLI::Range(2, 100000000))->capture_default_str();
  add_console_flags(sub, true, true);
  sub->callback([o, &action] {
    if (o->fixes_path.empty() && o->wav_paths.empty()) throw CLI::RequiredError("--fixes or --wav");
    o->v.estimate_noise = !o->no_estimate_noise;
    action = [o] { return run_calibrate(*o); };
  });
}

}  // namespace usbl::app
