#include <usbl/core/atomic_file.hpp>
#include <usbl/core/csv.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/input_file.hpp>
#include <usbl/core/messages.hpp>
#include <usbl/core/units.hpp>
#include <usbl/core/yaml_reader.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/installation_yaml.hpp>
#include <usbl/io/plausibility.hpp>
#include <usbl/io/reply_yaml.hpp>
#include <usbl/io/sound_profile_file.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/ocean/sound_speed.hpp>
#include <usbl/positioning/navigation.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace usbl::io {
namespace {

using Reader = core::YamlReader;

// `t_tx_s`, or `t_tx_utc` (ISO 8601) with recording.start_utc: survey logs stamp pings in UTC.
double ping_time_s(const core::CsvTable& table, std::size_t row, const std::optional<UtcTime>& start_utc) {
  if (!table.has_column("t_tx_utc")) return table.number(row, "t_tx_s");
  const auto where = table.source() + ":" + std::to_string(table.line_of(row)) + ": ";
  if (!start_utc) throw core::InputError(where + "t_tx_utc needs recording.start_utc in the configuration");
  const auto t = parse_utc(table.text(row, "t_tx_utc"));
  if (!t) throw core::InputError(where + "t_tx_utc '" + table.text(row, "t_tx_utc") + "' is not ISO 8601 UTC");
  return seconds_between(*start_utc, *t);
}

std::vector<double> read_ping_times(const std::filesystem::path& path, const std::optional<UtcTime>& start_utc) {
  const core::CsvTable table(path);
  table.require_columns({table.has_column("t_tx_utc") ? "t_tx_utc" : "t_tx_s"});
  std::vector<double> times_s;
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    const double t_s = ping_time_s(table, row, start_utc);
    if (!times_s.empty() && !(t_s > times_s.back())) {
      throw core::InputError(path.string() + ":" + std::to_string(table.line_of(row)) + ": t_tx_s does not increase");
    }
    times_s.push_back(t_s);
  }
  if (times_s.empty()) throw core::InputError(path.string() + ": no ping times");
  return times_s;
}

// The `sound_velocity:` block: the profile file is read and checked here, so that a bad
// profile is reported against the configuration line that names it.
ocean::SoundVelocityConfig parse_sound_velocity(const core::YamlReader& r, const YAML::Node& sv,
                                                const std::filesystem::path& base_dir) {
  r.check_keys(sv, "sound_velocity", {"profile_csv", "equation", "latitude_deg", "array_depth_m"});
  ocean::SoundVelocityConfig out;
  const YAML::Node csv = r.required(sv, "sound_velocity", "profile_csv");
  out.profile_csv = r.text(csv, "sound_velocity.profile_csv");
  if (const YAML::Node n = sv["equation"]; n.IsDefined() && !n.IsNull()) {
    const std::string name = r.text(n, "sound_velocity.equation");
    out.equation = ocean::sound_speed_equation_from_string(name);
    if (!out.equation) {
      r.fail(n, "sound_velocity.equation", "must be mackenzie, unesco or delgrosso, got '" + name + "'");
    }
  }
  if (const YAML::Node n = sv["latitude_deg"]; n.IsDefined() && !n.IsNull()) {
    out.latitude_deg = r.number(n, "sound_velocity.latitude_deg");
    if (!(*out.latitude_deg >= -90.0 && *out.latitude_deg <= 90.0)) {
      r.fail(n, "sound_velocity.latitude_deg", "must be within -90..90 deg, got " + n.Scalar());
    }
  }
  const std::filesystem::path csv_path = std::filesystem::path(out.profile_csv).is_absolute()
                                             ? std::filesystem::path(out.profile_csv)
                                             : base_dir / out.profile_csv;
  try {
    out.profile = read_sound_speed_profile_csv(csv_path, out.equation.value_or(ocean::SoundSpeedEquation::unesco),
                                               out.latitude_deg.value_or(45.0));
  } catch (const core::InputError& e) {
    r.fail(csv, "sound_velocity.profile_csv", e.what());
  }
  if (const YAML::Node n = sv["array_depth_m"]; n.IsDefined() && !n.IsNull()) {
    out.array_depth_m = r.number(n, "sound_velocity.array_depth_m");
    const double top_m = out.profile->points().front().depth_m, bottom_m = out.profile->points().back().depth_m;
    if (!(*out.array_depth_m >= top_m && *out.array_depth_m <= bottom_m)) {
      std::ostringstream msg;
      msg << "array depth " << n.Scalar() << " m is outside the profile (" << top_m << " .. " << bottom_m << " m in "
          << out.profile_csv << ")";
      r.fail(n, "sound_velocity.array_depth_m", msg.str());
    }
  }
  return out;
}

