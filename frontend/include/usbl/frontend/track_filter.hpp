#pragma once
/// \file
/// \brief The per-transponder tracker: a constant-velocity Kalman filter of a position in
/// one frame (G with navigation, else U), and the direction prior it or a known position
/// gives the cycle search (docs/front-end.md, "Prior-aided cycles and the tracker").

#include <usbl/array/cycle_resolution.hpp>

#include <Eigen/Core>
#include <optional>

namespace usbl::frontend {

/// \brief Settings of a TrackFilter.
struct TrackFilterSettings {
  /// Process noise: white acceleration of spectral density accel_sigma^2 x 1 s per axis, so
  /// accel_sigma is the std of the acceleration averaged over one second.
  double accel_sigma_mps2 = 0.2;
  /// A prediction further than this from the last accepted fix is refused, and the next
  /// update starts a new track.
  double max_gap_s = 10.0;
  /// Per-axis std of a new track's velocity.
  double speed_sigma_mps = 2.0;
  /// Angular acceleration of the frame itself (a track in the array frame turns with the
  /// vessel's roll, pitch and yaw): adds rotation_accel x |position| to accel_sigma, in
  /// quadrature. 0 for a track in G.
  double rotation_accel_radps2 = 0.0;
};

/// \brief A predicted or filtered position and its covariance.
struct TrackEstimate {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();
};

/// \brief Constant-velocity Kalman filter, state (position, velocity) in one frame, fed only
/// with positions that passed the caller's integrity test.
class TrackFilter {
 public:
  /// \brief Throws std::invalid_argument naming the setting that is not positive and finite.
  explicit TrackFilter(TrackFilterSettings settings);

  /// \brief The position predicted at `time_s`; empty without a track or beyond max_gap_s
  /// after the last update.
  [[nodiscard]] std::optional<TrackEstimate> predict(double time_s) const;
  /// \brief Chi-square of a measured position against the prediction (3 degrees of freedom),
  /// empty where predict() is.
  [[nodiscard]] std::optional<double> innovation_chi2(double time_s, const Eigen::Ref<const Eigen::Vector3d>& z_m,
                                                      const Eigen::Ref<const Eigen::Matrix3d>& r_m2) const;
  /// \brief Feeds a position with covariance `r_m2`; starts a new track (at rest, velocity
  /// std speed_sigma_mps) when there is none or the gap is longer than max_gap_s. Throws
  /// std::invalid_argument for a non-finite position or covariance.
  void update(double time_s, const Eigen::Ref<const Eigen::Vector3d>& z_m,
              const Eigen::Ref<const Eigen::Matrix3d>& r_m2);
  /// \brief Forgets the track.
  void reset() { active_ = false; }
  /// \brief Updates since the track (re)started.
  [[nodiscard]] int updates() const { return active_ ? updates_ : 0; }

 private:
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  void propagate(double time_s, Vector6& x, Matrix6& p) const;
  TrackFilterSettings settings_;
  bool active_ = false;
  int updates_ = 0;
  double time_s_ = 0.0;
  Vector6 x_ = Vector6::Zero();
  Matrix6 p_ = Matrix6::Zero();
};

/// \brief The direction prior of a position predicted in U with covariance `cov_array_m2`:
/// u = p / |p|, Cov_u = J Cov J^T + angle_sigma^2 (I - u u^T) with J = (I - u u^T) / |p|
/// (angle_sigma: rotations not in the position's covariance, e.g. installation and attitude).
/// Throws std::invalid_argument for a position at the origin or a negative angle sigma.
[[nodiscard]] array::DirectionPrior direction_prior(const Eigen::Ref<const Eigen::Vector3d>& p_array_m,
                                                    const Eigen::Ref<const Eigen::Matrix3d>& cov_array_m2,
                                                    double angle_sigma_rad);

}  // namespace usbl::frontend
