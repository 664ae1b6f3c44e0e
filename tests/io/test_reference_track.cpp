#include <usbl/core/errors.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/reference_track.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace usbl;
using namespace usbl::io;

namespace {

std::string track_error(const std::string& csv, const TrackContext& context = {}) {
  std::istringstream in(csv);
  try {
    (void)read_reference_track(in, "boat.csv", context);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

// A folder with a configuration whose T1 is a moving reference.
struct TrackedConfig {
  std::filesystem::path dir;
  explicit TrackedConfig(const std::string& name) : dir(std::filesystem::temp_directory_path() / name) {
    std::filesystem::create_directories(dir);
  }
  ~TrackedConfig() { std::filesystem::remove_all(dir); }
  void write(const std::string& file, const std::string& text) const { std::ofstream(dir / file) << text; }
  [[nodiscard]] std::string error_of(const std::string& transponder_keys) const {
    write("system.yaml", yaml(transponder_keys));
    try {
      (void)load_system_config(dir / "system.yaml");
    } catch (const core::InputError& e) {
      return e.what();
    }
    return "";
  }
  static std::string yaml(const std::string& transponder_keys) {
    return "sound_speed_mps: 1500\n"
           "array:\n  elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]\n"
           "transponders:\n"
           "  - id: T1\n"
           "    reply: {type: lfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}\n"
           "    turnaround_s: 0.01\n" +
           transponder_keys + "pings: {first_s: 0.05, interval_s: 1.0}\n";
  }
};

const char* kTrack =
    "time_s,east_m,north_m,up_m,heading_deg,pitch_deg,roll_deg,sigma_m\n"
    "0,0,0,1,90,0,0,0.02\n"
    "1,2,0,1,90,0,0,0.03\n";

}  // namespace

TEST(ReferenceTrack, ReadsPositionsAttitudeAndSigmas) {
  std::istringstream in(kTrack);
  const auto track = read_reference_track(in, "boat.csv", {});
  ASSERT_EQ(track.path.records().size(), 2U);
  EXPECT_TRUE(track.has_attitude);
  ASSERT_EQ(track.sigma_m.size(), 2U);
  EXPECT_DOUBLE_EQ(track.sigma_m[1].x(), 0.03);
  EXPECT_DOUBLE_EQ(track.sigma_m[1].y(), 0.03);
  const auto mid = track.path.pose_at(0.5);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->origin_local_m.x(), 1.0, 1e-12) << "linear interpolation between the records";
}

TEST(ReferenceTrack, AttitudeAndSigmasAreOptional) {
  std::istringstream in(
      "time_s,east_m,north_m,up_m,horizontal_sigma_m,vertical_sigma_m\n0,0,0,0,0.01,0.02\n1,1,0,0,0.01,0.02\n");
  const auto track = read_reference_track(in, "boat.csv", {});
  EXPECT_FALSE(track.has_attitude);
  ASSERT_EQ(track.sigma_m.size(), 2U);
  EXPECT_DOUBLE_EQ(track.sigma_m[0].y(), 0.02);
}

TEST(ReferenceTrack, GeodeticTrackNeedsTheOriginAndLandsInG) {
  const std::string csv = "time_s,lat_deg,lon_deg,height_m\n0,43.0,5.0,1.0\n1,43.0001,5.0,1.0\n";
  EXPECT_NE(track_error(csv).find("geodesy.origin"), std::string::npos) << track_error(csv);
  std::istringstream in(csv);
  const auto track = read_reference_track(in, "boat.csv", TrackContext{LocalFrame({43.0, 5.0, 0.0}), std::nullopt});
  EXPECT_NEAR(track.path.records()[0].origin_local_m.norm(), 1.0, 1e-6) << "1 m above the origin";
  // 1e-4 deg of latitude is 11.1 m of north (WGS84 meridian radius ~6.36e6 m at 43 deg).
  EXPECT_NEAR(track.path.records()[1].origin_local_m.y(), 11.1, 0.05);
}

TEST(ReferenceTrack, ErrorsNameTheFileAndLine) {
  EXPECT_NE(track_error("time_s,east_m,north_m,up_m\n0,0,0,0\n0,1,0,0\n").find("boat.csv:3: time does not increase"),
            std::string::npos);
  EXPECT_NE(track_error("time_s,east_m,north_m,up_m,sigma_m\n0,0,0,0,0.1\n1,1,0,0,-0.1\n").find("boat.csv:3: sigma_m"),
            std::string::npos);
  EXPECT_NE(track_error("time_s,east_m,north_m,up_m\n0,0,0,0\n1,x,0,0\n").find("boat.csv:3"), std::string::npos);
  EXPECT_NE(track_error("time_s,east_m,north_m,up_m,heading_deg\n0,0,0,0,0\n1,1,0,0,0\n").find("pitch_deg"),
            std::string::npos)
      << "half an attitude is refused";
  EXPECT_NE(track_error("time_s,east_m,north_m,up_m\n0,0,0,0\n").find("at least 2 records"), std::string::npos);
  EXPECT_NE(track_error("time_utc,east_m,north_m,up_m\n2026-01-01T00:00:00Z,0,0,0\n").find("recording.start_utc"),
            std::string::npos);
}

TEST(ReferenceTrackConfig, ReadsTrackAndOffsetAndWritesThemBack) {
  const TrackedConfig c("usbl_test_reference_track_config");
  c.write("boat.csv", kTrack);
  c.write("system.yaml", TrackedConfig::yaml("    track_csv: boat.csv\n    track_offset_m: [0, 0.5, -8]\n"));
  const auto config = load_system_config(c.dir / "system.yaml");
  const auto& t = config.transponders[0];
  ASSERT_TRUE(t.track);
  EXPECT_FALSE(t.position_local_m);
  EXPECT_EQ(t.track_csv, "boat.csv");
  EXPECT_DOUBLE_EQ(t.track_offset_m.z(), -8.0);
  const std::string yaml = system_config_to_yaml(config);
  EXPECT_NE(yaml.find("track_csv: boat.csv"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("track_offset_m"), std::string::npos) << yaml;
}

TEST(ReferenceTrackConfig, BadConfigurationsNameTheKeyOrTheFileLine) {
  const TrackedConfig c("usbl_test_reference_track_errors");
  c.write("boat.csv", kTrack);
  c.write("flat.csv", "time_s,east_m,north_m,up_m\n0,0,0,0\n1,1,0,0\n");
  c.write("bad.csv", "time_s,east_m,north_m,up_m\n0,0,0,0\n1,oops,0,0\n");
  const std::string both = c.error_of("    position_enu_m: [0, 0, -10]\n    track_csv: boat.csv\n");
  EXPECT_NE(both.find("system.yaml:9: transponders[0].track_csv"), std::string::npos) << both;
  const std::string offset_alone = c.error_of("    track_offset_m: [0, 0, -8]\n");
  EXPECT_NE(offset_alone.find("transponders[0].track_offset_m: needs track_csv"), std::string::npos) << offset_alone;
  const std::string no_attitude = c.error_of("    track_csv: flat.csv\n    track_offset_m: [0, 0, -8]\n");
  EXPECT_NE(no_attitude.find("transponders[0].track_offset_m"), std::string::npos) << no_attitude;
  EXPECT_NE(no_attitude.find("heading_deg"), std::string::npos) << no_attitude;
  const std::string bad_line = c.error_of("    track_csv: bad.csv\n");
  EXPECT_NE(bad_line.find("bad.csv:3"), std::string::npos) << bad_line;
  const std::string missing = c.error_of("    track_csv: none.csv\n");
  EXPECT_NE(missing.find("none.csv"), std::string::npos) << missing;
}
