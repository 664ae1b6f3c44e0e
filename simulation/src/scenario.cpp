#include <usbl/core/errors.hpp>
#include <usbl/core/input_file.hpp>
#include <usbl/core/precision.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/installation_yaml.hpp>
#include <usbl/io/reply_yaml.hpp>
#include <usbl/io/sound_profile_file.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/ocean/sound_speed.hpp>
#include <usbl/simulation/reference_trajectory.hpp>
#include <usbl/simulation/scenario.hpp>

#include <usbl/array/geometry.hpp>
#include <usbl/core/atomic_file.hpp>
#include <usbl/core/yaml_reader.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace usbl::simulation {
namespace {

using core::InputError;

using Reader = core::YamlReader;

// Plausibility limits of the scenario's sizes, far beyond any real survey and far below what
// fills a disk or runs for hours, so a typing slip fails at once naming its key.
constexpr double kMaxElementRadiusM = 10.0;       // USBL arrays are decimetres across
constexpr double kMaxTailS = 60.0;                // after the last reply
// Frames x channels: the recording is rendered and written block by block, so what bounds it
// is the file (12 GB of PCM16), not memory; over two hours of 4 channels at 192 kHz.
constexpr double kMaxRecordingSamples = 6.0e9;
constexpr double kMaxNavigationRows = 1.0e7;      // navigation rate x recording duration
constexpr std::size_t kMaxPingList = 10'000'000;  // like pings.count
constexpr double kMinPingIntervalS = 1e-3;        // and never shorter than the longest reply

std::string shortest(double value);

void parse_array(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "array", {"elements_m", "cross_spacing_m"});
  const bool has_elements = Reader::present(node, "elements_m");
  const bool has_cross = Reader::present(node, "cross_spacing_m");
  if (has_elements == has_cross) r.fail(node, "array", "give exactly one of elements_m or cross_spacing_m");
  if (has_cross) {
    const double d_m = r.bounded_or(node, "array", "cross_spacing_m", 0.0, 0.0, true);
    if (d_m > kMaxElementRadiusM) {
      r.fail(node["cross_spacing_m"], "array.cross_spacing_m",
             shortest(d_m) + " m is implausible (at most " + shortest(kMaxElementRadiusM) +
                 " m; USBL arrays are decimetres across)");
    }
    s.elements_array_m = array::ArrayGeometry::cross(d_m).elements_array_m();
    return;
  }
  const YAML::Node elements = node["elements_m"];
  if (!elements.IsSequence() || elements.size() < 3) {
    r.fail(elements, "array.elements_m", "expected a list of at least 3 element positions [x, y, z]");
  }
  s.elements_array_m.resize(3, static_cast<Eigen::Index>(elements.size()));
  for (std::size_t k = 0; k < elements.size(); ++k) {
    s.elements_array_m.col(static_cast<Eigen::Index>(k)) =
        r.vector3(elements[k], "array.elements_m[" + std::to_string(k) + "]");
    if (const double radius_m = s.elements_array_m.col(static_cast<Eigen::Index>(k)).norm();
        radius_m > kMaxElementRadiusM) {
      r.fail(elements[k], "array.elements_m[" + std::to_string(k) + "]",
             "an element " + shortest(radius_m) + " m from the array's origin is implausible (at most " +
                 shortest(kMaxElementRadiusM) + " m)");
    }
  }
  try {
    (void)array::ArrayGeometry(s.elements_array_m);
  } catch (const std::invalid_argument& e) {
    r.fail(elements, "array.elements_m", e.what());
  }
}

void parse_track_spec(const Reader& r, const YAML::Node& node, const std::string& key, TrackSpec& t,
                      const std::set<std::string>& extra_keys);

// A moving reference: its track (the vessel track's keys) and the carrier's own keys.
ReferenceTrajectorySpec parse_reference_trajectory(const Reader& r, const YAML::Node& node, const std::string& key) {
  ReferenceTrajectorySpec spec;
  spec.track.speed_mps = 1.5;
  spec.track.radius_m = 30.0;
  parse_track_spec(r, node, key, spec.track, {"antenna_up_m", "offset_m", "gnss_sigma_m", "gnss_rate_hz"});
  spec.antenna_up_m = r.number_or(node, key, "antenna_up_m", spec.antenna_up_m);
  if (Reader::present(node, "offset_m")) spec.offset_m = r.vector3(node["offset_m"], key + ".offset_m");
  spec.gnss_sigma_m = r.bounded_or(node, key, "gnss_sigma_m", spec.gnss_sigma_m, 0.0, false);
  if (spec.gnss_sigma_m > 10.0) r.fail(node["gnss_sigma_m"], key + ".gnss_sigma_m", "must be <= 10 m");
  spec.gnss_rate_hz = r.bounded_or(node, key, "gnss_rate_hz", spec.gnss_rate_hz, 0.0, true);
  if (spec.gnss_rate_hz > 1000.0) r.fail(node["gnss_rate_hz"], key + ".gnss_rate_hz", "must be <= 1000 Hz");
  return spec;
}

