// Direction finding with 3-D (non-planar) arrays, and the half-space of planar ones.
#include <usbl/array/cycle_resolution.hpp>
#include <usbl/array/plane_wave.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace {

using usbl::array::ArrayGeometry;
using usbl::array::CycleResolver;
using usbl::array::CycleResolverSettings;
using usbl::array::CycleStatus;
using usbl::array::ElementObservations;
using usbl::array::HalfSpace;

constexpr double kC = 1500.0;
constexpr double kF0 = 22000.0;

// The 5-element pyramid of small commercial heads: a 44.6 mm square 14.7 mm below the
// centre and an apex 58.8 mm above it (centroid at the origin).
ArrayGeometry pyramid() {
  Eigen::Matrix3Xd p(3, 5);
  p << 0.0223, -0.0223, -0.0223, 0.0223, 0.0,  //
      0.0223, 0.0223, -0.0223, -0.0223, 0.0,   //
      -0.0147, -0.0147, -0.0147, -0.0147, 0.0588;
  return ArrayGeometry(p);
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
  return v.normalized();
}

// Observations of a plane wave from u: t_i = t0 - p_i.u/c, phi_i = wrap(-2 pi f0 t_i + theta).
ElementObservations observe(const ArrayGeometry& g, const Eigen::Vector3d& u, double phase_sigma, double arrival_sigma,
                            std::mt19937_64& rng, double theta = -2.1) {
  std::normal_distribution<double> normal(0.0, 1.0);
  ElementObservations obs;
  obs.phase_sigma_rad = phase_sigma;
  obs.arrival_sigma_s = arrival_sigma;
  const double t0 = 0.0873;
  for (int i = 0; i < g.element_count(); ++i) {
    const double t_i = t0 - g.element_array_m(i).dot(u) / kC;
    obs.phase_rad.push_back(
        usbl::array::wrap_phase_rad(-2.0 * std::numbers::pi * kF0 * t_i + theta + phase_sigma * normal(rng)));
    obs.arrival_s.push_back(t_i + arrival_sigma * normal(rng));
  }
  return obs;
}

double angle_rad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(Array3d, PyramidIsThreeDimensionalAndTheCrossPlanar) {
  const auto g = pyramid();
  EXPECT_FALSE(g.is_planar());
  EXPECT_FALSE(g.cross_pairs().has_value());
  EXPECT_TRUE(ArrayGeometry::cross(0.3).is_planar());
  // S3 of the pyramid: x, y: 4 * 0.0223^2; z: 4 * 0.0147^2 + 0.0588^2 (centroid at 0).
  const Eigen::Matrix3d s = g.scatter_m2();
  EXPECT_NEAR(s(0, 0), 4.0 * 0.0223 * 0.0223, 1e-12);
  EXPECT_NEAR(s(2, 2), 4.0 * 0.0147 * 0.0147 + 0.0588 * 0.0588, 1e-12);
  EXPECT_NEAR(s(0, 2), 0.0, 1e-12) << "symmetric about the z axis";
}

TEST(Array3d, NoiseFreeRoundTripOverTheWholeSphere) {
  // direction -> phases and arrivals -> direction, and direction -> TDOAs -> direction,
  // over random directions of the full sphere (above and below the square's plane).
  const auto g = pyramid();
  const CycleResolver resolver(g, kF0, kC);
  std::mt19937_64 rng(11);
  int above = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d u = random_unit(rng);
    above += u.z() > 0.0 ? 1 : 0;
    // Sigmas tiny but positive: 1e-6 rad and 1e-9 s (1.5 um of path).
    const auto sol = resolver.solve(observe(g, u, 1e-6, 1e-9, rng));
    ASSERT_EQ(sol.status, CycleStatus::resolved) << "u " << u.transpose();
    ASSERT_TRUE(sol.u_array.has_value());
    // 1e-6 rad of phase over k * 0.05 m = 4.6 rad of aperture: 2e-7 rad of direction; 1e-5 is loose.
    EXPECT_LT(angle_rad(*sol.u_array, u), 1e-5) << "u " << u.transpose();
    EXPECT_NEAR(sol.cosines_xy.x(), u.x(), 1e-5);
    std::vector<double> tdoa_s;
    const auto pairs = g.all_pairs();
    for (const auto& pair : pairs) tdoa_s.push_back(usbl::array::plane_wave_tdoa_s(g, pair, u, kC));
    const auto from_tdoas = usbl::array::direction_from_tdoas(g, pairs, tdoa_s, kC);
    ASSERT_TRUE(from_tdoas.has_value());
    EXPECT_LT(angle_rad(*from_tdoas, u), 1e-12) << "exact delays give the exact direction";
  }
  EXPECT_GT(above, 900) << "about half the directions above the array";
  EXPECT_LT(above, 1100);
}

