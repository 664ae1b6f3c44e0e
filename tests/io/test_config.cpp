#include <usbl/core/errors.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/navigation.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

using namespace usbl::positioning;
using namespace usbl::core;
using namespace usbl::io;
using namespace usbl::ocean;

namespace {

const char* kGood = R"(sound_speed_mps: 1500.0
array:
  elements_m:
    - [ 0.15,  0.00, 0.0]
    - [ 0.00,  0.15, 0.0]
    - [-0.15,  0.00, 0.0]
    - [ 0.00, -0.15, 0.0]
installation:
  heading_deg: 2.0
  pitch_deg: -1.0
  roll_deg: 0.5
  lever_arm_m: [0.1, 0.2, -1.5]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
    turnaround_s: 0.010
    position_enu_m: [0.0, 0.0, -10.0]
  - id: T2
    reply: {type: cw, f_hz: 28000, duration_s: 0.004}
    turnaround_s: 0.010
pings:
  first_s: 0.05
  interval_s: 1.0
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

std::string error_of(const std::string& yaml) {
  try {
    (void)parse_system_config(yaml, "system.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, ReadsTheFormatsExample) {
  const auto c = parse_system_config(kGood, "system.yaml");
  EXPECT_DOUBLE_EQ(c.sound_speed_mps, 1500.0);
  EXPECT_EQ(c.elements_array_m.cols(), 4);
  EXPECT_TRUE(c.geometry().cross_pairs().has_value());
  EXPECT_NEAR(rad_to_deg(c.installation.angles.heading_rad), 2.0, 1e-12);
  EXPECT_NEAR(c.installation.lever_arm_vessel_m.z(), -1.5, 1e-15);
  ASSERT_EQ(c.transponders.size(), 2u);
  EXPECT_EQ(c.transponders[1].reply.type, usbl::dsp::ReplyType::cw);
  ASSERT_TRUE(c.transponders[0].position_local_m);
  EXPECT_FALSE(c.transponders[1].position_local_m);
  EXPECT_NEAR(*c.pings.time_of_ping_s(3), 3.05, 1e-12);
  EXPECT_TRUE(c.warnings.empty());
}

TEST(Config, WriteThenReadGivesTheSameValues) {
  const auto c = parse_system_config(kGood, "system.yaml");
  const auto back = parse_system_config(system_config_to_yaml(c), "round-trip.yaml");
  EXPECT_TRUE(back.elements_array_m.isApprox(c.elements_array_m));
  EXPECT_NEAR(back.installation.angles.pitch_rad, c.installation.angles.pitch_rad, 1e-15);
  EXPECT_EQ(back.transponders[0].id, "T1");
  EXPECT_DOUBLE_EQ(back.transponders[0].reply.f_end_hz, 24000.0);
  EXPECT_DOUBLE_EQ(back.pings.interval_s, 1.0);
}

TEST(Config, ErrorsNameFileLineAndKey) {
  struct Case {
    std::string from, to, expect;
  };
  const std::vector<Case> cases{
      {"sound_speed_mps: 1500.0", "sound_speed_mps: 1300.0", "system.yaml:1: sound_speed_mps"},
      {"sound_speed_mps: 1500.0", "sound_speed_mps: fast", "not a number"},
      {"    - [ 0.00, -0.15, 0.0]", "    - [ 0.00, -0.15]", "array.elements_m[3]"},
      {"    - [ 0.00, -0.15, 0.0]", "    - [ 0.15, 0.00, 0.0]", "array.elements_m"},
      {"  - id: T2", "  - id: T1", "duplicate transponder id 'T1'"},
      {"{type: cw, f_hz: 28000", "{type: cw, f_hz: 22000", "overlaps transponder 'T1'"},
      {"{type: cw,", "{type: sine,", "transponders[1].reply.type"},
      {"  interval_s: 1.0", "  interval_s: 0", "pings.interval_s"},
      {"    turnaround_s: 0.010\n    position", "    position", "transponders[0].turnaround_s: missing"},
      {"duration_s: 0.004}\n    turnaround_s: 0.010\npings", "duration_s: -1}\n    turnaround_s: 0.010\npings",
       "duration_s"},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(replace(kGood, c.from, c.to));
    EXPECT_NE(message.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << message;
    EXPECT_EQ(message.rfind("system.yaml", 0), 0u) << "the message must start with the file: " << message;
  }
}

TEST(Config, UnknownKeysAreErrorsWithTheClosestKnownKey) {
  const std::string message = error_of(replace(kGood, "pings:", "procesing: {min_snr_db: 12}\npings:"));
  EXPECT_NE(message.find("system.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("procesing: unknown key; did you mean 'processing'?"), std::string::npos) << message;
}

TEST(Config, LenientUnknownKeysAreWarnings) {
  const auto c = parse_system_config(replace(kGood, "pings:", "colour: blue\npings:"), "system.yaml", ".",
                                     usbl::core::UnknownKeyPolicy::warn);
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_NE(c.warnings[0].find("colour"), std::string::npos) << c.warnings[0];
}

TEST(Config, YamlSyntaxErrorNamesLine) {
  const std::string message = error_of("sound_speed_mps: [1500\narray: {");
  EXPECT_NE(message.find("system.yaml:"), std::string::npos) << message;
}

TEST(Config, PingTimesFromCsvRelativeToConfigFolder) {
  const auto dir = std::filesystem::temp_directory_path() / "usbl_test_config_pings";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "pings.csv") << "t_tx_s\n0.5\n1.7\n2.0\n";
  std::ofstream(dir / "system.yaml") << replace(kGood, "  first_s: 0.05\n  interval_s: 1.0\n",
                                                "  times_csv: pings.csv\n");
  const auto c = load_system_config(dir / "system.yaml");
  ASSERT_EQ(c.pings.times_s.size(), 3u);
  EXPECT_DOUBLE_EQ(*c.pings.time_of_ping_s(1), 1.7);
  EXPECT_FALSE(c.pings.time_of_ping_s(3));
  std::filesystem::remove_all(dir);
}

TEST(Config, FuzzFindingsGiveInputErrors) {
  // Inputs the fuzzer (fuzz/fuzz_config.cpp) found that reach yaml-cpp's own exceptions: each
  // must be an InputError naming the file, never another exception type.
  const auto dir = std::filesystem::path(USBL_SOURCE_DIR) / "tests/io/regressions";
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++checked;
    try {
      (void)load_system_config(entry.path());
      ADD_FAILURE() << entry.path() << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(entry.path().filename().string()), std::string::npos) << e.what();
    }
  }
  EXPECT_GE(checked, 1) << "the regression inputs are missing from " << dir;
}

TEST(Config, ScalarWhereAMappingBelongsIsAnError) {
  const std::string message =
      error_of(replace(kGood, "reply: {type: cw, f_hz: 28000, duration_s: 0.004}", "reply: 1.0"));
  EXPECT_NE(message.find("transponders[1].reply: expected a mapping"), std::string::npos) << message;
}

namespace {

// A folder holding a configuration with a `sound_velocity:` block and its profile CSV.
struct ProfileFolder {
  std::filesystem::path dir;
  explicit ProfileFolder(const std::string& name) : dir(std::filesystem::temp_directory_path() / name) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "ctd");
  }
  ~ProfileFolder() { std::filesystem::remove_all(dir); }
  std::filesystem::path write(const std::string& profile_csv, const std::string& block) const {
    std::ofstream(dir / "ctd" / "svp.csv") << profile_csv;
    std::ofstream(dir / "system.yaml") << kGood << block;
    return dir / "system.yaml";
  }
};

const char* kSpeedProfile = "depth_m,speed_mps\n0,1535\n30,1505\n60,1490\n200,1492\n";

std::string load_error(const std::filesystem::path& path) {
  try {
    (void)load_system_config(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, SoundVelocityBlockReadsTheProfileRelativeToTheConfigFolder) {
  const ProfileFolder folder("usbl_test_config_svp");
  const auto c = load_system_config(
      folder.write(kSpeedProfile, "sound_velocity: {profile_csv: ctd/svp.csv, array_depth_m: 4.0}\n"));
  ASSERT_TRUE(c.sound_velocity.has_value());
  ASSERT_TRUE(c.sound_velocity->profile.has_value());
  EXPECT_EQ(c.sound_velocity->profile->points().size(), 4u);
  EXPECT_DOUBLE_EQ(c.sound_velocity->profile->speed_at_mps(45.0), 1497.5) << "linear between 30 m and 60 m";
  EXPECT_DOUBLE_EQ(*c.sound_velocity->array_depth_m, 4.0);
  EXPECT_FALSE(c.sound_velocity->equation.has_value());
  // 1500 m/s in the configuration against 1531 m/s at 4 m: the cosines would be scaled by 2 %.
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_NE(c.warnings[0].find("differs from the profile's 1531 m/s at the array depth 4 m"), std::string::npos)
      << c.warnings[0];
  // Without the block the configuration stays uniform water.
  EXPECT_FALSE(parse_system_config(kGood, "system.yaml").sound_velocity.has_value());
}

TEST(Config, SoundVelocityFromTemperatureAndSalinityUsesTheNamedEquation) {
  const ProfileFolder folder("usbl_test_config_svp_ts");
  const auto path = folder.write("depth_m,temperature_c,salinity_ppt\n0,25,35\n1000,25,35\n",
                                 "sound_velocity:\n  profile_csv: ctd/svp.csv\n  equation: mackenzie\n"
                                 "  latitude_deg: 30\n");
  const auto c = load_system_config(path);
  ASSERT_TRUE(c.sound_velocity && c.sound_velocity->profile);
  // Mackenzie's published check value: 25 degC, 35 ppt, 1000 m -> 1550.744 m/s.
  EXPECT_NEAR(c.sound_velocity->profile->speed_at_mps(1000.0), 1550.744, 5e-4);
  EXPECT_EQ(*c.sound_velocity->equation, SoundSpeedEquation::mackenzie);
  EXPECT_DOUBLE_EQ(*c.sound_velocity->latitude_deg, 30.0);
  EXPECT_FALSE(c.sound_velocity->array_depth_m) << "unset: the depth comes from the navigation";
}

TEST(Config, SoundVelocityRoundTripsThroughWriteSystemConfig) {
  const ProfileFolder folder("usbl_test_config_svp_rt");
  const auto c = load_system_config(
      folder.write(kSpeedProfile,
                   "sound_velocity: {profile_csv: ctd/svp.csv, equation: delgrosso, latitude_deg: -12.5, "
                   "array_depth_m: 7.25}\n"));
  const auto written = folder.dir / "written.yaml";
  write_system_config(written, c);
  const auto back = load_system_config(written);
  ASSERT_TRUE(back.sound_velocity.has_value());
  EXPECT_EQ(back.sound_velocity->profile_csv, "ctd/svp.csv");
  EXPECT_EQ(*back.sound_velocity->equation, SoundSpeedEquation::del_grosso);
  EXPECT_DOUBLE_EQ(*back.sound_velocity->latitude_deg, -12.5);
  EXPECT_DOUBLE_EQ(*back.sound_velocity->array_depth_m, 7.25);
  ASSERT_EQ(back.sound_velocity->profile->points().size(), c.sound_velocity->profile->points().size());
  EXPECT_DOUBLE_EQ(back.sound_velocity->profile->points()[2].speed_mps, 1490.0);
  // And a configuration without the block writes none.
  EXPECT_EQ(system_config_to_yaml(parse_system_config(kGood, "system.yaml")).find("sound_velocity"), std::string::npos);
}

TEST(Config, SoundVelocityErrorsNameFileLineAndKey) {
  const ProfileFolder folder("usbl_test_config_svp_err");
  struct Case {
    std::string profile, block, expect;
  };
  // kGood has 23 lines, so the block starts on line 24.
  const std::vector<Case> cases{
      {kSpeedProfile, "sound_velocity: {profile_csv: ctd/missing.csv}\n",
       "system.yaml:24: sound_velocity.profile_csv: "},
      {kSpeedProfile, "sound_velocity: {profile_csv: ctd/missing.csv}\n", "cannot open"},
      {"depth_m,speed_mps\n0,1535\n30,1505\n20,1490\n", "sound_velocity: {profile_csv: ctd/svp.csv}\n",
       "svp.csv:4: profile point 3: depth 20"},
      {"depth_m,speed_mps\n0,1535\n30,1505\n20,1490\n", "sound_velocity: {profile_csv: ctd/svp.csv}\n",
       "system.yaml:24: sound_velocity.profile_csv"},
      {"depth_m,speed_mps\n0,1535\n30,150.5\n", "sound_velocity: {profile_csv: ctd/svp.csv}\n",
       "svp.csv:3: profile point 2: speed 150.5"},
      {kSpeedProfile, "sound_velocity: {profile_csv: ctd/svp.csv, array_depth_m: 250}\n",
       "system.yaml:24: sound_velocity.array_depth_m: array depth 250 m is outside the profile (0 .. 200 m"},
      {kSpeedProfile, "sound_velocity: {profile_csv: ctd/svp.csv, equation: chen}\n",
       "sound_velocity.equation: must be mackenzie, unesco or delgrosso, got 'chen'"},
      {kSpeedProfile, "sound_velocity:\n  profile_csv: ctd/svp.csv\n  latitude_deg: 95\n",
       "system.yaml:26: sound_velocity.latitude_deg"},
      {kSpeedProfile, "sound_velocity: {array_depth_m: 4}\n", "sound_velocity.profile_csv: missing"},
  };
  for (const auto& c : cases) {
    const std::string message = load_error(folder.write(c.profile, c.block));
    EXPECT_NE(message.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << message;
    EXPECT_NE(message.find("system.yaml"), std::string::npos) << "the message must name the configuration: " << message;
  }
}

TEST(Config, NavigationGapLimitDefaultsToTwoSecondsAndRoundTrips) {
  // A gap around a ping longer than a configurable limit gives no_navigation; the
  // limit has a default so that an outage is never interpolated over silently.
  auto c = parse_system_config(kGood, "system.yaml");
  ASSERT_TRUE(c.processing.max_nav_gap_s.has_value());
  EXPECT_DOUBLE_EQ(*c.processing.max_nav_gap_s, kDefaultMaxNavGap_s);
  EXPECT_DOUBLE_EQ(kDefaultMaxNavGap_s, 2.0);
  EXPECT_EQ(system_config_to_yaml(c).find("max_nav_gap_s"), std::string::npos) << "the default is not written";
  c.processing.max_nav_gap_s = 0.5;
  const auto back = parse_system_config(system_config_to_yaml(c), "round-trip.yaml");
  EXPECT_DOUBLE_EQ(*back.processing.max_nav_gap_s, 0.5);
  const auto set = parse_system_config(std::string(kGood) + "processing: {max_nav_gap_s: 7}\n", "system.yaml");
  EXPECT_DOUBLE_EQ(*set.processing.max_nav_gap_s, 7.0);
  EXPECT_NE(error_of(std::string(kGood) + "processing: {max_nav_gap_s: 0}\n")
                .find("processing.max_nav_gap_s: must be positive"),
            std::string::npos);
}

TEST(Config, RectangularReplyWindowIsRefusedNamingTaperFraction) {
  // taper_fraction 0 (rectangular) and 0.02 both leave sinc sidelobes the matched filter's
  // baseband output cannot hold; the reader refuses them at the key, 0.05 and 1 are accepted.
  for (const std::string value : {"0", "0.02"}) {
    const std::string message =
        error_of(replace(kGood, "duration_s: 0.004}\n    turnaround_s: 0.010\n    position",
                         "duration_s: 0.004, taper_fraction: " + value + "}\n    turnaround_s: 0.010\n    position"));
    EXPECT_EQ(message.rfind("system.yaml:15: transponders[0].reply.taper_fraction: ", 0), 0u) << message;
    EXPECT_NE(message.find("0.05"), std::string::npos)
        << "the message must give the smallest accepted value: " << message;
  }
  for (const double value : {0.05, 1.0}) {
    const auto c = parse_system_config(replace(kGood, "duration_s: 0.004}\n    turnaround_s: 0.010\n    position",
                                               "duration_s: 0.004, taper_fraction: " + std::to_string(value) +
                                                   "}\n    turnaround_s: 0.010\n    position"),
                                       "system.yaml");
    EXPECT_DOUBLE_EQ(c.transponders[0].reply.taper_fraction, value);
  }
}

TEST(Config, ThreeDimensionalArraysAreAcceptedAndTiltedPlanesRefused) {
  const std::string cross_elements =
      "    - [ 0.15,  0.00, 0.0]\n    - [ 0.00,  0.15, 0.0]\n    - [-0.15,  0.00, 0.0]\n    - [ 0.00, -0.15, 0.0]\n";
  const std::string pyramid =
      "    - [ 0.0223,  0.0223, -0.0147]\n    - [-0.0223,  0.0223, -0.0147]\n    - [-0.0223, -0.0223, -0.0147]\n"
      "    - [ 0.0223, -0.0223, -0.0147]\n    - [ 0.0, 0.0, 0.0588]\n";
  const auto c = parse_system_config(replace(kGood, cross_elements, pyramid), "system.yaml");
  EXPECT_EQ(c.elements_array_m.cols(), 5);
  EXPECT_FALSE(c.geometry().is_planar()) << "the pyramid is a 3-D array";
  // The cross tilted by raising +x and lowering -x: coplanar, z unequal.
  const std::string tilted =
      "    - [ 0.15,  0.00, 0.02]\n    - [ 0.00,  0.15, 0.0]\n    - [-0.15,  0.00, -0.02]\n    - [ 0.00, -0.15, 0.0]\n";
  const std::string message = error_of(replace(kGood, cross_elements, tilted));
  EXPECT_NE(message.find("array.elements_m"), std::string::npos) << message;
  EXPECT_NE(message.find("not level"), std::string::npos) << message;
  EXPECT_NE(message.find("0.04"), std::string::npos) << "the z difference is printed: " << message;
}

TEST(Config, MountingPresetAnglesAndHalfSpaceRoundTrip) {
  const auto standard = parse_system_config(kGood, "system.yaml");
  EXPECT_EQ(standard.installation.mounting.preset, "standard");
  EXPECT_FALSE(standard.installation.mounting.half_space);
  EXPECT_EQ(system_config_to_yaml(standard).find("mounting"), std::string::npos)
      << "a standard mounting writes no key, so older files read back unchanged";

  const auto upside_down = parse_system_config(
      replace(kGood, "  heading_deg: 2.0\n", "  mounting: upside_down\n  heading_deg: 2.0\n"), "system.yaml");
  EXPECT_EQ(upside_down.installation.mounting.preset, "upside_down");
  EXPECT_DOUBLE_EQ(upside_down.installation.mounting.nominal.roll_rad, std::numbers::pi);
  EXPECT_NEAR(upside_down.installation.angles.heading_rad, deg_to_rad(2.0), 1e-15) << "the misalignment stays";
  EXPECT_EQ(target_half_space(upside_down.installation.mounting), TargetHalfSpace::positive_z);
  const auto again = parse_system_config(system_config_to_yaml(upside_down), "again.yaml");
  EXPECT_EQ(again.installation.mounting.preset, "upside_down");

  const auto explicit_angles = parse_system_config(
      replace(kGood, "  heading_deg: 2.0\n",
              "  mounting: {heading_deg: 90, pitch_deg: 0, roll_deg: 180}\n  target_half_space: negative_z\n"
              "  heading_deg: 2.0\n"),
      "system.yaml");
  EXPECT_TRUE(explicit_angles.installation.mounting.preset.empty());
  EXPECT_NEAR(explicit_angles.installation.mounting.nominal.heading_rad, deg_to_rad(90.0), 1e-15);
  ASSERT_TRUE(explicit_angles.installation.mounting.half_space);
  EXPECT_EQ(target_half_space(explicit_angles.installation.mounting), TargetHalfSpace::negative_z)
      << "the explicit half-space wins over the one the upside-down angles imply";
  const auto back = parse_system_config(system_config_to_yaml(explicit_angles), "back.yaml");
  EXPECT_NEAR(back.installation.mounting.nominal.heading_rad, deg_to_rad(90.0), 1e-12);
  EXPECT_NEAR(back.installation.mounting.nominal.roll_rad, deg_to_rad(180.0), 1e-12);
  ASSERT_TRUE(back.installation.mounting.half_space);
  EXPECT_EQ(*back.installation.mounting.half_space, TargetHalfSpace::negative_z);
}

TEST(Config, WrittenAnglesAreNormalised) {
  auto c = parse_system_config(kGood, "system.yaml");
  c.installation.angles.roll_rad = deg_to_rad(-453.0);
  const auto back = parse_system_config(system_config_to_yaml(c), "back.yaml");
  EXPECT_NEAR(back.installation.angles.roll_rad, deg_to_rad(-93.0), 1e-12) << "(-180, 180] on writing";
}

TEST(Config, BadMountingNamesTheKeyAndThePresets) {
  const auto e = error_of(replace(kGood, "  heading_deg: 2.0\n", "  mounting: upsidedown\n  heading_deg: 2.0\n"));
  EXPECT_NE(e.find("system.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("installation.mounting"), std::string::npos) << e;
  EXPECT_NE(e.find("upside_down"), std::string::npos) << "lists the presets: " << e;
  const auto h = error_of(replace(kGood, "  heading_deg: 2.0\n", "  target_half_space: below\n  heading_deg: 2.0\n"));
  EXPECT_NE(h.find("installation.target_half_space"), std::string::npos) << h;
  EXPECT_NE(h.find("positive_z"), std::string::npos) << h;
  const auto m = error_of(replace(kGood, "  heading_deg: 2.0\n", "  mounting: {roll: 180}\n  heading_deg: 2.0\n"));
  EXPECT_NE(m.find("installation.mounting.roll"), std::string::npos) << "names the unknown key: " << m;
}
