// The plan file of `usbl plan`: values read with their defaults, every error naming the file,
// the line and the key.
#include <usbl/core/errors.hpp>
#include <usbl/io/plan_file.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

namespace usbl::io {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::string& text, const fs::path& base_dir = ".") {
  try {
    (void)parse_plan_file(text, "plan.yaml", base_dir);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PlanFile, ReadsEveryPatternTypeWithItsDefaults) {
  const auto plan = parse_plan_file(
      "noise: {direction_cosine_sigma: 1.0e-4, rtk_vertical_sigma_m: 0.03}\n"
      "estimate: {range_scale: true}\n"
      "vessel: {roll_motion_deg: 2}\n"
      "patterns:\n"
      "  - {name: a, type: line, length_m: 300, heading_deg: 45, passes: 2, transponders: [T1]}\n"
      "  - {type: crossing_lines, crossing_angle_deg: 60, centre_enu_m: [10, -5]}\n"
      "  - {type: circle, radius_m: 80, turns: 1.5, speed_mps: 1.5}\n"
      "  - {type: star, legs: 6, ping_interval_s: 2}\n",
      "plan.yaml", ".");
  EXPECT_DOUBLE_EQ(plan.direction_cosine_sigma, 1e-4);
  EXPECT_DOUBLE_EQ(plan.slant_range_sigma_m, 0.01) << "unset noise keeps usbl calibrate's default";
  EXPECT_DOUBLE_EQ(plan.rtk_vertical_sigma_m, 0.03);
  EXPECT_TRUE(plan.estimate_range_scale);
  EXPECT_FALSE(plan.estimate_transponder_positions);
  EXPECT_DOUBLE_EQ(plan.roll_motion_deg, 2.0);
  ASSERT_EQ(plan.patterns.size(), 4U);
  EXPECT_EQ(plan.patterns[0].name, "a");
  EXPECT_EQ(plan.patterns[0].passes, 2);
  EXPECT_EQ(plan.patterns[0].transponders, std::vector<std::string>{"T1"});
  EXPECT_EQ(plan.patterns[1].name, "crossing_lines") << "the type names an unnamed pattern";
  EXPECT_EQ(plan.patterns[1].type, PlanPatternType::crossing_lines);
  EXPECT_DOUBLE_EQ(plan.patterns[1].centre_local_m.x(), 10.0);
  EXPECT_EQ(plan.patterns[1].line, 6);
  EXPECT_DOUBLE_EQ(plan.patterns[2].turns, 1.5);
  EXPECT_EQ(plan.patterns[3].legs, 6);
  EXPECT_DOUBLE_EQ(plan.patterns[3].ping_interval_s, 2.0);
}

TEST(PlanFile, ErrorsNameTheLineAndTheKey) {
  EXPECT_EQ(
      error_of("patterns:\n  - {type: lines}\n"),
      "plan.yaml:2: patterns[0].type: unknown pattern type 'lines' (line, crossing_lines, circle, star or track)");
  EXPECT_NE(error_of("noise: {}\n").find("plan.yaml:1: patterns: missing required key"), std::string::npos)
      << error_of("noise: {}\n");
  EXPECT_NE(
      error_of("patterns:\n  - type: star\n    legs: 2.5\n").find("plan.yaml:3: patterns[0].legs: must be a whole"),
      std::string::npos);
  EXPECT_NE(error_of("patterns:\n  - {type: circle, radius_m: 0}\n").find("patterns[0].radius_m: must be > 0"),
            std::string::npos);
  const std::string typo = error_of("patterns:\n  - {type: line, lenght_m: 100}\n");
  EXPECT_NE(typo.find("plan.yaml:2: patterns[0].lenght_m: unknown key; did you mean 'length_m'?"), std::string::npos)
      << typo;
  const std::string other_shape = error_of("patterns:\n  - {type: circle, legs: 4}\n");
  EXPECT_NE(other_shape.find("patterns[0].legs: unknown key"), std::string::npos) << other_shape;
  EXPECT_NE(error_of("patterns:\n  - {type: line}\n  - {type: line}\n").find("plan.yaml:3: patterns[1].name"),
            std::string::npos);
  EXPECT_NE(error_of("patterns:\n  - {type: crossing_lines, crossing_angle_deg: 180}\n").find("must cross"),
            std::string::npos);
  EXPECT_NE(error_of("noise: {direction_cosine_sigma: -1}\npatterns: []\n").find("noise.direction_cosine_sigma"),
            std::string::npos);
  EXPECT_NE(error_of("patterns: [\n").find("plan.yaml:"), std::string::npos) << "YAML syntax errors name the file";
}

TEST(PlanFile, TrackReadsItsNavigationRelativeToThePlanAndNamesTheKeyWhenItCannot) {
  const fs::path dir = fs::temp_directory_path() / ("usbl_plan_file_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "nav.csv") << "time_s,east_m,north_m,up_m,heading_deg,pitch_deg,roll_deg\n"
                                    "0,0,0,0,90,0,0\n1,1,0,0,90,0,0\n2,2,0,0,90,0,0\n";
  const auto plan = parse_plan_file("patterns:\n  - {type: track, navigation_csv: nav.csv}\n", "plan.yaml", dir);
  ASSERT_EQ(plan.patterns[0].track.size(), 3U);
  EXPECT_DOUBLE_EQ(plan.patterns[0].track[2].origin_local_m.x(), 2.0);
  const std::string missing = error_of("patterns:\n  - {type: track, navigation_csv: none.csv}\n", dir);
  EXPECT_NE(missing.find("plan.yaml:2: patterns[0].navigation_csv: "), std::string::npos) << missing;
  EXPECT_NE(missing.find("none.csv"), std::string::npos) << missing;
  EXPECT_NE(error_of("patterns:\n  - {type: track}\n").find("patterns[0].navigation_csv: missing required key"),
            std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace usbl::io