TEST(Array3d, NoisyPyramidFindsTheHalfSpaceAndMeetsTheBound) {
  const auto g = pyramid();
  const CycleResolver resolver(g, kF0, kC);
  std::mt19937_64 rng(5);
  const double snr = 1000.0;  // 30 dB per element
  const double phase_sigma = 1.0 / std::sqrt(2.0 * snr);
  const int trials = 3000;
  int resolved = 0, wrong_side = 0;
  double sum_ratio = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::Vector3d u = random_unit(rng);
    // Envelope sigma of a 4 kHz LFM at 30 dB: ~3 us.
    const auto sol = resolver.solve(observe(g, u, phase_sigma, 3e-6, rng));
    if (sol.status != CycleStatus::resolved) continue;
    ++resolved;
    const Eigen::Vector3d mirror(u.x(), u.y(), -u.z());
    if (angle_rad(*sol.u_array, mirror) < angle_rad(*sol.u_array, u)) ++wrong_side;
    // Angle error squared over the bound's trace (phase data: f_rms = f0) averages 1.
    const double bound = usbl::array::direction_crb(g, u, snr, kF0, kC).trace();
    sum_ratio += std::pow(angle_rad(*sol.u_array, u), 2) / bound;
  }
  EXPECT_GE(resolved, trials * 99 / 100) << "30 dB resolves the pyramid's short baselines";
  // The mirror is closer only when |u_z| is within noise of 0 (sigma ~4 mrad): few of 3000.
  EXPECT_LE(wrong_side, 10) << "a 3-D array has no half-space ambiguity";
  // Mean of 3000 ratios with ~2 dof each: relative std ~ 1/sqrt(3000) = 1.8 %; 1.2x is the
  // acceptance of the front end, the constrained least squares should sit well inside it.
  EXPECT_LT(sum_ratio / resolved, 1.2) << "mean squared angle error / CRB";
  EXPECT_GT(sum_ratio / resolved, 0.85);
}

TEST(Array3d, PlanarArraysUseTheConfiguredHalfSpace) {
  const auto g = ArrayGeometry::cross(0.3);
  CycleResolverSettings above_settings;
  above_settings.half_space = HalfSpace::above;
  const CycleResolver below(g, kF0, kC), above(g, kF0, kC, above_settings);
  std::mt19937_64 rng(2);
  const Eigen::Vector3d u_below = Eigen::Vector3d(0.3, -0.4, -0.8).normalized();
  const Eigen::Vector3d u_above(u_below.x(), u_below.y(), -u_below.z());
  // The planar array cannot tell u from its mirror: the same observations fit both.
  const auto obs = observe(g, u_below, 0.01, 2e-6, rng);
  const auto sol_below = below.solve(obs), sol_above = above.solve(obs);
  ASSERT_EQ(sol_below.status, CycleStatus::resolved);
  ASSERT_EQ(sol_above.status, CycleStatus::resolved);
  // 0.01 rad over k d = 27.6 rad: cosines within 1e-3 (6 sigma).
  EXPECT_LT(angle_rad(*sol_below.u_array, u_below), 3e-3) << "default: below the array";
  EXPECT_LT(angle_rad(*sol_above.u_array, u_above), 3e-3) << "configured above";
  EXPECT_LT(sol_below.coarse_u_array.z(), 0.0);
  EXPECT_GT(sol_above.coarse_u_array.z(), 0.0);
}

