// The simulator through a sound-velocity profile (scenario key sound_velocity): arrivals
// against the closed-form arc of a constant gradient, and a uniform profile against the
// straight-line rendering of uniform water.
#include "scenario_text.hpp"

#include <usbl/core/errors.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/sound_profile_file.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/simulation/outputs.hpp>
#include <usbl/simulation/simulator.hpp>
#include <usbl/simulation/validation.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace usbl::simulation;
using usbl::simulation::test::kScenario;
using usbl::simulation::test::replace;
namespace pos = usbl::positioning;

namespace {

// c(z) = 1530 - 0.2 z from the surface to 300 m: a downward-refracting constant gradient.
constexpr double kC0 = 1530.0, kGradient = -0.2;
const char* kGradientBlock = "sound_velocity:\n  profile: [[0, 1530], [300, 1470]]\n";

std::string error_of(const std::string& yaml) {
  try {
    (void)parse_scenario(yaml, "s.yaml");
  } catch (const usbl::core::InputError& e) {
    return e.what();
  }
  return "";
}

int line_count(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// The arc through (0, z0) and (X, z1) in c = c0 + g (z - 0): the circle centred at the depth
// where c would vanish. Returns the launch angle at z0 and the travel time, from geometry and
// the closed-form time integral, nothing numerical.
struct Arc {
  double launch_rad;
  double time_s;
};
Arc constant_gradient_arc(double z0_m, double z1_m, double x_m) {
  const double c0 = kC0 + kGradient * z0_m, c1 = kC0 + kGradient * z1_m;
  const double zc_m = z0_m - c0 / kGradient;
  const double xc_m = (x_m * x_m + (z1_m - zc_m) * (z1_m - zc_m) - (z0_m - zc_m) * (z0_m - zc_m)) / (2.0 * x_m);
  // The ray is perpendicular to the radius at the launch point: tan(theta0) = (c0/g) / xc.
  const double theta0 = std::atan((c0 / kGradient) / xc_m);
  const double a = std::sin(theta0) / c0;
  const double theta1 = std::asin(a * c1);
  const double t_s = std::log((c1 / c0) * (1.0 + std::cos(theta0)) / (1.0 + std::cos(theta1))) / kGradient;
  return {theta0, t_s};
}

std::string gradient_scenario() {
  // T1 150 m east of the vessel at 50 m depth: about 3x its depth horizontally.
  return replace(kScenario, "position_enu_m: [40.0, 25.0, -50.0]", "position_enu_m: [153.0, -4.0, -50.0]") +
         kGradientBlock;
}

}  // namespace

TEST(LayeredSimulator, ConstantGradientArrivalsEqualTheArcClosedForm) {
  const ScenarioSimulator sim(parse_scenario(gradient_scenario(), "s.yaml"));
  ASSERT_FALSE(sim.truth().empty());
  for (const auto& row : sim.truth()) {
    const auto& tc = sim.scenario().transponders[row.transponder_index];
    // Stationary vessel without motion: the centre does not move, so each leg is one arc.
    const Eigen::Vector3d a_m = sim.point_local_m(-1, row.t_rx_s);
    const double z0_m = sim.depth_m(a_m), z1_m = sim.depth_m(row.p_local_m);
    const Eigen::Vector2d h_m = (row.p_local_m - a_m).head<2>();
    const Arc arc = constant_gradient_arc(z0_m, z1_m, h_m.norm());
    // Eigenray shooting stops within 1e-6 m horizontally (~1e-9 s of time); Simpson's error
    // is far smaller. 1e-8 s is 15 um of path.
    EXPECT_NEAR(row.t_rx_s - row.t_reply_s, arc.time_s, 1e-8) << row.transponder << ": reply leg against the arc";
    EXPECT_NEAR(row.t_interrogated_s - row.t_tx_s, arc.time_s, 1e-8) << row.transponder << ": interrogation leg";
    // Arrival direction back along the ray, from U into G with the pose at t_rx.
    ASSERT_TRUE(row.arrival_cos_x && row.arrival_cos_y);
    const double cz = std::copysign(
        std::sqrt(1.0 - *row.arrival_cos_x * *row.arrival_cos_x - *row.arrival_cos_y * *row.arrival_cos_y),
        row.p_array_m.z());
    const auto pose = sim.trajectory().pose_at(row.t_rx_s);
    const auto& inst = sim.scenario().installation;
    const Eigen::Vector3d u_local =
        pos::p_local_from_array(pose, inst, Eigen::Vector3d(*row.arrival_cos_x, *row.arrival_cos_y, cz)) -
        pos::p_local_from_array(pose, inst, Eigen::Vector3d::Zero());
    const Eigen::Vector2d h_unit = h_m.normalized();
    // Angle tolerance: 1e-6 m of horizontal miss over >= 50 m of ray is ~2e-8 rad.
    EXPECT_NEAR(u_local.z(), -std::cos(arc.launch_rad), 1e-7) << row.transponder << ": arrival angle from the vertical";
    EXPECT_NEAR(u_local.head<2>().dot(h_unit), std::sin(arc.launch_rad), 1e-7)
        << row.transponder << ": toward the transponder";
    EXPECT_NEAR(u_local.x() * h_unit.y() - u_local.y() * h_unit.x(), 0.0, 1e-7) << "in the vertical plane of the ray";
    // The bending is there to be seen: the geometric direction differs by far more.
    const double geometric_rad = std::atan2(h_m.norm(), z1_m - z0_m);
    if (row.transponder == "T1") {
      EXPECT_GT(std::abs(geometric_rad - arc.launch_rad), 1e-3) << "3x depth through -0.2 /s bends by mrad";
    }
    // Element times: the plane wave of that direction at the local speed, so a cross pair's
    // TDOA gives the arrival cosine back (d = 0.3 m, c at the array depth).
    const double c_array = kC0 + kGradient * z0_m;
    const auto t = [&](int e) { return row.t_rx_element_s[static_cast<std::size_t>(e)]; };
    EXPECT_NEAR(-c_array * (t(0) - t(2)) / 0.3, *row.arrival_cos_x, 1e-9) << "TDOA 1-3 against arrival_cos_x";
    EXPECT_NEAR(-c_array * (t(1) - t(3)) / 0.3, *row.arrival_cos_y, 1e-9) << "TDOA 2-4 against arrival_cos_y";
    (void)tc;
  }
}

TEST(LayeredSimulator, UniformProfileEqualsTheUniformRendering) {
  // A moving, rolling vessel so that the fixed points, Doppler and rotation all take part.
  std::string yaml = replace(kScenario, "  type: stationary\n  position_enu_m: [3.0, -4.0]\n  heading_deg: 30.0\n",
                             "  type: circle\n  radius_m: 30\n  speed_mps: 3.0\n");
  yaml +=
      "motion: {roll_amplitude_deg: 3, roll_period_s: 5, pitch_amplitude_deg: 2, pitch_period_s: 4, "
      "heave_amplitude_m: 0.3, heave_period_s: 6}\n";
  const ScenarioSimulator straight(parse_scenario(yaml, "s.yaml"));
  const ScenarioSimulator layered(
      parse_scenario(yaml + "sound_velocity:\n  profile: [[0, 1500], [500, 1500]]\n", "s.yaml"));
  ASSERT_EQ(straight.truth().size(), layered.truth().size());
  for (std::size_t k = 0; k < straight.truth().size(); ++k) {
    const auto& a = straight.truth()[k];
    const auto& b = layered.truth()[k];
    // Eigenrays stop within 1e-6 m horizontally: < 1e-9 s of travel time.
    EXPECT_NEAR(a.t_interrogated_s, b.t_interrogated_s, 2e-9) << "ping " << a.ping;
    EXPECT_NEAR(a.t_rx_s, b.t_rx_s, 2e-9) << "ping " << a.ping << " " << a.transponder;
    EXPECT_NEAR(a.doppler_factor, b.doppler_factor, 1e-9) << "same radial velocity";
    ASSERT_TRUE(b.arrival_cos_x);
    EXPECT_NEAR(*b.arrival_cos_x, a.cos_x, 1e-8) << "straight rays arrive from the geometric direction";
    EXPECT_NEAR(*b.arrival_cos_y, a.cos_y, 1e-8);
    // Per element the plane wave misses the spherical front by its curvature, r_perp^2 / (2 R c)
    // with r_perp <= 0.15 m; in a symmetric pair's TDOA that term cancels.
    const double curvature_s = 0.15 * 0.15 / (2.0 * a.range_at_rx_m * 1500.0);
    for (std::size_t e = 0; e < a.t_rx_element_s.size(); ++e) {
      EXPECT_NEAR(a.t_rx_element_s[e], b.t_rx_element_s[e], curvature_s + 2e-9) << "element " << e + 1;
    }
    EXPECT_NEAR(a.t_rx_element_s[0] - a.t_rx_element_s[2], b.t_rx_element_s[0] - b.t_rx_element_s[2], 2e-9)
        << "TDOA 1-3: curvature cancels between symmetric elements";
    EXPECT_NEAR(a.t_rx_element_s[1] - a.t_rx_element_s[3], b.t_rx_element_s[1] - b.t_rx_element_s[3], 2e-9);
  }
  // The waveforms: a time shift dt changes a signal of amplitude A and top frequency f by at
  // most 2 pi f A dt.
  const auto& row = straight.truth().front();
  const double dt_s = 0.15 * 0.15 / (2.0 * row.range_at_rx_m * 1500.0) + 2e-9;
  const double bound = 2.0 * std::numbers::pi * 18000.0 * row.amplitude_fs * dt_s * 1.05;
  double worst = 0.0, peak = 0.0;
  for (int n = 0; n < 400; ++n) {
    const double t_s = row.t_rx_s + n * 1e-5;
    for (int e = 0; e < 4; ++e) {
      worst = std::max(worst, std::abs(straight.signal_fs(e, t_s) - layered.signal_fs(e, t_s)));
      peak = std::max(peak, std::abs(straight.signal_fs(e, t_s)));
    }
  }
  EXPECT_GT(peak, 0.3 * row.amplitude_fs) << "the window holds the reply";
  EXPECT_LE(worst, bound) << "signals differ by more than the plane-wave time error allows";
}

TEST(LayeredSimulator, ScenarioKeyIsCheckedWithFileLineAndKey) {
  const int base = line_count(kScenario);
  const std::string bad_depth = error_of(
      std::string(kScenario) + "sound_velocity:\n  profile:\n    - [0, 1530]\n    - [20, 1530]\n    - [10, 1490]\n");
  EXPECT_NE(bad_depth.find("s.yaml:" + std::to_string(base + 5) + ": sound_velocity.profile[2]"), std::string::npos)
      << bad_depth;
  EXPECT_NE(bad_depth.find("does not increase"), std::string::npos) << bad_depth;
  const std::string bad_speed =
      error_of(std::string(kScenario) + "sound_velocity:\n  profile: [[0, 1530], [20, 2530]]\n");
  EXPECT_NE(bad_speed.find("sound_velocity.profile[1]"), std::string::npos) << bad_speed;
  EXPECT_NE(bad_speed.find("2530"), std::string::npos) << "the message prints the bad value: " << bad_speed;
  EXPECT_NE(error_of(std::string(kScenario) + "sound_velocity: {profile: [[0, 1500], [9, 1500]], profile_csv: a.csv}\n")
                .find("exactly one of profile_csv or profile"),
            std::string::npos);
  const std::string missing =
      error_of(std::string(kScenario) + "sound_velocity: {profile_csv: /nonexistent/svp.csv}\n");
  EXPECT_NE(missing.find("s.yaml:" + std::to_string(base + 1) + ": sound_velocity.profile_csv"), std::string::npos)
      << missing;
  EXPECT_NE(error_of(replace(kScenario, "navigation:", "propagation: {surface_reflection: true}\nnavigation:") +
                     kGradientBlock)
                .find("propagation.surface_reflection"),
            std::string::npos)
      << "the reflected path is not traced through a profile";
  // A CSV named relative to the scenario's folder, errors naming the CSV's own line.
  const auto dir = std::filesystem::temp_directory_path() / ("usbl_test_layered_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "svp.csv") << "depth_m,speed_mps\n0,1530\n20,1530\n40,1490\n";
  std::ofstream(dir / "bad.csv") << "depth_m,speed_mps\n0,1530\n20,1530\n15,1490\n";
  const auto good =
      parse_scenario(std::string(kScenario) + "sound_velocity: {profile_csv: svp.csv}\n", (dir / "s.yaml").string());
  ASSERT_TRUE(good.sound_velocity);
  EXPECT_EQ(good.sound_velocity->profile.points().size(), 3u);
  EXPECT_DOUBLE_EQ(good.sound_velocity->profile.speed_at_mps(30.0), 1510.0);
  std::string bad_csv;
  try {
    (void)parse_scenario(std::string(kScenario) + "sound_velocity: {profile_csv: bad.csv}\n",
                         (dir / "s.yaml").string());
  } catch (const usbl::core::InputError& e) {
    bad_csv = e.what();
  }
  EXPECT_NE(bad_csv.find("bad.csv:4"), std::string::npos) << "the CSV's line of the non-increasing depth: " << bad_csv;
  std::filesystem::remove_all(dir);
}

TEST(LayeredSimulator, SystemYamlCarriesTheProfile) {
  const ScenarioSimulator sim(parse_scenario(gradient_scenario(), "s.yaml"));
  const auto dir = std::filesystem::temp_directory_path() / ("usbl_test_layered_out_" + std::to_string(::getpid()));
  const auto files = write_simulation(sim, dir);
  ASSERT_FALSE(files.profile.empty());
  const auto profile = usbl::io::read_sound_speed_profile_csv(files.profile);
  ASSERT_EQ(profile.points().size(), 2u);
  EXPECT_DOUBLE_EQ(profile.speed_at_mps(300.0), 1470.0);
  std::ifstream in(files.system);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("sound_velocity:\n  profile_csv: svp.csv\n"), std::string::npos) << text.str();
  EXPECT_EQ(text.str().find("array_depth_m: "), std::string::npos)
      << "surface at up = 0: the processor takes the array depth from the navigation";
  EXPECT_GT(sim.mean_array_depth_m(), 0.0) << "the array is below the surface";
  const auto truth = read_truth_csv(files.truth_csv);
  ASSERT_EQ(truth.size(), sim.truth().size());
  ASSERT_TRUE(truth.front().arrival_cos_x);
  EXPECT_NEAR(*truth.front().arrival_cos_x, *sim.truth().front().arrival_cos_x, 0.5e-9)
      << "truth.csv states cosines to 1e-9";
  const auto config = usbl::io::load_system_config(files.system);
  EXPECT_DOUBLE_EQ(config.sound_speed_mps, sim.scenario().sound_speed_mps) << "the straight-line speed is kept";
  ASSERT_TRUE(config.sound_velocity && config.sound_velocity->profile) << "the processor reads the profile back";
  EXPECT_DOUBLE_EQ(config.sound_velocity->profile->speed_at_mps(150.0), 1500.0);
  EXPECT_TRUE(config.warnings.empty()) << "no unknown keys: "
                                       << (config.warnings.empty() ? "" : config.warnings.front());
  std::filesystem::remove_all(dir);
  // A sea surface elsewhere in G: the mean array depth is given instead.
  const ScenarioSimulator raised(parse_scenario(
      replace(gradient_scenario(), "navigation:", "propagation: {surface_up_m: 1.5}\nnavigation:"), "s.yaml"));
  const auto block = system_sound_velocity(raised, "svp.csv");
  ASSERT_TRUE(block && block->array_depth_m);
  EXPECT_NEAR(*block->array_depth_m, sim.mean_array_depth_m() + 1.5, 0.05) << "1.5 m more water above the array";
}

TEST(LayeredSimulator, ArcTracerPlacesAnErrorFreeFixOnTheTransponder) {
  // Through a thermocline, the simulator's eigenray arrival (its direction and half the round
  // trip) traced back by the positioning side's arc tracer, with the true installation and
  // navigation, must land on the transponder: two independent ray solutions meeting through
  // the simulator's frames and timing. Stationary vessel: both legs are the same ray.
  const std::string yaml =
      replace(kScenario, "position_enu_m: [40.0, 25.0, -50.0]", "position_enu_m: [153.0, -4.0, -50.0]") +
      "sound_velocity:\n  profile: [[0, 1530], [20, 1530], [40, 1490], [120, 1491.3]]\n";
  const ScenarioSimulator sim(parse_scenario(yaml, "s.yaml"));
  ASSERT_FALSE(sim.warnings().empty()) << "sound_speed_mps 1500 is not the profile's 1530 at the array";
  EXPECT_NE(sim.warnings().front().find("differs from the profile"), std::string::npos) << sim.warnings().front();
  const pos::Navigation navigation(sim.true_navigation_records());
  usbl::ocean::SoundVelocityConfig sv;
  sv.profile_csv = "inline";
  sv.profile = sim.scenario().sound_velocity->profile;
  const double c_mps = sim.scenario().sound_speed_mps;
  for (const auto& row : sim.truth()) {
    pos::Fix fix;
    fix.ping = row.ping;
    fix.transponder = row.transponder;
    fix.status = pos::FixStatus::ok;
    fix.t_rx_s = row.t_rx_s;
    fix.slant_range_m = row.slant_range_m;  // c x half the round trip: the tracer divides by c again
    fix.cos_x = row.arrival_cos_x;
    fix.cos_y = row.arrival_cos_y;
    const auto p = reposition_refracted_local_m(fix, navigation, sim.scenario().installation, sv, c_mps);
    ASSERT_TRUE(p) << row.transponder;
    // The eigenray stops within 1e-6 m of the transponder horizontally and the arc tracer is
    // exact; navigation interpolated on a stationary vessel adds nothing: 10 um is 10x that.
    EXPECT_NEAR((*p - row.p_local_m).norm(), 0.0, 1e-5) << row.transponder << " ping " << row.ping;
    // Along the chord the same time and direction miss by metres at 3x depth.
    if (row.transponder == "T1") {
      const auto straight = reposition_local_m(
          [&] {
            pos::Fix f = fix;
            f.p_array_m = row.slant_range_m * Eigen::Vector3d(*row.arrival_cos_x, *row.arrival_cos_y,
                                                              -std::sqrt(1.0 - *row.arrival_cos_x * *row.arrival_cos_x -
                                                                         *row.arrival_cos_y * *row.arrival_cos_y));
            return f;
          }(),
          navigation, sim.scenario().installation);
      ASSERT_TRUE(straight);
      EXPECT_GT((*straight - row.p_local_m).norm(), 1.0) << "a straight line through the thermocline misses";
    }
  }
}

TEST(LayeredSimulator, FrontEndIsComparedWithTheArrivingRay) {
  // Through a profile an error-free front end measures the bent arrival direction; the
  // comparison must not count the bending as front-end error.
  const ScenarioSimulator sim(parse_scenario(gradient_scenario(), "s.yaml"));
  std::vector<pos::Fix> fixes;
  for (const auto& row : sim.truth()) {
    pos::Fix fix;
    fix.ping = row.ping;
    fix.transponder = row.transponder;
    fix.status = pos::FixStatus::ok;
    fix.cos_x = row.arrival_cos_x;
    fix.cos_y = row.arrival_cos_y;
    fixes.push_back(fix);
  }
  const auto comparisons = compare_fixes(fixes, sim.truth());
  ASSERT_EQ(comparisons.size(), fixes.size());
  for (std::size_t k = 0; k < comparisons.size(); ++k) {
    ASSERT_TRUE(comparisons[k].cos_x_error && comparisons[k].cos_y_error && comparisons[k].bearing_error_deg);
    EXPECT_EQ(*comparisons[k].cos_x_error, 0.0);
    EXPECT_EQ(*comparisons[k].cos_y_error, 0.0);
    EXPECT_EQ(*comparisons[k].bearing_error_deg, 0.0);
  }
  // ... while the chord's cosines differ by the bending (T1, 3x its depth away).
  const auto& t1 = sim.truth().front();
  ASSERT_EQ(t1.transponder, "T1");
  EXPECT_GT(std::hypot(*t1.arrival_cos_x - t1.cos_x, *t1.arrival_cos_y - t1.cos_y), 1e-3);
}
