#include <usbl/array/cycle_resolution.hpp>
#include <usbl/array/plane_wave.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace {

using usbl::array::ArrayGeometry;
using usbl::array::CycleResolver;
using usbl::array::CycleStatus;
using usbl::array::ElementObservations;

constexpr double kC = 1500.0;
constexpr double kF0 = 22000.0;

Eigen::Vector3d direction(double azimuth_deg, double depression_deg) {
  const double az = azimuth_deg * std::numbers::pi / 180.0, el = depression_deg * std::numbers::pi / 180.0;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}

// Observations of a plane wave from u: t_i = t0 - p_i.u/c, phi_i = wrap(-2 pi f0 t_i + theta).
ElementObservations observe(const ArrayGeometry& g, const Eigen::Vector3d& u, double phase_sigma, double arrival_sigma,
                            std::mt19937_64& rng, double theta = 0.7) {
  std::normal_distribution<double> normal(0.0, 1.0);
  ElementObservations obs;
  obs.phase_sigma_rad = phase_sigma;
  obs.arrival_sigma_s = arrival_sigma;
  const double t0 = 0.123456789;
  for (int i = 0; i < g.element_count(); ++i) {
    const double t_i = t0 - g.element_array_m(i).dot(u) / kC;
    obs.phase_rad.push_back(
        usbl::array::wrap_phase_rad(-2.0 * std::numbers::pi * kF0 * t_i + theta + phase_sigma * normal(rng)));
    obs.arrival_s.push_back(t_i + arrival_sigma * normal(rng));
  }
  return obs;
}

TEST(CycleResolver, CrossResolvesEveryDirectionOfTheHemisphere) {
  const auto g = ArrayGeometry::cross(0.3);  // 0.3 m = 4.4 wavelengths at 22 kHz: phase wraps
  const CycleResolver resolver(g, kF0, kC);
  std::mt19937_64 rng(7);
  // 30 dB per element: phase sigma 1/sqrt(2 SNR) = 0.022 rad, envelope sigma ~3 us (LFM 4 kHz).
  const double phase_sigma = 0.022, arrival_sigma = 3e-6;
  int count = 0;
  for (double depression = 10.0; depression <= 90.0; depression += 10.0) {
    for (double azimuth = 0.0; azimuth < 360.0; azimuth += 15.0) {
      const auto u = direction(azimuth, depression);
      const auto sol = resolver.solve(observe(g, u, phase_sigma, arrival_sigma, rng));
      ASSERT_EQ(sol.status, CycleStatus::resolved) << "az " << azimuth << " dep " << depression;
      // cos sigma = lambda sigma_phi13 / (2 pi d) = 0.068 * 0.031 / (2 pi 0.3) = 1.1e-3; 6 sigma.
      EXPECT_NEAR(sol.cosines_xy.x(), u.x(), 7e-3) << "az " << azimuth << " dep " << depression;
      EXPECT_NEAR(sol.cosines_xy.y(), u.y(), 7e-3) << "az " << azimuth << " dep " << depression;
      // The unwrapped 13 difference is the plane-wave phase (no wrong cycle: error << 2 pi).
      const auto pairs = *g.cross_pairs();
      const double phase_13 = sol.unwrapped_phase_rad[pairs.pair_13.i] - sol.unwrapped_phase_rad[pairs.pair_13.j];
      EXPECT_NEAR(phase_13, usbl::array::plane_wave_phase_rad(g, pairs.pair_13, u, kF0, kC), 0.2)
          << "phase_13 must carry the right integer cycles";
      ++count;
    }
  }
  EXPECT_EQ(count, 9 * 24);
}

TEST(CycleResolver, CoarseDirectionHalfWayToAnAliasIsAmbiguousNotWrong) {
  const auto g = ArrayGeometry::cross(0.3);
  const CycleResolver resolver(g, kF0, kC);
  std::mt19937_64 rng(11);
  const auto u = direction(30.0, 50.0);
  auto obs = observe(g, u, 0.02, 3e-6, rng);
  // The four element phases of a cross repeat when u_xy moves by lambda/d * (m1, m2) with
  // m1 + m2 even (a checkerboard lattice: the diagonal pairs see the other aliases). Put the
  // coarse direction exactly half way to the alias at lambda/d * (1, 1).
  const double lambda_over_d = kC / kF0 / 0.3;
  const Eigen::Vector3d coarse_u = u + 0.5 * lambda_over_d * Eigen::Vector3d(1.0, 1.0, 0.0);
  for (int i = 0; i < 4; ++i)
    obs.arrival_s[static_cast<std::size_t>(i)] = 0.1 - g.element_array_m(i).dot(coarse_u) / kC;
  const auto sol = resolver.solve(obs);
  EXPECT_EQ(sol.status, CycleStatus::ambiguous) << "best " << sol.best_cost << " second " << sol.second_cost;
  // A quarter of the way instead: the true cycles win by a wide margin.
  const Eigen::Vector3d near_u = u + 0.25 * lambda_over_d * Eigen::Vector3d(1.0, 1.0, 0.0);
  for (int i = 0; i < 4; ++i) obs.arrival_s[static_cast<std::size_t>(i)] = 0.1 - g.element_array_m(i).dot(near_u) / kC;
  const auto near = resolver.solve(obs);
  EXPECT_EQ(near.status, CycleStatus::resolved) << "best " << near.best_cost << " second " << near.second_cost;
  EXPECT_NEAR(near.cosines_xy.x(), u.x(), 7e-3) << "resolved to the true cycles";
}

