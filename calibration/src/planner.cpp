#include <usbl/calibration/planner.hpp>
#include <usbl/core/units.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/fix_geometry.hpp>
#include <usbl/positioning/navigation.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace usbl::calibration {

using core::deg_to_rad;
using core::rad_to_deg;

namespace {

// The front end reports replies within 1 deg of the array plane (or above it) as degenerate
// geometry, not as fixes (z = -sqrt(1 - cx^2 - cy^2) cannot tell the half-spaces apart there).
constexpr double kPlaneSine = 0.017452406;

struct Segment {
  Eigen::Vector2d from;
  Eigen::Vector2d to;
};

Eigen::Vector2d bearing_unit(double bearing_deg) {
  const double b = deg_to_rad(bearing_deg);
  return {std::sin(b), std::cos(b)};
}

// The lines of a line, crossing-lines or star pattern in sailing order; each line `passes`
// times, alternating direction. The transits between lines are not part of the pattern.
std::vector<Segment> pattern_segments(const io::PlanPattern& p) {
  std::vector<double> bearings_deg;
  switch (p.type) {
    case io::PlanPatternType::line:
      bearings_deg = {p.heading_deg};
      break;
    case io::PlanPatternType::crossing_lines:
      bearings_deg = {p.heading_deg, p.heading_deg + p.crossing_angle_deg};
      break;
    case io::PlanPatternType::star:
      for (int k = 0; k < p.legs; ++k) bearings_deg.push_back(p.heading_deg + 180.0 * k / p.legs);
      break;
    default:
      break;
  }
  std::vector<Segment> segments;
  for (int pass = 0; pass < p.passes; ++pass) {
    for (std::size_t k = 0; k < bearings_deg.size(); ++k) {
      const Eigen::Vector2d half = 0.5 * p.length_m * bearing_unit(bearings_deg[k]);
      // Star legs alternate so that each starts near where the last one ended.
      const bool forward = p.type == io::PlanPatternType::star ? (pass + static_cast<int>(k)) % 2 == 0 : pass % 2 == 0;
      segments.push_back(forward ? Segment{p.centre_local_m - half, p.centre_local_m + half}
                                 : Segment{p.centre_local_m + half, p.centre_local_m - half});
    }
  }
  return segments;
}

positioning::VesselPose level_pose(const Eigen::Vector2d& position, double heading_rad) {
  positioning::VesselPose pose;
  pose.origin_local_m = Eigen::Vector3d(position.x(), position.y(), 0.0);
  constexpr double two_pi = 2.0 * std::numbers::pi;
  pose.attitude.heading_rad = std::fmod(std::fmod(heading_rad, two_pi) + two_pi, two_pi);
  return pose;
}

void add_swell(const io::PlanFile& plan, PlannedPing& ping) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  // Periods of the synthetic generator's swell: incommensurate with usual ping intervals.
  ping.pose.attitude.roll_rad = deg_to_rad(plan.roll_motion_deg) * std::sin(two_pi * ping.time_s / 8.3 + 0.4);
  ping.pose.attitude.pitch_rad = deg_to_rad(plan.pitch_motion_deg) * std::sin(two_pi * ping.time_s / 6.1 + 1.1);
}

PatternTrack line_track(const io::PlanPattern& p, const io::PlanFile& plan) {
  PatternTrack track;
  const double step_m = p.speed_mps * p.ping_interval_s;
  double t0_s = 0.0;
  for (const auto& segment : pattern_segments(p)) {
    const Eigen::Vector2d d = segment.to - segment.from;
    const double length_m = d.norm();
    const double heading_rad = std::atan2(d.x(), d.y());
    for (int k = 0; k * step_m <= length_m + 1e-9; ++k) {
      PlannedPing ping;
      ping.time_s = t0_s + k * p.ping_interval_s;
      ping.pose = level_pose(segment.from + (k * step_m / length_m) * d, heading_rad);
      add_swell(plan, ping);
      track.pings.push_back(ping);
    }
    // The next line starts one interval after this one's last ping (the transit is not sailed).
    t0_s = track.pings.back().time_s + p.ping_interval_s;
    track.length_m += length_m;
  }
  return track;
}

PatternTrack circle_track(const io::PlanPattern& p, const io::PlanFile& plan) {
  PatternTrack track;
  track.length_m = 2.0 * std::numbers::pi * p.radius_m * p.turns;
  const double step_m = p.speed_mps * p.ping_interval_s;
  for (int k = 0; k * step_m <= track.length_m + 1e-9; ++k) {
    const double bearing_rad = k * step_m / p.radius_m;  // clockwise from north, seen from above
    PlannedPing ping;
    ping.time_s = k * p.ping_interval_s;
    const Eigen::Vector2d position =
        p.centre_local_m + p.radius_m * Eigen::Vector2d(std::sin(bearing_rad), std::cos(bearing_rad));
    ping.pose = level_pose(position, bearing_rad + 0.5 * std::numbers::pi);
    add_swell(plan, ping);
    track.pings.push_back(ping);
  }
  return track;
}

PatternTrack recorded_track(const io::PlanPattern& p) {
  const positioning::Navigation navigation(p.track);
  PatternTrack track;
  // Each time from its index, so that round-off does not accumulate over a long track.
  for (std::size_t k = 0;; ++k) {
    const double t = navigation.first_time_s() + static_cast<double>(k) * p.ping_interval_s;
    if (!(t <= navigation.last_time_s())) break;
    const auto pose = navigation.pose_at(t);
    if (!pose) continue;
    if (!track.pings.empty()) {
      track.length_m += (pose->origin_local_m - track.pings.back().pose.origin_local_m).head<2>().norm();
    }
    track.pings.push_back({t, *pose});
  }
  return track;
}

