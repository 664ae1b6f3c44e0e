#pragma once
/// \file
/// \brief Measurement noise of one fix, for weighting and for the reported 1-sigma.

#include <Eigen/Core>
#include <optional>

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
  /// Multiplies every direction-cosine sigma, the fixes' own (from their SNR) included: what
  /// variance-component estimation scales the direction group by.
  double direction_cosine_scale = 1.0;

  /// \brief Throws std::invalid_argument (naming the value) unless all are >= 0 and some > 0.
  void validate() const;
};

/// \brief Covariance of the measured (cos_x, cos_y, range) of one fix from the acoustic errors:
/// diag(sc^2, sc^2, sR^2), with sc = `direction_cosine_sigma` when given (a per-fix value,
/// Observation::direction_cosine_sigma) else the model's, times `direction_cosine_scale`. These are the quantities the
/// least-squares residuals are formed in.
[[nodiscard]] Eigen::Matrix3d acoustic_covariance_measured(const NoiseModel& noise,
                                                           std::optional<double> direction_cosine_sigma = std::nullopt);

/// \brief 1-sigma of a direction cosine that carrier phases at post-matched-filter SNR
/// `snr_db` (per element, E/N0) give on this array at `wavelength_m`: each element's phase
/// has sigma 1/sqrt(2 SNR) (the front end's model), and the plane-wave fit of
/// phi_i = theta + 2 pi/lambda p_i.u over the elements has
/// cov(u_xy) = (lambda / 2 pi)^2 / (2 SNR) S^-1, S = sum (p_i - mean)(p_i - mean)^T (xy);
/// the value is the rms of the two cosines' sigmas. For the cross (spacing d) it is
/// lambda / (2 pi d sqrt(SNR)): 1.8e-4 at 50 dB for 14 kHz and d = 0.3 m, which the front end's
/// fixes reproduce within 4 % from 46 to 70 dB (docs/calibration.md). Throws
/// std::invalid_argument when the elements do not span the plane or the inputs are not finite.
[[nodiscard]] double direction_cosine_sigma_from_snr(const Eigen::Ref<const Eigen::Matrix3Xd>& elements_array_m,
                                                     double wavelength_m, double snr_db);

/// \brief Covariance in U of the observed P^U from the acoustic errors: with
/// `p = R (cx, cy, -sqrt(1 - cx^2 - cy^2))`, `Sigma = sR^2 u u^T + sc^2 (Jx Jx^T + Jy Jy^T)`.
[[nodiscard]] Eigen::Matrix3d acoustic_covariance_array(const NoiseModel& noise,
                                                        const Eigen::Ref<const Eigen::Vector3d>& p_array_m);

/// \brief Covariance in G of the vessel position error, diag(sh^2, sh^2, sv^2).
[[nodiscard]] Eigen::Matrix3d navigation_covariance_local(const NoiseModel& noise);

}  // namespace usbl::calibration
