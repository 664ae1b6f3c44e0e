#include <usbl/frontend/track_filter.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace usbl::frontend {
namespace {

void check_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("tracker ") + name + " must be positive and finite, got " +
                                std::to_string(value));
  }
}

}  // namespace

TrackFilter::TrackFilter(TrackFilterSettings settings) : settings_(settings) {
  check_positive(settings.accel_sigma_mps2, "accel_sigma_mps2");
  check_positive(settings.max_gap_s, "max_gap_s");
  check_positive(settings.speed_sigma_mps, "speed_sigma_mps");
  if (!(settings.rotation_accel_radps2 >= 0.0) || !std::isfinite(settings.rotation_accel_radps2)) {
    throw std::invalid_argument("tracker rotation_accel_radps2 must be >= 0 and finite, got " +
                                std::to_string(settings.rotation_accel_radps2));
  }
}

void TrackFilter::propagate(double time_s, Vector6& x, Matrix6& p) const {
  // Fixes of one transponder come in time order; a reply that arrives before the previous
  // one's (a split recording) is predicted at the last time, not backwards.
  const double dt = std::max(time_s - time_s_, 0.0);
  Matrix6 f = Matrix6::Identity();
  f.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  // Continuous white acceleration of density q = accel_sigma^2 x 1 s, plus what the frame's
  // own rotation makes of a position at this distance.
  const double rotation_mps2 = settings_.rotation_accel_radps2 * x.head<3>().norm();
  const double q = settings_.accel_sigma_mps2 * settings_.accel_sigma_mps2 + rotation_mps2 * rotation_mps2;
  Matrix6 noise = Matrix6::Zero();
  noise.topLeftCorner<3, 3>() = q * dt * dt * dt / 3.0 * Eigen::Matrix3d::Identity();
  noise.topRightCorner<3, 3>() = q * dt * dt / 2.0 * Eigen::Matrix3d::Identity();
  noise.bottomLeftCorner<3, 3>() = noise.topRightCorner<3, 3>();
  noise.bottomRightCorner<3, 3>() = q * dt * Eigen::Matrix3d::Identity();
  x = f * x;
  p = f * p * f.transpose() + noise;
}

std::optional<TrackEstimate> TrackFilter::predict(double time_s) const {
  if (!active_ || !(time_s - time_s_ <= settings_.max_gap_s)) return std::nullopt;
  Vector6 x = x_;
  Matrix6 p = p_;
  propagate(time_s, x, p);
  return TrackEstimate{x.head<3>(), p.topLeftCorner<3, 3>()};
}

std::optional<double> TrackFilter::innovation_chi2(double time_s, const Eigen::Ref<const Eigen::Vector3d>& z_m,
                                                   const Eigen::Ref<const Eigen::Matrix3d>& r_m2) const {
  const auto predicted = predict(time_s);
  if (!predicted) return std::nullopt;
  const Eigen::Vector3d v = z_m - predicted->position_m;
  const Eigen::Matrix3d s = predicted->covariance_m2 + r_m2;
  return v.dot(s.ldlt().solve(v));
}

void TrackFilter::update(double time_s, const Eigen::Ref<const Eigen::Vector3d>& z_m,
                         const Eigen::Ref<const Eigen::Matrix3d>& r_m2) {
  if (!z_m.allFinite() || !r_m2.allFinite() || !std::isfinite(time_s)) {
    throw std::invalid_argument("tracker update needs a finite time, position and covariance");
  }
  if (!active_ || !(time_s - time_s_ <= settings_.max_gap_s)) {
    x_.head<3>() = z_m;
    x_.tail<3>().setZero();
    p_.setZero();
    p_.topLeftCorner<3, 3>() = r_m2;
    p_.bottomRightCorner<3, 3>() = settings_.speed_sigma_mps * settings_.speed_sigma_mps * Eigen::Matrix3d::Identity();
    time_s_ = time_s;
    active_ = true;
    updates_ = 1;
    return;
  }
  propagate(time_s, x_, p_);
  time_s_ = std::max(time_s, time_s_);
  Eigen::Matrix<double, 3, 6> h = Eigen::Matrix<double, 3, 6>::Zero();
  h.leftCols<3>().setIdentity();
  const Eigen::Matrix3d s = h * p_ * h.transpose() + r_m2;
  const Eigen::Matrix<double, 6, 3> gain = p_ * h.transpose() * s.inverse();
  x_ += gain * (z_m - h * x_);
  // Joseph form: stays symmetric and positive with the very different scales of a coarse
  // (metres) and a fine (centimetres) fix.
  const Matrix6 i_kh = Matrix6::Identity() - gain * h;
  p_ = i_kh * p_ * i_kh.transpose() + gain * r_m2 * gain.transpose();
  ++updates_;
}

array::DirectionPrior direction_prior(const Eigen::Ref<const Eigen::Vector3d>& p_array_m,
                                      const Eigen::Ref<const Eigen::Matrix3d>& cov_array_m2, double angle_sigma_rad) {
  const double range_m = p_array_m.norm();
  if (!(range_m > 0.0) || !std::isfinite(range_m)) {
    throw std::invalid_argument(
        "direction prior needs a position away from the array, got |p| = " + std::to_string(range_m) + " m");
  }
  if (!(angle_sigma_rad >= 0.0)) {
    throw std::invalid_argument("direction prior angle sigma must be >= 0, got " + std::to_string(angle_sigma_rad));
  }
  array::DirectionPrior prior;
  prior.u_array = p_array_m / range_m;
  const Eigen::Matrix3d tangent = Eigen::Matrix3d::Identity() - prior.u_array * prior.u_array.transpose();
  const Eigen::Matrix3d j = tangent / range_m;
  prior.covariance = j * cov_array_m2 * j.transpose() + angle_sigma_rad * angle_sigma_rad * tangent;
  return prior;
}

}  // namespace usbl::frontend
