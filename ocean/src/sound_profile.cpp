#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace usbl::ocean {
namespace {

constexpr double kMinSpeed_mps = 1350.0;
constexpr double kMaxSpeed_mps = 1750.0;
constexpr double kFlatGradient_per_s = 1e-9;  // below this a layer is treated as uniform

// One layer crossed from depth z0 to z1 (z1 > z0) by a ray with Snell parameter a.
struct LayerCrossing {
  double horizontal_m = 0.0;
  double time_s = 0.0;
  bool turns = false;  // the ray becomes horizontal inside the layer
};

LayerCrossing cross_layer(double c0_mps, double c1_mps, double z0_m, double z1_m, double a_s_per_m) {
  LayerCrossing out;
  const double sin0 = a_s_per_m * c0_mps, sin1 = a_s_per_m * c1_mps;
  if (sin1 >= 1.0 || sin0 >= 1.0) {
    out.turns = true;
    return out;
  }
  const double cos0 = std::sqrt(1.0 - sin0 * sin0), cos1 = std::sqrt(1.0 - sin1 * sin1);
  const double dz_m = z1_m - z0_m;
  const double g_per_s = (c1_mps - c0_mps) / dz_m;
  if (std::abs(g_per_s) < kFlatGradient_per_s) {
    out.horizontal_m = dz_m * sin0 / cos0;
    out.time_s = dz_m / (c0_mps * cos0);
    return out;
  }
  if (a_s_per_m == 0.0) {  // vertical ray: t = integral dz / (c0 + g z) = ln(c1/c0) / g
    out.time_s = std::log(c1_mps / c0_mps) / g_per_s;
    return out;
  }
  // Arc solution: x = (cos0 - cos1) / (a g), t = ln[(c1/c0) (1 + cos0) / (1 + cos1)] / g.
  out.horizontal_m = (cos0 - cos1) / (a_s_per_m * g_per_s);
  out.time_s = std::log((c1_mps / c0_mps) * (1.0 + cos0) / (1.0 + cos1)) / g_per_s;
  return out;
}

}  // namespace

SoundSpeedProfile::SoundSpeedProfile(std::vector<ProfilePoint> points) : points_(std::move(points)) {
  if (points_.size() < 2) {
    throw std::invalid_argument("sound-speed profile needs at least 2 points, got " + std::to_string(points_.size()));
  }
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const auto& p = points_[k];
    if (!std::isfinite(p.depth_m) || p.depth_m < 0.0) {
      throw std::invalid_argument("profile point " + std::to_string(k + 1) + ": depth must be >= 0 m, got " +
                                  std::to_string(p.depth_m));
    }
    if (!(p.speed_mps >= kMinSpeed_mps && p.speed_mps <= kMaxSpeed_mps)) {
      throw std::invalid_argument("profile point " + std::to_string(k + 1) + ": speed " + std::to_string(p.speed_mps) +
                                  " m/s is outside the plausible 1350-1750 m/s");
    }
    if (k > 0 && !(p.depth_m > points_[k - 1].depth_m)) {
      throw std::invalid_argument("profile point " + std::to_string(k + 1) + ": depth " + std::to_string(p.depth_m) +
                                  " m does not increase (previous " + std::to_string(points_[k - 1].depth_m) + " m)");
    }
  }
}

double SoundSpeedProfile::speed_at_mps(double depth_m) const {
  if (depth_m <= points_.front().depth_m) return points_.front().speed_mps;
  if (depth_m >= points_.back().depth_m) return points_.back().speed_mps;
  const auto upper = std::upper_bound(points_.begin(), points_.end(), depth_m,
                                      [](double z, const ProfilePoint& p) { return z < p.depth_m; });
  const auto lower = upper - 1;
  const double fraction = (depth_m - lower->depth_m) / (upper->depth_m - lower->depth_m);
  return lower->speed_mps + fraction * (upper->speed_mps - lower->speed_mps);
}

