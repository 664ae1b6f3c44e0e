#include <usbl/core/atomic_file.hpp>
#include <usbl/core/csv.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/precision.hpp>
#include <usbl/io/sound_profile_file.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/ocean/sound_speed.hpp>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace usbl::io {

ocean::SoundSpeedProfile read_sound_speed_profile_csv(const std::filesystem::path& path,
                                                      ocean::SoundSpeedEquation equation, double latitude_deg) {
  const core::CsvTable table(path);
  const bool direct = table.has_column("speed_mps");
  if (direct) {
    table.require_columns({"depth_m", "speed_mps"});
  } else {
    table.require_columns({"depth_m", "temperature_c", "salinity_ppt"});
  }
  std::vector<ocean::ProfilePoint> points;
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    ocean::ProfilePoint p;
    p.depth_m = table.number(row, "depth_m");
    if (direct) {
      p.speed_mps = table.number(row, "speed_mps");
    } else {
      ocean::WaterColumnPoint w{table.number(row, "temperature_c"), table.number(row, "salinity_ppt"), p.depth_m,
                                std::nullopt, latitude_deg};
      try {
        p.speed_mps = ocean::sound_speed_mps(equation, w);
      } catch (const std::invalid_argument& e) {
        throw core::InputError(path.string() + ":" + std::to_string(table.line_of(row)) + ": " + e.what());
      }
    }
    points.push_back(p);
  }
  try {
    return ocean::SoundSpeedProfile(std::move(points));
  } catch (const std::invalid_argument& e) {
    // Point k of the message is data row k: name its line.
    const std::string what = e.what();
    std::size_t line = 0;
    if (const auto pos = what.find("profile point "); pos != std::string::npos) {
      const std::size_t k = std::stoul(what.substr(pos + 14));
      if (k >= 1 && k <= table.row_count()) line = table.line_of(k - 1);
    }
    throw core::InputError(path.string() + (line ? ":" + std::to_string(line) : std::string()) + ": " + what);
  }
}

void write_sound_speed_profile_csv(const std::filesystem::path& path, const ocean::SoundSpeedProfile& profile) {
  core::AtomicOutputFile file(path);
  file.stream() << "depth_m,speed_mps\n";
  // Depth to 0.1 mm, speed to 0.1 mm/s: far below what a profiler measures.
  for (const auto& p : profile.points()) {
    file.stream() << core::fixed_text(p.depth_m, core::length_decimals) << ','
                  << core::fixed_text(p.speed_mps, core::length_decimals) << '\n';
  }
  file.commit();
}

}  // namespace usbl::io