// A WGS84 position written as {lat_deg, lon_deg, height_m}.
GeodeticPosition read_geodetic(const Reader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) r.fail(node, key, "expected {lat_deg: ..., lon_deg: ..., height_m: ...}");
  r.check_keys(node, key, {"lat_deg", "lon_deg", "height_m"});
  GeodeticPosition p;
  const YAML::Node lat = r.required(node, key, "lat_deg"), lon = r.required(node, key, "lon_deg");
  p.lat_deg = r.number(lat, key + ".lat_deg");
  p.lon_deg = r.number(lon, key + ".lon_deg");
  p.height_m = r.number_or(node, key, "height_m", 0.0);
  if (!(p.lat_deg >= -90.0 && p.lat_deg <= 90.0))
    r.fail(lat, key + ".lat_deg", "must be within -90..90 deg, got " + lat.Scalar());
  if (!(p.lon_deg >= -180.0 && p.lon_deg <= 360.0)) {
    r.fail(lon, key + ".lon_deg", "must be within -180..360 deg, got " + lon.Scalar());
  }
  return p;
}

// The survey-data keys (geodesy, recording): read before the transponders, whose geodetic
// positions need the origin.
void parse_survey_keys(const Reader& r, const YAML::Node& root, SystemConfig& config) {
  if (const YAML::Node g = root["geodesy"]; g.IsDefined() && !g.IsNull()) {
    r.check_keys(g, "geodesy", {"origin"});
    config.geodesy_origin = read_geodetic(r, r.required(g, "geodesy", "origin"), "geodesy.origin");
  }
  if (const YAML::Node rec = root["recording"]; rec.IsDefined() && !rec.IsNull()) {
    r.check_keys(rec, "recording", {"start_utc"});
    if (const YAML::Node n = rec["start_utc"]; n.IsDefined() && !n.IsNull()) {
      const std::string text = r.text(n, "recording.start_utc");
      config.recording_start_utc = parse_utc(text);
      if (!config.recording_start_utc) {
        r.fail(n, "recording.start_utc", "expected UTC as YYYY-MM-DDThh:mm:ss.sssZ, got '" + text + "'");
      }
    }
  }
}

void read_transponder_geodetic(const Reader& r, const YAML::Node& t, const std::string& key, const SystemConfig& config,
                               TransponderConfig& tc) {
  const YAML::Node pos = t["position_geodetic"];
  if (!pos.IsDefined() || pos.IsNull()) return;
  if (tc.position_local_m)
    r.fail(pos, key + ".position_geodetic", "give position_enu_m or position_geodetic, not both");
  if (!config.geodesy_origin) r.fail(pos, key + ".position_geodetic", "needs geodesy.origin to place it in G");
  tc.position_geodetic = read_geodetic(r, pos, key + ".position_geodetic");
  tc.position_local_m = LocalFrame(*config.geodesy_origin).to_local_m(*tc.position_geodetic);
}

void write_geodetic(YAML::Emitter& out, const GeodeticPosition& p) {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "lat_deg" << YAML::Value << p.lat_deg << YAML::Key << "lon_deg"
      << YAML::Value << p.lon_deg << YAML::Key << "height_m" << YAML::Value << p.height_m << YAML::EndMap;
}

void write_survey_keys(YAML::Emitter& out, const SystemConfig& config) {
  if (config.geodesy_origin) {
    out << YAML::Key << "geodesy" << YAML::Value << YAML::BeginMap << YAML::Key << "origin" << YAML::Value;
    write_geodetic(out, *config.geodesy_origin);
    out << YAML::EndMap;
  }
  if (config.recording_start_utc) {
    out << YAML::Key << "recording" << YAML::Value << YAML::BeginMap << YAML::Key << "start_utc" << YAML::Value
        << format_utc(*config.recording_start_utc, 9) << YAML::EndMap;
  }
}

}  // namespace

std::optional<LocalFrame> SystemConfig::local_frame() const {
  if (!geodesy_origin) return std::nullopt;
  return LocalFrame(*geodesy_origin);
}

std::optional<double> PingSchedule::time_of_ping_s(std::size_t index) const {
  if (!times_s.empty()) {
    if (index >= times_s.size()) return std::nullopt;
    return times_s[index];
  }
  return first_s + static_cast<double>(index) * interval_s;
}

std::string_view to_string(CycleAid aid) {
  switch (aid) {
    case CycleAid::automatic:
      return "auto";
    case CycleAid::prior:
      return "prior";
    case CycleAid::tracker:
      return "tracker";
    case CycleAid::off:
      return "off";
  }
  return "auto";
}

std::optional<std::size_t> SystemConfig::transponder_index(const std::string& id) const {
  for (std::size_t k = 0; k < transponders.size(); ++k) {
    if (transponders[k].id == id) return k;
  }
  return std::nullopt;
}

