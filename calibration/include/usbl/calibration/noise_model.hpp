#pragma once
/// \file
/// \brief Measurement noise of one fix, for weighting and for the reported 1-sigma.

#include <Eigen/Core>

namespace usbl::calibration {

/// \brief 1-sigma errors of one fix. The acoustic part is the front end's: independent errors
/// of the two direction cosines and of the slant range; the navigation part is the RTK error of
/// the vessel position (horizontal per axis, vertical). Only the shape matters for the
/// estimate; the reported sigmas are rescaled by the residuals (posterior variance factor).
struct NoiseModel {
  double direction_cosine_sigma = 2e-4;
  double slant_range_sigma_m = 0.01;
  double horizontal_position_sigma_m = 0.01;
  double vertical_position_sigma_m = 0.02;

  /// \brief Throws std::invalid_argument (naming the value) unless all are >= 0 and some > 0.
  void validate() const;
};

/// \brief Covariance of the measured (cos_x, cos_y, range) of one fix from the acoustic errors:
/// diag(sc^2, sc^2, sR^2). These are the quantities the least-squares residuals are formed in.
[[nodiscard]] Eigen::Matrix3d acoustic_covariance_measured(const NoiseModel& noise);

/// \brief Covariance in U of the observed P^U from the acoustic errors: with
/// `p = R (cx, cy, -sqrt(1 - cx^2 - cy^2))`, `Sigma = sR^2 u u^T + sc^2 (Jx Jx^T + Jy Jy^T)`.
[[nodiscard]] Eigen::Matrix3d acoustic_covariance_array(const NoiseModel& noise,
                                                        const Eigen::Ref<const Eigen::Vector3d>& p_array_m);

/// \brief Covariance in G of the vessel position error, diag(sh^2, sh^2, sv^2).
[[nodiscard]] Eigen::Matrix3d navigation_covariance_local(const NoiseModel& noise);

}  // namespace usbl::calibration
