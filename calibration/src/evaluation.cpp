#include <usbl/calibration/evaluation.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <cmath>

namespace usbl::calibration {

std::optional<Eigen::Vector3d> repositioned_local_m(const ObservationSet& set, const Observation& o,
                                                    const positioning::Installation& installation, double range_scale) {
  if (set.sound_velocity) {
    // Straight-equivalent P^U (observations.hpp): its direction and |P^U| / c are the arrival
    // direction and the one-way time; the position comes from the ray through the profile,
    // scaled by 1/k (k = 1/s for a profile scaled by s).
    const double range_m = o.p_array_m.norm();
    const auto traced = ocean::ray_traced_position(
        *set.sound_velocity, positioning::VesselPose{o.origin_local_m, o.attitude}, installation, o.p_array_m / range_m,
        range_m / set.sound_speed_mps, 1.0 / range_scale);
    if (!traced) return std::nullopt;
    return traced->p_local_m;
  }
  const Eigen::Matrix3d C_vessel_from_array = positioning::C_array_from_vessel(installation).transpose();
  const Eigen::Vector3d p_vessel_m = C_vessel_from_array * o.p_array_m / range_scale + installation.lever_arm_vessel_m;
  return Eigen::Vector3d(o.origin_local_m + o.C_local_from_vessel * p_vessel_m);
}

std::vector<std::optional<double>> horizontal_errors_m(
    const ObservationSet& set, const positioning::Installation& installation, double range_scale,
    const std::vector<std::optional<Eigen::Vector3d>>* transponder_positions_local_m) {
  const auto& positions =
      transponder_positions_local_m ? *transponder_positions_local_m : set.transponder_positions_local_m;
  std::vector<std::optional<double>> out(set.observations.size());
  for (std::size_t i = 0; i < set.observations.size(); ++i) {
    const auto& o = set.observations[i];
    // A moving reference is compared with where it replied from.
    const std::optional<Eigen::Vector3d> reference = o.reference_local_m ? o.reference_local_m
                                                     : o.transponder_index < positions.size()
                                                         ? positions[o.transponder_index]
                                                         : std::nullopt;
    if (!reference) continue;
    if (const auto p_local_m = repositioned_local_m(set, o, installation, range_scale)) {
      out[i] = (*p_local_m - *reference).head<2>().norm();
    }
  }
  return out;
}

double rms(const std::vector<std::optional<double>>& values) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& v : values) {
    if (!v) continue;
    sum += *v * *v;
    ++n;
  }
  return n == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(n));
}

std::optional<Eigen::Vector3d> residual_array_m(const Observation& observation,
                                                const positioning::Installation& configured,
                                                const positioning::Installation& estimated, double range_scale) {
  if (!observation.has_prediction) return std::nullopt;
  // The stored prediction used the configured lever arm; move it to the estimated one.
  const Eigen::Vector3d p_vessel_m =
      observation.p_vessel_m + configured.lever_arm_vessel_m - estimated.lever_arm_vessel_m;
  return Eigen::Vector3d(observation.p_array_m -
                         range_scale * positioning::C_array_from_vessel(estimated) * p_vessel_m);
}

}  // namespace usbl::calibration
