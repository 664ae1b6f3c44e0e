#include <usbl/core/atomic_file.hpp>
#include <usbl/core/csv.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/reference_track.hpp>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace usbl::io {

namespace {

// Which optional column groups the table has, checked for completeness up front so a half
// group is named once instead of failing on the first row.
struct Columns {
  bool geodetic = false;
  bool utc = false;
  bool attitude = false;
  bool one_sigma = false;
  bool two_sigmas = false;
};

Columns columns_of(const core::CsvTable& table) {
  Columns c;
  c.geodetic = table.has_column("lat_deg");
  c.utc = table.has_column("time_utc");
  table.require_columns({c.utc ? "time_utc" : "time_s"});
  if (c.geodetic) {
    table.require_columns({"lat_deg", "lon_deg", "height_m"});
  } else {
    table.require_columns({"east_m", "north_m", "up_m"});
  }
  c.attitude = table.has_column("heading_deg") || table.has_column("pitch_deg") || table.has_column("roll_deg");
  if (c.attitude) table.require_columns({"heading_deg", "pitch_deg", "roll_deg"});
  c.one_sigma = table.has_column("sigma_m");
  c.two_sigmas = table.has_column("horizontal_sigma_m") || table.has_column("vertical_sigma_m");
  if (c.one_sigma && c.two_sigmas) {
    throw core::InputError(table.source() +
                           ": give sigma_m or horizontal_sigma_m and vertical_sigma_m, not both kinds");
  }
  if (c.two_sigmas) table.require_columns({"horizontal_sigma_m", "vertical_sigma_m"});
  return c;
}

double checked_sigma(const core::CsvTable& table, std::size_t row, const std::string& column) {
  const double sigma_m = table.number(row, column);
  if (!(sigma_m >= 0.0)) {
    throw core::InputError(table.source() + ":" + std::to_string(table.line_of(row)) + ": " + column + " " +
                           table.text(row, column) + " must be >= 0");
  }
  return sigma_m;
}

ReferenceTrack track_from_table(const core::CsvTable& table, const TrackContext& context) {
  const std::string& source = table.source();
  const Columns c = columns_of(table);
  if (c.geodetic && !context.frame) {
    throw core::InputError(source + ": lat_deg/lon_deg need geodesy.origin in the configuration");
  }
  if (c.utc && !context.start_utc) {
    throw core::InputError(source + ": time_utc needs recording.start_utc in the configuration");
  }
  std::vector<positioning::NavRecord> records;
  std::vector<Eigen::Vector2d> sigmas;
  records.reserve(table.row_count());
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    const std::string where = source + ":" + std::to_string(table.line_of(row)) + ": ";
    positioning::NavRecord r;
    if (c.utc) {
      const auto t = parse_utc(table.text(row, "time_utc"));
      if (!t) throw core::InputError(where + "time_utc '" + table.text(row, "time_utc") + "' is not ISO 8601 UTC");
      r.time_s = seconds_between(*context.start_utc, *t);
    } else {
      r.time_s = table.number(row, "time_s");
    }
    positioning::VesselAttitude attitude;
    if (c.attitude) {
      attitude = {core::deg_to_rad(table.number(row, "heading_deg")), core::deg_to_rad(table.number(row, "pitch_deg")),
                  core::deg_to_rad(table.number(row, "roll_deg"))};
    }
    if (c.geodetic) {
      const GeodeticPosition g{table.number(row, "lat_deg"), table.number(row, "lon_deg"),
                               table.number(row, "height_m")};
      if (!(std::abs(g.lat_deg) <= 90.0 && std::abs(g.lon_deg) <= 360.0)) {
        throw core::InputError(where + "lat_deg/lon_deg outside -90..90 / -360..360");
      }
      r.origin_local_m = context.frame->to_local_m(g);
      // The heading is logged against true north at the antenna; G's north differs by the
      // meridian convergence away from the origin.
      if (c.attitude) attitude = context.frame->attitude_in_local(g, attitude);
    } else {
      r.origin_local_m = {table.number(row, "east_m"), table.number(row, "north_m"), table.number(row, "up_m")};
    }
    r.heading_deg = core::rad_to_deg(attitude.heading_rad);
    r.pitch_deg = core::rad_to_deg(attitude.pitch_rad);
    r.roll_deg = core::rad_to_deg(attitude.roll_rad);
    if (!records.empty() && !(r.time_s > records.back().time_s)) {
      throw core::InputError(where + "time does not increase");
    }
    records.push_back(r);
    if (c.one_sigma) {
      const double s_m = checked_sigma(table, row, "sigma_m");
      sigmas.emplace_back(s_m, s_m);
    } else if (c.two_sigmas) {
      sigmas.emplace_back(checked_sigma(table, row, "horizontal_sigma_m"),
                          checked_sigma(table, row, "vertical_sigma_m"));
    }
  }
  if (records.size() < 2) throw core::InputError(source + ": a reference track needs at least 2 records");
  try {
    return ReferenceTrack{positioning::Navigation(std::move(records)), c.attitude, std::move(sigmas), source};
  } catch (const std::invalid_argument& e) {
    throw core::InputError(source + ": " + e.what());
  }
}

}  // namespace

ReferenceTrack read_reference_track(const std::filesystem::path& path, const TrackContext& context) {
  return track_from_table(core::CsvTable(path), context);
}

ReferenceTrack read_reference_track(std::istream& in, const std::string& source, const TrackContext& context) {
  return track_from_table(core::CsvTable(in, source), context);
}

void write_reference_track_csv(const std::filesystem::path& path, const std::vector<ReferenceTrackRecord>& records) {
  core::AtomicOutputFile file(path);
  auto& out = file.stream();
  out.precision(12);
  out << "time_s,east_m,north_m,up_m,heading_deg,pitch_deg,roll_deg,sigma_m\n";
  for (const auto& r : records) {
    out << r.time_s << ',' << r.antenna_local_m.x() << ',' << r.antenna_local_m.y() << ',' << r.antenna_local_m.z()
        << ',' << core::rad_to_deg(r.attitude.heading_rad) << ',' << core::rad_to_deg(r.attitude.pitch_rad) << ','
        << core::rad_to_deg(r.attitude.roll_rad) << ',' << r.sigma_m << '\n';
  }
  file.commit();
}

}  // namespace usbl::io
