#pragma once
/// \file
/// \brief Point transforms between U (array), B (vessel), G (local ENU) and A (auxiliary).

#include <usbl/positioning/fix_geometry.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace usbl::positioning {

/// \brief The nominal way the array is mounted (conventions.md "Mounting"): a rotation the
/// user knows, in the angle convention of InstallationAngles, on top of which the small
/// misalignment is estimated.
struct Mounting {
  /// Preset name ("standard", "upside_down", "sideways_starboard", "sideways_port") or
  /// empty when the nominal angles were given explicitly.
  std::string preset = "standard";
  InstallationAngles nominal;
  /// Planar arrays: the half-space of U the transponders are in; empty = implied by the
  /// mounting (mounting_half_space()).
  std::optional<TargetHalfSpace> half_space;
};

/// \brief The nominal angles of a preset, or empty for an unknown name. standard: zero
/// (looking down); upside_down: roll 180 deg (looking up, e.g. from the seabed or under a
/// frame); sideways_starboard / sideways_port: roll +90 / -90 deg (the array's -z, the side
/// it looks to, toward starboard / port).
[[nodiscard]] std::optional<InstallationAngles> mounting_preset(std::string_view name);
/// \brief The preset names, for messages.
[[nodiscard]] std::vector<std::string> mounting_preset_names();

/// \brief How the array sits on the vessel: C_B^U = C_B^U(mounting.nominal) * C_B^U(angles)
/// and the lever arm l^B (acoustic centre of the array in B). `angles` is the misalignment
/// the calibration estimates, a rotation about the vessel's axes, so that heading, pitch and
/// roll mean the same for every mounting.
struct Installation {
  InstallationAngles angles;
  Eigen::Vector3d lever_arm_vessel_m = Eigen::Vector3d::Zero();
  Mounting mounting{};
};

/// \brief C_B^U(mounting.nominal): the rotation of the nominal mounting alone.
[[nodiscard]] Eigen::Matrix3d C_array_from_vessel_nominal(const Mounting& mounting);
/// \brief The full C_B^U of an installation: nominal mounting times misalignment.
[[nodiscard]] Eigen::Matrix3d C_array_from_vessel(const Installation& installation);
/// \brief The half-space of U the transponders are in: the configured one, else negative_z
/// when the vessel's down direction points into U's -z half (standard), positive_z when it
/// points into +z (upside down), and negative_z, the side the array faces, when it lies
/// within 30 deg of the array plane (sideways).
[[nodiscard]] TargetHalfSpace target_half_space(const Mounting& mounting);

/// \brief P^U = C_B^U (P^B - l^B).
[[nodiscard]] Eigen::Vector3d p_array_from_vessel(const Installation& installation,
                                                  const Eigen::Ref<const Eigen::Vector3d>& p_vessel_m);
/// \brief P^B = C_U^B P^U + l^B (C_U^B = transpose of C_B^U).
[[nodiscard]] Eigen::Vector3d p_vessel_from_array(const Installation& installation,
                                                  const Eigen::Ref<const Eigen::Vector3d>& p_array_m);

/// \brief Vessel pose in G: the B origin's ENU position and the attitude.
struct VesselPose {
  Eigen::Vector3d origin_local_m = Eigen::Vector3d::Zero();
  VesselAttitude attitude;
};

/// \brief P^G = C_B^G P^B + p_vessel^G.
[[nodiscard]] Eigen::Vector3d p_local_from_vessel(const VesselPose& pose,
                                                  const Eigen::Ref<const Eigen::Vector3d>& p_vessel_m);
/// \brief P^B = C_G^B (P^G - p_vessel^G).
[[nodiscard]] Eigen::Vector3d p_vessel_from_local(const VesselPose& pose,
                                                  const Eigen::Ref<const Eigen::Vector3d>& p_local_m);
/// \brief U -> B -> G in one call.
[[nodiscard]] Eigen::Vector3d p_local_from_array(const VesselPose& pose, const Installation& installation,
                                                 const Eigen::Ref<const Eigen::Vector3d>& p_array_m);
/// \brief G -> B -> U in one call: the prediction of where a surveyed transponder appears.
[[nodiscard]] Eigen::Vector3d p_array_from_local(const VesselPose& pose, const Installation& installation,
                                                 const Eigen::Ref<const Eigen::Vector3d>& p_local_m);

/// \brief Paper Eq. 35: the 4x4 homogeneous transform [[C, t], [0, 1]] (P^i = C P^j + t).
[[nodiscard]] Eigen::Matrix4d homogeneous_transform(const Eigen::Ref<const Eigen::Matrix3d>& C_to_from,
                                                    const Eigen::Ref<const Eigen::Vector3d>& t_to_m);
/// \brief Inverse of a rigid homogeneous transform: [[C^T, -C^T t], [0, 1]].
[[nodiscard]] Eigen::Matrix4d invert_homogeneous(const Eigen::Ref<const Eigen::Matrix4d>& T_to_from);

/// \brief Paper Eq. 38: C_A^B for a vessel at horizontal distance L from the transponder's
/// surface point, the A frame turned by theta about z: [[c,-s,0,L],[s,c,0,0],[0,0,1,0],[0,0,0,1]].
[[nodiscard]] Eigen::Matrix4d T_vessel_from_aux(double horizontal_distance_m, double theta_rad);
/// \brief Paper Eq. 39: C_B^A, the inverse of Eq. 38.
[[nodiscard]] Eigen::Matrix4d T_aux_from_vessel(double horizontal_distance_m, double theta_rad);

}  // namespace usbl::positioning
