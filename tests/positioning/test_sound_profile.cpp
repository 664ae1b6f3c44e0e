#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/sound_profile.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

using namespace usbl::positioning;

namespace {

// A strong thermocline: warm mixed layer, sharp drop, slow deep increase.
SoundSpeedProfile thermocline() {
  return SoundSpeedProfile({{0.0, 1530.0}, {20.0, 1529.0}, {40.0, 1500.0}, {80.0, 1490.0}, {300.0, 1492.0}});
}

// Independent reference: integrate the ray equations in arc length with RK4,
// dx/ds = c p_x, dz/ds = c p_z, dp_z/ds = -(dc/dz)/c^2, dt/ds = 1/c (p = slowness vector).
struct Numeric {
  double x_m, z_m, t_s;
};
Numeric integrate_ray(const SoundSpeedProfile& profile, double z0_m, double angle_rad, double end_depth_m) {
  const double ds_m = 0.002;
  double x = 0, z = z0_m, t = 0;
  const double c0 = profile.speed_at_mps(z0_m);
  const double px = std::sin(angle_rad) / c0;
  double pz = std::cos(angle_rad) / c0;
  auto dcdz = [&](double depth) {
    const double h = 1e-4;
    return (profile.speed_at_mps(depth + h) - profile.speed_at_mps(depth - h)) / (2 * h);
  };
  while (z < end_depth_m) {
    auto f = [&](double zz, double pzz, double& dx, double& dz, double& dpz, double& dt) {
      const double c = profile.speed_at_mps(zz);
      dx = c * px;
      dz = c * pzz;
      dpz = -dcdz(zz) / (c * c);
      dt = 1.0 / c;
    };
    double k1[4], k2[4], k3[4], k4[4];
    f(z, pz, k1[0], k1[1], k1[2], k1[3]);
    f(z + 0.5 * ds_m * k1[1], pz + 0.5 * ds_m * k1[2], k2[0], k2[1], k2[2], k2[3]);
    f(z + 0.5 * ds_m * k2[1], pz + 0.5 * ds_m * k2[2], k3[0], k3[1], k3[2], k3[3]);
    f(z + ds_m * k3[1], pz + ds_m * k3[2], k4[0], k4[1], k4[2], k4[3]);
    const double step = ds_m;
    const double dz = step / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
    double fraction = 1.0;
    if (z + dz > end_depth_m) fraction = (end_depth_m - z) / dz;  // land exactly on the end depth
    x += fraction * step / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
    t += fraction * step / 6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3]);
    pz += fraction * step / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]);
    z += fraction * dz;
    if (pz <= 0) break;
  }
  return {x, z, t};
}

}  // namespace

TEST(SoundProfile, ArcSolutionAgreesWithNumericalRayIntegrationThroughLayers) {
  const auto profile = thermocline();
  for (const double angle_deg : {0.0, 20.0, 45.0, 60.0}) {
    const double angle = angle_deg * std::numbers::pi / 180;
    const auto arc = trace_ray_to_depth(profile, 5.0, angle, 250.0);
    ASSERT_TRUE(arc) << angle_deg;
    const auto numeric = integrate_ray(profile, 5.0, angle, 250.0);
    // RK4 with 2 mm steps across kinks of dc/dz: errors of order step * path length * |dg|/c ~ 1e-4 m.
    EXPECT_NEAR(arc->horizontal_m, numeric.x_m, 2e-3) << "launch " << angle_deg << " deg";
    EXPECT_NEAR(arc->travel_time_s, numeric.t_s, 2e-6) << "launch " << angle_deg << " deg";
  }
}

TEST(SoundProfile, ConstantGradientEndPointLiesOnTheRayCircle) {
  // c = c0 + g z: the ray is a circle of radius 1/(a g) centred where c would vanish.
  const double c0 = 1500.0, g = 0.05;
  const SoundSpeedProfile profile({{0.0, c0}, {1000.0, c0 + g * 1000.0}});
  const double angle = 0.6;
  const auto end = trace_ray_to_depth(profile, 0.0, angle, 400.0);
  ASSERT_TRUE(end);
  const double a = std::sin(angle) / c0, radius_m = 1.0 / (a * g);
  const double centre_depth_m = -c0 / g;  // depth where c = 0
  const double centre_x_m = radius_m * std::cos(angle);  // the ray starts tangent to angle from vertical
  const double dx = end->horizontal_m - centre_x_m, dz = 400.0 - centre_depth_m;
  EXPECT_NEAR(std::hypot(dx, dz), radius_m, 1e-6 * radius_m) << "end point must lie on the circle";
}

