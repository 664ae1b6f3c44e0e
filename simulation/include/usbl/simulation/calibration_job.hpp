#pragma once
/// \file
/// \brief `usbl calibrate` as one call: the inputs read, the run from a fixes file or the
/// passes over a recording, and the report, residuals and configuration texts prepared, so the
/// program only parses, prints and commits. It lives here because the recording form needs
/// the front end and the calibration (see calibration_survey.hpp).

#include <usbl/calibration/calibration_run.hpp>
#include <usbl/core/unknown_keys.hpp>
#include <usbl/positioning/frames.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace usbl::simulation {

/// \brief The inputs, the outputs and the estimator settings of one calibration.
struct CalibrationJobRequest {
  std::string config_path;
  std::string fixes_path;  ///< the fixes of `usbl process`, or
  std::string wav_path;    ///< one recording, calibrated in `passes` passes into `out_dir`
  std::string nav_path;
  std::string truth_path;  ///< optional truth.json of a simulation: the summary shows errors
  std::string out_dir;
  int passes = 2;
  bool overwrite_config = false;  ///< `write_config_path` may be the input configuration
  std::string report_path, residuals_path, write_config_path, plot_dir;
  calibration::CalibrationOptionValues values;
  double max_nav_gap_s = -1.0;  ///< < 0: the configuration's processing.max_nav_gap_s
  core::UnknownKeyPolicy key_policy = core::UnknownKeyPolicy::error;
  std::function<void(int pass, double fraction)> progress;  ///< recording form only
};

/// \brief What the run gave; `error` non-empty when it gave no usable result.
struct CalibrationJob {
  std::vector<std::string> warnings;  ///< of the configuration
  std::optional<positioning::InstallationAngles> truth;
  calibration::CalibrationRun run;
  std::string passes_text;  ///< recording form: one line per pass and its fixes file
  std::string error;
  std::vector<std::string> notes;                       ///< observability, noise-model and method remarks
  std::string report_json, residuals_csv, config_text;  ///< residuals/config empty when not asked
};

/// \brief Names the outputs of the recording form under `out_dir` (calibration.json,
/// calibrated.yaml, plots/), creates that folder, and checks every output before any work.
/// Throws core::UsageError for a command line that cannot be right, std::runtime_error for an
/// output folder that is missing or read-only.
void plan_calibration_outputs(CalibrationJobRequest& request);

/// \brief Reads the inputs, runs the calibration (writing each pass's fixes into `out_dir` in
/// the recording form) and prepares the output texts. Input problems throw naming the file.
[[nodiscard]] CalibrationJob run_calibration_job(const CalibrationJobRequest& request);

/// \brief Writes the report, residuals and configuration together: all new or none.
void write_calibration_outputs(const CalibrationJobRequest& request, const CalibrationJob& job);

}  // namespace usbl::simulation
