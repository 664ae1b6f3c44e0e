#include <usbl/frontend/fix_placement.hpp>
#include <usbl/io/config.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/fix_geometry.hpp>
#include <usbl/positioning/frames.hpp>

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

using namespace usbl;
using positioning::Fix;
using positioning::FixStatus;

namespace {

io::SystemConfig base_config() {
  return io::parse_system_config(
      "sound_speed_mps: 1500\n"
      "array: {elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]}\n"
      "installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0.5, 1.0, -2.0]}\n"
      "transponders:\n"
      "  - {id: T1, reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}, turnaround_s: 0.01}\n"
      "pings: {first_s: 0.05, interval_s: 0.5}\n",
      "test.yaml");
}

// The vessel sails east at 2 m/s, bow east (heading 90 deg), level.
positioning::Navigation eastward_navigation() {
  std::vector<positioning::NavRecord> records(2);
  records[0].time_s = 0.0;
  records[0].origin_local_m = Eigen::Vector3d(100.0, 200.0, 0.0);
  records[0].heading_deg = 90.0;
  records[1].time_s = 2.0;
  records[1].origin_local_m = Eigen::Vector3d(104.0, 200.0, 0.0);
  records[1].heading_deg = 90.0;
  return positioning::Navigation(records);
}

Fix ok_fix(double t_rx_s, const Eigen::Vector3d& p_array_m) {
  Fix f;
  f.transponder = "T1";
  f.status = FixStatus::ok;
  f.t_rx_s = t_rx_s;
  f.p_array_m = p_array_m;
  return f;
}

ocean::SoundVelocityConfig uniform_water(double speed_mps) {
  ocean::SoundVelocityConfig sv;
  sv.profile_csv = "uniform.csv";
  sv.profile = ocean::SoundSpeedProfile({{0.0, speed_mps}, {500.0, speed_mps}});
  return sv;
}

}  // namespace

TEST(FixPlacer, PlacesAFixInTheLocalFrameWithThePoseAtItsReceiveTime) {
  const auto config = base_config();
  std::vector<Fix> fixes{ok_fix(1.0, Eigen::Vector3d(3.0, 4.0, -10.0))};
  const auto navigation = eastward_navigation();
  frontend::FixPlacer(config).place(fixes, &navigation);
  // Installation angles zero: P^B = P^U + lever arm = (3.5 stbd, 5 bow, -12 up). Bow east,
  // so starboard is south: east = 102 + 5, north = 200 - 3.5, up = -12 (vessel at t = 1 s
  // halfway between the records, at 102 m east).
  ASSERT_TRUE(fixes[0].p_local_m.has_value());
  EXPECT_NEAR(fixes[0].p_local_m->x(), 107.0, 1e-9) << "east: bow component plus the interpolated origin";
  EXPECT_NEAR(fixes[0].p_local_m->y(), 196.5, 1e-9) << "north: minus the starboard component";
  EXPECT_NEAR(fixes[0].p_local_m->z(), -12.0, 1e-9) << "up: array frame z plus the lever arm's z";
  EXPECT_EQ(fixes[0].status, FixStatus::ok);
}

TEST(FixPlacer, OkFixOutsideTheNavigationBecomesNoNavigationOthersKeepTheirStatus) {
  const auto config = base_config();
  std::vector<Fix> fixes{ok_fix(5.0, Eigen::Vector3d(3.0, 4.0, -10.0)), ok_fix(6.0, Eigen::Vector3d(1.0, 1.0, -9.0))};
  fixes[1].status = FixStatus::low_snr;
  const auto navigation = eastward_navigation();
  frontend::FixPlacer(config).place(fixes, &navigation);
  EXPECT_EQ(fixes[0].status, FixStatus::no_navigation) << "t_rx 5 s is after the last record (2 s)";
  EXPECT_FALSE(fixes[0].p_local_m.has_value());
  EXPECT_EQ(fixes[1].status, FixStatus::low_snr) << "only ok fixes are downgraded";
  EXPECT_FALSE(fixes[1].p_local_m.has_value());
}

TEST(FixPlacer, FixWithoutArrayPositionIsLeftAsItIs) {
  const auto config = base_config();
  Fix f;
  f.transponder = "T1";
  f.status = FixStatus::no_detection;
  std::vector<Fix> fixes{f};
  const auto navigation = eastward_navigation();
  frontend::FixPlacer(config).place(fixes, &navigation);
  EXPECT_EQ(fixes[0].status, FixStatus::no_detection);
  EXPECT_FALSE(fixes[0].p_local_m.has_value());
}

TEST(FixPlacer, WithoutNavigationFixesStayInTheArrayFrame) {
  const auto config = base_config();
  std::vector<Fix> fixes{ok_fix(1.0, Eigen::Vector3d(3.0, 4.0, -10.0))};
  frontend::FixPlacer(config).place(fixes, nullptr);
  EXPECT_FALSE(fixes[0].p_local_m.has_value());
  EXPECT_EQ(*fixes[0].p_array_m, Eigen::Vector3d(3.0, 4.0, -10.0));
  EXPECT_EQ(fixes[0].status, FixStatus::ok);
}

