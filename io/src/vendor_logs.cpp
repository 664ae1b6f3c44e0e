#include <usbl/core/input_file.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/io/nmea.hpp>
#include <usbl/io/vendor_logs.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace usbl::io {

std::optional<VendorLogFormat> vendor_log_format_from_string(const std::string& name) {
  if (name == "psimssb") return VendorLogFormat::psimssb;
  if (name == "usbllong") return VendorLogFormat::usbllong;
  return std::nullopt;
}

namespace {

using positioning::Fix;
constexpr std::size_t kMaxBadExamples = 5;

struct LogState {
  std::string source;
  VendorLogResult* out = nullptr;
  std::set<std::string> seen_in_ping;
  int ping = -1;
  void bad(std::size_t line, const std::string& reason) {
    ++out->bad_lines;
    if (out->bad_examples.size() < kMaxBadExamples) {
      out->bad_examples.push_back(source + ":" + std::to_string(line) + ": " + reason);
    }
  }
  // A new interrogation cycle starts when a transponder repeats within the current one.
  int ping_for(const std::string& id) {
    if (ping < 0 || seen_in_ping.count(id)) {
      ++ping;
      seen_in_ping.clear();
    }
    seen_in_ping.insert(id);
    return ping;
  }
};

// An ok fix from a position in U: cosines and range consistent with it; t_tx from the range.
Fix make_fix(const SystemConfig& config, std::size_t transponder, int ping, double t_rx_s,
             const Eigen::Vector3d& p_array_m) {
  Fix f;
  f.ping = ping;
  f.transponder = config.transponders[transponder].id;
  f.status = positioning::FixStatus::ok;
  const double range_m = p_array_m.norm();
  f.t_rx_s = t_rx_s;
  f.t_tx_s = t_rx_s - 2.0 * range_m / config.sound_speed_mps - config.transponders[transponder].turnaround_s;
  f.slant_range_m = range_m;
  f.cos_x = p_array_m.x() / range_m;
  f.cos_y = p_array_m.y() / range_m;
  f.p_array_m = p_array_m;
  f.flags = "imported";
  return f;
}

std::size_t transponder_or_throw(const SystemConfig& config, const std::string& id, const std::string& where) {
  const auto index = config.transponder_index(id);
  if (!index) {
    throw core::InputError(where + "transponder '" + id + "' is not in " + config.source +
                           " (add it to transponders: with this id)");
  }
  return *index;
}

void read_psimssb_line(const NmeaSentence& s, std::size_t line, LogState& st, const VendorLogOptions& options,
                       const SystemConfig& config, const positioning::Navigation* navigation,
                       std::optional<std::pair<std::int64_t, double>>& day_state) {
  if (s.talker != "P" || s.type != "SIMSSB") return;
  if (s.fields.size() < 10) return st.bad(line, "PSIMSSB: " + std::to_string(s.fields.size()) + " fields, expected 12");
  if (s.fields[2] != "A") return st.bad(line, "PSIMSSB: status '" + s.fields[2] + "' is not A (valid)");
  if (s.fields[4] != "C") return st.bad(line, "PSIMSSB: coordinate system '" + s.fields[4] + "' (only C, Cartesian)");
  // A filtered position (filter F) is the USBL's track, not a measurement: calibrating on
  // it would count each ping again, smoothed.
  if (s.fields[6] == "F") return;
  const std::string orientation = s.fields[5];
  if (orientation != "H" && orientation != "N" && orientation != "B") {
    return st.bad(line, "PSIMSSB: orientation '" + orientation + "' (H, N or B)");
  }
  const auto tod = parse_nmea_time_of_day(s.fields[0]);
  const auto x = parse_nmea_number(s.fields[7]), y = parse_nmea_number(s.fields[8]),
             depth = parse_nmea_number(s.fields[9]);
  if (!tod || !x || !y || !depth) return st.bad(line, "PSIMSSB: time or x, y, depth is not a number");
  const std::string where = st.source + ":" + std::to_string(line) + ": ";
  const std::size_t index = transponder_or_throw(config, s.fields[1], where);
  // Date from the recording start, rolled over at midnight like the NMEA reader.
  auto& [day, last_tod] = *day_state;
  if (*tod - last_tod < -43200.0) ++day;
  if (*tod - last_tod > 43200.0) --day;
  last_tod = *tod;
  const double t_rx_s = seconds_between(*options.start_utc, UtcTime{day, *tod});
  const Eigen::Vector3d p_reported_m(*x, *y, -*depth);
  Eigen::Vector3d p_array_m;
  const int ping = st.ping_for(s.fields[1]);
  if (orientation == "B") {  // project extension: the vessel frame, not compensated
    p_array_m = positioning::p_array_from_vessel(config.installation, p_reported_m);
  } else {
    const auto pose = navigation ? navigation->pose_at(t_rx_s, config.processing.max_nav_gap_s) : std::nullopt;
    if (!pose) {
      ++st.out->no_navigation;
      Fix f;
      f.ping = ping;
      f.transponder = config.transponders[index].id;
      f.status = positioning::FixStatus::no_navigation;
      f.t_tx_s = t_rx_s;
      st.out->fixes.push_back(f);
      return;
    }
    // Undo the USBL's compensation: back from H (levelled, heading-aligned) or N (east, north)
    // into G's axes, then into the vessel frame with the attitude at t_rx.
    const Eigen::Vector3d p_g_rel_m =
        orientation == "H" ? Eigen::Vector3d(positioning::rot_z(-pose->attitude.heading_rad) * p_reported_m)
                           : p_reported_m;
    const Eigen::Vector3d p_vessel_m = positioning::C_local_from_vessel(pose->attitude).transpose() * p_g_rel_m;
    p_array_m = positioning::p_array_from_vessel(config.installation, p_vessel_m);
    ++st.out->compensated;
  }
  st.out->fixes.push_back(make_fix(config, index, ping, t_rx_s, p_array_m));
}

// EvoLogics USBLLONG: current time, measurement time, remote address, X, Y, Z (device frame),
// E, N, U (AHRS-rotated), roll, pitch, yaw (rad), propagation time (us), RSSI, integrity, accuracy.
void read_usbllong_line(const std::string& text, std::size_t line, LogState& st, const VendorLogOptions& options,
                        const SystemConfig& config) {
  const auto at = text.find("USBLLONG,");
  if (at == std::string::npos) return;
  std::vector<std::string> fields;
  std::size_t start = at + 9;
  for (std::size_t k = start; k <= text.size(); ++k) {
    if (k == text.size() || text[k] == ',' || text[k] == '\r') {
      fields.push_back(text.substr(start, k - start));
      start = k + 1;
      if (k < text.size() && text[k] == '\r') break;
    }
  }
  if (fields.size() < 16) {
    return st.bad(line, "USBLLONG: " + std::to_string(fields.size()) + " fields, expected 16 (truncated?)");
  }
  std::vector<double> v;
  for (std::size_t k = 0; k < 16; ++k) {
    if (k == 2) {
      v.push_back(0.0);
      continue;
    }
    const auto n = parse_nmea_number(fields[k]);
    if (!n) return st.bad(line, "USBLLONG: field " + std::to_string(k + 1) + " '" + fields[k] + "' is not a number");
    v.push_back(*n);
  }
  const std::string where = st.source + ":" + std::to_string(line) + ": ";
  const std::size_t index = transponder_or_throw(config, fields[2], where);
  const Eigen::Vector3d p_array_m(v[3], v[4], v[5]);
  if (!(p_array_m.norm() > 0.0)) return st.bad(line, "USBLLONG: X, Y, Z is the zero vector");
  const int ping = st.ping_for(fields[2]);
  st.out->fixes.push_back(make_fix(config, index, ping, v[1] + options.device_clock_offset_s, p_array_m));
}

}  // namespace