namespace {
SystemConfig parse_root(const YAML::Node& root, const std::string& source_name, const std::filesystem::path& base_dir,
                        core::UnknownKeyPolicy unknown_keys);
}  // namespace

SystemConfig parse_system_config(const std::string& yaml_text, const std::string& source_name,
                                 const std::filesystem::path& base_dir, core::UnknownKeyPolicy unknown_keys) {
  SystemConfig config;
  core::parse_yaml_checked(yaml_text, source_name, [&](const YAML::Node& root) {
    config = parse_root(root, source_name, base_dir, unknown_keys);
    check_plausible_sizes(root, config);
  });
  return config;
}

namespace {
void read_array(const Reader& r, const YAML::Node& root, SystemConfig& config) {
  const YAML::Node array_node = r.required(root, "", "array");
  r.check_keys(array_node, "array", {"elements_m"});
  const YAML::Node elements = r.required(array_node, "array", "elements_m");
  if (!elements.IsSequence() || elements.size() < 3) {
    r.fail(elements, "array.elements_m", "expected a list of at least 3 element positions [x, y, z]");
  }
  config.elements_array_m.resize(3, static_cast<Eigen::Index>(elements.size()));
  for (std::size_t k = 0; k < elements.size(); ++k) {
    config.elements_array_m.col(static_cast<Eigen::Index>(k)) =
        r.vector3(elements[k], "array.elements_m[" + std::to_string(k) + "]");
  }
  try {
    (void)config.geometry();
  } catch (const std::invalid_argument& e) {
    r.fail(elements, "array.elements_m", e.what());
  }
}

void read_installation(const Reader& r, const YAML::Node& root, SystemConfig& config) {
  if (const YAML::Node inst = root["installation"]; inst.IsDefined() && !inst.IsNull()) {
    r.check_keys(inst, "installation",
                 {"heading_deg", "pitch_deg", "roll_deg", "lever_arm_m", kMountingKey, kTargetHalfSpaceKey});
    config.installation.mounting = read_mounting(r, inst);
    config.installation.angles.heading_rad = core::deg_to_rad(r.number_or(inst, "installation", "heading_deg", 0.0));
    config.installation.angles.pitch_rad = core::deg_to_rad(r.number_or(inst, "installation", "pitch_deg", 0.0));
    config.installation.angles.roll_rad = core::deg_to_rad(r.number_or(inst, "installation", "roll_deg", 0.0));
    if (const YAML::Node lever = inst["lever_arm_m"]; lever.IsDefined() && !lever.IsNull()) {
      config.installation.lever_arm_vessel_m = r.vector3(lever, "installation.lever_arm_m");
    }
  }
}

// Each transponder with its own id and its own reply band (the matched filters separate
// the replies by band).
// A moving reference: the track file (read now, so its errors name its line) and the offset
// from its antenna to the transducer.
void read_transponder_track(const Reader& r, const YAML::Node& t, const std::string& key,
                            const std::filesystem::path& base_dir, const SystemConfig& config, TransponderConfig& tc) {
  const YAML::Node csv = t["track_csv"];
  const YAML::Node offset = t["track_offset_m"];
  if (!csv.IsDefined() || csv.IsNull()) {
    if (offset.IsDefined() && !offset.IsNull()) r.fail(offset, key + ".track_offset_m", "needs track_csv");
    return;
  }
  if (tc.position_local_m) {
    r.fail(csv, key + ".track_csv", "give position_enu_m, position_geodetic or track_csv, only one");
  }
  tc.track_csv = r.text(csv, key + ".track_csv");
  const std::filesystem::path path =
      std::filesystem::path(tc.track_csv).is_absolute() ? std::filesystem::path(tc.track_csv) : base_dir / tc.track_csv;
  tc.track = read_reference_track(path, TrackContext{config.local_frame(), config.recording_start_utc});
  if (offset.IsDefined() && !offset.IsNull()) {
    tc.track_offset_m = r.vector3(offset, key + ".track_offset_m");
    if (!tc.track->has_attitude && tc.track_offset_m != Eigen::Vector3d::Zero()) {
      r.fail(offset, key + ".track_offset_m",
             "turning the offset needs the carrier's attitude: " + tc.track_csv +
                 " has no heading_deg, pitch_deg, roll_deg columns");
    }
  }
}

void read_transponders(const Reader& r, const YAML::Node& root, const std::filesystem::path& base_dir,
                       SystemConfig& config) {
  const YAML::Node transponders = r.required(root, "", "transponders");
  if (!transponders.IsSequence() || transponders.size() == 0) {
    r.fail(transponders, "transponders", "expected a non-empty list of transponders");
  }
  for (std::size_t k = 0; k < transponders.size(); ++k) {
    const std::string key = "transponders[" + std::to_string(k) + "]";
    const YAML::Node t = transponders[k];
    r.check_keys(t, key,
                 {"id", "reply", "turnaround_s", "position_enu_m", "position_geodetic", "track_csv", "track_offset_m"});
    TransponderConfig tc;
    tc.id = r.text(r.required(t, key, "id"), key + ".id");
    if (tc.id.empty() || tc.id.find_first_of(", \t\"'") != std::string::npos || core::has_control_character(tc.id)) {
      r.fail(t["id"], key + ".id",
             std::string("'")
                 .append(core::printable(tc.id))
                 .append("' must be non-empty, without commas, quotes, spaces or control characters"));
    }
    if (config.transponder_index(tc.id)) r.fail(t["id"], key + ".id", "duplicate transponder id '" + tc.id + "'");
    tc.reply = io::read_reply(r, r.required(t, key, "reply"), key + ".reply");
    const YAML::Node turnaround = r.required(t, key, "turnaround_s");
    tc.turnaround_s = r.number(turnaround, key + ".turnaround_s");
    if (tc.turnaround_s < 0.0) r.fail(turnaround, key + ".turnaround_s", "must be >= 0, got " + turnaround.Scalar());
    if (const YAML::Node pos = t["position_enu_m"]; pos.IsDefined() && !pos.IsNull()) {
      tc.position_local_m = r.vector3(pos, key + ".position_enu_m");
    }
    read_transponder_geodetic(r, t, key, config, tc);
    read_transponder_track(r, t, key, base_dir, config, tc);
    for (std::size_t j = 0; j < config.transponders.size(); ++j) {
      const auto& other = config.transponders[j].reply;
      if (tc.reply.band_low_hz() < other.band_high_hz() && other.band_low_hz() < tc.reply.band_high_hz()) {
        std::ostringstream msg;
        msg << "reply band " << tc.reply.band_low_hz() << "-" << tc.reply.band_high_hz() << " Hz overlaps transponder '"
            << config.transponders[j].id << "' (" << other.band_low_hz() << "-" << other.band_high_hz()
            << " Hz); each transponder needs its own band";
        r.fail(t["reply"], key + ".reply", msg.str());
      }
    }
    config.transponders.push_back(std::move(tc));
  }
}

// The interrogation times: a CSV of times (relative to the configuration's folder) or a
// first time and an interval.
void read_pings(const Reader& r, const YAML::Node& root, const std::filesystem::path& base_dir, SystemConfig& config) {
  const YAML::Node pings = r.required(root, "", "pings");
  r.check_keys(pings, "pings", {"first_s", "interval_s", "times_csv"});
  if (const YAML::Node csv = pings["times_csv"]; csv.IsDefined() && !csv.IsNull()) {
    config.pings.times_csv = r.text(csv, "pings.times_csv");
    const std::filesystem::path csv_path = std::filesystem::path(config.pings.times_csv).is_absolute()
                                               ? std::filesystem::path(config.pings.times_csv)
                                               : base_dir / config.pings.times_csv;
    config.pings.times_s = read_ping_times(csv_path, config.recording_start_utc);
  } else {
    const YAML::Node first = r.required(pings, "pings", "first_s");
    const YAML::Node interval = r.required(pings, "pings", "interval_s");
    config.pings.first_s = r.number(first, "pings.first_s");
    config.pings.interval_s = r.number(interval, "pings.interval_s");
    if (!(config.pings.interval_s > 0.0))
      r.fail(interval, "pings.interval_s", "must be positive, got " + interval.Scalar());
    if (config.pings.first_s < 0.0) r.fail(first, "pings.first_s", "must be >= 0, got " + first.Scalar());
  }
}

// A positive number under `parent` (the fallback when absent); `below_one` for a probability.
double positive_or(const Reader& r, const YAML::Node& parent, const std::string& path, const char* key, double fallback,
                   bool below_one = false) {
  const YAML::Node n = parent[key];
  if (!n.IsDefined() || n.IsNull()) return fallback;
  const double v = r.number(n, path + "." + key);
  if (!(v > 0.0) || (below_one && !(v < 1.0))) {
    r.fail(n, path + "." + key,
           std::string(below_one ? "must be in (0, 1)" : "must be positive") + ", got " + n.Scalar());
  }
  return v;
}

void read_cycle_aid(const Reader& r, const YAML::Node& proc, ProcessingConfig& p) {
  if (const YAML::Node n = proc["cycle_aid"]; n.IsDefined() && !n.IsNull()) {
    const std::string v = r.text(n, "processing.cycle_aid");
    if (v == "auto") {
      p.cycle_aid = CycleAid::automatic;
    } else if (v == "prior") {
      p.cycle_aid = CycleAid::prior;
    } else if (v == "tracker") {
      p.cycle_aid = CycleAid::tracker;
    } else if (v == "off") {
      p.cycle_aid = CycleAid::off;
    } else {
      r.fail(n, "processing.cycle_aid", "must be auto, prior, tracker or off, got " + v);
    }
  }
  p.max_wrong_cycle_probability =
      positive_or(r, proc, "processing", "max_wrong_cycle_probability", p.max_wrong_cycle_probability, true);
  if (const YAML::Node n = proc["cycle_prior"]; n.IsDefined() && !n.IsNull()) {
    r.check_keys(n, "processing.cycle_prior",
                 {"installation_sigma_deg", "attitude_sigma_deg", "navigation_sigma_m", "transponder_sigma_m"});
    auto& c = p.cycle_prior;
    const std::string path = "processing.cycle_prior";
    c.installation_sigma_deg = positive_or(r, n, path, "installation_sigma_deg", c.installation_sigma_deg);
    c.attitude_sigma_deg = positive_or(r, n, path, "attitude_sigma_deg", c.attitude_sigma_deg);
    c.navigation_sigma_m = positive_or(r, n, path, "navigation_sigma_m", c.navigation_sigma_m);
    c.transponder_sigma_m = positive_or(r, n, path, "transponder_sigma_m", c.transponder_sigma_m);
  }
  if (const YAML::Node n = proc["tracker"]; n.IsDefined() && !n.IsNull()) {
    r.check_keys(n, "processing.tracker", {"accel_sigma_mps2", "max_gap_s", "gate_probability", "speed_sigma_mps"});
    auto& t = p.tracker;
    const std::string path = "processing.tracker";
    t.accel_sigma_mps2 = positive_or(r, n, path, "accel_sigma_mps2", t.accel_sigma_mps2);
    t.max_gap_s = positive_or(r, n, path, "max_gap_s", t.max_gap_s);
    t.gate_probability = positive_or(r, n, path, "gate_probability", t.gate_probability, true);
    t.speed_sigma_mps = positive_or(r, n, path, "speed_sigma_mps", t.speed_sigma_mps);
  }
  if (const YAML::Node n = proc["cycle_chain"]; n.IsDefined() && !n.IsNull()) {
    r.check_keys(n, "processing.cycle_chain", {"gate", "max_gap_s", "window_pings", "max_ping_chi2"});
    auto& c = p.cycle_chain;
    const std::string path = "processing.cycle_chain";
    c.gate = positive_or(r, n, path, "gate", c.gate);
    // Direction cosines of two aliases differ by at most 2 per axis, so a gate of a half or
    // more could never tell them apart (the chains check each ping's spacing against it too).
    if (!(c.gate < 0.5)) r.fail(n["gate"], path + ".gate", "must be in (0, 0.5), got " + n["gate"].Scalar());
    c.max_gap_s = positive_or(r, n, path, "max_gap_s", c.max_gap_s);
    c.window_pings = positive_or(r, n, path, "window_pings", c.window_pings);
    if (c.window_pings != std::floor(c.window_pings)) {
      r.fail(n["window_pings"], path + ".window_pings", "must be a whole number, got " + n["window_pings"].Scalar());
    }
    c.max_ping_chi2 = positive_or(r, n, path, "max_ping_chi2", c.max_ping_chi2);
  }
}

void read_processing(const Reader& r, const YAML::Node& root, SystemConfig& config) {
  if (const YAML::Node proc = root["processing"]; proc.IsDefined() && !proc.IsNull()) {
    r.check_keys(proc, "processing",
                 {"detection_threshold_db", "min_snr_db", "max_range_m", "max_nav_gap_s", "fft_size",
                  "coarse_sigma_factor", "cycle_decision_margin", "motion_correction", "first_arrival_db", "cycle_aid",
                  "max_wrong_cycle_probability", "cycle_prior", "tracker", "cycle_chain"});
    auto& p = config.processing;
    p.detection_threshold_db = r.number_or(proc, "processing", "detection_threshold_db", p.detection_threshold_db);
    p.min_snr_db = r.number_or(proc, "processing", "min_snr_db", p.min_snr_db);
    if (const YAML::Node n = proc["max_range_m"]; n.IsDefined() && !n.IsNull()) {
      p.max_range_m = r.number(n, "processing.max_range_m");
      if (!(*p.max_range_m > 0.0)) r.fail(n, "processing.max_range_m", "must be positive, got " + n.Scalar());
    }
    if (const YAML::Node n = proc["max_nav_gap_s"]; n.IsDefined() && !n.IsNull()) {
      p.max_nav_gap_s = r.number(n, "processing.max_nav_gap_s");
      if (!(*p.max_nav_gap_s > 0.0)) r.fail(n, "processing.max_nav_gap_s", "must be positive, got " + n.Scalar());
    }
    if (const YAML::Node n = proc["fft_size"]; n.IsDefined() && !n.IsNull()) {
      p.fft_size = r.number(n, "processing.fft_size");
      const double v = *p.fft_size;
      if (!(v >= 2.0 && v <= 1073741824.0 && v == std::floor(v) && std::fmod(v, 2.0) == 0.0 &&
            std::exp2(std::round(std::log2(v))) == v)) {
        r.fail(n, "processing.fft_size", "must be a power of two, got " + n.Scalar());
      }
    }
    if (const YAML::Node n = proc["coarse_sigma_factor"]; n.IsDefined() && !n.IsNull()) {
      p.coarse_sigma_factor = r.number(n, "processing.coarse_sigma_factor");
      if (!(*p.coarse_sigma_factor >= 1.0))
        r.fail(n, "processing.coarse_sigma_factor", "must be >= 1, got " + n.Scalar());
    }
    if (const YAML::Node n = proc["cycle_decision_margin"]; n.IsDefined() && !n.IsNull()) {
      p.cycle_decision_margin = r.number(n, "processing.cycle_decision_margin");
      if (!(*p.cycle_decision_margin >= 0.0)) {
        r.fail(n, "processing.cycle_decision_margin", "must be >= 0, got " + n.Scalar());
      }
    }
    if (const YAML::Node n = proc["motion_correction"]; n.IsDefined() && !n.IsNull()) {
      const std::string v = r.text(n, "processing.motion_correction");
      if (v != "true" && v != "false") {
        r.fail(n, "processing.motion_correction", "must be true or false, got " + v);
      }
      p.motion_correction = v == "true";
    }
    if (const YAML::Node n = proc["first_arrival_db"]; n.IsDefined() && !n.IsNull()) {
      p.first_arrival_db = r.number(n, "processing.first_arrival_db");
      if (!(*p.first_arrival_db > 0.0 && *p.first_arrival_db <= 30.0)) {
        r.fail(n, "processing.first_arrival_db", "must be in (0, 30] dB, got " + n.Scalar());
      }
    }
    read_cycle_aid(r, proc, p);
  }
}

void read_sound_velocity(const Reader& r, const YAML::Node& root, const std::string& source_name,
                         const std::filesystem::path& base_dir, SystemConfig& config) {
  if (const YAML::Node sv = root["sound_velocity"]; sv.IsDefined() && !sv.IsNull()) {
    config.sound_velocity = parse_sound_velocity(r, sv, base_dir);
    // The array turns time differences into direction cosines with sound_speed_mps: it must be
    // the speed at the array, or every cosine is scaled by the ratio.
    if (const auto& depth = config.sound_velocity->array_depth_m) {
      const double at_array_mps = config.sound_velocity->profile->speed_at_mps(*depth);
      if (std::abs(at_array_mps - config.sound_speed_mps) > 1.0) {
        std::ostringstream msg;
        msg << source_name << ": sound_speed_mps " << config.sound_speed_mps << " m/s differs from the profile's "
            << at_array_mps << " m/s at the array depth " << *depth
            << " m; the array's direction cosines use sound_speed_mps, so it should be the speed at the array";
        config.warnings.push_back(msg.str());
      }
    }
  }
}

SystemConfig parse_root(const YAML::Node& root, const std::string& source_name, const std::filesystem::path& base_dir,
                        core::UnknownKeyPolicy unknown_keys) {
  SystemConfig config;
  config.source = source_name;
  const Reader r(source_name, config.warnings, unknown_keys);
  if (!root.IsMap()) throw core::InputError(source_name + ": expected a YAML mapping at the top level");
  r.check_keys(root, "",
               {"sound_speed_mps", "array", "installation", "transponders", "pings", "processing", "sound_velocity",
                "geodesy", "recording"});
  parse_survey_keys(r, root, config);

  const YAML::Node c_node = r.required(root, "", "sound_speed_mps");
  config.sound_speed_mps = r.number(c_node, "sound_speed_mps");
  if (config.sound_speed_mps < 1400.0 || config.sound_speed_mps > 1600.0) {
    r.fail(c_node, "sound_speed_mps", "must be within 1400-1600 m/s for sea water, got " + c_node.Scalar());
  }
  read_array(r, root, config);
  read_installation(r, root, config);
  read_transponders(r, root, base_dir, config);
  read_pings(r, root, base_dir, config);
  read_processing(r, root, config);
  read_sound_velocity(r, root, source_name, base_dir, config);
  return config;
}
}  // namespace

