#include <usbl/core/atomic_file.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/geodesy.hpp>
#include <usbl/io/nmea.hpp>
#include <usbl/io/survey_export.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <map>
#include <stdexcept>

namespace usbl::io {

std::optional<ExportFormat> export_format_from_string(const std::string& name) {
  if (name == "psimssb") return ExportFormat::psimssb;
  if (name == "gga") return ExportFormat::gga;
  if (name == "geojson") return ExportFormat::geojson;
  return std::nullopt;
}

namespace {

using positioning::Fix;

bool usable(const Fix& f) {
  return f.status == positioning::FixStatus::ok && f.t_rx_s && f.p_array_m;
}

// The transponder in G: from the fixes file, else from the navigation at t_rx.
std::optional<Eigen::Vector3d> local_position(const Fix& f, const SystemConfig& config,
                                              const positioning::Navigation* navigation) {
  if (f.p_local_m) return f.p_local_m;
  if (navigation == nullptr) return std::nullopt;
  const auto pose = navigation->pose_at(*f.t_rx_s, config.processing.max_nav_gap_s);
  if (!pose) return std::nullopt;
  return positioning::p_local_from_array(*pose, config.installation, *f.p_array_m);
}

// A usable fix's position in G and on the ellipsoid; empty, and counted as skipped, when it has
// none (no east/north/up in the file and no navigation at t_rx).
struct ExportedPosition {
  Eigen::Vector3d p_local_m;
  GeodeticPosition geodetic;
};
std::optional<ExportedPosition> exported_position(const Fix& f, const SystemConfig& config, const LocalFrame& frame,
                                                  const positioning::Navigation* navigation, ExportSummary& summary) {
  const auto p = local_position(f, config, navigation);
  if (!p) {
    ++summary.skipped;
    return std::nullopt;
  }
  return ExportedPosition{*p, frame.to_geodetic(*p)};
}

std::string utc_text(const std::optional<UtcTime>& start, double t_s) {
  return start ? format_utc(add_seconds(*start, t_s), 3) : std::string();
}

void write_psimssb(std::ostream& out, const SystemConfig& config, const std::vector<Fix>& fixes,
                   const positioning::Navigation& navigation, const UtcTime& start, int decimals,
                   ExportSummary& summary) {
  char body[256];
  for (const auto& f : fixes) {
    if (!usable(f)) continue;
    const auto pose = navigation.pose_at(*f.t_rx_s, config.processing.max_nav_gap_s);
    if (!pose) {
      ++summary.skipped;
      continue;
    }
    // Levelled, heading-aligned vessel frame H: C_G^H = Rz(heading) (the inverse of Rz(-heading)).
    const Eigen::Vector3d p_vessel_m = positioning::p_vessel_from_array(config.installation, *f.p_array_m);
    const Eigen::Vector3d p_h_m =
        positioning::rot_z(pose->attitude.heading_rad) * positioning::C_local_from_vessel(pose->attitude) * p_vessel_m;
    const UtcTime t = add_seconds(start, *f.t_rx_s);
    std::snprintf(body, sizeof body, "PSIMSSB,%s,%s,A,,C,H,M,%.4f,%.4f,%.4f,,N,",
                  nmea_time_of_day(t.second_of_day, decimals).c_str(), f.transponder.c_str(), p_h_m.x(), p_h_m.y(),
                  -p_h_m.z());
    out << nmea_sentence(body) << "\r\n";
    ++summary.written;
    if (f.filtered_m && f.filtered_sigma_m) {
      // The tracker's position beside the measured one, filter F, with its horizontal 1-sigma
      // as the accuracy: in G when the fixes were made with navigation (they then have
      // east/north/up), else in U like x_u_m..z_u_m.
      const Eigen::Vector3d offset_local_m =
          f.p_local_m ? Eigen::Vector3d(*f.filtered_m - pose->origin_local_m)
                      : Eigen::Vector3d(positioning::C_local_from_vessel(pose->attitude) *
                                        positioning::p_vessel_from_array(config.installation, *f.filtered_m));
      const Eigen::Vector3d f_h_m = positioning::rot_z(pose->attitude.heading_rad) * offset_local_m;
      const double accuracy_m = f.filtered_sigma_m->head<2>().norm();
      std::snprintf(body, sizeof body, "PSIMSSB,%s,%s,A,,C,H,F,%.4f,%.4f,%.4f,%.3f,N,",
                    nmea_time_of_day(t.second_of_day, decimals).c_str(), f.transponder.c_str(), f_h_m.x(), f_h_m.y(),
                    -f_h_m.z(), accuracy_m);
      out << nmea_sentence(body) << "\r\n";
    }
  }
}

void write_gga(std::ostream& out, const SystemConfig& config, const LocalFrame& frame, const std::vector<Fix>& fixes,
               const positioning::Navigation* navigation, const UtcTime& start, int decimals, ExportSummary& summary) {
  char body[256];
  for (const auto& f : fixes) {
    if (!usable(f)) continue;
    const auto position = exported_position(f, config, frame, navigation, summary);
    if (!position) continue;
    const GeodeticPosition& g = position->geodetic;
    const UtcTime t = add_seconds(start, *f.t_rx_s);
    // Quality 1 (a position fix): chart plotters drop sentences of any other quality.
    std::snprintf(body, sizeof body, "GPGGA,%s,%s,%s,1,00,,%.3f,M,0.000,M,,",
                  nmea_time_of_day(t.second_of_day, decimals).c_str(), nmea_angle(g.lat_deg, true, 7).c_str(),
                  nmea_angle(g.lon_deg, false, 7).c_str(), g.height_m);
    out << nmea_sentence(body) << "\r\n";
    ++summary.written;
  }
}

nlohmann::json point(const GeodeticPosition& g) {
  return nlohmann::json::array({g.lon_deg, g.lat_deg, g.height_m});
}

void write_geojson(std::ostream& out, const SystemConfig& config, const LocalFrame& frame,
                   const std::vector<Fix>& fixes, const positioning::Navigation* navigation,
                   const std::optional<UtcTime>& start, ExportSummary& summary) {
  nlohmann::json features = nlohmann::json::array();
  std::map<std::string, nlohmann::json> tracks;
  for (const auto& f : fixes) {
    if (!usable(f)) continue;
    const auto position = exported_position(f, config, frame, navigation, summary);
    if (!position) continue;
    const GeodeticPosition& g = position->geodetic;
    nlohmann::json props = {{"ping", f.ping},      {"transponder", f.transponder},
                            {"status", "ok"},      {"time_utc", utc_text(start, *f.t_rx_s)},
                            {"t_rx_s", *f.t_rx_s}, {"up_m", position->p_local_m.z()}};
    features.push_back(
        {{"type", "Feature"}, {"geometry", {{"type", "Point"}, {"coordinates", point(g)}}}, {"properties", props}});
    auto& track = tracks[f.transponder];
    if (track.is_null()) track = nlohmann::json::array();
    track.push_back(point(g));
    ++summary.written;
  }
  for (const auto& [id, coords] : tracks) {
    if (coords.size() < 2) continue;  // a LineString needs two positions
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
                        {"properties", {{"kind", "transponder_track"}, {"transponder", id}}}});
  }
  if (navigation != nullptr) {
    nlohmann::json coords = nlohmann::json::array();
    for (const auto& r : navigation->records()) coords.push_back(point(frame.to_geodetic(r.origin_local_m)));
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
                        {"properties", {{"kind", "vessel_track"}}}});
  }
  const nlohmann::json doc = {{"type", "FeatureCollection"}, {"features", features}};
  out << doc.dump(1) << "\n";
}

}  // namespace