void parse_transponders(const Reader& r, const YAML::Node& node, Scenario& s) {
  if (!node.IsSequence() || node.size() == 0) r.fail(node, "transponders", "expected a non-empty list of transponders");
  for (std::size_t k = 0; k < node.size(); ++k) {
    const std::string key = "transponders[" + std::to_string(k) + "]";
    const YAML::Node t = node[k];
    r.check_keys(t, key, {"id", "reply", "turnaround_s", "position_enu_m", "trajectory"});
    io::TransponderConfig tc;
    tc.id = r.text(r.required(t, key, "id"), key + ".id");
    if (tc.id.empty() || tc.id.find_first_of(", \t") != std::string::npos) {
      r.fail(t["id"], key + ".id", "'" + tc.id + "' must be non-empty, without commas or spaces");
    }
    for (const auto& other : s.transponders) {
      if (other.id == tc.id) r.fail(t["id"], key + ".id", "duplicate transponder id '" + tc.id + "'");
    }
    tc.reply = io::read_reply(r, r.required(t, key, "reply"), key + ".reply");
    tc.turnaround_s = r.bounded_or(t, key, "turnaround_s", 0.0, 0.0, false);
    if (!Reader::present(t, "turnaround_s")) r.fail(t, key + ".turnaround_s", "missing required key");
    if (Reader::present(t, "trajectory")) {
      if (Reader::present(t, "position_enu_m")) {
        r.fail(t["position_enu_m"], key + ".position_enu_m", "give position_enu_m or trajectory, not both");
      }
      s.reference_trajectories.push_back(parse_reference_trajectory(r, t["trajectory"], key + ".trajectory"));
      tc.position_local_m = ReferenceTrajectory(*s.reference_trajectories.back(), 0).transducer_local_m(0.0);
    } else {
      tc.position_local_m = r.vector3(r.required(t, key, "position_enu_m"), key + ".position_enu_m");
      s.reference_trajectories.emplace_back();
    }
    for (const auto& other : s.transponders) {
      if (tc.reply.band_low_hz() < other.reply.band_high_hz() && other.reply.band_low_hz() < tc.reply.band_high_hz()) {
        r.fail(t["reply"], key + ".reply", "reply band overlaps transponder '" + other.id +
                                               "'; each transponder needs its own band");
      }
    }
    s.transponders.push_back(std::move(tc));
  }
}

void parse_pings(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "pings", {"first_s", "interval_s", "count", "times_s"});
  if (Reader::present(node, "times_s")) {
    const YAML::Node list = node["times_s"];
    if (!list.IsSequence() || list.size() == 0) r.fail(list, "pings.times_s", "expected a non-empty list of times");
    if (list.size() > kMaxPingList) {
      r.fail(list, "pings.times_s",
             std::to_string(list.size()) + " pings are over the limit of " + std::to_string(kMaxPingList));
    }
    for (std::size_t k = 0; k < list.size(); ++k) {
      const double t_s = r.number(list[k], "pings.times_s[" + std::to_string(k) + "]");
      if (t_s < 0.0 || (!s.pings.times_s.empty() && !(t_s > s.pings.times_s.back()))) {
        r.fail(list[k], "pings.times_s[" + std::to_string(k) + "]", "times must be >= 0 and increase");
      }
      s.pings.times_s.push_back(t_s);
    }
    return;
  }
  s.pings.first_s = r.bounded_or(node, "pings", "first_s", s.pings.first_s, 0.0, false);
  s.pings.interval_s = r.bounded_or(node, "pings", "interval_s", s.pings.interval_s, 0.0, true);
  const double count = r.bounded_or(node, "pings", "count", s.pings.count, 1.0, false);
  if (count != std::floor(count) || count > 1e7) r.fail(node["count"], "pings.count", "must be a whole number <= 1e7");
  s.pings.count = static_cast<int>(count);
}