VendorLogResult read_vendor_log(std::istream& in, const std::string& source, const VendorLogOptions& options,
                                const SystemConfig& config, const positioning::Navigation* navigation) {
  VendorLogResult out;
  LogState st{source, &out, {}, -1};
  if (options.format == VendorLogFormat::psimssb && !options.start_utc) {
    throw core::InputError(config.source +
                           ": importing $PSIMSSB needs recording.start_utc to put its UTC times on "
                           "the recording clock");
  }
  std::optional<std::pair<std::int64_t, double>> day_state;
  if (options.start_utc) day_state = std::make_pair(options.start_utc->day, options.start_utc->second_of_day);
  std::string text;
  std::size_t line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (options.format == VendorLogFormat::usbllong) {
      read_usbllong_line(text, line, st, options, config);
      continue;
    }
    const auto parsed = parse_nmea(text);
    if (!parsed.sentence) {
      st.bad(line, parsed.error);
      continue;
    }
    read_psimssb_line(*parsed.sentence, line, st, options, config, navigation, day_state);
  }
  if (out.fixes.empty()) {
    std::string msg = source + ": no valid " +
                      std::string(options.format == VendorLogFormat::psimssb ? "$PSIMSSB" : "USBLLONG") + " fix";
    if (!out.bad_examples.empty()) msg += "; first bad line " + out.bad_examples.front();
    throw core::InputError(msg);
  }
  if (out.no_navigation > 0 && out.compensated == 0) {
    throw core::InputError(source +
                           ": the fixes are attitude-compensated (orientation H or N); give --nav covering "
                           "their times so the compensation can be undone");
  }
  if (options.format == VendorLogFormat::usbllong) {
    out.notes.push_back(
        "USBLLONG: X, Y, Z (device frame) used as the array frame U; E, N, U and the device's "
        "roll, pitch, yaw are not used");
  }
  return out;
}

VendorLogResult read_vendor_log(const std::filesystem::path& path, const VendorLogOptions& options,
                                const SystemConfig& config, const positioning::Navigation* navigation) {
  std::istringstream in(core::read_text_input(path));
  return read_vendor_log(in, path.string(), options, config, navigation);
}

}  // namespace usbl::io