TEST(CycleResolver, ToneWithUselessEnvelopeIsAmbiguousOnWideSpacing) {
  const auto g = ArrayGeometry::cross(0.3);
  const CycleResolver resolver(g, kF0, kC);
  std::mt19937_64 rng(5);
  // A 4 ms tone: envelope timing ~17 us at 30 dB, about one carrier half cycle.
  const auto sol = resolver.solve(observe(g, direction(100.0, 40.0), 0.022, 17e-6, rng));
  EXPECT_EQ(sol.status, CycleStatus::ambiguous);
}

TEST(CycleResolver, GeneralPlanarArraysByLeastSquaresOverAllPairs) {
  std::mt19937_64 rng(3);
  for (const int n : {3, 5, 6}) {
    Eigen::Matrix3Xd p(3, n);
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * i / n + 0.3;
      p.col(i) << 0.12 * std::cos(a), 0.12 * std::sin(a), 0.01;
    }
    const ArrayGeometry g(p);
    ASSERT_FALSE(g.cross_pairs().has_value());
    const CycleResolver resolver(g, kF0, kC);
    for (double azimuth = 0.0; azimuth < 360.0; azimuth += 45.0) {
      for (const double depression : {20.0, 55.0, 89.0}) {
        const auto u = direction(azimuth, depression);
        const auto sol = resolver.solve(observe(g, u, 0.02, 2e-6, rng));
        ASSERT_EQ(sol.status, CycleStatus::resolved) << n << " elements, az " << azimuth << " dep " << depression;
        // sigma_cos ~ sigma_phi / (k r sqrt(n/2)) < 1e-3 here; 6e-3 is > 6 sigma.
        EXPECT_NEAR(sol.cosines_xy.x(), u.x(), 6e-3) << n << " elements";
        EXPECT_NEAR(sol.cosines_xy.y(), u.y(), 6e-3) << n << " elements";
      }
    }
  }
}

TEST(CycleResolver, LeastSquaresAttainsTheCramerRaoBound) {
  const auto g = ArrayGeometry::cross(0.3);
  const CycleResolver resolver(g, kF0, kC);
  std::mt19937_64 rng(99);
  const double snr = 1000.0;                              // 30 dB per element
  const double phase_sigma = 1.0 / std::sqrt(2.0 * snr);  // phase CRB of one element
  const auto u = direction(60.0, 45.0);
  const int trials = 3000;
  double sum = 0.0, sum_sq = 0.0;
  for (int k = 0; k < trials; ++k) {
    const auto sol = resolver.solve(observe(g, u, phase_sigma, 2e-6, rng));
    ASSERT_EQ(sol.status, CycleStatus::resolved);
    sum += sol.cosines_xy.x();
    sum_sq += sol.cosines_xy.x() * sol.cosines_xy.x();
  }
  const double var = sum_sq / trials - (sum / trials) * (sum / trials);
  // Phase-only data: the bound with f_rms = f0.
  const double crb = usbl::array::direction_cosine_crb(g, snr, kF0, kC)(0, 0);
  const double closed_form = kC * kC / (4.0 * std::numbers::pi * std::numbers::pi * kF0 * kF0 * 0.09 * snr);
  EXPECT_NEAR(crb / closed_form, 1.0, 1e-12) << "cross: c^2 / (4 pi^2 f^2 d^2 SNR)";
  // 3000 trials: the sample variance has a relative std of sqrt(2/3000) = 2.6 %; 10 % is ~4 sigma.
  EXPECT_NEAR(var / crb, 1.0, 0.10) << "LS over all elements is efficient for phase data";
}

