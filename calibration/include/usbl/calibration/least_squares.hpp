#pragma once
/// \file
/// \brief Joint least-squares calibration (Gauss-Newton, robust, with covariance).
///
/// Model of one fix: `P^U = k C_B^U(alpha, beta, gamma) (C_G^B (P_T^G - p_vessel^G) - l^B)`.
/// Always estimated: the three installation angles. Optionally: the transponder positions
/// P_T^G (always for transponders without a surveyed position), a slant-range scale k
/// (sound-speed scale: the range scales with the assumed sound speed; the direction cosines
/// are taken as right), and the horizontal lever arm (l_x, l_y).
///
/// Residuals are formed in the measured quantities of each fix (Observation::measured): the two
/// direction cosines against the components of the predicted unit vector `C_B^U P^B / |P^B|`,
/// and the range against `k |P^B|`. There the front end's errors are additive and zero-mean, so
/// the estimate has no bias from `z = -R sqrt(1 - cx^2 - cy^2)` (second order in the direction
/// noise, large at shallow depression). Each residual is weighted by the inverse of its
/// covariance (NoiseModel: diag(sc^2, sc^2, sR^2) plus the RTK error of the vessel position
/// propagated into the cosines and the range).
///
/// Robustness: iteratively reweighted with a Huber or Cauchy loss on the whitened residual
/// norm, in units of a robust scale (median of the norms / 1.538, the median of a chi
/// distribution with 3 degrees of freedom); fixes beyond `rejection_threshold` robust sigmas
/// are rejected. The final estimate is plain weighted least squares on the kept fixes, and its
/// covariance `s0^2 H^-1` (H the Gauss-Newton information, s0^2 the posterior variance factor)
/// gives every parameter's 1-sigma.
///
/// Noise levels: by default (LeastSquaresConfig::variance_components) the NoiseModel is only
/// the prior. The variances of the groups (direction cosines, slant range, horizontal and
/// vertical navigation) are estimated from the residuals (variance_components.hpp): after each
/// robust solve every group is scaled by its weighted square sum over its redundancy number
/// and the estimate solved again, until each group's residuals match its noise. The weights and
/// the covariance then use the estimated noise (LeastSquaresResult::estimated_noise).

#include <usbl/calibration/noise_model.hpp>
#include <usbl/calibration/observability.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/variance_components.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace usbl::calibration {

/// \brief Robust loss on the whitened residual norm.
enum class RobustLoss { none, huber, cauchy };

[[nodiscard]] std::string_view to_string(RobustLoss loss);

/// \brief The model of the vessel position errors (the NoiseModel's RTK sigmas).
enum class NavigationErrors {
  /// Each fix has its own error of the full sigma, independent of the others.
  per_fix,
  /// The errors belong to the navigation records (sigma each, correlation
  /// exp(-|dt| / navigation_correlation_time_s) between records, none when that is 0); a fix's
  /// error is the interpolation of its two records' (Observation::nav_record ...). A fix
  /// between two white records then has (1 - f)^2 + f^2 of the variance, and fixes between the
  /// same records share their error: the two transponders of a ping, 1 ms apart with 50 ms
  /// records, have one error. The weights use each fix's variance; the covariance is the
  /// sandwich H^-1 (H + cross terms) H^-1 with the shared parts. On the paper scenario the
  /// per_fix model leaves the sigmas of the RTK part 20-25 % short.
  per_record,
};

