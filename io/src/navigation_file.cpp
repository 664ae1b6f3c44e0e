#include <usbl/core/atomic_file.hpp>
#include <usbl/core/csv.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/precision.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/positioning/navigation.hpp>

#include <string>

namespace usbl::io {

using positioning::Navigation;
using positioning::NavRecord;

namespace {
positioning::Navigation navigation_from_table(const core::CsvTable& table) {
  const std::string& source = table.source();
  table.require_columns({"time_s", "east_m", "north_m", "up_m", "heading_deg", "pitch_deg", "roll_deg"});
  std::vector<positioning::NavRecord> records;
  records.reserve(table.row_count());
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    positioning::NavRecord r;
    r.time_s = table.number(row, "time_s");
    r.origin_local_m = {table.number(row, "east_m"), table.number(row, "north_m"), table.number(row, "up_m")};
    r.heading_deg = table.number(row, "heading_deg");
    r.pitch_deg = table.number(row, "pitch_deg");
    r.roll_deg = table.number(row, "roll_deg");
    if (!records.empty() && !(r.time_s > records.back().time_s)) {
      throw core::InputError(source + ":" + std::to_string(table.line_of(row)) + ": time_s " +
                             table.text(row, "time_s") + " does not increase (previous " +
                             std::to_string(records.back().time_s) + ")");
    }
    records.push_back(r);
  }
  if (records.size() < 2) throw core::InputError(source + ": navigation needs at least 2 records");
  return positioning::Navigation(std::move(records));
}
}  // namespace

positioning::Navigation read_navigation_csv(const std::filesystem::path& path) {
  return navigation_from_table(core::CsvTable(path));
}

positioning::Navigation read_navigation_csv(std::istream& in, const std::string& source) {
  return navigation_from_table(core::CsvTable(in, source));
}

void write_navigation_csv(const std::filesystem::path& path, const std::vector<positioning::NavRecord>& records) {
  core::AtomicOutputFile file(path);
  auto& out = file.stream();
  using core::fixed_text;
  out << "time_s,east_m,north_m,up_m,heading_deg,pitch_deg,roll_deg\n";
  for (const auto& r : records) {
    out << fixed_text(r.time_s, core::time_decimals);
    for (int k = 0; k < 3; ++k) out << ',' << fixed_text(r.origin_local_m[k], core::length_decimals);
    for (const double angle_deg : {r.heading_deg, r.pitch_deg, r.roll_deg}) {
      out << ',' << fixed_text(angle_deg, core::angle_decimals);
    }
    out << '\n';
  }
  file.commit();
}

}  // namespace usbl::io