// A transponder 1.5 deg below the cross's plane at 27 dB: the cosines' radial sigma
// (1 / (sqrt(SNR) k d) = 1.6e-3) is 5 times the 3.4e-4 by which |u_xy| is short of 1, so about
// 40 % of the pings measure |u_xy| > 1. Within 3 radial sigmas those are directions on the
// plane, not lost, and u_z's stated sigma covers the 0.026 they are off (as it covers the
// error of the others, whose u_z = sqrt(1 - |u_xy|^2) is far from linear in the noise).
TEST(CycleResolver, CosinesJustPastTheUnitCircleThroughNoiseGiveADirectionOnThePlane) {
  const auto g = ArrayGeometry::cross(0.3);
  const CycleResolver resolver(g, kF0, kC);
  std::mt19937_64 rng(2024);
  const double snr = std::pow(10.0, 2.7);
  const double phase_sigma = 1.0 / std::sqrt(2.0 * snr);
  const double k = 2.0 * std::numbers::pi * kF0 / kC;
  const double sigma_r = 1.0 / (std::sqrt(snr) * k * 0.3);
  const auto u = direction(30.0, 1.5);
  const int trials = 2000;
  int resolved = 0, with_direction = 0, on_plane = 0, z_within_2_sigma = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const auto sol = resolver.solve(observe(g, u, phase_sigma, 3e-6, rng));
    if (sol.status != CycleStatus::resolved) continue;
    ++resolved;
    if (!sol.u_array) continue;
    ++with_direction;
    const Eigen::Vector3d& v = *sol.u_array;
    ASSERT_NEAR(v.norm(), 1.0, 1e-12) << "a unit direction";
    ASSERT_LE(v.z(), 0.0) << "the configured half-space (below)";
    if (sol.on_plane) {
      ++on_plane;
      ASSERT_GT(sol.cosines_xy.squaredNorm(), 1.0) << "on the plane only when the cosines were outside the circle";
      ASSERT_EQ(v.z(), 0.0) << "the constrained estimate lies on the plane";
      ASSERT_NEAR(v.head<2>().normalized().dot(sol.cosines_xy.normalized()), 1.0, 1e-12)
          << "moved radially onto the circle";
      // On the plane u_z's 2-sigma interval is what |u_xy| = 1 - 2 sigma_r gives,
      // sqrt(1 - (1 - 2 sigma_r)^2) = 0.057: a sigma of 0.028, not a fixed guess.
      const double expected = 0.5 * std::sqrt(1.0 - (1.0 - 2.0 * sigma_r) * (1.0 - 2.0 * sigma_r));
      ASSERT_NEAR(std::sqrt(sol.fine_covariance(2, 2)), expected, 0.01 * expected)
          << "u_z's sigma on the plane from the cosines' radial sigma";
    }
    if (std::abs(v.z() - u.z()) <= 2.0 * std::sqrt(sol.fine_covariance(2, 2))) ++z_within_2_sigma;
  }
  ASSERT_GT(resolved, trials * 99 / 100) << "27 dB on a 0.3 m cross at 22 kHz resolves nearly every ping";
  // Lost only beyond 3 radial sigmas (0.13 % one-sided, 3 expected of 2000); 0.5 % allows
  // for Poisson scatter of that (10 is 4 sigma above 3).
  EXPECT_GE(with_direction, resolved - resolved / 200) << "cosines past the circle by noise keep a direction";
  // P(|u_xy| > 1) = P(N > 3.4e-4 / 1.6e-3 = 0.21) = 0.42; 2000 trials: +-0.011, so 0.35-0.49 is
  // 6 sigma wide.
  EXPECT_GT(on_plane, resolved * 35 / 100) << "about 42 % of the pings land past the circle";
  EXPECT_LT(on_plane, resolved * 49 / 100) << "about 42 % of the pings land past the circle";
  // The stated sigma must cover the error as a Gaussian's would (>= 95 % within 2 sigma less
  // 3 binomial sigmas of 2000, 1.5 %): an overstated sigma passes this, so it is also bounded
  // on the plane above.
  EXPECT_GE(z_within_2_sigma, with_direction * 935 / 1000) << "u_z's stated sigma covers its error";
}

TEST(CycleResolver, BadConfigurationIsRejected) {
  const auto g = ArrayGeometry::cross(0.3);
  EXPECT_THROW(CycleResolver(g, 0.0, kC), std::invalid_argument);
  EXPECT_THROW(CycleResolver(g, kF0, -1.0), std::invalid_argument);
  usbl::array::CycleResolverSettings negative_excess;
  negative_excess.plane_excess_sigmas = -1.0;
  EXPECT_THROW(CycleResolver(g, kF0, kC, negative_excess), std::invalid_argument) << "plane_excess_sigmas -1";
  negative_excess.plane_excess_sigmas = std::numeric_limits<double>::infinity();
  EXPECT_THROW(CycleResolver(g, kF0, kC, negative_excess), std::invalid_argument) << "plane_excess_sigmas inf";
  const CycleResolver resolver(g, kF0, kC);
  ElementObservations obs;
  obs.phase_rad = {0, 0, 0};
  obs.arrival_s = {0, 0, 0};
  obs.phase_sigma_rad = 0.01;
  obs.arrival_sigma_s = 1e-6;
  EXPECT_THROW((void)resolver.solve(obs), std::invalid_argument) << "3 values for 4 elements";
  obs.phase_rad = {0, 0, 0, 0};
  obs.arrival_s = {0, 0, 0, 0};
  obs.phase_sigma_rad = 0.0;
  EXPECT_THROW((void)resolver.solve(obs), std::invalid_argument) << "zero sigma";
  EXPECT_THROW((void)usbl::array::direction_cosine_crb(g, 0.0, kF0, kC), std::invalid_argument);
}

}  // namespace