std::vector<double> SoundSpeedProfile::boundaries_between(double shallow_m, double deep_m) const {
  std::vector<double> depths;
  for (const auto& p : points_) {
    if (p.depth_m > shallow_m && p.depth_m < deep_m) depths.push_back(p.depth_m);
  }
  return depths;
}

double SoundSpeedProfile::harmonic_mean_speed_mps(double depth_a_m, double depth_b_m) const {
  const double z0 = std::min(depth_a_m, depth_b_m), z1 = std::max(depth_a_m, depth_b_m);
  if (z1 - z0 < 1e-12) return speed_at_mps(z0);
  double slowness_integral_s = 0.0, z_m = z0;
  auto boundaries = boundaries_between(z0, z1);
  boundaries.push_back(z1);
  for (const double next_m : boundaries) {
    slowness_integral_s += cross_layer(speed_at_mps(z_m), speed_at_mps(next_m), z_m, next_m, 0.0).time_s;
    z_m = next_m;
  }
  return (z1 - z0) / slowness_integral_s;
}

std::optional<RayToDepth> trace_ray_to_depth(const SoundSpeedProfile& profile, double start_depth_m,
                                             double launch_angle_rad, double end_depth_m) {
  if (!(launch_angle_rad >= 0.0 && launch_angle_rad < std::numbers::pi / 2)) {
    throw std::invalid_argument("launch angle must be in [0, 90) deg from the vertical, got " +
                                std::to_string(launch_angle_rad) + " rad");
  }
  if (!(end_depth_m >= start_depth_m)) {
    throw std::invalid_argument("end depth " + std::to_string(end_depth_m) + " m is above the start depth " +
                                std::to_string(start_depth_m) + " m");
  }
  const double a_s_per_m = std::sin(launch_angle_rad) / profile.speed_at_mps(start_depth_m);
  RayToDepth out;
  double z_m = start_depth_m;
  auto boundaries = profile.boundaries_between(start_depth_m, end_depth_m);
  boundaries.push_back(end_depth_m);
  for (const double next_m : boundaries) {
    if (next_m <= z_m) continue;
    const auto crossing = cross_layer(profile.speed_at_mps(z_m), profile.speed_at_mps(next_m), z_m, next_m, a_s_per_m);
    if (crossing.turns) return std::nullopt;
    out.horizontal_m += crossing.horizontal_m;
    out.travel_time_s += crossing.time_s;
    z_m = next_m;
  }
  return out;
}

