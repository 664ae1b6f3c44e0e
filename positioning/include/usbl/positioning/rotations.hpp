#pragma once
/// \file
/// \brief Rotation matrices of the U (array), B (vessel) and G (local ENU) frames.
///
/// Naming: `C_to_from` maps coordinates of frame "from" into frame "to", so
/// `C_array_from_vessel` is the paper's C_B^U and `C_local_from_vessel` is C_B^G.
/// `rot_x/rot_y/rot_z` are *active* right-handed rotations by a positive angle.

#include <usbl/core/units.hpp>

#include <Eigen/Core>

namespace usbl::positioning {

/// \brief Active right-handed rotation about x: [[1,0,0],[0,c,-s],[0,s,c]].
[[nodiscard]] Eigen::Matrix3d rot_x(double angle_rad);
/// \brief Active right-handed rotation about y: [[c,0,s],[0,1,0],[-s,0,c]].
[[nodiscard]] Eigen::Matrix3d rot_y(double angle_rad);
/// \brief Active right-handed rotation about z: [[c,-s,0],[s,c,0],[0,0,1]].
[[nodiscard]] Eigen::Matrix3d rot_z(double angle_rad);

/// \brief Vessel attitude from the navigation data.
/// heading: clockwise from north; pitch: bow up positive; roll: starboard down positive.
struct VesselAttitude {
  double heading_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};

/// \brief C_B^G = Rz(-heading) * Rx(pitch) * Ry(roll): vessel (x stbd, y bow, z up) to ENU.
[[nodiscard]] Eigen::Matrix3d C_local_from_vessel(const VesselAttitude& attitude);

/// \brief Installation angles of the array relative to the vessel (paper III.A).
/// heading alpha: +Y toward -X; pitch beta: +Y toward +Z; roll gamma: +X toward +Z.
struct InstallationAngles {
  double heading_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};

/// \brief Paper Eq. 32: C_B^U(alpha) = [[c,s,0],[-s,c,0],[0,0,1]] (= rot_z(-alpha)).
[[nodiscard]] Eigen::Matrix3d C_array_from_vessel_heading(double heading_rad);
/// \brief Paper Eq. 33: C_B^U(beta) = [[1,0,0],[0,c,s],[0,-s,c]] (= rot_x(-beta)).
[[nodiscard]] Eigen::Matrix3d C_array_from_vessel_pitch(double pitch_rad);
/// \brief Corrected Eq. 34 (conventions.md): C_B^U(gamma) = [[c,0,s],[0,1,0],[-s,0,c]] (= rot_y(gamma)).
[[nodiscard]] Eigen::Matrix3d C_array_from_vessel_roll(double roll_rad);
/// \brief C_B^U = C(gamma) * C(beta) * C(alpha): heading first, then pitch, then roll.
[[nodiscard]] Eigen::Matrix3d C_array_from_vessel(const InstallationAngles& angles);

/// \brief Inverse of C_array_from_vessel(): the three angles of a rotation matrix
/// (pitch in [-90, 90] deg; heading and roll in (-180, 180] deg).
[[nodiscard]] InstallationAngles installation_angles_from_matrix(const Eigen::Ref<const Eigen::Matrix3d>& C_array_from_vessel);

/// \brief An angle in degrees wrapped into (-180, 180]: -453 -> -93, -180 and 180 -> 180.
/// Every angle the toolkit reports goes through this (or normalized_angle_rad()).
[[nodiscard]] double normalized_angle_deg(double angle_deg);
/// \brief An angle in radians wrapped into (-pi, pi].
[[nodiscard]] double normalized_angle_rad(double angle_rad);
/// \brief The three angles each wrapped into (-pi, pi] (the rotation is unchanged).
[[nodiscard]] InstallationAngles normalized_angles(const InstallationAngles& angles);

/// \brief Nearest rotation matrix (SVD, determinant +1): re-orthonormalises an estimate.
[[nodiscard]] Eigen::Matrix3d nearest_rotation(const Eigen::Ref<const Eigen::Matrix3d>& matrix);

}  // namespace usbl::positioning
