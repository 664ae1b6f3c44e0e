#include <usbl/positioning/frames.hpp>

#include <cmath>

namespace usbl::positioning {

Eigen::Vector3d p_array_from_vessel(const Installation& installation,
                                    const Eigen::Ref<const Eigen::Vector3d>& p_vessel_m) {
  return C_array_from_vessel(installation.angles) * (p_vessel_m - installation.lever_arm_vessel_m);
}

Eigen::Vector3d p_vessel_from_array(const Installation& installation,
                                    const Eigen::Ref<const Eigen::Vector3d>& p_array_m) {
  return C_array_from_vessel(installation.angles).transpose() * p_array_m + installation.lever_arm_vessel_m;
}

Eigen::Vector3d p_local_from_vessel(const VesselPose& pose, const Eigen::Ref<const Eigen::Vector3d>& p_vessel_m) {
  return C_local_from_vessel(pose.attitude) * p_vessel_m + pose.origin_local_m;
}

Eigen::Vector3d p_vessel_from_local(const VesselPose& pose, const Eigen::Ref<const Eigen::Vector3d>& p_local_m) {
  return C_local_from_vessel(pose.attitude).transpose() * (p_local_m - pose.origin_local_m);
}

Eigen::Vector3d p_local_from_array(const VesselPose& pose, const Installation& installation,
                                   const Eigen::Ref<const Eigen::Vector3d>& p_array_m) {
  return p_local_from_vessel(pose, p_vessel_from_array(installation, p_array_m));
}

Eigen::Vector3d p_array_from_local(const VesselPose& pose, const Installation& installation,
                                   const Eigen::Ref<const Eigen::Vector3d>& p_local_m) {
  return p_array_from_vessel(installation, p_vessel_from_local(pose, p_local_m));
}

Eigen::Matrix4d homogeneous_transform(const Eigen::Ref<const Eigen::Matrix3d>& C_to_from,
                                      const Eigen::Ref<const Eigen::Vector3d>& t_to_m) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = C_to_from;
  T.topRightCorner<3, 1>() = t_to_m;
  return T;
}

Eigen::Matrix4d invert_homogeneous(const Eigen::Ref<const Eigen::Matrix4d>& T_to_from) {
  const Eigen::Matrix3d C_from_to = T_to_from.topLeftCorner<3, 3>().transpose();
  return homogeneous_transform(C_from_to, -C_from_to * T_to_from.topRightCorner<3, 1>());
}

Eigen::Matrix4d T_vessel_from_aux(double horizontal_distance_m, double theta_rad) {
  return homogeneous_transform(rot_z(theta_rad), Eigen::Vector3d(horizontal_distance_m, 0.0, 0.0));
}

Eigen::Matrix4d T_aux_from_vessel(double horizontal_distance_m, double theta_rad) {
  return invert_homogeneous(T_vessel_from_aux(horizontal_distance_m, theta_rad));
}

}  // namespace usbl::positioning
