#include <usbl/core/atomic_file.hpp>
#include <usbl/core/csv.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/messages.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/positioning/fixes.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

namespace usbl::io {

using positioning::Fix;
using positioning::fix_status_from_string;
using positioning::FixStatus;

namespace {

// Physical precision, not 15 digits of noise: times 1 ns, TDOAs 1 ps (1 ns of TDOA is already
// 5e-6 in cosine on a 0.3 m baseline), lengths 0.1 mm, SNR 0.01 dB, phases and cosines 1e-9.
constexpr int kTimeDecimals = 9, kTdoaDecimals = 12, kLengthDecimals = 4, kSnrDecimals = 2, kUnitDecimals = 9;

// std::to_chars gives printf's "%.*f" digits (exact, ties to even, independent of the
// locale) at a fraction of printf's cost, which dominates writing a fixes file; a value too
// long for the 63-character buffer is written by snprintf into it, truncated.
void put_fixed(std::ostream& out, double value, int decimals) {
  if (!std::isfinite(value)) {
    out << std::to_string(value);
    return;
  }
  char text[64];
  const auto [end, error] = std::to_chars(text, text + sizeof text - 1, value, std::chars_format::fixed, decimals);
  if (error == std::errc{}) {
    out.write(text, end - text);
    return;
  }
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  out << text;
}

void put(std::ostream& out, const std::optional<double>& value, int decimals) {
  out << ',';
  if (value) put_fixed(out, *value, decimals);
}

void write_fixes_rows(const std::filesystem::path& path, const std::vector<positioning::Fix>& fixes,
                      const LocalFrame* frame, const UtcTime* start_utc);

}  // namespace

const std::vector<std::string>& fixes_csv_columns() {
  static const std::vector<std::string> columns{
      "ping",      "transponder", "status",       "t_tx_s",       "t_rx_s", "snr_db", "slant_range_m",
      "tdoa_13_s", "tdoa_24_s",   "phase_13_rad", "phase_24_rad", "cos_x",  "cos_y",  "x_u_m",
      "y_u_m",     "z_u_m",       "east_m",       "north_m",      "up_m"};
  return columns;
}

void write_fixes_csv(const std::filesystem::path& path, const std::vector<positioning::Fix>& fixes) {
  write_fixes_rows(path, fixes, nullptr, nullptr);
}

void write_fixes_csv(const std::filesystem::path& path, const std::vector<positioning::Fix>& fixes,
                     const LocalFrame& frame, const UtcTime& start_utc) {
  write_fixes_rows(path, fixes, &frame, &start_utc);
}

namespace {
void put_survey_columns(std::ostream& out, const positioning::Fix& f, const LocalFrame& frame, const UtcTime& start) {
  out << ',' << (f.t_rx_s ? format_utc(add_seconds(start, *f.t_rx_s), 6) : std::string());
  if (!f.p_local_m) {
    out << ",,,";
    return;
  }
  const GeodeticPosition g = frame.to_geodetic(*f.p_local_m);
  const auto precision = out.precision(14);
  out << ',' << g.lat_deg << ',' << g.lon_deg << ',';
  out << g.height_m;
  out.precision(precision);
}

void write_fixes_rows(const std::filesystem::path& path, const std::vector<positioning::Fix>& fixes,
                      const LocalFrame* frame, const UtcTime* start_utc) {
  core::AtomicOutputFile file(path);
  auto& out = file.stream();
  const auto& columns = fixes_csv_columns();
  for (std::size_t k = 0; k < columns.size(); ++k) out << (k ? "," : "") << columns[k];
  out << ",flags,tracked,filt_x_m,filt_y_m,filt_z_m,filt_sigma_x_m,filt_sigma_y_m,filt_sigma_z_m"
      << (frame ? ",time_utc,lat_deg,lon_deg,height_m" : "") << "\n";
  for (const auto& f : fixes) {
    out << f.ping << ',' << core::csv_field(f.transponder) << ',' << to_string(f.status) << ',';
    put_fixed(out, f.t_tx_s, kTimeDecimals);
    put(out, f.t_rx_s, kTimeDecimals);
    put(out, f.snr_db, kSnrDecimals);
    put(out, f.slant_range_m, kLengthDecimals);
    put(out, f.tdoa_13_s, kTdoaDecimals);
    put(out, f.tdoa_24_s, kTdoaDecimals);
    put(out, f.phase_13_rad, kUnitDecimals);
    put(out, f.phase_24_rad, kUnitDecimals);
    put(out, f.cos_x, kUnitDecimals);
    put(out, f.cos_y, kUnitDecimals);
    for (int k = 0; k < 3; ++k) {
      put(out, f.p_array_m ? std::optional<double>((*f.p_array_m)(k)) : std::nullopt, kLengthDecimals);
    }
    for (int k = 0; k < 3; ++k) {
      put(out, f.p_local_m ? std::optional<double>((*f.p_local_m)(k)) : std::nullopt, kLengthDecimals);
    }
    out << ',' << f.flags << ',' << (f.tracked ? 1 : 0);
    for (int k = 0; k < 3; ++k) {
      put(out, f.filtered_m ? std::optional<double>((*f.filtered_m)(k)) : std::nullopt, kLengthDecimals);
    }
    for (int k = 0; k < 3; ++k) {
      put(out, f.filtered_sigma_m ? std::optional<double>((*f.filtered_sigma_m)(k)) : std::nullopt, kLengthDecimals);
    }
    if (frame) put_survey_columns(out, f, *frame, *start_utc);
    out << '\n';
  }
  file.commit();
}
}  // namespace

namespace {
std::vector<positioning::Fix> fixes_from_table(const core::CsvTable& table) {
  table.require_columns(fixes_csv_columns());
  std::vector<positioning::Fix> fixes;
  fixes.reserve(table.row_count());
  const std::string& source = table.source();
  const bool has_flags = table.has_column("flags");
  const bool has_tracked = table.has_column("tracked");
  const bool has_filtered = table.has_column("filt_x_m") && table.has_column("filt_y_m") &&
                            table.has_column("filt_z_m") && table.has_column("filt_sigma_x_m") &&
                            table.has_column("filt_sigma_y_m") && table.has_column("filt_sigma_z_m");
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    const std::string where = source + ":" + std::to_string(table.line_of(row)) + ": ";
    positioning::Fix f;
    const double ping = table.number(row, "ping");
    if (ping < 0 || ping > 2.0e9 || ping != std::floor(ping)) {
      throw core::InputError(where + "ping must be a whole number from 0 to 2e9, got " +
                             core::printable(table.text(row, "ping")));
    }
    f.ping = static_cast<int>(ping);
    f.transponder = table.identifier(row, "transponder");
    if (f.transponder.empty()) throw core::InputError(where + "transponder is empty");
    const auto status = positioning::fix_status_from_string(table.text(row, "status"));
    if (!status) throw core::InputError(where + "unknown status '" + core::printable(table.text(row, "status")) + "'");
    f.status = *status;
    f.t_tx_s = table.number(row, "t_tx_s");
    f.t_rx_s = table.optional_number(row, "t_rx_s");
    f.snr_db = table.optional_number(row, "snr_db");
    f.slant_range_m = table.optional_number(row, "slant_range_m");
    f.tdoa_13_s = table.optional_number(row, "tdoa_13_s");
    f.tdoa_24_s = table.optional_number(row, "tdoa_24_s");
    f.phase_13_rad = table.optional_number(row, "phase_13_rad");
    f.phase_24_rad = table.optional_number(row, "phase_24_rad");
    f.cos_x = table.optional_number(row, "cos_x");
    f.cos_y = table.optional_number(row, "cos_y");
    const auto x = table.optional_number(row, "x_u_m"), y = table.optional_number(row, "y_u_m"),
               z = table.optional_number(row, "z_u_m");
    if (x && y && z) f.p_array_m = Eigen::Vector3d(*x, *y, *z);
    const auto e = table.optional_number(row, "east_m"), n = table.optional_number(row, "north_m"),
               u = table.optional_number(row, "up_m");
    if (e && n && u) f.p_local_m = Eigen::Vector3d(*e, *n, *u);
    if (has_flags) f.flags = table.text(row, "flags");
    if (has_tracked) {
      const std::string tracked = table.text(row, "tracked");
      if (!tracked.empty() && tracked != "0" && tracked != "1") {
        throw core::InputError(where + "tracked must be 0 or 1, got '" + core::printable(tracked) + "'");
      }
      f.tracked = tracked == "1";
    }
    if (has_filtered) {
      const auto fx = table.optional_number(row, "filt_x_m"), fy = table.optional_number(row, "filt_y_m"),
                 fz = table.optional_number(row, "filt_z_m");
      const auto sx = table.optional_number(row, "filt_sigma_x_m"), sy = table.optional_number(row, "filt_sigma_y_m"),
                 sz = table.optional_number(row, "filt_sigma_z_m");
      if (fx && fy && fz && sx && sy && sz) {
        f.filtered_m = Eigen::Vector3d(*fx, *fy, *fz);
        f.filtered_sigma_m = Eigen::Vector3d(*sx, *sy, *sz);
      }
    }
    if (f.status == positioning::FixStatus::ok && (!f.t_rx_s || !f.slant_range_m || !f.p_array_m)) {
      throw core::InputError(where + "status ok but t_rx_s, slant_range_m or x_u_m/y_u_m/z_u_m is empty");
    }
    fixes.push_back(std::move(f));
  }
  return fixes;
}
}  // namespace

std::vector<positioning::Fix> read_fixes_csv(const std::filesystem::path& path) {
  return fixes_from_table(core::CsvTable(path));
}

std::vector<positioning::Fix> read_fixes_csv(std::istream& in, const std::string& source) {
  return fixes_from_table(core::CsvTable(in, source));
}

}  // namespace usbl::io
