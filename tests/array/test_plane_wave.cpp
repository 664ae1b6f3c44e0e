#include <usbl/array/plane_wave.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace usbl::array;

namespace {
Eigen::Vector3d random_lower_hemisphere(std::mt19937& rng, double max_off_nadir_rad) {
  std::uniform_real_distribution<double> az(-std::numbers::pi, std::numbers::pi), c(std::cos(max_off_nadir_rad), 1.0);
  const double cos_off = c(rng), sin_off = std::sqrt(1 - cos_off * cos_off), a = az(rng);
  return {sin_off * std::cos(a), sin_off * std::sin(a), -cos_off};
}
}  // namespace

TEST(PlaneWave, Eq11SignForTheCross) {
  // A transponder toward +x reaches element 1 (+x) first: t_1 < t_3, tdoa_13 < 0,
  // and phase_13 = 2 pi d cos_x / lambda > 0.
  const auto g = ArrayGeometry::cross(0.3);
  const Eigen::Vector3d u(0.5, 0.0, -std::sqrt(0.75));
  const auto pairs = *g.cross_pairs();
  EXPECT_LT(plane_wave_tdoa_s(g, pairs.pair_13, u, 1500.0), 0.0);
  const double f0 = 25000.0, lambda = 1500.0 / f0;
  EXPECT_NEAR(plane_wave_phase_rad(g, pairs.pair_13, u, f0, 1500.0), 2 * std::numbers::pi * 0.3 * 0.5 / lambda,
              1e-12);
}

TEST(PlaneWave, DirectionPhaseDirectionRoundTripForSpacingsOfSeveralWavelengths) {
  std::mt19937 rng(5);
  const double c = 1500.0;
  for (const double f0 : {10000.0, 20000.0, 30000.0}) {
    for (const double d : {0.1, 0.3, 0.6}) {  // up to 12 wavelengths
      const auto g = ArrayGeometry::cross(d);
      const auto pairs = *g.cross_pairs();
      for (int k = 0; k < 200; ++k) {
        const Eigen::Vector3d u = random_lower_hemisphere(rng, 1.4);
        const double phase13 = plane_wave_phase_rad(g, pairs.pair_13, u, f0, c);
        const double phase24 = plane_wave_phase_rad(g, pairs.pair_24, u, f0, c);
        // The measurement only gives the wrapped phase; the integer cycle is given here.
        const double cycles13 = std::round((phase13 - wrap_phase_rad(phase13)) / (2 * std::numbers::pi));
        const double cycles24 = std::round((phase24 - wrap_phase_rad(phase24)) / (2 * std::numbers::pi));
        const double unwrapped13 = wrap_phase_rad(phase13) + 2 * std::numbers::pi * cycles13;
        const double unwrapped24 = wrap_phase_rad(phase24) + 2 * std::numbers::pi * cycles24;
        const auto back = direction_from_cosines(direction_cosine_from_phase(unwrapped13, f0, c, d),
                                                 direction_cosine_from_phase(unwrapped24, f0, c, d));
        ASSERT_TRUE(back);
        EXPECT_LT((*back - u).norm(), 1e-9) << "f0=" << f0 << " d=" << d << " (d/lambda=" << d * f0 / c << ")";
      }
    }
  }
}

TEST(PlaneWave, LeastSquaresFromAllPairsOfAGeneralArray) {
  std::mt19937 rng(6);
  Eigen::Matrix3Xd p(3, 5);
  p << 0.2, 0.05, -0.15, -0.1, 0.07, 0.0, 0.19, 0.1, -0.17, -0.2, 0, 0, 0, 0, 0;
  const ArrayGeometry g(p);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d u = random_lower_hemisphere(rng, 1.3);
    std::vector<double> tdoa_s;
    for (const auto& pair : g.all_pairs()) tdoa_s.push_back(plane_wave_tdoa_s(g, pair, u, 1500.0));
    const auto cosines = direction_cosines_from_tdoas(g, g.all_pairs(), tdoa_s, 1500.0);
    ASSERT_TRUE(cosines);
    EXPECT_LT((*cosines - u.head<2>()).norm(), 1e-12);
  }
}

TEST(PlaneWave, WavefrontCurvatureTurnsASphericalWaveIntoThePlaneWave) {
  // Property over 2000 sources 2-300 m away in the lower hemisphere, on the paper's cross and
  // a 0.6 m one: the exact spherical extra path minus the curvature is the plane wave's
  // -p_i . u on every element, and a pair's cosine from the spherical path difference is
  // short by the factor 1 - (a/R)^2 (1 - u_a^2) / 2 the function's comment states.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> log_range(std::log(2.0), std::log(300.0));
  for (const double d_m : {0.3, 0.6}) {
    const auto g = ArrayGeometry::cross(d_m);
    const double a_m = 0.5 * d_m;
    for (int k = 0; k < 1000; ++k) {
      const Eigen::Vector3d u = random_lower_hemisphere(rng, 1.5);
      const double range_m = std::exp(log_range(rng));
      for (int i = 0; i < g.element_count(); ++i) {
        const Eigen::Vector3d p_m = g.element_array_m(i);
        const double spherical_m = (range_m * u - p_m).norm() - range_m;
        EXPECT_NEAR(spherical_m - wavefront_curvature_m(p_m, u, range_m), -p_m.dot(u), 1e-12)
            << "element " << i << " range " << range_m << " m";
      }
      const Eigen::Vector3d e1 = g.element_array_m(0), e3 = g.element_array_m(2);
      const double cos_spherical = -(((range_m * u - e1).norm() - (range_m * u - e3).norm())) / (2.0 * a_m);
      const double factor = 1.0 - (a_m / range_m) * (a_m / range_m) * (1.0 - u.x() * u.x()) / 2.0;
      EXPECT_NEAR(cos_spherical, factor * u.x(), 2.0 * std::pow(a_m / range_m, 4) + 1e-13)
          << "next term is O((a/R)^4); range " << range_m << " m";
    }
  }
  // At 10 m straight below the paper's cross: -1.1e-4 of a cosine, and the mean arrival is
  // late by a^2 (1 + u_z^2) / (4 R) = 1.1 mm of path (what the front end removes).
  const auto g = ArrayGeometry::cross(0.3);
  const Eigen::Vector3d down(0.0, 0.0, -1.0);
  double mean_m = 0.0;
  for (int i = 0; i < 4; ++i) mean_m += wavefront_curvature_m(g.element_array_m(i), down, 10.0) / 4.0;
  EXPECT_NEAR(mean_m, 0.15 * 0.15 * 2.0 / 40.0, 1e-6);
  EXPECT_THROW((void)wavefront_curvature_m(g.element_array_m(0), down, 0.0), std::invalid_argument);
  EXPECT_THROW((void)wavefront_curvature_m(g.element_array_m(0), down, std::nan("")), std::invalid_argument);
}

TEST(PlaneWave, WrapPhaseRange) {
  EXPECT_NEAR(wrap_phase_rad(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_phase_rad(-std::numbers::pi), std::numbers::pi, 1e-12) << "(-pi, pi]";
  EXPECT_NEAR(wrap_phase_rad(0.5 + 8 * std::numbers::pi), 0.5, 1e-12);
  EXPECT_FALSE(direction_from_cosines(0.9, 0.9));
}