TEST(SoundProfile, TimeToDepthAndDepthFromTimeAreInverse) {
  const auto profile = thermocline();
  for (const double angle_deg : {0.0, 10.0, 35.0, 55.0}) {
    const double angle = angle_deg * std::numbers::pi / 180;
    const auto to_depth = trace_ray_to_depth(profile, 3.0, angle, 180.0);
    ASSERT_TRUE(to_depth);
    const auto end = trace_ray(profile, 3.0, angle, to_depth->travel_time_s);
    ASSERT_TRUE(end) << angle_deg;
    EXPECT_NEAR(end->depth_m, 180.0, 1e-6) << angle_deg;
    EXPECT_NEAR(end->horizontal_m, to_depth->horizontal_m, 1e-6) << angle_deg;
  }
  // Below the last profile point the speed is constant: straight-line continuation.
  const auto deep = trace_ray(profile, 3.0, 0.0, 1.0);
  ASSERT_TRUE(deep);
  EXPECT_GT(deep->depth_m, 300.0);
}

TEST(SoundProfile, VerticalRayTimeIsDepthOverHarmonicMean) {
  const auto profile = thermocline();
  const auto vertical = trace_ray_to_depth(profile, 2.0, 0.0, 200.0);
  ASSERT_TRUE(vertical);
  EXPECT_NEAR(vertical->travel_time_s, 198.0 / profile.harmonic_mean_speed_mps(2.0, 200.0), 1e-12);
  EXPECT_NEAR(vertical->horizontal_m, 0.0, 1e-12);
  const double c_h = profile.harmonic_mean_speed_mps(0.0, 300.0);
  EXPECT_GT(c_h, 1490.0);
  EXPECT_LT(c_h, 1530.0);
}

TEST(SoundProfile, RayThatTurnsIsReported) {
  // Speed rising fast with depth refracts a shallow-grazing ray back up.
  const SoundSpeedProfile profile({{0.0, 1480.0}, {50.0, 1560.0}});
  EXPECT_FALSE(trace_ray_to_depth(profile, 0.0, 80.0 * std::numbers::pi / 180, 49.0));
  EXPECT_FALSE(trace_ray(profile, 0.0, 80.0 * std::numbers::pi / 180, 1.0));
}

TEST(SoundProfile, BadProfilesAreRejectedWithTheirLine) {
  EXPECT_THROW(SoundSpeedProfile({{0.0, 1500.0}}), std::invalid_argument);
  EXPECT_THROW(SoundSpeedProfile({{0.0, 1500.0}, {0.0, 1501.0}}), std::invalid_argument);
  EXPECT_THROW(SoundSpeedProfile({{0.0, 1500.0}, {10.0, 340.0}}), std::invalid_argument);
  const auto path = std::filesystem::temp_directory_path() / "usbl_profile_bad.csv";
  std::ofstream(path) << "depth_m,speed_mps\n0,1500\n10,1499\n5,1498\n";
  try {
    (void)read_sound_speed_profile_csv(path);
    FAIL() << "non-increasing depth accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("usbl_profile_bad.csv:4:"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "depth_m,temperature_c,salinity_ppt\n0,25,35\n1000,4,35\n";
  const auto from_ts = read_sound_speed_profile_csv(path, SoundSpeedEquation::mackenzie);
  EXPECT_NEAR(from_ts.points()[0].speed_mps, mackenzie_1981_mps(25, 35, 0), 1e-9);
  std::filesystem::remove(path);
}

TEST(SoundProfile, RefractedFixReducesToStraightLineInUniformWater) {
  const SoundSpeedProfile uniform({{0.0, 1500.0}, {500.0, 1500.0}});
  const Eigen::Vector3d u = Eigen::Vector3d(0.3, -0.4, -0.866).normalized();
  const auto fix = refracted_fix(uniform, 5.0, u, 0.1);
  ASSERT_TRUE(fix);
  EXPECT_LT((fix->offset_local_m - 150.0 * u).norm(), 1e-6) << "uniform water: offset = c t u";
  EXPECT_NEAR(fix->harmonic_mean_speed_mps, 1500.0, 1e-9);
  EXPECT_FALSE(refracted_fix(uniform, 5.0, Eigen::Vector3d(0.5, 0.0, 0.2), 0.1)) << "upward direction";
}

TEST(SoundProfile, RefractionBendsTheEndPointAwayFromTheChord) {
  // Through the thermocline the curved ray ends at a different point than the straight line
  // at the harmonic-mean speed would give; the arc solution must see the difference.
  const auto profile = thermocline();
  const Eigen::Vector3d u = Eigen::Vector3d(0.8, 0.0, -0.6).normalized();
  const auto fix = refracted_fix(profile, 2.0, u, 0.15);
  ASSERT_TRUE(fix);
  const Eigen::Vector3d straight = fix->harmonic_mean_speed_mps * 0.15 * u;
  EXPECT_GT((fix->offset_local_m - straight).norm(), 0.05) << "a 40 m/s thermocline bends a 53 deg ray by decimetres";
  EXPECT_NEAR(fix->offset_local_m.y(), 0.0, 1e-9) << "the ray stays in its vertical plane";
}