// A track's keys under `key` (the vessel's `track`, or a moving reference's `trajectory` with
// its own keys besides).
void parse_track_spec(const Reader& r, const YAML::Node& node, const std::string& key, TrackSpec& t,
                      const std::set<std::string>& extra_keys) {
  std::set<std::string> keys{
      "type",        "centre_enu_m",   "radius_m", "clockwise",   "width_m",  "height_m",       "rotation_deg",
      "start_enu_m", "direction_deg",  "length_m", "spacing_m",   "count",    "points_enu_m",   "harmonics",
      "speed_mps",   "start_fraction", "heading",  "heading_deg", "crab_deg", "position_enu_m", "turn_radius_m"};
  keys.insert(extra_keys.begin(), extra_keys.end());
  r.check_keys(node, key, keys);
  const std::string type = r.text(r.required(node, key, "type"), key + ".type");
  const std::vector<std::pair<std::string, TrackType>> types{
      {"stationary", TrackType::stationary}, {"circle", TrackType::circle},    {"lines", TrackType::lines},
      {"box", TrackType::box},               {"figure_eight", TrackType::figure_eight},
      {"waypoints", TrackType::waypoints},   {"wander", TrackType::wander}};
  bool known = false;
  for (const auto& [name, value] : types) {
    if (name == type) {
      t.type = value;
      known = true;
    }
  }
  if (!known) {
    r.fail(node["type"], key + ".type",
           "'" + type + "' is not a track type (stationary, circle, lines, box, figure_eight, waypoints, wander)");
  }
  if (Reader::present(node, "centre_enu_m")) t.centre_local_m = r.vector2(node["centre_enu_m"], key + ".centre_enu_m");
  if (Reader::present(node, "position_enu_m")) {
    t.centre_local_m = r.vector2(node["position_enu_m"], key + ".position_enu_m");
  }
  t.radius_m = r.bounded_or(node, key, "radius_m", t.radius_m, 0.0, true);
  t.clockwise = r.boolean_or(node, key, "clockwise", t.clockwise);
  t.width_m = r.bounded_or(node, key, "width_m", t.width_m, 0.0, true);
  t.height_m = r.bounded_or(node, key, "height_m", t.height_m, 0.0, true);
  t.rotation_deg = r.number_or(node, key, "rotation_deg", t.rotation_deg);
  if (Reader::present(node, "start_enu_m")) t.start_local_m = r.vector2(node["start_enu_m"], key + ".start_enu_m");
  t.line_direction_deg = r.number_or(node, key, "direction_deg", t.line_direction_deg);
  t.line_length_m = r.bounded_or(node, key, "length_m", t.line_length_m, 0.0, true);
  t.line_spacing_m = r.number_or(node, key, "spacing_m", t.line_spacing_m);
  const double lines = r.bounded_or(node, key, "count", t.line_count, 1.0, false);
  if (lines != std::floor(lines) || lines > 1000)
    r.fail(node["count"], key + ".count", "must be a whole number <= 1000");
  t.line_count = static_cast<int>(lines);
  if (t.type == TrackType::lines && t.line_count < 2 && t.line_spacing_m == 0.0) {
    r.fail(node, key, "lines needs count >= 2 with a non-zero spacing_m");
  }
  if (t.type == TrackType::waypoints) {
    const YAML::Node points = r.required(node, key, "points_enu_m");
    if (!points.IsSequence() || points.size() < 2) {
      r.fail(points, key + ".points_enu_m", "expected a list of at least 2 points [east, north]");
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      t.waypoints_local_m.push_back(r.vector2(points[k], key + ".points_enu_m[" + std::to_string(k) + "]"));
      if (k > 0 && (t.waypoints_local_m[k] - t.waypoints_local_m[k - 1]).norm() < 1e-3) {
        r.fail(points[k], key + ".points_enu_m[" + std::to_string(k) + "]", "repeats the previous point");
      }
    }
  }
  const double harmonics = r.bounded_or(node, key, "harmonics", t.wander_harmonics, 1.0, false);
  if (harmonics != std::floor(harmonics) || harmonics > 20) {
    r.fail(node["harmonics"], key + ".harmonics", "must be a whole number from 1 to 20");
  }
  t.wander_harmonics = static_cast<int>(harmonics);
  t.speed_mps = r.bounded_or(node, key, "speed_mps", t.type == TrackType::stationary ? 0.0 : t.speed_mps, 0.0, false);
  if (t.speed_mps > 20.0) r.fail(node["speed_mps"], key + ".speed_mps", "must be <= 20 m/s");
  if (t.type != TrackType::stationary && t.speed_mps == 0.0) {
    r.fail(node["speed_mps"], key + ".speed_mps", "must be positive for a moving track (use type: stationary)");
  }
  t.start_fraction = r.number_or(node, key, "start_fraction", t.start_fraction);
  t.turn_radius_m = r.bounded_or(node, key, "turn_radius_m", t.turn_radius_m, 0.0, true);
  if (t.start_fraction < 0.0 || t.start_fraction > 1.0) {
    r.fail(node["start_fraction"], key + ".start_fraction", "must be within 0..1");
  }
  if (Reader::present(node, "heading")) {
    const std::string mode = r.text(node["heading"], key + ".heading");
    if (mode == "along_track") {
      t.heading_mode = HeadingMode::along_track;
    } else if (mode == "fixed") {
      t.heading_mode = HeadingMode::fixed;
    } else {
      r.fail(node["heading"], key + ".heading", "'" + mode + "' is not along_track or fixed");
    }
  } else if (t.type == TrackType::stationary) {
    t.heading_mode = HeadingMode::fixed;
  }
  t.heading_deg = r.number_or(node, key, "heading_deg", t.heading_deg);
  t.crab_deg = r.number_or(node, key, "crab_deg", t.crab_deg);
}

