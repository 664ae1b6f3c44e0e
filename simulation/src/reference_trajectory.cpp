#include <usbl/positioning/rotations.hpp>
#include <usbl/simulation/reference_trajectory.hpp>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace usbl::simulation {

ReferenceTrajectory::ReferenceTrajectory(const ReferenceTrajectorySpec& spec, std::uint64_t seed)
    : spec_(spec), path_(spec.track, MotionSpec{}, seed), seed_(seed) {
  if (!(spec.gnss_rate_hz > 0.0) || !std::isfinite(spec.gnss_rate_hz)) {
    throw std::invalid_argument("ReferenceTrajectorySpec.gnss_rate_hz must be positive, got " +
                                std::to_string(spec.gnss_rate_hz));
  }
  if (!(spec.gnss_sigma_m >= 0.0) || !std::isfinite(spec.gnss_sigma_m)) {
    throw std::invalid_argument("ReferenceTrajectorySpec.gnss_sigma_m must be >= 0, got " +
                                std::to_string(spec.gnss_sigma_m));
  }
}

positioning::VesselPose ReferenceTrajectory::antenna_pose_at(double time_s) const {
  positioning::VesselPose pose = path_.pose_at(time_s);
  pose.origin_local_m.z() += spec_.antenna_up_m;
  return pose;
}

Eigen::Vector3d ReferenceTrajectory::transducer_local_m(double time_s) const {
  const auto pose = antenna_pose_at(time_s);
  return pose.origin_local_m + positioning::C_local_from_vessel(pose.attitude) * spec_.offset_m;
}

double ReferenceTrajectory::interrogation_arrival_s(double t_tx_s,
                                                    const Eigen::Ref<const Eigen::Vector3d>& centre_local_m,
                                                    double sound_speed_mps) const {
  double t_s = t_tx_s + (transducer_local_m(t_tx_s) - centre_local_m).norm() / sound_speed_mps;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double next_s = t_tx_s + (transducer_local_m(t_s) - centre_local_m).norm() / sound_speed_mps;
    const double change_s = std::abs(next_s - t_s);
    t_s = next_s;
    if (change_s < 1e-14 * std::max(1.0, std::abs(t_s))) break;
  }
  return t_s;
}

std::vector<io::ReferenceTrackRecord> ReferenceTrajectory::gnss_records(double end_s, bool antithetic) const {
  // Its own stream, apart from the vessel's navigation and the acoustic noise.
  std::mt19937_64 rng(seed_ ^ 0x5EFE2E7CE7AC4ULL);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double sign = antithetic ? -1.0 : 1.0;
  std::vector<io::ReferenceTrackRecord> out;
  const double step_s = 1.0 / spec_.gnss_rate_hz;
  const auto count = static_cast<std::size_t>(std::floor(end_s / step_s)) + 2;
  out.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double t_s = static_cast<double>(k) * step_s;
    const auto pose = antenna_pose_at(t_s);
    io::ReferenceTrackRecord r;
    r.time_s = t_s;
    r.antenna_local_m = pose.origin_local_m;
    for (int axis = 0; axis < 3; ++axis) r.antenna_local_m(axis) += sign * spec_.gnss_sigma_m * gauss(rng);
    r.attitude = pose.attitude;
    r.sigma_m = spec_.gnss_sigma_m;
    out.push_back(r);
  }
  return out;
}

}  // namespace usbl::simulation
