#pragma once
/// \file
/// \brief The survey planner of `usbl plan`: what each candidate calibration pattern will
/// give, before anyone sails it.
///
/// For each pattern of the plan file the vessel's poses at the ping times are laid out (lines
/// sailed at the pattern's speed with the heading along the line, a circle with the heading on
/// the tangent, or a recorded track with its own attitude), and the noise-free fixes of every
/// listed transponder are formed with the configuration's installation as the truth. The
/// joint least-squares estimator of `usbl calibrate` (same noise model, same per-record
/// navigation errors, same near-plane band) is run on them: with residuals of zero its
/// covariance is the unscaled inverse information `H^-1` (with the shared-navigation sandwich),
/// the sigma the calibration would report for fixes with exactly the assumed noise. The
/// planner then reports each angle's sigma, the correlations, the condition of the
/// problem, the fixes lost near the array plane, what cannot be separated (in words), and,
/// with a sound-velocity profile in the configuration, how far the rays bend at the
/// farthest fix against one fix's direction noise.

#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/observability.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/plan_file.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace usbl::calibration {

/// \brief The vessel at one ping of a pattern.
struct PlannedPing {
  double time_s = 0.0;
  positioning::VesselPose pose;
};

/// \brief The pings of a pattern and the distance sailed.
struct PatternTrack {
  std::vector<PlannedPing> pings;
  double length_m = 0.0;
};

/// \brief Lays out the pings of `pattern` (vessel swell from the plan). Throws
/// std::invalid_argument when the pattern yields fewer than 2 pings.
[[nodiscard]] PatternTrack pattern_track(const io::PlanPattern& pattern, const io::PlanFile& plan);

/// \brief How the fixes of a pattern were formed.
struct PatternFixCounts {
  std::size_t fixes_total = 0;        ///< pings x transponders
  std::size_t fixes_above_plane = 0;  ///< within 1 deg of the array plane or above: no fix from the front end
};

/// \brief The observations of a pattern: noise-free without `noise_rng`, else with the plan's
/// noise drawn (direction cosines, slant range, and one RTK position error per ping shared
/// by its transponders), as the fix-level model of the estimator assumes.
[[nodiscard]] ObservationSet pattern_observations(const io::SystemConfig& config, const io::PlanFile& plan,
                                                  const io::PlanPattern& pattern, const PatternTrack& track,
                                                  std::mt19937_64* noise_rng = nullptr,
                                                  PatternFixCounts* counts = nullptr);

/// \brief The least-squares settings `usbl calibrate` would use with the plan's noise and estimates.
[[nodiscard]] LeastSquaresConfig planner_estimator_config(const io::PlanFile& plan);

/// \brief Refraction at the farthest fix of a pattern (with a profile in the configuration).
struct RefractionCheck {
  std::string transponder;
  double horizontal_m = 0.0;         ///< of the farthest fix
  double depth_difference_m = 0.0;   ///< transponder below the acoustic centre
  bool reachable = true;             ///< false: no downward ray reaches it (the ray turns first)
  double bending_rad = 0.0;          ///< arrival angle of the eigenray minus the straight line's
  double direction_noise_rad = 0.0;  ///< one fix's direction noise at that angle
  /// Farthest horizontal distance at which the bending stays within the noise (a search
  /// over the pattern's span; empty when even the nearest fix exceeds it).
  std::optional<double> max_horizontal_within_noise_m;
};

/// \brief What one pattern will give.
struct PatternPrediction {
  std::string name;
  io::PlanPatternType type = io::PlanPatternType::line;
  /// ok: every parameter is determined; otherwise the estimator's status and, in `message`,
  /// what cannot be separated and why.
  CalibrationStatus status = CalibrationStatus::ok;
  std::string message;
  positioning::InstallationAngles angle_sigmas;  ///< predicted 1-sigma (rad); zero when not ok
  Eigen::Matrix3d angle_correlation = Eigen::Matrix3d::Identity();
  std::vector<std::string> parameter_names;
  Eigen::MatrixXd covariance;  ///< all estimated parameters (order of parameter_names)
  /// Largest over smallest eigenvalue of the parameters' correlation matrix (1: independent).
  double condition_number = 0.0;
  /// The least determined combination of parameters, in words ("0.71 heading - 0.70 roll").
  std::string weakest_combination;
  std::size_t pings = 0;
  std::size_t fixes_total = 0;
  std::size_t fixes_above_plane = 0;  ///< within 1 deg of the plane or above (never fixes)
  std::size_t fixes_near_plane = 0;   ///< left out by the estimator's near-plane band
  std::size_t fixes_used = 0;
  double duration_s = 0.0;
  double length_m = 0.0;
  double max_horizontal_m = 0.0;  ///< farthest horizontal distance array to transponder
  std::optional<RefractionCheck> refraction;
  std::vector<std::string> warnings;  ///< in words: shallow water, long lines, weak angles
};

/// \brief The candidate patterns side by side.
struct SurveyPlan {
  std::vector<PatternPrediction> patterns;
  std::optional<std::size_t> best;  ///< smallest largest-angle sigma among the ok patterns
  std::vector<std::string> notes;   ///< remarks on the whole plan (no profile, ...)
};

/// \brief The planner.
class SurveyPlanner {
 public:
  /// \brief Throws std::invalid_argument naming the problem: no patterns, a pattern naming
  /// a transponder the configuration does not have, or one without a surveyed position.
  SurveyPlanner(io::SystemConfig config, io::PlanFile plan);
  [[nodiscard]] SurveyPlan process() const;
  [[nodiscard]] PatternPrediction predict(const io::PlanPattern& pattern) const;

 private:
  io::SystemConfig config_;
  io::PlanFile plan_;
};

}  // namespace usbl::calibration

#include <usbl/core/json.hpp>
#include <usbl/io/gnuplot_figure.hpp>

namespace usbl::calibration {

/// \brief The comparison table for standard output: one row per pattern (sigmas in deg), then
/// each pattern's correlations, what it cannot determine, and its warnings.
[[nodiscard]] std::string survey_plan_table_text(const SurveyPlan& plan);
/// \brief The plan as a JSON document (docs/formats.md, "usbl plan report").
[[nodiscard]] core::Json survey_plan_json(const SurveyPlan& plan);
/// \brief One CSV row per pattern (header first; sigmas in deg).
[[nodiscard]] std::string survey_plan_csv_text(const SurveyPlan& plan);
/// \brief Each angle's predicted sigma per pattern (log scale; patterns that cannot determine
/// the angles are left out).
[[nodiscard]] io::PlotSpec survey_plan_plot(const SurveyPlan& plan);

}  // namespace usbl::calibration
