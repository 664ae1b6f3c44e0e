#pragma once
/// \file
/// \brief The paper's incremental iteration (Section IV, Fig. 20), generalised to arbitrary tracks.
///
/// Each iteration, in the order of Table 5 (roll, pitch, heading), corrects the observations
/// with the accumulated angles, `q = (C_B^U)^T P^U`, estimates one single-axis increment by
/// comparing q with the prediction P^B, adds it to the accumulated angle and corrects again:
/// - roll (Eq. 58-59): from the difference of the two vertically stacked transponders seen in
///   the same ping, the angle in the x-z plane from `P1^B - P2^B` to `q1 - q2`; for the
///   paper's geometry (difference (0, 0, dh)) this is `asin(dx / dh)` of Eq. 59;
/// - pitch (Eq. 63): the angle in the y-z plane from P^B to q (for P^B = (L, 0, -h),
///   `atan(q_y / q_z)`);
/// - heading (Eq. 67): the angle in the x-y plane from P^B to q (for P^B = (L, 0, -h),
///   `atan(-q_y / q_x)`).
/// Over many fixes each increment is `atan2(sum cross, sum dot)`: the least-squares
/// single-axis rotation in that plane (fixes weighted by their length in the plane, so fixes
/// that see the transponder nearly along the axis, and carry no information, weigh nothing).
/// The iteration stops when every increment is below its threshold.

#include <usbl/calibration/observability.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/positioning/rotations.hpp>

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace usbl::calibration {

/// \brief Settings of the paper's method. The thresholds are in degrees, the unit of the
/// paper's Table 5 (its first increments are about 2, the true angle in degrees): Section V
/// uses 1e-5 deg for roll and heading and 1e-6 deg for pitch.
struct PaperMethodConfig {
  double roll_threshold_deg = 1e-5;
  double pitch_threshold_deg = 1e-6;
  double heading_threshold_deg = 1e-5;
  int max_iterations = 100;
  /// Transponder pair for the roll step (upper, lower); empty: the first two surveyed
  /// transponders (config order) seen in the same pings.
  std::optional<std::string> upper_transponder;
  std::optional<std::string> lower_transponder;
  /// Largest horizontal separation of the roll pair per metre of vertical separation; a pair
  /// beyond it is refused (no_dual_transponder). The paper's pair is exactly vertical; far from
  /// vertical the roll step mixes in heading and need not converge. Default: no limit (the
  /// iteration then reports not_converged); `usbl calibrate` uses 0.1 (5.7 deg from vertical).
  double max_pair_tilt = std::numeric_limits<double>::infinity();
  /// Pitch and heading from transponder 1 only (the paper) or from every surveyed transponder.
  bool pitch_heading_from_all_transponders = false;
  std::size_t min_fixes = 10;
};

/// \brief One row of Table 5: the increments of one iteration.
struct PaperIteration {
  double roll_increment_rad = 0.0;
  double pitch_increment_rad = 0.0;
  double heading_increment_rad = 0.0;
};

/// \brief Result of the paper's method.
struct PaperMethodResult {
  CalibrationStatus status = CalibrationStatus::ok;
  std::string message;
  positioning::InstallationAngles angles;   ///< accumulated increments
  std::vector<PaperIteration> iterations;   ///< Table 5
  std::size_t pairs_used = 0;               ///< dual-transponder pings used for roll
  std::size_t fixes_used = 0;               ///< fixes used for pitch and heading
};

/// \brief The paper's incremental estimator.
class PaperMethod {
 public:
  /// \brief Throws std::invalid_argument when a threshold is not positive, max_iterations < 1,
  /// max_pair_tilt < 0, or only one of the two roll transponders is named.
  explicit PaperMethod(PaperMethodConfig config);
  /// \brief Starts from zero angles (the paper: accumulate all increments). Checks the
  /// transponders (two surveyed for roll) and the geometry (assess_geometry) first.
  [[nodiscard]] PaperMethodResult estimate(const ObservationSet& set) const;
  [[nodiscard]] const PaperMethodConfig& config() const { return config_; }

 private:
  PaperMethodConfig config_;
};

}  // namespace usbl::calibration