TEST(Array3d, DirectionBoundGeneralisesTheCosineBound) {
  const auto cross = ArrayGeometry::cross(0.3);
  const Eigen::Vector3d u = Eigen::Vector3d(0.2, 0.5, -0.6).normalized();
  const Eigen::Matrix3d full = usbl::array::direction_crb(cross, u, 500.0, 22500.0, kC);
  const Eigen::Matrix2d cosines = usbl::array::direction_cosine_crb(cross, 500.0, 22500.0, kC);
  EXPECT_LT((full.topLeftCorner<2, 2>() - cosines).norm(), 1e-9 * cosines.norm())
      << "planar: the x, y block is the cosine bound";
  EXPECT_NEAR((full * u).norm(), 0.0, 1e-12 * full.norm()) << "no variance along u";
  EXPECT_THROW((void)usbl::array::direction_crb(cross, Eigen::Vector3d::UnitX(), 500.0, 22500.0, kC),
               std::invalid_argument)
      << "a planar array cannot measure elevation in its own plane";
  EXPECT_THROW((void)usbl::array::direction_crb(cross, 2.0 * u, 500.0, 22500.0, kC), std::invalid_argument)
      << "not a unit vector";
  // The pyramid sees the horizon as well as the nadir.
  EXPECT_NO_THROW((void)usbl::array::direction_crb(pyramid(), Eigen::Vector3d::UnitX(), 500.0, 22500.0, kC));
}

void expect_refused(const Eigen::Matrix3Xd& p, const std::string& what, const std::string& value) {
  try {
    const ArrayGeometry g(p);
    ADD_FAILURE() << what << " accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(value), std::string::npos)
        << what << ": message prints the value: " << e.what();
  }
}

TEST(Array3d, DegenerateLayoutsAreRefusedWithTheValue) {
  Eigen::Matrix3Xd line(3, 4);  // on a slanted line through 3-D space
  line << 0.0, 0.01, 0.02, 0.03, 0.0, 0.01, 0.02, 0.03, 0.0, 0.02, 0.04, 0.06;
  expect_refused(line, "collinear 3-D elements", "collinear");
  Eigen::Matrix3Xd tilted(3, 4);  // a square tilted 10 deg about x: coplanar, z unequal
  const double s = std::sin(10.0 * std::numbers::pi / 180.0), co = std::cos(10.0 * std::numbers::pi / 180.0);
  tilted << 0.05, -0.05, -0.05, 0.05, 0.05 * co, 0.05 * co, -0.05 * co, -0.05 * co, 0.05 * s, 0.05 * s, -0.05 * s,
      -0.05 * s;
  expect_refused(tilted, "coplanar but not level", "not level");
  expect_refused(tilted, "coplanar but not level", std::to_string(2 * 0.05 * s).substr(0, 6));
  Eigen::Matrix3Xd three(3, 3);  // three points are always coplanar: not a 3-D layout
  three << 0.05, -0.05, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.03;
  expect_refused(three, "3 elements off one level", "not level");
  Eigen::Matrix3Xd two(3, 2);
  two << 0.05, -0.05, 0.0, 0.0, 0.0, 0.03;
  expect_refused(two, "2 elements", "got 2");
  Eigen::Matrix3Xd same = pyramid().elements_array_m();
  same.col(4) = same.col(0) + Eigen::Vector3d(0.0, 0.0, 0.0004);
  expect_refused(same, "coincident elements", "0.0004");
  Eigen::Matrix3Xd shallow = pyramid().elements_array_m();  // 0.2 mm of depth: neither planar nor 3-D
  shallow.row(2) << -0.0001, -0.0001, -0.0001, -0.0001, 0.0004;
  expect_refused(shallow, "nearly planar", "not level");
}

}  // namespace
