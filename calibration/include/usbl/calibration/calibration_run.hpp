#pragma once
/// \file
/// \brief The calibration of `usbl calibrate`: all three estimators on one set of fixes, each
/// method's outcome and horizontal errors, and the chosen method's residuals per fix.

#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/noise_model.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/paper_method.hpp>
#include <usbl/calibration/wahba.hpp>
#include <usbl/core/json.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/gnuplot_figure.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace usbl::calibration {

/// \brief The three estimators.
enum class CalibrationMethod { paper, wahba, lsq };

[[nodiscard]] std::string_view to_string(CalibrationMethod method);
/// \brief Inverse of to_string(); empty for an unknown name.
[[nodiscard]] std::optional<CalibrationMethod> calibration_method_from_string(std::string_view name);

/// \brief What to estimate and how the fixes are weighted.
struct CalibrationRequest {
  CalibrationMethod method = CalibrationMethod::lsq;  ///< whose angles and residuals are reported first
  /// `--method all`: the report and the summary put the three methods side by side at the
  /// top; `method` (lsq) still gives the top-level angles, the residuals and --write-config.
  bool all_methods = false;
  std::size_t min_fixes = 10;
  bool direction_sigma_from_snr =
      true;                             ///< each fix's cosine sigma from its snr_db (else noise.direction_cosine_sigma)
  double direction_sigma_floor = 1e-5;  ///< added in quadrature to the SNR's sigma
  /// \brief Navigation gap beyond which a fix is skipped; empty: the configuration's
  /// processing.max_nav_gap_s; 0: no limit.
  std::optional<double> max_nav_gap_s;
  NoiseModel noise;
  bool estimate_transponder_positions = false;  ///< lsq: also the surveyed ones
  bool estimate_range_scale = false;            ///< lsq
  bool estimate_horizontal_lever_arm = false;   ///< lsq
  RobustLoss loss = RobustLoss::huber;
  double rejection_threshold = 5.0;            ///< lsq: robust sigmas
  double navigation_correlation_time_s = 0.0;  ///< lsq: of the navigation records' errors
  /// lsq: estimate the groups' noise from the residuals (`noise` the prior); false: `noise` is taken as it is.
  bool estimate_noise = true;
};

/// \brief Why a calibration produced no result for the chosen method.
enum class CalibrationRunStatus {
  ok,
  unavailable_option,   ///< an estimate the configuration does not allow (a profile with transponder or lever-arm
                        ///< estimation)
  unknown_transponder,  ///< a fix names a transponder the configuration does not have
  no_observations,      ///< too few usable fixes (see `message` and the set's counts)
  method_failed,        ///< the chosen estimator declined (see the method's status)
};

/// \brief One estimator's outcome in a common shape.
struct MethodOutcome {
  CalibrationMethod method = CalibrationMethod::lsq;
  CalibrationStatus status = CalibrationStatus::ok;
  std::string message;
  positioning::Installation installation;
  double range_scale = 1.0;
  std::optional<positioning::InstallationAngles> sigma;  ///< paper, wahba: least-squares information at the estimate
  std::vector<bool> used;                                ///< per observation
  double after_rms_m = 0.0;                              ///< NaN without an estimate
  /// \brief ok or not_converged: an estimate exists (the other statuses carry none).
  [[nodiscard]] bool has_estimate() const {
    return status == CalibrationStatus::ok || status == CalibrationStatus::not_converged;
  }
  [[nodiscard]] std::size_t used_count() const;
};

/// \brief One observation against the chosen method's installation.
struct ResidualRow {
  int ping = 0;
  std::string transponder;
  double t_rx_s = 0.0;
  bool used = false;
  /// \brief P^U - k C_B^U P^B against the reference position (with a profile: the held
  /// ray-traced prediction, both in straight-equivalent form); empty without a reference.
  std::optional<Eigen::Vector3d> residual_array_m;
  std::optional<double> horizontal_error_before_m;
  std::optional<double> horizontal_error_after_m;
};

