#pragma once
/// \file
/// \brief Closed-form installation angles: Wahba's problem solved by SVD.
///
/// The rotation C minimising `sum w_i |u_i - C v_i|^2` over unit observed directions
/// `u_i = P^U / |P^U|` and predicted ones `v_i = P^B / |P^B|` is `C = U diag(1, 1, d) V^T`
/// with `B = sum w_i u_i v_i^T = U S V^T` and `d = det(U) det(V)` (the determinant guard
/// keeps C a rotation rather than a reflection). Directions only, so a range or sound-speed
/// scale error does not bias the angles. No iteration, no starting guess.

#include <usbl/calibration/observability.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <string>

namespace usbl::calibration {

/// \brief Settings of the closed-form estimator.
struct WahbaConfig {
  /// Minimum fixes and direction spread; every fix has weight 1.
  GeometryCheckOptions geometry;
};

/// \brief Result of the closed form.
struct WahbaResult {
  CalibrationStatus status = CalibrationStatus::ok;
  std::string message;
  positioning::InstallationAngles angles;
  Eigen::Matrix3d C_array_from_vessel = Eigen::Matrix3d::Identity();
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();  ///< of B, descending
  std::size_t fixes_used = 0;
};

/// \brief Closed-form estimator.
class WahbaEstimator {
 public:
  /// \brief Throws std::invalid_argument when geometry.min_fixes < 2 or the geometry options are bad.
  explicit WahbaEstimator(WahbaConfig config);
  [[nodiscard]] WahbaResult estimate(const ObservationSet& set) const;

 private:
  WahbaConfig config_;
};

}  // namespace usbl::calibration
