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
/// by tenths of a degree. The closed form cannot tell them apart well itself: its direction
/// residual has one scale for every fix, while the noise of a fix in direction grows with its
/// SNR and its RTK error with the inverse range, so a rejection on that residual also drops
/// good close-range fixes. As a method of its own it is therefore solved on the least squares'
/// inliers (`wahba_on_least_squares_inliers`), the fixes the whitened, per-fix-weighted
/// rejection keeps. `estimate(set)` alone has a simpler loop (solve again without the fixes
/// whose |u_i - C v_i| exceeds `rejection_threshold` robust sigmas, until the kept set stops
/// changing), which is what the least squares starts from before it has inliers.
///
/// With a nominal mounting (frames.hpp) C is the full C_B^U and `angles` the misalignment
/// C_B^U(nominal)^T C.

#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/observability.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <string>
#include <string_view>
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

/// \brief Which fixes the closed form was solved on.
enum class WahbaRejection {
  none,                   ///< every usable fix (rejection_threshold 0)
  own_loop,               ///< its own loop on the direction residual (rejection_threshold)
  least_squares_inliers,  ///< the least squares' inliers
};

[[nodiscard]] std::string_view to_string(WahbaRejection rejection);

/// \brief Result of the closed form.
struct WahbaResult {
  CalibrationStatus status = CalibrationStatus::ok;
  std::string message;
  positioning::InstallationAngles angles;
  Eigen::Matrix3d C_array_from_vessel = Eigen::Matrix3d::Identity();
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();  ///< of B, descending
  std::size_t fixes_used = 0;
  std::size_t fixes_rejected = 0;  ///< predicted fixes left out as outliers
  int rejection_rounds = 0;        ///< solves after the first (own loop)
  WahbaRejection rejection = WahbaRejection::none;
  /// Per observation: used in the final solve.
  std::vector<bool> inlier;
};

/// \brief Closed-form estimator.
class WahbaEstimator {
 public:
  /// \brief Throws std::invalid_argument when geometry.min_fixes < 2, the geometry options are
  /// bad, rejection_threshold is negative or not finite, or max_rejection_rounds < 0.
  explicit WahbaEstimator(WahbaConfig config);
  /// \brief Closed form with its own rejection loop (or none, rejection_threshold 0).
  [[nodiscard]] WahbaResult estimate(const ObservationSet& set) const;
  /// \brief Closed form on the usable fixes marked in `keep` (one flag per observation; the
  /// least squares' inliers), without a rejection of its own. Too few of them is
  /// too_few_fixes. Throws std::invalid_argument when keep's size is not the observations'.
  [[nodiscard]] WahbaResult estimate(const ObservationSet& set, const std::vector<bool>& keep) const;

 private:
  WahbaConfig config_;
};

/// \brief The closed form as a method: solved on the least squares' inliers. `lsq` is a least
/// squares already run on `set` (as `usbl calibrate` does for every method); without one, or
/// when it stopped before deciding its inliers, `LeastSquaresEstimator(lsq_config)` is run here
/// for them. When the least squares has no inliers at all (it failed before solving), the
/// closed form falls back to its own loop and its message says so.
[[nodiscard]] WahbaResult wahba_on_least_squares_inliers(const ObservationSet& set, const WahbaConfig& config,
                                                         const LeastSquaresConfig& lsq_config,
                                                         const LeastSquaresResult* lsq = nullptr);

}  // namespace usbl::calibration
