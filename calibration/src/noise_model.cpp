#include <usbl/calibration/noise_model.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace usbl::calibration {

void NoiseModel::validate() const {
  const double values[] = {direction_cosine_sigma, slant_range_sigma_m, horizontal_position_sigma_m,
                           vertical_position_sigma_m};
  const char* names[] = {"direction_cosine_sigma", "slant_range_sigma_m", "horizontal_position_sigma_m",
                         "vertical_position_sigma_m"};
  bool any_positive = false;
  for (int i = 0; i < 4; ++i) {
    if (!(values[i] >= 0.0) || !std::isfinite(values[i])) {
      throw std::invalid_argument(std::string("NoiseModel.") + names[i] + " must be finite and >= 0, got " +
                                  std::to_string(values[i]));
    }
    any_positive = any_positive || values[i] > 0.0;
  }
  if (!(direction_cosine_scale > 0.0) || !std::isfinite(direction_cosine_scale)) {
    throw std::invalid_argument("NoiseModel.direction_cosine_scale must be finite and > 0, got " +
                                std::to_string(direction_cosine_scale));
  }
  if (!any_positive) throw std::invalid_argument("NoiseModel: every sigma is 0; at least one must be > 0");
}

double direction_cosine_sigma_from_snr(const Eigen::Ref<const Eigen::Matrix3Xd>& elements_array_m, double wavelength_m,
                                       double snr_db) {
  if (!(wavelength_m > 0.0) || !std::isfinite(wavelength_m)) {
    throw std::invalid_argument("direction_cosine_sigma_from_snr: wavelength_m must be positive, got " +
                                std::to_string(wavelength_m));
  }
  if (!std::isfinite(snr_db)) {
    throw std::invalid_argument("direction_cosine_sigma_from_snr: snr_db must be finite, got " +
                                std::to_string(snr_db));
  }
  const Eigen::Index n = elements_array_m.cols();
  Eigen::Vector2d mean_m = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) mean_m += elements_array_m.col(i).head<2>();
  if (n > 0) mean_m /= static_cast<double>(n);
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d d = elements_array_m.col(i).head<2>() - mean_m;
    S += d * d.transpose();
  }
  const double det = S.determinant();
  if (!(det > 1e-12 * std::max(1e-30, S.trace() * S.trace()))) {
    throw std::invalid_argument("direction_cosine_sigma_from_snr: the " + std::to_string(n) +
                                " elements do not span the horizontal plane");
  }
  const double snr = std::pow(10.0, snr_db / 10.0);
  const double k = wavelength_m / (2.0 * std::numbers::pi);
  const Eigen::Matrix2d cov = (k * k / (2.0 * snr)) * S.inverse();
  return std::sqrt(0.5 * cov.trace());
}

Eigen::Matrix3d acoustic_covariance_measured(const NoiseModel& noise, std::optional<double> direction_cosine_sigma) {
  const double sc = noise.direction_cosine_scale * direction_cosine_sigma.value_or(noise.direction_cosine_sigma);
  const double sc2 = sc * sc;
  const double sr2 = noise.slant_range_sigma_m * noise.slant_range_sigma_m;
  return Eigen::Vector3d(sc2, sc2, sr2).asDiagonal();
}

Eigen::Matrix3d acoustic_covariance_array(const NoiseModel& noise, const Eigen::Ref<const Eigen::Vector3d>& p_array_m) {
  const double range_m = p_array_m.norm();
  if (!(range_m > 0.0)) return Eigen::Matrix3d::Identity() * (noise.slant_range_sigma_m * noise.slant_range_sigma_m);
  const Eigen::Vector3d u = p_array_m / range_m;
  const double cx = u.x();
  const double cy = u.y();
  // z = -R sqrt(1 - cx^2 - cy^2): dz/dcx = R cx / s. Near the horizon s -> 0 and z is
  // unbounded; the floor keeps the matrix finite (such fixes then weigh little in z).
  const double s = std::max(std::sqrt(std::max(0.0, 1.0 - cx * cx - cy * cy)), 1e-3);
  const Eigen::Vector3d j_cx(range_m, 0.0, range_m * cx / s);
  const Eigen::Vector3d j_cy(0.0, range_m, range_m * cy / s);
  const double sc = noise.direction_cosine_scale * noise.direction_cosine_sigma;
  const double sc2 = sc * sc;
  const double sr2 = noise.slant_range_sigma_m * noise.slant_range_sigma_m;
  return sr2 * u * u.transpose() + sc2 * (j_cx * j_cx.transpose() + j_cy * j_cy.transpose());
}

Eigen::Matrix3d navigation_covariance_local(const NoiseModel& noise) {
  const double h2 = noise.horizontal_position_sigma_m * noise.horizontal_position_sigma_m;
  const double v2 = noise.vertical_position_sigma_m * noise.vertical_position_sigma_m;
  return Eigen::Vector3d(h2, h2, v2).asDiagonal();
}

}  // namespace usbl::calibration
