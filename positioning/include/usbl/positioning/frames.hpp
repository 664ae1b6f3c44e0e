#pragma once
/// \file
/// \brief Point transforms between U (array), B (vessel), G (local ENU) and A (auxiliary).

#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>

namespace usbl::positioning {

/// \brief How the array sits on the vessel: C_B^U from the angles and the lever arm l^B
/// (acoustic centre of the array in B).
struct Installation {
  InstallationAngles angles;
  Eigen::Vector3d lever_arm_vessel_m = Eigen::Vector3d::Zero();
};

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