void parse_track(const Reader& r, const YAML::Node& node, Scenario& s) {
  parse_track_spec(r, node, "track", s.track, {});
}

void parse_motion(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "motion",
               {"roll_amplitude_deg", "roll_period_s", "pitch_amplitude_deg", "pitch_period_s", "yaw_amplitude_deg",
                "yaw_period_s", "heave_amplitude_m", "heave_period_s", "roll_mean_deg", "pitch_mean_deg"});
  auto& m = s.motion;
  m.roll_amplitude_deg = r.bounded_or(node, "motion", "roll_amplitude_deg", m.roll_amplitude_deg, 0.0, false);
  m.roll_period_s = r.bounded_or(node, "motion", "roll_period_s", m.roll_period_s, 0.0, true);
  m.pitch_amplitude_deg = r.bounded_or(node, "motion", "pitch_amplitude_deg", m.pitch_amplitude_deg, 0.0, false);
  m.pitch_period_s = r.bounded_or(node, "motion", "pitch_period_s", m.pitch_period_s, 0.0, true);
  m.yaw_amplitude_deg = r.bounded_or(node, "motion", "yaw_amplitude_deg", m.yaw_amplitude_deg, 0.0, false);
  m.yaw_period_s = r.bounded_or(node, "motion", "yaw_period_s", m.yaw_period_s, 0.0, true);
  m.heave_amplitude_m = r.bounded_or(node, "motion", "heave_amplitude_m", m.heave_amplitude_m, 0.0, false);
  m.heave_period_s = r.bounded_or(node, "motion", "heave_period_s", m.heave_period_s, 0.0, true);
  m.roll_mean_deg = r.number_or(node, "motion", "roll_mean_deg", m.roll_mean_deg);
  m.pitch_mean_deg = r.number_or(node, "motion", "pitch_mean_deg", m.pitch_mean_deg);
  if (std::abs(m.roll_mean_deg) + m.roll_amplitude_deg > 45.0 || std::abs(m.pitch_mean_deg) + m.pitch_amplitude_deg > 45.0) {
    r.fail(node, "motion", "roll and pitch must stay within +-45 deg");
  }
}

void parse_recording(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "recording", {"sample_rate_hz", "sample_format", "tail_s"});
  auto& rec = s.recording;
  rec.sample_rate_hz = r.bounded_or(node, "recording", "sample_rate_hz", rec.sample_rate_hz, 1000.0, false);
  if (rec.sample_rate_hz != std::floor(rec.sample_rate_hz) || rec.sample_rate_hz > 2e6) {
    r.fail(node["sample_rate_hz"], "recording.sample_rate_hz", "must be a whole number of Hz up to 2 MHz");
  }
  if (Reader::present(node, "sample_format")) {
    const std::string f = r.text(node["sample_format"], "recording.sample_format");
    const std::vector<std::pair<std::string, dsp::SampleFormat>> formats{
        {"pcm16", dsp::SampleFormat::pcm16},     {"pcm24", dsp::SampleFormat::pcm24},
        {"pcm32", dsp::SampleFormat::pcm32},     {"float32", dsp::SampleFormat::float32},
        {"float64", dsp::SampleFormat::float64}};
    bool known = false;
    for (const auto& [name, value] : formats) {
      if (name == f) {
        rec.sample_format = value;
        known = true;
      }
    }
    if (!known) {
      r.fail(node["sample_format"], "recording.sample_format",
             "'" + f + "' is not a sample format (pcm16, pcm24, pcm32, float32, float64)");
    }
  }
  rec.tail_s = r.bounded_or(node, "recording", "tail_s", rec.tail_s, 0.0, false);
  if (rec.tail_s > kMaxTailS) {
    r.fail(node["tail_s"], "recording.tail_s",
           shortest(rec.tail_s) + " s is over the limit of " + shortest(kMaxTailS) + " s");
  }
}