std::optional<RayEnd> trace_ray(const SoundSpeedProfile& profile, double start_depth_m, double launch_angle_rad,
                                double travel_time_s) {
  if (!(travel_time_s >= 0.0) || !std::isfinite(travel_time_s)) {
    throw std::invalid_argument("travel time must be >= 0 s, got " + std::to_string(travel_time_s));
  }
  const double a_s_per_m = std::sin(launch_angle_rad) / profile.speed_at_mps(start_depth_m);
  // Walk whole layers while their time fits, then solve the last one for the depth.
  double z_m = start_depth_m, x_m = 0.0, t_s = 0.0;
  auto boundaries = profile.boundaries_between(start_depth_m, std::numeric_limits<double>::infinity());
  for (const double next_m : boundaries) {
    const auto crossing = cross_layer(profile.speed_at_mps(z_m), profile.speed_at_mps(next_m), z_m, next_m, a_s_per_m);
    if (crossing.turns || t_s + crossing.time_s >= travel_time_s) break;
    x_m += crossing.horizontal_m;
    t_s += crossing.time_s;
    z_m = next_m;
  }
  // Inside one layer (or below the profile) time grows monotonically with depth until the
  // ray turns: bracket and bisect on depth.
  const double remaining_s = travel_time_s - t_s;
  const auto layer_end = std::upper_bound(boundaries.begin(), boundaries.end(), z_m);
  const double c_z = profile.speed_at_mps(z_m);
  double lo_m = z_m;
  double hi_m =
      layer_end != boundaries.end() ? *layer_end : z_m + remaining_s * 2.0 * profile.points().back().speed_mps;
  auto time_to = [&](double depth_m) {
    return cross_layer(c_z, profile.speed_at_mps(depth_m), z_m, depth_m, a_s_per_m);
  };
  if (remaining_s <= 0.0) return RayEnd{x_m, z_m, std::asin(std::min(1.0, a_s_per_m * c_z))};
  auto at_hi = time_to(hi_m);
  if (at_hi.turns) {
    // The ray turns inside this layer, where a c(z) = 1: search only above that depth.
    const double g_per_s = (profile.speed_at_mps(hi_m) - c_z) / (hi_m - z_m);
    hi_m = z_m + (1.0 / a_s_per_m - c_z) / g_per_s * (1.0 - 1e-12);
    at_hi = time_to(hi_m);
  }
  if (at_hi.turns || at_hi.time_s < remaining_s) return std::nullopt;  // turns before the time is used
  for (int iteration = 0; iteration < 200 && hi_m - lo_m > 1e-10; ++iteration) {
    const double mid_m = 0.5 * (lo_m + hi_m);
    const auto at_mid = time_to(mid_m);
    if (!at_mid.turns && at_mid.time_s < remaining_s) {
      lo_m = mid_m;
    } else {
      hi_m = mid_m;
    }
  }
  const double end_m = 0.5 * (lo_m + hi_m);
  const auto last = time_to(end_m);
  if (last.turns) return std::nullopt;
  return RayEnd{x_m + last.horizontal_m, end_m, std::asin(std::min(1.0, a_s_per_m * profile.speed_at_mps(end_m)))};
}

std::optional<RefractedFix> refracted_fix(const SoundSpeedProfile& profile, double array_depth_m,
                                          const Eigen::Ref<const Eigen::Vector3d>& u_arrival_local,
                                          double one_way_time_s) {
  const double norm = u_arrival_local.norm();
  if (!(norm > 0.0) || !(u_arrival_local.z() < 0.0)) return std::nullopt;
  const Eigen::Vector3d u = u_arrival_local / norm;
  const double launch_angle_rad = std::acos(std::clamp(-u.z(), -1.0, 1.0));  // from the vertical (down)
  if (!(launch_angle_rad < std::numbers::pi / 2)) return std::nullopt;
  const auto end = trace_ray(profile, array_depth_m, launch_angle_rad, one_way_time_s);
  if (!end) return std::nullopt;
  const double horizontal_norm = u.head<2>().norm();
  RefractedFix fix;
  if (horizontal_norm > 0.0) fix.offset_local_m.head<2>() = end->horizontal_m * u.head<2>() / horizontal_norm;
  fix.offset_local_m.z() = -(end->depth_m - array_depth_m);
  fix.harmonic_mean_speed_mps = profile.harmonic_mean_speed_mps(array_depth_m, end->depth_m);
  fix.straight_line_range_m = fix.offset_local_m.norm();
  return fix;
}

