#include <usbl/simulation/calibration_job.hpp>

#include <usbl/calibration/calibration_summary.hpp>
#include <usbl/calibration/fix_checks.hpp>
#include <usbl/core/atomic_file.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/input_file.hpp>
#include <usbl/core/json.hpp>
#include <usbl/core/output_checks.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/config_edit.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/io/survey_navigation.hpp>
#include <usbl/io/truth_file.hpp>
#include <usbl/simulation/calibration_survey.hpp>

#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

namespace usbl::simulation {
namespace {

namespace fs = std::filesystem;

calibration::CalibrationRequest calibration_request(const CalibrationJobRequest& r) {
  auto values = r.values;
  if (r.max_nav_gap_s >= 0.0) values.max_nav_gap_s = r.max_nav_gap_s;
  return calibration::request_from_options(values);
}

const std::string& data_path(const CalibrationJobRequest& r) {
  return r.fixes_path.empty() ? r.wav_path : r.fixes_path;
}

/// The runs of a recording (one per pass, each pass's fixes written), or the one run of a fixes file.
calibration::CalibrationRun calibrate(const CalibrationJobRequest& r, const io::SystemConfig& config,
                                      const positioning::Navigation& navigation, std::string& passes_text) {
  if (r.wav_path.empty()) {
    return calibration::run_calibration(config, navigation, io::read_fixes_csv(r.fixes_path), calibration_request(r));
  }
  SurveyRequest request;
  request.calibration = calibration_request(r);
  request.passes = r.passes;
  request.progress = r.progress;
  auto survey = run_calibration_survey(config, r.wav_path, navigation, request);
  std::vector<std::string> files;
  for (std::size_t k = 0; k < survey.passes.size(); ++k) {
    files.push_back((fs::path(r.out_dir) / ("fixes_pass" + std::to_string(k + 1) + ".csv")).string());
    io::write_fixes_csv(files.back(), survey.passes[k].fixes);
  }
  passes_text = survey_passes_text(survey, files);
  return std::move(survey.passes.back().run);
}

std::vector<std::string> run_notes(const CalibrationJobRequest& r, const calibration::CalibrationRun& run) {
  std::vector<std::string> notes;
  if (!run.observations.message.empty()) notes.push_back(run.observations.message);
  const double s0 = run.lsq.posterior_variance_factor;
  if ((r.values.method == "lsq" || r.values.method == "all") && (s0 > 2.0 || s0 < 0.5)) {
    std::ostringstream note;
    note << "posterior variance factor " << s0 << ": the residuals are " << std::sqrt(s0)
         << " times the assumed noise ("
         << (r.values.direction_noise == "snr" ? "SNR and --direction-sigma-floor" : "--direction-sigma")
         << ", --range-sigma, --rtk-*-sigma); the sigmas are rescaled, but check the noise model";
    notes.push_back(note.str());
  }
  if (!run.chosen().message.empty()) notes.push_back(r.values.method + ": " + run.chosen().message);
  return notes;
}

/// The user's configuration with the new installation: comments and layout kept.
std::string written_config(const CalibrationJobRequest& r, const calibration::CalibrationRun& run) {
  const std::string inputs =
      (r.fixes_path.empty() ? "recording " + r.wav_path + " (" + std::to_string(r.passes) + " passes)"
                            : "fixes " + r.fixes_path) +
      ", navigation " + r.nav_path + ", configuration " + r.config_path;
  auto edit = calibration::installation_config_edit(run, r.values.estimate_lever_arm, inputs);
  edit.source_dir = fs::absolute(r.config_path).parent_path();
  edit.target_dir = fs::absolute(r.write_config_path).parent_path();
  return io::edit_system_config_text(core::read_text_input(r.config_path), r.config_path, edit);
}

}  // namespace

void plan_calibration_outputs(CalibrationJobRequest& r) {
  if (!r.wav_path.empty()) {
    if (r.out_dir.empty()) throw core::UsageError("--wav needs --out DIR for the fixes of each pass");
    core::check_output_folder("--out", r.out_dir);
    const fs::path dir(r.out_dir);
    if (r.report_path.empty()) r.report_path = (dir / "calibration.json").string();
    if (r.write_config_path.empty()) r.write_config_path = (dir / "calibrated.yaml").string();
    if (r.plot_dir.empty()) r.plot_dir = (dir / "plots").string();
    if (!fs::exists(dir)) fs::create_directory(dir);
  } else if (r.report_path.empty()) {
    throw core::UsageError("--report is required with --fixes");
  }
  core::check_output_file("--report", r.report_path);
  core::check_output_file("--residuals", r.residuals_path);
  core::check_output_file("--write-config", r.write_config_path);
  core::check_output_folder("--plot", r.plot_dir);
  std::error_code ec;
  if (!r.write_config_path.empty() && !r.overwrite_config && fs::equivalent(r.config_path, r.write_config_path, ec)) {
    throw core::UsageError("--write-config " + r.write_config_path +
                           " is the input configuration; give another name or --overwrite-config");
  }
  // --overwrite-config asks for the configuration to be replaced: it is then no protected input.
  std::vector<core::NamedPath> inputs{{"--nav", r.nav_path}};
  if (!r.overwrite_config) inputs.emplace_back("--config", r.config_path);
  if (!r.fixes_path.empty()) inputs.emplace_back("--fixes", r.fixes_path);
  if (!r.wav_path.empty()) inputs.emplace_back("--wav", r.wav_path);
  core::check_output_paths(
      inputs,
      {{"--report", r.report_path}, {"--residuals", r.residuals_path}, {"--write-config", r.write_config_path}});
}

CalibrationJob run_calibration_job(const CalibrationJobRequest& r) {
  CalibrationJob job;
  const auto config = io::load_system_config(r.config_path, r.key_policy);
  job.warnings = config.warnings;
  if (!r.truth_path.empty()) job.truth = io::read_truth_installation(r.truth_path).angles;
  // Survey navigation (geodetic, UTC, NMEA) as `usbl process` reads it.
  const auto navigation = io::read_survey_navigation(r.nav_path, io::NavigationContext::from_config(config)).navigation;
  job.run = calibrate(r, config, navigation, job.passes_text);
  if (job.run.status != calibration::CalibrationRunStatus::ok) {
    job.error = calibration::run_failure_message(job.run, r.config_path, data_path(r), r.nav_path);
    return job;
  }
  const auto& chosen = job.run.chosen();
  if (const auto bad = chosen.sigma ? calibration::unusable_angle_sigmas(*chosen.sigma) : std::nullopt) {
    job.error = data_path(r) + ": method " + r.values.method + ": " + *bad;
    return job;
  }
  job.notes = run_notes(r, job.run);
  job.report_json = core::json_text(calibration::calibration_report_json(job.run));
  if (!r.residuals_path.empty()) job.residuals_csv = calibration::calibration_residuals_csv(job.run);
  if (!r.write_config_path.empty()) job.config_text = written_config(r, job.run);
  return job;
}

void write_calibration_outputs(const CalibrationJobRequest& r, const CalibrationJob& job) {
  core::AtomicOutputFile report(r.report_path);
  report.write(job.report_json);
  std::unique_ptr<core::AtomicOutputFile> residuals, config;
  if (!r.residuals_path.empty()) {
    residuals = std::make_unique<core::AtomicOutputFile>(r.residuals_path);
    residuals->write(job.residuals_csv);
  }
  if (!r.write_config_path.empty()) {
    config = std::make_unique<core::AtomicOutputFile>(r.write_config_path);
    config->write(job.config_text);
  }
  core::commit_together({&report, residuals.get(), config.get()});
}

}  // namespace usbl::simulation