void parse_noise(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "noise", {"rms_fs", "snr_db", "reference_range_m", "amplitude_at_1m_fs"});
  auto& n = s.noise;
  n.rms_fs = r.bounded_or(node, "noise", "rms_fs", n.rms_fs, 0.0, false);
  if (n.rms_fs >= 0.5) r.fail(node["rms_fs"], "noise.rms_fs", "must be below 0.5 of full scale");
  n.reference_range_m = r.bounded_or(node, "noise", "reference_range_m", n.reference_range_m, 0.0, true);
  if (Reader::present(node, "snr_db")) n.snr_db = r.number(node["snr_db"], "noise.snr_db");
  if (Reader::present(node, "amplitude_at_1m_fs")) {
    n.amplitude_at_1m_fs = r.bounded_or(node, "noise", "amplitude_at_1m_fs", 0.0, 0.0, true);
  }
  if (n.snr_db.has_value() == n.amplitude_at_1m_fs.has_value()) {
    r.fail(node, "noise", "give exactly one of snr_db (with reference_range_m) or amplitude_at_1m_fs");
  }
  if (n.snr_db && n.rms_fs == 0.0) r.fail(node, "noise.snr_db", "needs rms_fs > 0 (use amplitude_at_1m_fs for no noise)");
}

void parse_propagation(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "propagation",
               {"spherical_spreading", "absorption", "absorption_db_per_km", "surface_reflection",
                "surface_reflection_coefficient", "surface_up_m"});
  auto& p = s.propagation;
  p.spherical_spreading = r.boolean_or(node, "propagation", "spherical_spreading", p.spherical_spreading);
  p.absorption = r.boolean_or(node, "propagation", "absorption", p.absorption);
  if (Reader::present(node, "absorption_db_per_km")) {
    p.absorption_db_per_km = r.bounded_or(node, "propagation", "absorption_db_per_km", 0.0, 0.0, false);
  }
  p.surface_reflection = r.boolean_or(node, "propagation", "surface_reflection", p.surface_reflection);
  p.surface_reflection_coefficient =
      r.number_or(node, "propagation", "surface_reflection_coefficient", p.surface_reflection_coefficient);
  if (std::abs(p.surface_reflection_coefficient) > 1.0) {
    r.fail(node["surface_reflection_coefficient"], "propagation.surface_reflection_coefficient",
           "must be within -1..1");
  }
  p.surface_up_m = r.number_or(node, "propagation", "surface_up_m", p.surface_up_m);
}

void parse_navigation(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "navigation", {"rate_hz", "rtk", "attitude_sigma_deg", "correlation_time_s"});
  auto& n = s.navigation;
  n.rate_hz = r.bounded_or(node, "navigation", "rate_hz", n.rate_hz, 0.0, true);
  if (n.rate_hz > 1000.0) r.fail(node["rate_hz"], "navigation.rate_hz", "must be <= 1000 Hz");
  n.correlation_time_s = r.bounded_or(node, "navigation", "correlation_time_s", n.correlation_time_s, 0.0, false);
  if (Reader::present(node, "rtk")) {
    const YAML::Node rtk = node["rtk"];
    r.check_keys(rtk, "navigation.rtk", {"horizontal_m", "horizontal_ppm", "vertical_m", "vertical_ppm", "base_enu_m"});
    n.horizontal_sigma_m = r.bounded_or(rtk, "navigation.rtk", "horizontal_m", n.horizontal_sigma_m, 0.0, false);
    n.horizontal_ppm = r.bounded_or(rtk, "navigation.rtk", "horizontal_ppm", n.horizontal_ppm, 0.0, false);
    n.vertical_sigma_m = r.bounded_or(rtk, "navigation.rtk", "vertical_m", n.vertical_sigma_m, 0.0, false);
    n.vertical_ppm = r.bounded_or(rtk, "navigation.rtk", "vertical_ppm", n.vertical_ppm, 0.0, false);
    if (Reader::present(rtk, "base_enu_m")) n.rtk_base_local_m = r.vector3(rtk["base_enu_m"], "navigation.rtk.base_enu_m");
  }
  if (Reader::present(node, "attitude_sigma_deg")) {
    const YAML::Node a = node["attitude_sigma_deg"];
    r.check_keys(a, "navigation.attitude_sigma_deg", {"heading", "pitch", "roll"});
    n.heading_sigma_deg = r.bounded_or(a, "navigation.attitude_sigma_deg", "heading", 0.0, 0.0, false);
    n.pitch_sigma_deg = r.bounded_or(a, "navigation.attitude_sigma_deg", "pitch", 0.0, 0.0, false);
    n.roll_sigma_deg = r.bounded_or(a, "navigation.attitude_sigma_deg", "roll", 0.0, 0.0, false);
  }
}