std::optional<ArcEigenray> solve_eigenray(const SoundSpeedProfile& profile, double shallow_depth_m, double deep_depth_m,
                                          double horizontal_m, double tolerance_m) {
  if (!(deep_depth_m > shallow_depth_m) || !(horizontal_m >= 0.0) || !std::isfinite(horizontal_m)) {
    throw std::invalid_argument("eigenray needs deep depth > shallow depth and horizontal >= 0, got " +
                                std::to_string(shallow_depth_m) + " m, " + std::to_string(deep_depth_m) + " m, " +
                                std::to_string(horizontal_m) + " m");
  }
  if (!(tolerance_m > 0.0)) {
    throw std::invalid_argument("eigenray tolerance must be > 0, got " + std::to_string(tolerance_m));
  }
  auto shoot = [&](double angle_rad) { return trace_ray_to_depth(profile, shallow_depth_m, angle_rad, deep_depth_m); };
  if (horizontal_m == 0.0) {
    const auto vertical = shoot(0.0);
    return ArcEigenray{0.0, vertical->travel_time_s, 0.0};
  }
  // The steepest angle that still reaches the deep end: a c_max < 1 over the path.
  const double c_start = profile.speed_at_mps(shallow_depth_m);
  double c_max = std::max(c_start, profile.speed_at_mps(deep_depth_m));
  for (const double z : profile.boundaries_between(shallow_depth_m, deep_depth_m)) {
    c_max = std::max(c_max, profile.speed_at_mps(z));
  }
  double lo_rad = 0.0;
  // Just inside the limit; step back while rounding still makes the ray graze (a c = 1).
  const double limit_rad = std::asin(std::min(1.0, c_start / c_max));
  double hi_rad = limit_rad;
  std::optional<RayToDepth> at_hi;
  for (double back_rad = 1e-9; back_rad < 1e-2 && !at_hi; back_rad *= 10.0) {
    hi_rad = limit_rad - back_rad;
    at_hi = shoot(hi_rad);
  }
  if (!at_hi || at_hi->horizontal_m < horizontal_m) return std::nullopt;
  // Bisection: x(angle) at the fixed end depth grows monotonically until the ray turns.
  RayToDepth best = *at_hi;
  double best_rad = hi_rad;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double mid_rad = 0.5 * (lo_rad + hi_rad);
    const auto at_mid = shoot(mid_rad);
    if (at_mid && at_mid->horizontal_m < horizontal_m) {
      lo_rad = mid_rad;
    } else {
      hi_rad = mid_rad;
    }
    if (at_mid) {
      best = *at_mid;
      best_rad = mid_rad;
      if (std::abs(at_mid->horizontal_m - horizontal_m) <= tolerance_m) break;
    }
    if (hi_rad - lo_rad <= 1e-16) break;
  }
  return ArcEigenray{best_rad, best.travel_time_s, best.horizontal_m};
}

double acoustic_centre_depth_m(const SoundVelocityConfig& sound_velocity,
                               const Eigen::Ref<const Eigen::Vector3d>& centre_local_m) {
  return sound_velocity.array_depth_m ? *sound_velocity.array_depth_m : -centre_local_m.z();
}

namespace {
const SoundSpeedProfile& checked_profile(const SoundVelocityConfig& sound_velocity) {
  if (!sound_velocity.profile) throw std::invalid_argument("sound_velocity has no loaded profile");
  return *sound_velocity.profile;
}
Eigen::Matrix3d local_from_array(const positioning::VesselPose& pose, const positioning::Installation& installation) {
  return positioning::C_local_from_vessel(pose.attitude) * positioning::C_array_from_vessel(installation).transpose();
}
}  // namespace

std::optional<RayTracedPosition> ray_traced_position(const SoundVelocityConfig& sound_velocity,
                                                     const positioning::VesselPose& pose,
                                                     const positioning::Installation& installation,
                                                     const Eigen::Ref<const Eigen::Vector3d>& u_array,
                                                     double one_way_time_s, double profile_scale) {
  const SoundSpeedProfile& profile = checked_profile(sound_velocity);
  if (!(profile_scale > 0.0)) {
    throw std::invalid_argument("profile scale must be > 0, got " + std::to_string(profile_scale));
  }
  const Eigen::Matrix3d C = local_from_array(pose, installation);
  const Eigen::Vector3d centre_local_m = positioning::p_local_from_array(pose, installation, Eigen::Vector3d::Zero());
  const Eigen::Vector3d u_local = C * u_array;
  const double depth_m = acoustic_centre_depth_m(sound_velocity, centre_local_m);
  // Speeds x s: same paths, times / s; so trace the unscaled profile for s x t.
  const auto fix = refracted_fix(profile, depth_m, u_local, one_way_time_s * profile_scale);
  if (!fix) return std::nullopt;
  RayTracedPosition out;
  out.p_local_m = centre_local_m + fix->offset_local_m;
  out.p_array_m = C.transpose() * fix->offset_local_m;
  out.harmonic_mean_speed_mps = profile_scale * fix->harmonic_mean_speed_mps;
  return out;
}

