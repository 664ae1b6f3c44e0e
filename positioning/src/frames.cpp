#include <usbl/positioning/frames.hpp>

#include <cmath>
#include <numbers>

namespace usbl::positioning {

std::optional<InstallationAngles> mounting_preset(std::string_view name) {
  constexpr double kQuarter = std::numbers::pi / 2.0;
  if (name == "standard") return InstallationAngles{};
  if (name == "upside_down") return InstallationAngles{0.0, 0.0, std::numbers::pi};
  if (name == "sideways_starboard") return InstallationAngles{0.0, 0.0, kQuarter};
  if (name == "sideways_port") return InstallationAngles{0.0, 0.0, -kQuarter};
  return std::nullopt;
}

std::vector<std::string> mounting_preset_names() {
  return {"standard", "upside_down", "sideways_starboard", "sideways_port"};
}

Eigen::Matrix3d C_array_from_vessel_nominal(const Mounting& mounting) {
  return C_array_from_vessel(mounting.nominal);
}

Eigen::Matrix3d C_array_from_vessel(const Installation& installation) {
  return C_array_from_vessel_nominal(installation.mounting) * C_array_from_vessel(installation.angles);
}

TargetHalfSpace target_half_space(const Mounting& mounting) {
  if (mounting.half_space) return *mounting.half_space;
  // z of the vessel's down direction (0, 0, -1) in U; sin(30 deg) = 0.5.
  const double down_z = -C_array_from_vessel_nominal(mounting)(2, 2);
  return down_z > 0.5 ? TargetHalfSpace::positive_z : TargetHalfSpace::negative_z;
}

Eigen::Vector3d p_array_from_vessel(const Installation& installation,
                                    const Eigen::Ref<const Eigen::Vector3d>& p_vessel_m) {
  return C_array_from_vessel(installation) * (p_vessel_m - installation.lever_arm_vessel_m);
}

Eigen::Vector3d p_vessel_from_array(const Installation& installation,
                                    const Eigen::Ref<const Eigen::Vector3d>& p_array_m) {
  return C_array_from_vessel(installation).transpose() * p_array_m + installation.lever_arm_vessel_m;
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
