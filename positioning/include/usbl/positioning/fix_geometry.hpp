#pragma once
/// \file
/// \brief Slant range, direction cosines and position in U (paper Eq. 10, 14-20).

#include <Eigen/Core>
#include <optional>

namespace usbl::positioning {

/// \brief Eq. 10 with the transponder's turnaround: `R = c * (t_rx - t_tx - turnaround) / 2`,
/// with `t_rx` the reply's arrival at the acoustic centre.
[[nodiscard]] double slant_range_m(double sound_speed_mps, double t_tx_s, double t_rx_s, double turnaround_s);

/// \brief Inverse of slant_range_m(): the arrival time of the reply at the acoustic centre.
[[nodiscard]] double reply_arrival_s(double sound_speed_mps, double t_tx_s, double slant_range_m,
                                     double turnaround_s);

/// \brief Which side of its x-y plane a planar array takes the transponders to be on: the
/// two are indistinguishable from the phases, so the sign of z is a configuration.
/// negative_z is the paper's case (array looking down, transponders below it).
enum class TargetHalfSpace { negative_z, positive_z };

/// \brief -1 for negative_z, +1 for positive_z.
[[nodiscard]] double z_sign(TargetHalfSpace half_space);

/// \brief Eq. 16-18 with z up (conventions.md): `x = R cos_x, y = R cos_y,
/// z = -sqrt(R^2 - x^2 - y^2)` (transponder below the array; +sqrt for positive_z). Empty
/// when the cosines describe no real direction (`cos_x^2 + cos_y^2 > 1 + 1e-9`) or the range
/// is not positive.
[[nodiscard]] std::optional<Eigen::Vector3d> position_array_m(double slant_range_m, double cos_x, double cos_y,
                                                              TargetHalfSpace half_space = TargetHalfSpace::negative_z);

/// \brief Eq. 19: horizontal azimuth from the x axis toward y, `atan2(cos_y, cos_x)`.
[[nodiscard]] double horizontal_azimuth_from_x_rad(double cos_x, double cos_y);

/// \brief The slant/azimuth/pitch form of Eq. 20 (Fig. 3): azimuth phi measured from +y
/// (bow) toward +x (starboard); pitch psi is the depression below the array plane.
struct SlantAzimuthPitch {
  double slant_range_m = 0.0;
  double azimuth_rad = 0.0;
  double depression_rad = 0.0;
};

/// \brief Eq. 20: `x = R cos(psi) sin(phi), y = R cos(psi) cos(phi), z = -R sin(psi)`.
[[nodiscard]] Eigen::Vector3d position_from_slant_azimuth_pitch(const SlantAzimuthPitch& sap);
/// \brief Inverse of Eq. 20.
[[nodiscard]] SlantAzimuthPitch slant_azimuth_pitch_from_position(const Eigen::Ref<const Eigen::Vector3d>& p_array_m);

}  // namespace usbl::positioning