TEST(FixPlacer, RayTracingThroughUniformWaterAtTheProcessingSpeedKeepsTheStraightLine) {
  auto config = base_config();
  config.sound_velocity = uniform_water(1500.0);
  const Eigen::Vector3d p_array_m(3.0, 4.0, -10.0);
  std::vector<Fix> fixes{ok_fix(1.0, p_array_m)};
  const auto navigation = eastward_navigation();
  frontend::FixPlacer(config).place(fixes, &navigation);
  ASSERT_TRUE(fixes[0].p_array_m.has_value());
  ASSERT_TRUE(fixes[0].p_local_m.has_value());
  // No refraction in uniform water; 1e-6 m allows the tracer's rounding over 11 m.
  EXPECT_NEAR((*fixes[0].p_array_m - p_array_m).norm(), 0.0, 1e-6) << "a straight ray at the same speed";
  EXPECT_NEAR((*fixes[0].p_local_m - Eigen::Vector3d(107.0, 196.5, -12.0)).norm(), 0.0, 1e-6)
      << "the local position follows the traced array position";
}

TEST(FixPlacer, RayTracingScalesTheRangeByTheProfileSpeedOverTheProcessingSpeed) {
  auto config = base_config();
  config.sound_velocity = uniform_water(1530.0);
  const Eigen::Vector3d p_array_m(3.0, 4.0, -10.0);
  std::vector<Fix> fixes{ok_fix(1.0, p_array_m)};
  const auto navigation = eastward_navigation();
  frontend::FixPlacer(config).place(fixes, &navigation);
  ASSERT_TRUE(fixes[0].p_array_m.has_value());
  // The one-way time |p| / 1500 travelled at 1530 m/s along the same direction.
  EXPECT_NEAR((*fixes[0].p_array_m - p_array_m * (1530.0 / 1500.0)).norm(), 0.0, 1e-6)
      << "range scaled by 1530/1500, direction unchanged in uniform water";
}

TEST(FixPlacer, RayThatTurnsBeforeItsTimeMakesTheFixDegenerate) {
  auto config = base_config();
  ocean::SoundVelocityConfig sv;
  sv.profile_csv = "gradient.csv";
  // 2 m/s per metre: a ray leaving 0.6 deg below the horizontal turns within centimetres.
  sv.profile = ocean::SoundSpeedProfile({{0.0, 1500.0}, {100.0, 1700.0}});
  config.sound_velocity = sv;
  std::vector<Fix> fixes{ok_fix(1.0, Eigen::Vector3d(100.0, 0.0, -1.0))};
  const auto navigation = eastward_navigation();
  frontend::FixPlacer(config).place(fixes, &navigation);
  EXPECT_EQ(fixes[0].status, FixStatus::degenerate_geometry);
  EXPECT_FALSE(fixes[0].p_array_m.has_value());
  EXPECT_FALSE(fixes[0].p_local_m.has_value());
}

TEST(FixPlacer, RayTracingWithoutNavigationUsesTheConfiguredArrayDepth) {
  auto config = base_config();
  config.sound_velocity = uniform_water(1530.0);
  std::vector<Fix> fixes{ok_fix(1.0, Eigen::Vector3d(3.0, 4.0, -10.0))};
  EXPECT_THROW(frontend::FixPlacer(config).place(fixes, nullptr), std::invalid_argument)
      << "without navigation the array depth must be configured";
  config.sound_velocity->array_depth_m = 2.0;
  frontend::FixPlacer(config).place(fixes, nullptr);
  ASSERT_TRUE(fixes[0].p_array_m.has_value());
  EXPECT_NEAR((*fixes[0].p_array_m - Eigen::Vector3d(3.0, 4.0, -10.0) * (1530.0 / 1500.0)).norm(), 0.0, 1e-6);
  EXPECT_FALSE(fixes[0].p_local_m.has_value()) << "no navigation, no local position";
}

TEST(FixPlacer, RejectsANonPositiveSoundSpeedNamingIt) {
  auto config = base_config();
  config.sound_speed_mps = -3.0;
  try {
    frontend::FixPlacer placer(config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-3"), std::string::npos) << e.what();
  }
}

TEST(FixPlacer, EveryMountingPlacesTheTransponderWhereItIs) {
  // The front end knows only the cosines and the range; the side of the array plane comes
  // from the mounting. With that side the placed fix is the transponder itself, to round-off.
  const Eigen::Vector3d transponder_local_m(110.0, 190.0, -40.0);  // to starboard (south) of the eastbound vessel
  for (const char* preset : {"standard", "upside_down", "sideways_starboard"}) {
    auto config = base_config();
    config.processing.motion_correction = false;
    config.installation.mounting.preset = preset;
    config.installation.mounting.nominal = *positioning::mounting_preset(preset);
    config.installation.angles = {0.01, -0.02, 0.015};
    const auto navigation = eastward_navigation();
    const auto pose = *navigation.pose_at(1.0, std::nullopt);
    const Eigen::Vector3d p_true = positioning::p_array_from_local(pose, config.installation, transponder_local_m);
    const double range_m = p_true.norm();
    const auto p_measured = positioning::position_array_m(range_m, p_true.x() / range_m, p_true.y() / range_m,
                                                          positioning::target_half_space(config.installation.mounting));
    ASSERT_TRUE(p_measured) << preset;
    std::vector<Fix> fixes{ok_fix(1.0, *p_measured)};
    frontend::FixPlacer(config).place(fixes, &navigation);
    ASSERT_TRUE(fixes[0].p_local_m) << preset;
    EXPECT_LT((*fixes[0].p_local_m - transponder_local_m).norm(), 1e-9)
        << preset << ": placed at " << fixes[0].p_local_m->transpose();
  }
}