double fix_harmonic_mean_speed_mps(const SoundVelocityConfig& sound_velocity, const positioning::VesselPose& pose,
                                   const positioning::Installation& installation,
                                   const Eigen::Ref<const Eigen::Vector3d>& p_array_m) {
  const SoundSpeedProfile& profile = checked_profile(sound_velocity);
  const Eigen::Vector3d centre_local_m = positioning::p_local_from_array(pose, installation, Eigen::Vector3d::Zero());
  const double depth_m = acoustic_centre_depth_m(sound_velocity, centre_local_m);
  const Eigen::Vector3d offset_local_m = local_from_array(pose, installation) * p_array_m;
  return profile.harmonic_mean_speed_mps(depth_m, depth_m - offset_local_m.z());
}

std::optional<RayTime> ray_time_to_position(const SoundVelocityConfig& sound_velocity,
                                            const positioning::VesselPose& pose,
                                            const positioning::Installation& installation,
                                            const Eigen::Ref<const Eigen::Vector3d>& u_array,
                                            const Eigen::Ref<const Eigen::Vector3d>& p_array_m) {
  const SoundSpeedProfile& profile = checked_profile(sound_velocity);
  const Eigen::Matrix3d C = local_from_array(pose, installation);
  const Eigen::Vector3d centre_local_m = positioning::p_local_from_array(pose, installation, Eigen::Vector3d::Zero());
  const Eigen::Vector3d offset_local_m = C * p_array_m;
  const double norm = u_array.norm();
  if (!(norm > 0.0)) return std::nullopt;
  const Eigen::Vector3d u_local = C * u_array / norm;
  if (!(u_local.z() < 0.0) || !(offset_local_m.z() < 0.0)) return std::nullopt;
  const double launch_angle_rad = std::acos(std::clamp(-u_local.z(), -1.0, 1.0));
  if (!(launch_angle_rad < std::numbers::pi / 2)) return std::nullopt;
  const double depth_m = acoustic_centre_depth_m(sound_velocity, centre_local_m);
  const auto ray = trace_ray_to_depth(profile, depth_m, launch_angle_rad, depth_m - offset_local_m.z());
  if (!ray) return std::nullopt;
  const double horizontal_norm = u_local.head<2>().norm();
  const Eigen::Vector2d end_xy = horizontal_norm > 0.0
                                     ? Eigen::Vector2d(ray->horizontal_m * u_local.head<2>() / horizontal_norm)
                                     : Eigen::Vector2d::Zero();
  return RayTime{ray->travel_time_s, (end_xy - offset_local_m.head<2>()).norm()};
}

std::optional<RayPrediction> predict_arrival(const SoundVelocityConfig& sound_velocity,
                                             const Eigen::Ref<const Eigen::Vector3d>& centre_local_m,
                                             const Eigen::Ref<const Eigen::Vector3d>& transponder_local_m) {
  const SoundSpeedProfile& profile = checked_profile(sound_velocity);
  const Eigen::Vector3d d = transponder_local_m - centre_local_m;
  const double array_depth_m = acoustic_centre_depth_m(sound_velocity, centre_local_m);
  const double transponder_depth_m = array_depth_m - d.z();
  if (!(transponder_depth_m > array_depth_m)) return std::nullopt;
  const double horizontal_m = d.head<2>().norm();
  const auto ray = solve_eigenray(profile, array_depth_m, transponder_depth_m, horizontal_m);
  if (!ray) return std::nullopt;
  RayPrediction out;
  out.one_way_time_s = ray->travel_time_s;
  const double s = std::sin(ray->launch_angle_rad);
  out.u_arrival_local.z() = -std::cos(ray->launch_angle_rad);
  if (horizontal_m > 0.0) out.u_arrival_local.head<2>() = s * d.head<2>() / horizontal_m;
  return out;
}

}  // namespace usbl::ocean
