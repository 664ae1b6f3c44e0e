#include <usbl/calibration/synthetic.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fix_geometry.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace usbl::calibration {

using core::deg_to_rad;
using core::rad_to_deg;

SyntheticScenario::SyntheticScenario(SyntheticScenarioConfig config) : config_(std::move(config)) {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("SyntheticScenarioConfig.") + name + " must be > 0, got " + std::to_string(v));
    }
  };
  const auto non_negative = [](double v, const char* name) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("SyntheticScenarioConfig.") + name + " must be >= 0, got " + std::to_string(v));
    }
  };
  if (config_.transponders_local_m.empty()) throw std::invalid_argument("SyntheticScenarioConfig: no transponders");
  if (config_.pings == 0) throw std::invalid_argument("SyntheticScenarioConfig.pings must be >= 1, got 0");
  positive(config_.ping_interval_s, "ping_interval_s");
  positive(config_.sound_speed_mps, "sound_speed_mps");
  positive(config_.carrier_hz, "carrier_hz");
  positive(config_.element_spacing_m, "element_spacing_m");
  positive(config_.range_scale, "range_scale");
  non_negative(config_.track_min_radius_m, "track_min_radius_m");
  if (!(config_.track_max_radius_m >= config_.track_min_radius_m)) {
    throw std::invalid_argument("SyntheticScenarioConfig.track_max_radius_m must be >= track_min_radius_m, got " +
                                std::to_string(config_.track_max_radius_m));
  }
  non_negative(config_.roll_motion_deg, "roll_motion_deg");
  non_negative(config_.pitch_motion_deg, "pitch_motion_deg");
  non_negative(config_.direction_cosine_sigma, "direction_cosine_sigma");
  non_negative(config_.slant_range_sigma_m, "slant_range_sigma_m");
  non_negative(config_.rtk_horizontal_sigma_m, "rtk_horizontal_sigma_m");
  non_negative(config_.rtk_vertical_sigma_m, "rtk_vertical_sigma_m");
  non_negative(config_.rtk_ppm, "rtk_ppm");
  non_negative(config_.rtk_base_distance_m, "rtk_base_distance_m");
  non_negative(config_.navigation_record_interval_s, "navigation_record_interval_s");
  if (!(config_.outlier_fraction >= 0.0 && config_.outlier_fraction <= 1.0)) {
    throw std::invalid_argument("SyntheticScenarioConfig.outlier_fraction must be in [0, 1], got " +
                                std::to_string(config_.outlier_fraction));
  }
  for (const auto& p : config_.transponders_local_m) {
    if (!(p.z() < 0.0)) throw std::invalid_argument("SyntheticScenarioConfig: transponder up must be < 0, got " + std::to_string(p.z()));
  }
}

namespace {

struct TruePose {
  Eigen::Vector3d origin_local_m;
  positioning::VesselAttitude attitude;
};

// A meander over the transponders: the horizontal distance swings between the two radii,
// the bearing turns round several times and wobbles; heading follows the course (numerical
// derivative) with yaw; roll and pitch are swell.
TruePose true_pose(const SyntheticScenarioConfig& c, double t_s) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const auto position = [&c](double t) {
    const double r = c.track_min_radius_m +
                     (c.track_max_radius_m - c.track_min_radius_m) * (0.5 - 0.5 * std::cos(two_pi * t / 611.0));
    const double bearing = two_pi * t / 1237.0 + 0.9 * std::sin(two_pi * t / 331.0);
    return Eigen::Vector3d(r * std::sin(bearing), r * std::cos(bearing), 0.0);
  };
  TruePose pose;
  pose.origin_local_m = position(t_s);
  const Eigen::Vector3d velocity = (position(t_s + 0.5) - position(t_s - 0.5));
  double heading = std::atan2(velocity.x(), velocity.y()) + deg_to_rad(5.0) * std::sin(two_pi * t_s / 47.0);
  heading = std::fmod(heading + two_pi, two_pi);
  pose.attitude.heading_rad = heading;
  pose.attitude.roll_rad = deg_to_rad(c.roll_motion_deg) * std::sin(two_pi * t_s / 8.3 + 0.4);
  pose.attitude.pitch_rad = deg_to_rad(c.pitch_motion_deg) * std::sin(two_pi * t_s / 6.1 + 1.1);
  return pose;
}

// One generator for every random draw of a set, so a seed fixes the whole set; the draws are
// taken in a fixed order (fix by fix, then the navigation grid).
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : rng_(seed) {}
  double gauss() { return gauss_(rng_); }
  double uniform() { return uniform_(rng_); }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

