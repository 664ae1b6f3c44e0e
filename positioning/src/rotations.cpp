#include <usbl/positioning/rotations.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace usbl::positioning {

Eigen::Matrix3d rot_x(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}

Eigen::Matrix3d rot_y(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}

Eigen::Matrix3d rot_z(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d C_local_from_vessel(const VesselAttitude& attitude) {
  return rot_z(-attitude.heading_rad) * rot_x(attitude.pitch_rad) * rot_y(attitude.roll_rad);
}

Eigen::Matrix3d C_array_from_vessel_heading(double heading_rad) {
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  Eigen::Matrix3d m;
  m << c, s, 0, -s, c, 0, 0, 0, 1;
  return m;
}

Eigen::Matrix3d C_array_from_vessel_pitch(double pitch_rad) {
  const double c = std::cos(pitch_rad), s = std::sin(pitch_rad);
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, c, s, 0, -s, c;
  return m;
}

Eigen::Matrix3d C_array_from_vessel_roll(double roll_rad) {
  // conventions.md: the printed Eq. 34 has the sign of sin(gamma) flipped.
  const double c = std::cos(roll_rad), s = std::sin(roll_rad);
  Eigen::Matrix3d m;
  m << c, 0, s, 0, 1, 0, -s, 0, c;
  return m;
}

Eigen::Matrix3d C_array_from_vessel(const InstallationAngles& angles) {
  return C_array_from_vessel_roll(angles.roll_rad) * C_array_from_vessel_pitch(angles.pitch_rad) *
         C_array_from_vessel_heading(angles.heading_rad);
}

InstallationAngles installation_angles_from_matrix(const Eigen::Ref<const Eigen::Matrix3d>& C) {
  // C = Ry(g) Rx(-b) Rz(-a): row 1 is [-cb sa, cb ca, sb]; column 2 is [sg cb, sb, cg cb].
  InstallationAngles angles;
  angles.pitch_rad = std::asin(std::clamp(C(1, 2), -1.0, 1.0));
  angles.heading_rad = std::atan2(-C(1, 0), C(1, 1));
  angles.roll_rad = std::atan2(C(0, 2), C(2, 2));
  return angles;
}

double normalized_angle_deg(double angle_deg) {
  if (!std::isfinite(angle_deg)) return angle_deg;
  // remainder() is exact and lands in [-180, 180]; -180 is the one end the interval leaves out.
  const double wrapped = std::remainder(angle_deg, 360.0);
  return wrapped <= -180.0 ? wrapped + 360.0 : wrapped;
}

double normalized_angle_rad(double angle_rad) {
  if (!std::isfinite(angle_rad)) return angle_rad;
  const double wrapped = std::remainder(angle_rad, 2.0 * std::numbers::pi);
  return wrapped <= -std::numbers::pi ? wrapped + 2.0 * std::numbers::pi : wrapped;
}

InstallationAngles normalized_angles(const InstallationAngles& angles) {
  return {normalized_angle_rad(angles.heading_rad), normalized_angle_rad(angles.pitch_rad),
          normalized_angle_rad(angles.roll_rad)};
}

Eigen::Matrix3d nearest_rotation(const Eigen::Ref<const Eigen::Matrix3d>& matrix) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(matrix, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

}  // namespace usbl::positioning