std::vector<std::size_t> pattern_transponders(const io::SystemConfig& config, const io::PlanPattern& pattern) {
  std::vector<std::size_t> indices;
  if (pattern.transponders.empty()) {
    for (std::size_t t = 0; t < config.transponders.size(); ++t) indices.push_back(t);
  }
  for (const auto& id : pattern.transponders) {
    const auto index = config.transponder_index(id);
    if (!index) {
      throw std::invalid_argument("pattern '" + pattern.name + "' (line " + std::to_string(pattern.line) +
                                  "): transponder '" + id + "' is not in the configuration");
    }
    indices.push_back(*index);
  }
  for (const std::size_t t : indices) {
    if (!config.transponders[t].position_local_m) {
      throw std::invalid_argument("pattern '" + pattern.name + "' (line " + std::to_string(pattern.line) +
                                  "): transponder '" + config.transponders[t].id +
                                  "' has no surveyed position; the planner needs one");
    }
  }
  return indices;
}

}  // namespace

PatternTrack pattern_track(const io::PlanPattern& pattern, const io::PlanFile& plan) {
  PatternTrack track;
  switch (pattern.type) {
    case io::PlanPatternType::circle:
      track = circle_track(pattern, plan);
      break;
    case io::PlanPatternType::track:
      track = recorded_track(pattern);
      break;
    default:
      track = line_track(pattern, plan);
      break;
  }
  if (track.pings.size() < 2) {
    throw std::invalid_argument("pattern '" + pattern.name + "' (line " + std::to_string(pattern.line) + ") has " +
                                std::to_string(track.pings.size()) +
                                " ping(s): lengthen it or shorten ping_interval_s");
  }
  return track;
}

ObservationSet pattern_observations(const io::SystemConfig& config, const io::PlanFile& plan,
                                    const io::PlanPattern& pattern, const PatternTrack& track,
                                    std::mt19937_64* noise_rng, PatternFixCounts* counts) {
  const auto transponders = pattern_transponders(config, pattern);
  ObservationSet set;
  for (const auto& tc : config.transponders) {
    set.transponder_ids.push_back(tc.id);
    set.transponder_positions_local_m.push_back(tc.position_local_m);
  }
  set.installation = config.installation;
  set.sound_speed_mps = config.sound_speed_mps;
  PatternFixCounts local_counts;
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto draw = [&](double sigma) { return noise_rng ? sigma * gauss(*noise_rng) : 0.0; };
  for (std::size_t k = 0; k < track.pings.size(); ++k) {
    const PlannedPing& ping = track.pings[k];
    // One RTK error per ping: its transponders' fixes share the navigation record.
    const Eigen::Vector3d nav_error(draw(plan.rtk_horizontal_sigma_m), draw(plan.rtk_horizontal_sigma_m),
                                    draw(plan.rtk_vertical_sigma_m));
    for (const std::size_t t : transponders) {
      ++local_counts.fixes_total;
      const Eigen::Vector3d& p_transponder_local_m = *config.transponders[t].position_local_m;
      const Eigen::Vector3d p_true_m =
          positioning::p_array_from_local(ping.pose, config.installation, p_transponder_local_m);
      const double range_m = p_true_m.norm();
      const Eigen::Vector3d u = p_true_m / range_m;
      const double cos_x = u.x() + draw(plan.direction_cosine_sigma);
      const double cos_y = u.y() + draw(plan.direction_cosine_sigma);
      const double range_obs_m = range_m + draw(plan.slant_range_sigma_m);
      const auto p_array_m = positioning::position_array_m(range_obs_m, cos_x, cos_y);
      if (u.z() > -kPlaneSine || !p_array_m) {
        ++local_counts.fixes_above_plane;
        continue;
      }
      Observation o;
      o.ping = static_cast<int>(k);
      o.transponder_index = t;
      o.t_rx_s = ping.time_s;
      o.p_array_m = *p_array_m;
      o.measured = AcousticMeasurement{cos_x, cos_y, range_obs_m};
      o.attitude = ping.pose.attitude;
      o.C_local_from_vessel = positioning::C_local_from_vessel(ping.pose.attitude);
      o.origin_local_m = ping.pose.origin_local_m + nav_error;
      o.nav_record = k;
      o.nav_record_time_s = ping.time_s;
      o.nav_next_record_time_s = ping.time_s + pattern.ping_interval_s;
      o.has_prediction = true;
      o.p_vessel_m = predicted_p_vessel_m(o.C_local_from_vessel, o.origin_local_m, p_transponder_local_m,
                                          config.installation.lever_arm_vessel_m);
      set.observations.push_back(o);
    }
  }
  set.fixes_total = local_counts.fixes_total;
  if (counts) *counts = local_counts;
  return set;
}

LeastSquaresConfig planner_estimator_config(const io::PlanFile& plan) {
  LeastSquaresConfig config;
  config.noise.direction_cosine_sigma = plan.direction_cosine_sigma;
  config.noise.slant_range_sigma_m = plan.slant_range_sigma_m;
  config.noise.horizontal_position_sigma_m = plan.rtk_horizontal_sigma_m;
  config.noise.vertical_position_sigma_m = plan.rtk_vertical_sigma_m;
  config.estimate_transponder_positions = plan.estimate_transponder_positions;
  config.estimate_range_scale = plan.estimate_range_scale;
  config.estimate_horizontal_lever_arm = plan.estimate_horizontal_lever_arm;
  config.navigation_errors = NavigationErrors::per_record;  // as usbl calibrate
  config.geometry.min_fixes = 10;
  return config;
}

}  // namespace usbl::calibration