// The configuration `usbl process` would have: a cross of four elements, the installation angles
// zero (to be calibrated), one LFM reply per transponder, 5 kHz apart.
io::SystemConfig system_config(const SyntheticScenarioConfig& c) {
  io::SystemConfig config;
  config.sound_speed_mps = c.sound_speed_mps;
  const double arm_m = c.element_spacing_m / 2.0;
  config.elements_array_m.resize(3, 4);
  config.elements_array_m << arm_m, 0.0, -arm_m, 0.0, 0.0, arm_m, 0.0, -arm_m, 0.0, 0.0, 0.0, 0.0;
  config.installation.lever_arm_vessel_m = c.lever_arm_vessel_m;  // angles: zero, to be calibrated
  config.installation.mounting = c.mounting;                      // known: the nominal mounting
  for (std::size_t t = 0; t < c.transponders_local_m.size(); ++t) {
    io::TransponderConfig tc;
    tc.id = std::to_string(t + 1);
    tc.id.insert(tc.id.begin(), 'T');  // (not "T" + ...: GCC 12 -Wrestrict false positive)
    tc.reply.type = dsp::ReplyType::lfm;
    tc.reply.f_start_hz = 20000.0 + 5000.0 * static_cast<double>(t);
    tc.reply.f_end_hz = tc.reply.f_start_hz + 4000.0;
    tc.reply.duration_s = 0.004;
    tc.turnaround_s = 0.010;
    if (c.surveyed) tc.position_local_m = c.transponders_local_m[t];
    config.transponders.push_back(tc);
  }
  config.pings.first_s = 0.05;
  config.pings.interval_s = c.ping_interval_s;
  return config;
}

struct Arrival {
  double t_rx_s = 0.0;
  TruePose pose;              ///< the vessel at t_rx_s
  Eigen::Vector3d p_array_m;  ///< the transponder in the array frame at t_rx_s
};

// Arrival time from the range at t_rx (two passes of the fixed point are plenty at 2 m/s).
Arrival arrival(const SyntheticScenarioConfig& c, const positioning::Installation& truth,
                const Eigen::Vector3d& transponder_local_m, double t_reply_s) {
  Arrival a;
  a.t_rx_s = t_reply_s;
  a.pose = true_pose(c, a.t_rx_s);
  for (int pass = 0; pass < 3; ++pass) {
    const positioning::VesselPose vp{a.pose.origin_local_m, a.pose.attitude};
    a.p_array_m = positioning::p_array_from_local(vp, truth, transponder_local_m);
    a.t_rx_s = t_reply_s + 2.0 * a.p_array_m.norm() / c.sound_speed_mps;
    a.pose = true_pose(c, a.t_rx_s);
  }
  return a;
}

struct Observation {
  double range_m = 0.0;
  double cos_x = 0.0;
  double cos_y = 0.0;
  bool outlier = false;
};

// The front end's errors on the true range and direction, then (outlier_fraction of the fixes)
// a wrong phase cycle or a multipath arrival.
Observation observe(const SyntheticScenarioConfig& c, const Eigen::Vector3d& u, double range_m, Noise& noise) {
  Observation o;
  o.range_m = c.range_scale * range_m + c.slant_range_sigma_m * noise.gauss();
  o.cos_x = u.x() + c.direction_cosine_sigma * noise.gauss();
  o.cos_y = u.y() + c.direction_cosine_sigma * noise.gauss();
  if (!(c.outlier_fraction > 0.0 && noise.uniform() < c.outlier_fraction)) return o;
  o.outlier = true;
  if (noise.uniform() < 0.5) {
    // Wrong phase cycle on one baseline: the cosine off by lambda / d.
    const double cycle_slip = c.sound_speed_mps / c.carrier_hz / c.element_spacing_m;  // lambda / d in cos units
    const double sign = noise.uniform() < 0.5 ? -1.0 : 1.0;
    double& target = noise.uniform() < 0.5 ? o.cos_x : o.cos_y;
    target += sign * cycle_slip;
    if (o.cos_x * o.cos_x + o.cos_y * o.cos_y >= 1.0) target -= 2.0 * sign * cycle_slip;
  } else {
    // Multipath: a longer path from a slightly different direction.
    o.range_m += 0.5 + 10.0 * noise.uniform();
    o.cos_x += 0.02 * noise.gauss();
    o.cos_y += 0.02 * noise.gauss();
  }
  return o;
}

// The fix the front end reports for the observation of the true direction u. Within 1 deg of
// the array plane (or on its other side) the front end's z, taken on the configured side, would
// mirror the transponder: such replies are reported degenerate.
positioning::Fix make_fix(double t_rx_s, const Eigen::Vector3d& u, const Observation& o,
                          positioning::TargetHalfSpace half_space) {
  positioning::Fix fix;
  const bool grazing = positioning::z_sign(half_space) * u.z() < 0.017452406;
  const auto p_obs = grazing ? std::nullopt : positioning::position_array_m(o.range_m, o.cos_x, o.cos_y, half_space);
  if (!p_obs) {
    fix.status = positioning::FixStatus::degenerate_geometry;
    return fix;
  }
  fix.status = positioning::FixStatus::ok;
  fix.t_rx_s = t_rx_s;
  fix.snr_db = 25.0;
  fix.slant_range_m = o.range_m;
  fix.cos_x = o.cos_x;
  fix.cos_y = o.cos_y;
  fix.p_array_m = *p_obs;
  return fix;
}