/// \brief Settings of the joint estimator.
struct LeastSquaresConfig {
  NoiseModel noise;
  bool estimate_transponder_positions = false;  ///< also for surveyed ones (unsurveyed: always)
  bool estimate_range_scale = false;            ///< sound-speed (slant-range) scale factor k
  bool estimate_horizontal_lever_arm = false;   ///< l_x, l_y
  RobustLoss loss = RobustLoss::huber;
  double robust_threshold = 3.0;      ///< loss corner, in robust sigmas of the whitened norm
  double rejection_threshold = 5.0;   ///< fixes beyond this many robust sigmas are rejected
  /// Fixes predicted so close to the array plane that noise can push the measured cosines past
  /// the unit circle (where the front end reports no fix) are left out: the front end's loss
  /// there is one-sided and would bias the rest. Kept: `s = -u_z >= sqrt(2 m sigma(cos))` of the
  /// prediction, m this many direction sigmas (0: keep all).
  double horizon_margin_sigmas = 3.0;
  int max_iterations = 100;
  double step_tolerance = 1e-12;      ///< stop when every scaled step is below this
  /// Where the RTK position errors live (NavigationErrors).
  NavigationErrors navigation_errors = NavigationErrors::per_fix;
  /// With per_record: correlation time of the records' position errors (s; 0: independent from
  /// record to record). Real RTK errors wander over seconds to minutes.
  double navigation_correlation_time_s = 0.0;
  std::optional<positioning::InstallationAngles> initial_angles;  ///< default: closed form
  GeometryCheckOptions geometry;
  /// Estimate the groups' noise from the residuals (on by default; `noise` is then the prior).
  VarianceComponentConfig variance_components;
};

/// \brief Result of the joint estimator.
struct LeastSquaresResult {
  CalibrationStatus status = CalibrationStatus::ok;
  std::string message;                       ///< problems, or notes on weak parameters
  positioning::InstallationAngles angles;
  positioning::InstallationAngles angle_sigmas;  ///< 1-sigma of each angle (rad)
  std::vector<std::optional<Eigen::Vector3d>> transponder_positions_local_m;  ///< used (surveyed or estimated)
  std::vector<std::optional<Eigen::Vector3d>> transponder_position_sigmas_m;  ///< only for estimated ones
  double range_scale = 1.0;
  double range_scale_sigma = 0.0;
  Eigen::Vector3d lever_arm_vessel_m = Eigen::Vector3d::Zero();  ///< used (configured or estimated x, y)
  Eigen::Vector2d lever_arm_sigma_m = Eigen::Vector2d::Zero();
  std::vector<std::string> parameter_names;  ///< order of `covariance`
  Eigen::MatrixXd covariance;
  double posterior_variance_factor = 1.0;    ///< s0^2: chi^2 / degrees of freedom
  double robust_scale = 1.0;                 ///< final robust sigma of the whitened norm
  std::vector<bool> inlier;                  ///< per observation
  std::size_t fixes_used = 0;
  std::size_t fixes_rejected = 0;
  std::size_t fixes_near_horizon = 0;        ///< of the rejected: left out by horizon_margin_sigmas
  /// The near-plane band left out: fixes predicted closer than this to the array plane (on
  /// the transponders' side, frames.hpp target_half_space); 0 when the exclusion is off.
  double near_plane_limit_deg = 0.0;
  int iterations = 0;
  /// Pairs of used fixes whose navigation errors the covariance counts as correlated.
  std::size_t correlated_navigation_pairs = 0;
  /// The noise the final weights and covariance use: the configured one, or with
  /// variance-component estimation its estimate.
  NoiseModel estimated_noise;
  /// Per group (NoiseGroup order): prior and estimated sigma, redundancy; empty when off.
  std::vector<NoiseGroupEstimate> noise_groups;
  int variance_component_iterations = 0;  ///< re-solves with updated variances
  bool variance_components_converged = true;
};

/// \brief The joint estimator.
class LeastSquaresEstimator {
 public:
  /// \brief Throws std::invalid_argument naming a bad setting (noise, thresholds, iterations).
  explicit LeastSquaresEstimator(LeastSquaresConfig config);
  [[nodiscard]] LeastSquaresResult estimate(const ObservationSet& set) const;
  [[nodiscard]] const LeastSquaresConfig& config() const { return config_; }

 private:
  LeastSquaresConfig config_;
};

/// \brief First-order 1-sigma of the three angles at a given estimate (angles only, the other
/// parameters held at their configured values), from the same information matrix as the
/// least-squares estimator and scaled by the posterior variance factor of the residuals. Used
/// for the sigmas of the paper and closed-form methods; empty without predicted fixes.
[[nodiscard]] std::optional<positioning::InstallationAngles> angle_sigmas_at(
    const ObservationSet& set, const positioning::InstallationAngles& angles, const NoiseModel& noise);

}  // namespace usbl::calibration