void parse_processing(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "processing", {"detection_threshold_db", "min_snr_db", "max_range_m", "max_nav_gap_s"});
  auto& p = s.processing;
  p.detection_threshold_db = r.number_or(node, "processing", "detection_threshold_db", p.detection_threshold_db);
  p.min_snr_db = r.number_or(node, "processing", "min_snr_db", p.min_snr_db);
  if (Reader::present(node, "max_range_m")) p.max_range_m = r.bounded_or(node, "processing", "max_range_m", 0, 0, true);
  if (Reader::present(node, "max_nav_gap_s")) {
    p.max_nav_gap_s = r.bounded_or(node, "processing", "max_nav_gap_s", 0, 0, true);
  }
}

// `sound_velocity: {profile_csv: file | profile: [[depth_m, speed_mps], ...], equation, latitude_deg}`.
// A number as a user wrote it (no trailing zeros), for messages.
std::string shortest(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void parse_sound_velocity(const Reader& r, const YAML::Node& node, const std::filesystem::path& base_dir, Scenario& s) {
  r.check_keys(node, "sound_velocity", {"profile_csv", "profile", "equation", "latitude_deg"});
  const bool has_csv = Reader::present(node, "profile_csv");
  const bool has_inline = Reader::present(node, "profile");
  if (has_csv == has_inline) r.fail(node, "sound_velocity", "give exactly one of profile_csv or profile");
  auto equation = ocean::SoundSpeedEquation::unesco;
  if (Reader::present(node, "equation")) {
    const std::string name = r.text(node["equation"], "sound_velocity.equation");
    const auto parsed = ocean::sound_speed_equation_from_string(name);
    if (!parsed) {
      r.fail(node["equation"], "sound_velocity.equation", "'" + name + "' is not mackenzie, unesco or delgrosso");
    }
    equation = *parsed;
  }
  const double latitude_deg = r.number_or(node, "sound_velocity", "latitude_deg", 45.0);
  if (std::abs(latitude_deg) > 90.0) {
    r.fail(node["latitude_deg"], "sound_velocity.latitude_deg", "must be within +-90, got " + shortest(latitude_deg));
  }
  std::vector<ocean::ProfilePoint> points;
  std::string csv;
  if (has_csv) {
    csv = r.text(node["profile_csv"], "sound_velocity.profile_csv");
    std::filesystem::path path(csv);
    if (path.is_relative()) path = base_dir / path;
    try {
      points = io::read_sound_speed_profile_csv(path, equation, latitude_deg).points();
    } catch (const std::exception& e) {
      r.fail(node["profile_csv"], "sound_velocity.profile_csv", e.what());
    }
  } else {
    const YAML::Node list = node["profile"];
    if (!list.IsSequence() || list.size() < 2) {
      r.fail(list, "sound_velocity.profile", "expected a list of at least 2 points [depth_m, speed_mps]");
    }
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string key = "sound_velocity.profile[" + std::to_string(k) + "]";
      const Eigen::Vector2d p = r.vector2(list[k], key);
      if (p.x() < 0.0) r.fail(list[k], key, "depth must be >= 0 m, got " + shortest(p.x()));
      if (!points.empty() && !(p.x() > points.back().depth_m)) {
        r.fail(
            list[k], key,
            "depth " + shortest(p.x()) + " m does not increase (previous " + shortest(points.back().depth_m) + " m)");
      }
      if (p.y() < 1350.0 || p.y() > 1750.0) {
        r.fail(list[k], key, "speed must be within 1350-1750 m/s, got " + shortest(p.y()));
      }
      points.push_back({p.x(), p.y()});
    }
  }
  try {
    s.sound_velocity = SoundVelocitySpec{ocean::SoundSpeedProfile(std::move(points)), csv, equation, latitude_deg};
  } catch (const std::invalid_argument& e) {
    r.fail(node, "sound_velocity", e.what());
  }
}

