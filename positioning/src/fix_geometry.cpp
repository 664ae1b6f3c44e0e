#include <usbl/positioning/fix_geometry.hpp>

#include <cmath>

namespace usbl::positioning {

double slant_range_m(double sound_speed_mps, double t_tx_s, double t_rx_s, double turnaround_s) {
  return 0.5 * sound_speed_mps * (t_rx_s - t_tx_s - turnaround_s);
}

double reply_arrival_s(double sound_speed_mps, double t_tx_s, double slant_range_m, double turnaround_s) {
  return t_tx_s + turnaround_s + 2.0 * slant_range_m / sound_speed_mps;
}

double z_sign(TargetHalfSpace half_space) {
  return half_space == TargetHalfSpace::positive_z ? 1.0 : -1.0;
}

std::optional<Eigen::Vector3d> position_array_m(double slant_range_m, double cos_x, double cos_y,
                                                TargetHalfSpace half_space) {
  const double horizontal_sq = cos_x * cos_x + cos_y * cos_y;
  if (!(slant_range_m > 0.0) || !std::isfinite(horizontal_sq) || horizontal_sq > 1.0 + 1e-9) return std::nullopt;
  const double x_m = slant_range_m * cos_x;
  const double y_m = slant_range_m * cos_y;
  const double z_m = z_sign(half_space) * slant_range_m * std::sqrt(std::max(0.0, 1.0 - horizontal_sq));
  return Eigen::Vector3d(x_m, y_m, z_m);
}

double horizontal_azimuth_from_x_rad(double cos_x, double cos_y) { return std::atan2(cos_y, cos_x); }

Eigen::Vector3d position_from_slant_azimuth_pitch(const SlantAzimuthPitch& sap) {
  const double horizontal_m = sap.slant_range_m * std::cos(sap.depression_rad);
  return {horizontal_m * std::sin(sap.azimuth_rad), horizontal_m * std::cos(sap.azimuth_rad),
          -sap.slant_range_m * std::sin(sap.depression_rad)};
}

SlantAzimuthPitch slant_azimuth_pitch_from_position(const Eigen::Ref<const Eigen::Vector3d>& p_array_m) {
  SlantAzimuthPitch sap;
  sap.slant_range_m = p_array_m.norm();
  sap.azimuth_rad = std::atan2(p_array_m.x(), p_array_m.y());
  sap.depression_rad = std::atan2(-p_array_m.z(), p_array_m.head<2>().norm());
  return sap;
}

}  // namespace usbl::positioning