SystemConfig load_system_config(const std::filesystem::path& path, core::UnknownKeyPolicy unknown_keys) {
  return parse_system_config(core::read_text_input(path), path.string(),
                             path.parent_path().empty() ? "." : path.parent_path(), unknown_keys);
}

namespace {
// The nominal mounting as it was given (a preset's name, or the angles); nothing for the
// standard mounting, so that configurations without the key read back unchanged.
void write_mounting(YAML::Emitter& out, const positioning::Mounting& mounting) {
  if (mounting.preset.empty()) {
    out << YAML::Key << kMountingKey << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "heading_deg" << YAML::Value << core::rad_to_deg(mounting.nominal.heading_rad);
    out << YAML::Key << "pitch_deg" << YAML::Value << core::rad_to_deg(mounting.nominal.pitch_rad);
    out << YAML::Key << "roll_deg" << YAML::Value << core::rad_to_deg(mounting.nominal.roll_rad);
    out << YAML::EndMap;
  } else if (mounting.preset != "standard") {
    out << YAML::Key << kMountingKey << YAML::Value << mounting.preset;
  }
  if (mounting.half_space) {
    out << YAML::Key << kTargetHalfSpaceKey << YAML::Value << std::string(to_string(*mounting.half_space));
  }
}

void write_vector(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

void write_array(YAML::Emitter& out, const SystemConfig& config) {
  out << YAML::Key << "array" << YAML::Value << YAML::BeginMap << YAML::Key << "elements_m" << YAML::Value
      << YAML::BeginSeq;
  for (Eigen::Index k = 0; k < config.elements_array_m.cols(); ++k) write_vector(out, config.elements_array_m.col(k));
  out << YAML::EndSeq << YAML::EndMap;
}

void write_installation(YAML::Emitter& out, const positioning::Installation& installation) {
  out << YAML::Key << "installation" << YAML::Value << YAML::BeginMap;
  write_mounting(out, installation.mounting);
  const auto angles = positioning::normalized_angles(installation.angles);
  out << YAML::Key << "heading_deg" << YAML::Value << core::rad_to_deg(angles.heading_rad);
  out << YAML::Key << "pitch_deg" << YAML::Value << core::rad_to_deg(angles.pitch_rad);
  out << YAML::Key << "roll_deg" << YAML::Value << core::rad_to_deg(angles.roll_rad);
  out << YAML::Key << "lever_arm_m" << YAML::Value;
  write_vector(out, installation.lever_arm_vessel_m);
  out << YAML::EndMap;
}

void write_transponder(YAML::Emitter& out, const TransponderConfig& t) {
  out << YAML::BeginMap << YAML::Key << "id" << YAML::Value << t.id;
  out << YAML::Key << "reply" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << std::string(dsp::to_string(t.reply.type));
  write_reply_fields(out, t.reply);
  out << YAML::Key << "taper_fraction" << YAML::Value << t.reply.taper_fraction << YAML::EndMap;
  out << YAML::Key << "turnaround_s" << YAML::Value << t.turnaround_s;
  if (t.position_geodetic) {
    out << YAML::Key << "position_geodetic" << YAML::Value;
    write_geodetic(out, *t.position_geodetic);
  } else if (t.position_local_m) {
    out << YAML::Key << "position_enu_m" << YAML::Value;
    write_vector(out, *t.position_local_m);
  }
  if (!t.track_csv.empty()) {
    out << YAML::Key << "track_csv" << YAML::Value << t.track_csv;
    if (t.track_offset_m != Eigen::Vector3d::Zero()) {
      out << YAML::Key << "track_offset_m" << YAML::Value;
      write_vector(out, t.track_offset_m);
    }
  }
  out << YAML::EndMap;
}

void write_pings(YAML::Emitter& out, const PingSchedule& pings) {
  out << YAML::Key << "pings" << YAML::Value << YAML::BeginMap;
  if (!pings.times_csv.empty()) {
    out << YAML::Key << "times_csv" << YAML::Value << pings.times_csv;
  } else {
    out << YAML::Key << "first_s" << YAML::Value << pings.first_s;
    out << YAML::Key << "interval_s" << YAML::Value << pings.interval_s;
  }
  out << YAML::EndMap;
}

// The cycle search's settings; like the other processing keys, defaults are left out so
// that files written before a default existed read back the same.
void write_cycle_settings(YAML::Emitter& out, const ProcessingConfig& p) {
  const ProcessingConfig defaults;
  if (p.cycle_aid != defaults.cycle_aid) {
    out << YAML::Key << "cycle_aid" << YAML::Value << std::string(to_string(p.cycle_aid));
  }
  if (p.max_wrong_cycle_probability != defaults.max_wrong_cycle_probability) {
    out << YAML::Key << "max_wrong_cycle_probability" << YAML::Value << p.max_wrong_cycle_probability;
  }
  const auto& c = p.cycle_prior;
  const auto& cd = defaults.cycle_prior;
  if (c.installation_sigma_deg != cd.installation_sigma_deg || c.attitude_sigma_deg != cd.attitude_sigma_deg ||
      c.navigation_sigma_m != cd.navigation_sigma_m || c.transponder_sigma_m != cd.transponder_sigma_m) {
    out << YAML::Key << "cycle_prior" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "installation_sigma_deg" << YAML::Value << c.installation_sigma_deg;
    out << YAML::Key << "attitude_sigma_deg" << YAML::Value << c.attitude_sigma_deg;
    out << YAML::Key << "navigation_sigma_m" << YAML::Value << c.navigation_sigma_m;
    out << YAML::Key << "transponder_sigma_m" << YAML::Value << c.transponder_sigma_m;
    out << YAML::EndMap;
  }
  const auto& t = p.tracker;
  const auto& td = defaults.tracker;
  if (t.accel_sigma_mps2 != td.accel_sigma_mps2 || t.max_gap_s != td.max_gap_s ||
      t.gate_probability != td.gate_probability || t.speed_sigma_mps != td.speed_sigma_mps) {
    out << YAML::Key << "tracker" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "accel_sigma_mps2" << YAML::Value << t.accel_sigma_mps2;
    out << YAML::Key << "max_gap_s" << YAML::Value << t.max_gap_s;
    out << YAML::Key << "gate_probability" << YAML::Value << t.gate_probability;
    out << YAML::Key << "speed_sigma_mps" << YAML::Value << t.speed_sigma_mps;
    out << YAML::EndMap;
  }
  const auto& ch = p.cycle_chain;
  const auto& chd = defaults.cycle_chain;
  if (ch.gate != chd.gate || ch.max_gap_s != chd.max_gap_s || ch.window_pings != chd.window_pings ||
      ch.max_ping_chi2 != chd.max_ping_chi2) {
    out << YAML::Key << "cycle_chain" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "gate" << YAML::Value << ch.gate;
    out << YAML::Key << "max_gap_s" << YAML::Value << ch.max_gap_s;
    out << YAML::Key << "window_pings" << YAML::Value << ch.window_pings;
    out << YAML::Key << "max_ping_chi2" << YAML::Value << ch.max_ping_chi2;
    out << YAML::EndMap;
  }
}

void write_processing(YAML::Emitter& out, const ProcessingConfig& p) {
  out << YAML::Key << "processing" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "detection_threshold_db" << YAML::Value << p.detection_threshold_db;
  out << YAML::Key << "min_snr_db" << YAML::Value << p.min_snr_db;
  if (p.max_range_m) out << YAML::Key << "max_range_m" << YAML::Value << *p.max_range_m;
  // The default is left out, so files written before the default existed read back the same.
  if (p.max_nav_gap_s && *p.max_nav_gap_s != kDefaultMaxNavGap_s) {
    out << YAML::Key << "max_nav_gap_s" << YAML::Value << *p.max_nav_gap_s;
  }
  if (p.fft_size) out << YAML::Key << "fft_size" << YAML::Value << *p.fft_size;
  if (p.coarse_sigma_factor) out << YAML::Key << "coarse_sigma_factor" << YAML::Value << *p.coarse_sigma_factor;
  if (p.cycle_decision_margin) out << YAML::Key << "cycle_decision_margin" << YAML::Value << *p.cycle_decision_margin;
  if (!p.motion_correction) out << YAML::Key << "motion_correction" << YAML::Value << false;
  if (p.first_arrival_db) out << YAML::Key << "first_arrival_db" << YAML::Value << *p.first_arrival_db;
  write_cycle_settings(out, p);
  out << YAML::EndMap;
}

void write_sound_velocity(YAML::Emitter& out, const ocean::SoundVelocityConfig& sv) {
  out << YAML::Key << "sound_velocity" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "profile_csv" << YAML::Value << sv.profile_csv;
  if (sv.equation) out << YAML::Key << "equation" << YAML::Value << std::string(to_string(*sv.equation));
  if (sv.latitude_deg) out << YAML::Key << "latitude_deg" << YAML::Value << *sv.latitude_deg;
  if (sv.array_depth_m) out << YAML::Key << "array_depth_m" << YAML::Value << *sv.array_depth_m;
  out << YAML::EndMap;
}
}  // namespace

std::string system_config_to_yaml(const SystemConfig& config) {
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << YAML::BeginMap;
  out << YAML::Key << "sound_speed_mps" << YAML::Value << config.sound_speed_mps;
  write_array(out, config);
  write_installation(out, config.installation);
  out << YAML::Key << "transponders" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : config.transponders) write_transponder(out, t);
  out << YAML::EndSeq;
  write_pings(out, config.pings);
  write_processing(out, config.processing);
  if (config.sound_velocity) write_sound_velocity(out, *config.sound_velocity);
  write_survey_keys(out, config);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void write_system_config(const std::filesystem::path& path, const SystemConfig& config) {
  core::AtomicOutputFile file(path);
  file.stream() << system_config_to_yaml(config);
  file.commit();
}

}  // namespace usbl::io