// The recording runs at least to the last ping plus one interval and the tail (replies from
// far transponders add their travel time, checked again by the simulator); refuse a schedule
// whose recording or navigation file alone would be over the limits.
void check_recording_size(const Reader& r, const YAML::Node& root, const Scenario& s) {
  const auto& p = s.pings;
  double last_s = 0.0, gap_s = p.interval_s;
  if (!p.times_s.empty()) {
    last_s = p.times_s.back();
    gap_s = p.times_s.size() > 1 ? last_s - p.times_s[p.times_s.size() - 2] : 0.0;
  } else {
    last_s = p.first_s + (p.count - 1) * p.interval_s;
  }
  const double duration_s = last_s + gap_s + s.recording.tail_s;
  double longest_reply_s = 0.0;
  for (const auto& t : s.transponders) longest_reply_s = std::max(longest_reply_s, t.reply.duration_s);
  const double minimum_s = std::max(kMinPingIntervalS, longest_reply_s);
  if (p.times_s.empty() && p.count > 1 && p.interval_s < minimum_s) {
    r.fail(root["pings"]["interval_s"], "pings.interval_s",
           shortest(p.interval_s) + " s is shorter than " + shortest(minimum_s) +
               " s (1 ms, and the longest reply's duration)");
  }
  const double channels = static_cast<double>(s.elements_array_m.cols());
  const double samples = duration_s * s.recording.sample_rate_hz * channels;
  const YAML::Node pings = root["pings"];
  // Name the key that makes the schedule long.
  std::string name = "times_s";
  if (p.times_s.empty()) {
    if (p.first_s > (p.count - 1) * p.interval_s) {
      name = "first_s";
    } else {
      name = p.interval_s <= 60.0 && Reader::present(pings, "count") ? "count" : "interval_s";
    }
  }
  const std::string key = "pings." + name;
  const YAML::Node at = Reader::present(pings, name) ? pings[name] : pings;
  if (!(samples <= kMaxRecordingSamples)) {
    r.fail(at, key,
           "the recording would last at least " + shortest(duration_s) + " s: " + shortest(samples) + " samples (x " +
               shortest(channels) + " channels at " + shortest(s.recording.sample_rate_hz) +
               " Hz) is over the limit of " + shortest(kMaxRecordingSamples));
  }
  const double rows = duration_s * s.navigation.rate_hz;
  if (!(rows <= kMaxNavigationRows)) {
    const YAML::Node nav = root["navigation"];
    r.fail(nav.IsDefined() && nav["rate_hz"].IsDefined() ? nav["rate_hz"] : at, "navigation.rate_hz",
           shortest(s.navigation.rate_hz) + " Hz over " + shortest(duration_s) + " s is " + shortest(rows) +
               " navigation rows, over the limit of " + shortest(kMaxNavigationRows));
  }
}

}  // namespace

std::vector<double> PingSpec::transmit_times_s() const {
  if (!times_s.empty()) return times_s;
  std::vector<double> out(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) out[static_cast<std::size_t>(k)] = first_s + k * interval_s;
  return out;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name) {
  Scenario s;
  s.source = source_name;
  s.yaml_text = yaml_text;
  // Any yaml-cpp exception the checks miss still becomes an InputError naming the line.
  core::parse_yaml_checked(yaml_text, source_name, [&](const YAML::Node& root) {
    const Reader r(source_name, s.warnings);
    if (!root.IsMap()) throw InputError(source_name + ": expected a YAML mapping at the top level");
    r.check_keys(root, "",
                 {"name", "description", "seed", "antithetic", "sound_speed_mps", "array", "installation",
                  "transponders", "pings", "track", "motion", "recording", "noise", "propagation", "navigation",
                  "processing", "sound_velocity"});
    if (Reader::present(root, "name")) s.name = r.text(root["name"], "name");
    if (Reader::present(root, "description")) s.description = r.text(root["description"], "description");
    const double seed = r.bounded_or(root, "", "seed", 1.0, 0.0, false);
    if (seed != std::floor(seed) || seed > 9.0e15) r.fail(root["seed"], "seed", "must be a whole number");
    s.seed = static_cast<std::uint64_t>(seed);
    s.antithetic = r.boolean_or(root, "", "antithetic", s.antithetic);

    const YAML::Node c_node = r.required(root, "", "sound_speed_mps");
    s.sound_speed_mps = r.number(c_node, "sound_speed_mps");
    if (s.sound_speed_mps < 1400.0 || s.sound_speed_mps > 1600.0) {
      r.fail(c_node, "sound_speed_mps", "must be within 1400-1600 m/s for sea water, got " + c_node.Scalar());
    }
    parse_array(r, r.required(root, "", "array"), s);
    if (Reader::present(root, "installation")) {
      const YAML::Node inst = root["installation"];
      r.check_keys(inst, "installation",
                   {"heading_deg", "pitch_deg", "roll_deg", "lever_arm_m", io::kMountingKey, io::kTargetHalfSpaceKey});
      s.installation.mounting = io::read_mounting(r, inst);
      s.installation.angles.heading_rad = core::deg_to_rad(r.number_or(inst, "installation", "heading_deg", 0.0));
      s.installation.angles.pitch_rad = core::deg_to_rad(r.number_or(inst, "installation", "pitch_deg", 0.0));
      s.installation.angles.roll_rad = core::deg_to_rad(r.number_or(inst, "installation", "roll_deg", 0.0));
      for (const char* name : {"heading_deg", "pitch_deg", "roll_deg"}) {
        if (std::abs(r.number_or(inst, "installation", name, 0.0)) > 30.0) {
          r.fail(inst[name], std::string("installation.") + name, "must be within +-30 deg");
        }
      }
      if (Reader::present(inst, "lever_arm_m")) {
        s.installation.lever_arm_vessel_m = r.vector3(inst["lever_arm_m"], "installation.lever_arm_m");
      }
    }
    parse_transponders(r, r.required(root, "", "transponders"), s);
    parse_pings(r, r.required(root, "", "pings"), s);
    parse_track(r, r.required(root, "", "track"), s);
    if (Reader::present(root, "motion")) parse_motion(r, root["motion"], s);
    if (Reader::present(root, "recording")) parse_recording(r, root["recording"], s);
    parse_noise(r, r.required(root, "", "noise"), s);
    if (Reader::present(root, "propagation")) parse_propagation(r, root["propagation"], s);
    if (Reader::present(root, "navigation")) parse_navigation(r, root["navigation"], s);
    if (Reader::present(root, "processing")) parse_processing(r, root["processing"], s);
    if (Reader::present(root, "sound_velocity")) {
      parse_sound_velocity(r, root["sound_velocity"], std::filesystem::path(source_name).parent_path(), s);
      // The image-source trick needs a straight-line medium; a reflected eigenray is not modelled.
      if (s.propagation.surface_reflection) {
        r.fail(root["propagation"]["surface_reflection"], "propagation.surface_reflection",
               "not supported together with sound_velocity (only the direct ray is traced)");
      }
    }

    // Every reply band must lie below Nyquist, otherwise the recording cannot hold it.
    for (std::size_t k = 0; k < s.transponders.size(); ++k) {
      const double nyquist_hz = 0.5 * s.recording.sample_rate_hz;
      if (s.transponders[k].reply.band_high_hz() >= nyquist_hz) {
        const YAML::Node rec = root["recording"];
        r.fail(rec.IsDefined() ? rec["sample_rate_hz"] : root, "recording.sample_rate_hz",
               "Nyquist " + std::to_string(nyquist_hz) + " Hz is below transponder '" + s.transponders[k].id +
                   "' band top " + std::to_string(s.transponders[k].reply.band_high_hz()) + " Hz");
      }
    }
    check_recording_size(r, root, s);
  });
  return s;
}