// A navigation record at t_s: the true pose with the RTK error at that time's base distance.
positioning::NavRecord nav_record(const SyntheticScenarioConfig& c, double t_s, const TruePose& pose, Noise& noise) {
  const double d_m = c.rtk_base_distance_m + pose.origin_local_m.head<2>().norm();
  const double sh = c.rtk_horizontal_sigma_m + c.rtk_ppm * d_m;
  const double sv = c.rtk_vertical_sigma_m + c.rtk_ppm * d_m;
  positioning::NavRecord rec;
  rec.time_s = t_s;
  // Three draws in one constructor call would come in whatever order the compiler evaluates
  // its arguments (unspecified in C++); named and in this order, a seed gives one set on every
  // compiler (this is the order GCC 12 took, so the sets and figures made with it stand).
  const double up_m = sv * noise.gauss();
  const double north_m = sh * noise.gauss();
  const double east_m = sh * noise.gauss();
  rec.origin_local_m = pose.origin_local_m + Eigen::Vector3d(east_m, north_m, up_m);
  rec.heading_deg = rad_to_deg(pose.attitude.heading_rad);
  rec.pitch_deg = rad_to_deg(pose.attitude.pitch_rad);
  rec.roll_deg = rad_to_deg(pose.attitude.roll_rad);
  return rec;
}

// The receiver's records around the arrivals (the others change nothing), each with its own
// error and the true pose at its time. `grid_records` holds the record numbers, repeated.
void add_grid_records(const SyntheticScenarioConfig& c, std::vector<long long> grid_records, Noise& noise,
                      std::vector<positioning::NavRecord>& navigation) {
  std::sort(grid_records.begin(), grid_records.end());
  grid_records.erase(std::unique(grid_records.begin(), grid_records.end()), grid_records.end());
  for (const long long k : grid_records) {
    const double t_s = static_cast<double>(k) * c.navigation_record_interval_s;
    navigation.push_back(nav_record(c, t_s, true_pose(c, t_s), noise));
  }
}

// Time order, one record per time, and one record a second before the first and after the
// last, so every fix lies inside the navigation even after the times are printed and read back.
void close_navigation(std::vector<positioning::NavRecord>& navigation) {
  std::sort(navigation.begin(), navigation.end(),
            [](const positioning::NavRecord& a, const positioning::NavRecord& b) { return a.time_s < b.time_s; });
  // Equal arrival times (equal ranges) would make the navigation non-increasing: keep one.
  navigation.erase(std::unique(navigation.begin(), navigation.end(),
                               [](const positioning::NavRecord& a, const positioning::NavRecord& b) {
                                 return !(b.time_s > a.time_s);
                               }),
                   navigation.end());
  auto before = navigation.front();
  before.time_s -= 1.0;
  auto after = navigation.back();
  after.time_s += 1.0;
  navigation.insert(navigation.begin(), before);
  navigation.push_back(after);
}

}  // namespace

SyntheticData SyntheticScenario::generate(std::uint64_t seed) const {
  const auto& c = config_;
  Noise noise(seed);
  SyntheticData data;
  data.config = system_config(c);
  const positioning::Installation truth{c.true_angles, c.lever_arm_vessel_m, c.mounting};
  const positioning::TargetHalfSpace half_space = positioning::target_half_space(c.mounting);
  std::vector<long long> grid_records;  // with navigation_record_interval_s: the records needed
  for (std::size_t ping = 0; ping < c.pings; ++ping) {
    const double t_tx_s = data.config.pings.first_s + static_cast<double>(ping) * c.ping_interval_s;
    for (std::size_t t = 0; t < c.transponders_local_m.size(); ++t) {
      const auto& transponder = data.config.transponders[t];
      const Arrival a = arrival(c, truth, c.transponders_local_m[t], t_tx_s + transponder.turnaround_s);
      const double range_m = a.p_array_m.norm();
      const Eigen::Vector3d u = a.p_array_m / range_m;
      const Observation o = observe(c, u, range_m, noise);
      positioning::Fix fix = make_fix(a.t_rx_s, u, o, half_space);
      fix.ping = static_cast<int>(ping);
      fix.transponder = transponder.id;
      fix.t_tx_s = t_tx_s;
      data.fixes.push_back(fix);
      data.outlier.push_back(o.outlier);
      if (c.navigation_record_interval_s > 0.0) {
        const auto k = static_cast<long long>(std::floor(a.t_rx_s / c.navigation_record_interval_s));
        grid_records.push_back(k);
        grid_records.push_back(k + 1);
      } else {
        // Navigation at exactly t_rx: the RTK error of this record is the error of this fix.
        data.navigation.push_back(nav_record(c, a.t_rx_s, a.pose, noise));
      }
    }
  }
  add_grid_records(c, std::move(grid_records), noise, data.navigation);
  close_navigation(data.navigation);
  return data;
}

}  // namespace usbl::calibration
