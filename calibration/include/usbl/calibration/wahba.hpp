#pragma once
/// \file
/// \brief Closed-form installation angles: Wahba's problem solved by SVD.
///
/// The rotation C minimising `sum w_i |u_i - C v_i|^2` over unit observed directions
/// `u_i = P^U / |P^U|` and predicted ones `v_i = P^B / |P^B|` is `C = U diag(1, 1, d) V^T`
/// with `B = sum w_i u_i v_i^T = U S V^T` and `d = det(U) det(V)` (the determinant guard
/// keeps C a rotation rather than a reflection). Directions only, so a range or sound-speed
/// scale error does not bias the angles. No starting guess.
///
/// Outliers (a wrong phase cycle moves a direction by lambda / d) would pull the closed form
/// by tenths of a degree, so it is solved again without the fixes whose direction residual
/// |u_i - C v_i| exceeds `rejection_threshold` robust sigmas, until the kept set stops
/// changing: the same rule, at the same threshold, as the least squares' rejection.
///
/// With a nominal mounting (frames.hpp) C is the full C_B^U and `angles` the misalignment
/// C_B^U(nominal)^T C.

#include <usbl/calibration/observability.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace usbl::calibration {

/// \brief Settings of the closed-form estimator.
struct WahbaConfig {
  /// Minimum fixes and direction spread; every fix has weight 1.
  GeometryCheckOptions geometry;
  /// Fixes whose direction residual exceeds this many robust sigmas (median / 1.1774, the
  /// median of a 2-D Rayleigh) are left out and the closed form solved again; 0 keeps every fix.
  double rejection_threshold = 5.0;
  int max_rejection_rounds = 20;  ///< solves after the first
};

/// \brief Result of the closed form.
struct WahbaResult {
  CalibrationStatus status = CalibrationStatus::ok;
  std::string message;
  positioning::InstallationAngles angles;
  Eigen::Matrix3d C_array_from_vessel = Eigen::Matrix3d::Identity();
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();  ///< of B, descending
  std::size_t fixes_used = 0;
  std::size_t fixes_rejected = 0;  ///< predicted fixes left out as outliers
  int rejection_rounds = 0;        ///< solves after the first
  /// Per observation: used in the final solve.
  std::vector<bool> inlier;
};

/// \brief Closed-form estimator.
class WahbaEstimator {
 public:
  /// \brief Throws std::invalid_argument when geometry.min_fixes < 2, the geometry options are
  /// bad, rejection_threshold is negative or not finite, or max_rejection_rounds < 0.
  explicit WahbaEstimator(WahbaConfig config);
  [[nodiscard]] WahbaResult estimate(const ObservationSet& set) const;

 private:
  WahbaConfig config_;
};

}  // namespace usbl::calibration