ExportSummary export_fixes(const std::filesystem::path& path, ExportFormat format, const SystemConfig& config,
                           const std::vector<positioning::Fix>& fixes, const positioning::Navigation* navigation,
                           const std::optional<UtcTime>& start_utc, const std::string& fixes_source,
                           int time_decimals) {
  if (time_decimals < 0 || time_decimals > 6) {
    throw std::invalid_argument("export_fixes: time_decimals must be 0..6, got " + std::to_string(time_decimals));
  }
  ExportSummary summary;
  for (const auto& f : fixes) summary.not_ok += usable(f) ? 0 : 1;
  const auto frame = config.local_frame();
  if (format != ExportFormat::psimssb && !frame) {
    throw core::InputError(config.source + ": geodesy.origin is needed to export latitude and longitude");
  }
  if (format != ExportFormat::geojson && !start_utc) {
    throw core::InputError(config.source +
                           ": recording.start_utc is needed for the sentences' UTC time (or give --wav with a BWF time "
                           "reference)");
  }
  if (format == ExportFormat::psimssb && navigation == nullptr) {
    throw core::InputError(fixes_source + ": $PSIMSSB (orientation H) needs --nav: the attitude levels the fixes");
  }
  core::AtomicOutputFile file(path);
  auto& out = file.stream();
  switch (format) {
    case ExportFormat::psimssb:
      write_psimssb(out, config, fixes, *navigation, *start_utc, time_decimals, summary);
      break;
    case ExportFormat::gga:
      write_gga(out, config, *frame, fixes, navigation, *start_utc, time_decimals, summary);
      break;
    case ExportFormat::geojson:
      write_geojson(out, config, *frame, fixes, navigation, start_utc, summary);
      break;
  }
  if (summary.written == 0) {
    throw core::InputError(fixes_source + ": no ok fix could be exported" +
                           (summary.skipped > 0 ? " (no east/north/up and no navigation at t_rx)" : ""));
  }
  file.commit();
  return summary;
}

}  // namespace usbl::io