Scenario load_scenario(const std::filesystem::path& path) {
  return parse_scenario(core::read_text_input(path), path.string());
}

io::SystemConfig system_config_for(const Scenario& scenario, const std::string& times_csv) {
  io::SystemConfig config;
  config.sound_speed_mps = scenario.sound_speed_mps;
  config.elements_array_m = scenario.elements_array_m;
  config.installation.angles = positioning::InstallationAngles{};  // before calibration: zero
  config.installation.mounting = scenario.installation.mounting;   // known to the user; not estimated
  config.installation.lever_arm_vessel_m = scenario.installation.lever_arm_vessel_m;
  config.transponders = scenario.transponders;
  for (std::size_t k = 0; k < config.transponders.size() && k < scenario.reference_trajectories.size(); ++k) {
    if (const auto& moving = scenario.reference_trajectories[k]) {
      auto& t = config.transponders[k];
      t.position_local_m.reset();
      t.track_csv = reference_track_file_name(t);
      t.track_offset_m = moving->offset_m;
    }
  }
  config.pings.times_csv = times_csv;
  config.pings.times_s = scenario.pings.transmit_times_s();
  config.processing = scenario.processing;
  return config;
}

std::string reference_track_file_name(const io::TransponderConfig& transponder) {
  return transponder.id + "_track.csv";
}

void write_ping_times_csv(const std::filesystem::path& path, const std::vector<double>& times_s) {
  core::AtomicOutputFile file(path);
  file.stream() << "t_tx_s\n";
  for (const double t_s : times_s) file.stream() << core::fixed_text(t_s, core::time_decimals) << '\n';
  file.commit();
}

std::string_view to_string(TrackType type) {
  switch (type) {
    case TrackType::stationary: return "stationary";
    case TrackType::circle: return "circle";
    case TrackType::lines: return "lines";
    case TrackType::box: return "box";
    case TrackType::figure_eight: return "figure_eight";
    case TrackType::waypoints: return "waypoints";
    case TrackType::wander: return "wander";
  }
  return "unknown";
}

std::string_view to_string(dsp::SampleFormat format) {
  switch (format) {
    case dsp::SampleFormat::pcm16: return "pcm16";
    case dsp::SampleFormat::pcm24: return "pcm24";
    case dsp::SampleFormat::pcm32: return "pcm32";
    case dsp::SampleFormat::float32: return "float32";
    case dsp::SampleFormat::float64: return "float64";
  }
  return "unknown";
}

}  // namespace usbl::simulation