/// \brief Everything the report, the residuals and the new configuration need.
struct CalibrationRun {
  CalibrationRunStatus status = CalibrationRunStatus::ok;
  std::string message;  ///< why not ok
  CalibrationRequest request;
  ObservationBuildResult observations;  ///< its message notes skipped fixes when ok
  PaperMethodConfig paper_config;
  PaperMethodResult paper;
  WahbaResult wahba;
  LeastSquaresConfig lsq_config;
  LeastSquaresResult lsq;
  /// \brief Horizontal errors are taken against the survey, or (none surveyed) the
  /// least-squares transponder positions.
  bool reference_surveyed = true;
  std::vector<std::optional<Eigen::Vector3d>> reference_local_m;
  double before_rms_m = 0.0;
  std::vector<MethodOutcome> methods;  ///< paper, wahba, lsq
  std::vector<ResidualRow> residuals;  ///< of the chosen method, one per observation

  [[nodiscard]] const MethodOutcome& chosen() const;
};

/// \brief The calibration settings as a user names them (the `usbl calibrate` options, the
/// Python keywords), with the program's defaults; request_from_options() checks and converts.
struct CalibrationOptionValues {
  std::string method = "lsq";  ///< paper, wahba, lsq, or all (side by side; lsq at the top level)
  bool estimate_transponder = false;
  bool estimate_range_scale = false;
  bool estimate_lever_arm = false;
  std::string loss = "huber";            ///< huber, cauchy or none
  double direction_sigma = 2e-4;         ///< 1-sigma of a direction cosine (fixed weights, or fixes without SNR)
  std::string direction_noise = "snr";   ///< snr or fixed
  double direction_sigma_floor = 1e-5;   ///< added in quadrature to the SNR's sigma
  double range_sigma_m = 0.01;
  double rtk_horizontal_sigma_m = 0.01;
  double rtk_vertical_sigma_m = 0.02;
  double rtk_correlation_time_s = 0.0;
  double rejection_sigmas = 5.0;
  bool estimate_noise = true;           ///< the sigmas above are priors of the variance-component estimate
  std::optional<double> max_nav_gap_s;  ///< empty: the configuration's processing.max_nav_gap_s; 0: no limit
  std::size_t min_fixes = 10;
};

/// \brief The request the named settings describe. Throws std::invalid_argument naming the
/// setting for an unknown method, loss or direction-noise name, or min_fixes below 2.
[[nodiscard]] CalibrationRequest request_from_options(const CalibrationOptionValues& values);

/// \brief The one-line message of a run without a result, naming the file the user has to
/// look at (the configuration, the fixes or recording, and the navigation when fixes fell outside it).
[[nodiscard]] std::string run_failure_message(const CalibrationRun& run, const std::string& config_name,
                                              const std::string& fixes_name, const std::string& nav_name);

/// \brief Runs the three estimators. Data that allow no result give a status, not an
/// exception; a bad request (min_fixes 0, negative sigmas) throws std::invalid_argument.
[[nodiscard]] CalibrationRun run_calibration(const io::SystemConfig& config, const positioning::Navigation& navigation,
                                             const std::vector<positioning::Fix>& fixes,
                                             const CalibrationRequest& request);

/// \brief The calibration report (docs/formats.md), numbers with 10 significant digits.
[[nodiscard]] core::Json calibration_report_json(const CalibrationRun& run);

/// \brief A PNG of the run and its file name.
struct CalibrationFigure {
  std::string file;
  io::PlotSpec spec;
};

/// \brief The paper's Fig. 22-24 for this run: accumulated angles per iteration of the paper
/// method (when it iterated), and the first referenced transponder's horizontal and vertical
/// error before and after the chosen method.
[[nodiscard]] std::vector<CalibrationFigure> calibration_figures(const CalibrationRun& run);

}  // namespace usbl::calibration
