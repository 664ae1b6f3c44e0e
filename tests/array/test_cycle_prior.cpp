#include <usbl/array/cycle_resolution.hpp>
#include <usbl/array/plane_wave.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace {

using usbl::array::ArrayGeometry;
using usbl::array::CycleResolver;
using usbl::array::CycleResolverSettings;
using usbl::array::CycleStatus;
using usbl::array::DirectionPrior;
using usbl::array::ElementObservations;

constexpr double kC = 1500.0;
constexpr double kF0 = 22000.0;

Eigen::Vector3d direction(double azimuth_deg, double depression_deg) {
  const double az = azimuth_deg * std::numbers::pi / 180.0, el = depression_deg * std::numbers::pi / 180.0;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}

// Noise-free phases and arrivals of a plane wave from u, with the sigmas a 14 dB reply
// would have: phase 1/sqrt(2 SNR) = 0.14 rad, envelope (4 kHz chirp, factor 1.2) 11 us.
ElementObservations noise_free(const ArrayGeometry& g, const Eigen::Vector3d& u) {
  ElementObservations obs;
  const double snr = std::pow(10.0, 1.4);
  obs.phase_sigma_rad = 1.0 / std::sqrt(2.0 * snr);
  obs.arrival_sigma_s = 1.2 / (2.0 * std::numbers::pi * 1150.0 * std::sqrt(2.0 * snr));
  for (int i = 0; i < g.element_count(); ++i) {
    const double t_i = 0.1 - g.element_array_m(i).dot(u) / kC;
    obs.phase_rad.push_back(usbl::array::wrap_phase_rad(-2.0 * std::numbers::pi * kF0 * t_i + 0.3));
    obs.arrival_s.push_back(t_i);
  }
  return obs;
}

DirectionPrior prior_at(const Eigen::Vector3d& u, double sigma) {
  DirectionPrior prior;
  prior.u_array = u.normalized();
  prior.covariance = sigma * sigma * (Eigen::Matrix3d::Identity() - prior.u_array * prior.u_array.transpose());
  return prior;
}

CycleResolverSettings aided() {
  CycleResolverSettings s;
  s.max_wrong_cycle_probability = 1e-4;
  return s;
}

TEST(CyclePrior, BadSettingsAndPriorsAreRejected) {
  const auto g = ArrayGeometry::cross(0.3);
  CycleResolverSettings s;
  s.max_wrong_cycle_probability = 0.0;
  EXPECT_THROW(CycleResolver(g, kF0, kC, s), std::invalid_argument) << "probability 0 can never be met";
  s.max_wrong_cycle_probability = 1.0;
  EXPECT_THROW(CycleResolver(g, kF0, kC, s), std::invalid_argument) << "probability 1 accepts everything";
  const CycleResolver resolver(g, kF0, kC, aided());
  const auto obs = noise_free(g, direction(30.0, 50.0));
  DirectionPrior not_unit = prior_at(direction(30.0, 50.0), 0.01);
  not_unit.u_array *= 2.0;
  EXPECT_THROW((void)resolver.solve(obs, &not_unit), std::invalid_argument);
  DirectionPrior nan_cov = prior_at(direction(30.0, 50.0), 0.01);
  nan_cov.covariance(0, 0) = std::nan("");
  EXPECT_THROW((void)resolver.solve(obs, &nan_cov), std::invalid_argument);
}

TEST(CyclePrior, PriorPicksTheRightCycleWhereThePingAloneIsAmbiguous) {
  const auto g = ArrayGeometry::cross(0.3);
  const CycleResolver single(g, kF0, kC);
  const CycleResolver resolver(g, kF0, kC, aided());
  const auto pairs = *g.cross_pairs();
  int checked = 0;
  for (double depression = 20.0; depression <= 80.0; depression += 20.0) {
    for (double azimuth = 0.0; azimuth < 360.0; azimuth += 45.0) {
      const Eigen::Vector3d u = direction(azimuth, depression);
      const auto obs = noise_free(g, u);
      // The envelope's cosine sigma at 14 dB is ~0.1 (11 us x c / 0.21 m), the diagonal
      // alias 0.32 away: chi-square ~10 < 13.8, so one ping cannot decide.
      const auto alone = single.solve(obs);
      ASSERT_EQ(alone.status, CycleStatus::ambiguous) << "az " << azimuth << " dep " << depression;
      EXPECT_FALSE(alone.single_ping_resolved);
      EXPECT_GT(alone.wrong_cycle_probability, 1e-4) << "the probability must agree that one ping is not enough";
      // A prior of 0.02 (a 1 deg installation, 1 m at 50 m) puts the alias 16 sigma away.
      const DirectionPrior prior = prior_at(u + Eigen::Vector3d(0.01, -0.01, 0.0), 0.02);
      const auto with = resolver.solve(obs, &prior);
      ASSERT_EQ(with.status, CycleStatus::resolved) << "az " << azimuth << " dep " << depression;
      EXPECT_FALSE(with.single_ping_resolved) << "the flag says the prior was needed";
      EXPECT_LT(with.wrong_cycle_probability, 1e-4);
      const double phase_13 = with.unwrapped_phase_rad[pairs.pair_13.i] - with.unwrapped_phase_rad[pairs.pair_13.j];
      EXPECT_NEAR(phase_13, usbl::array::plane_wave_phase_rad(g, pairs.pair_13, u, kF0, kC), 1e-6)
          << "noise-free phases: the right cycle reproduces the plane wave";
      EXPECT_NEAR(with.cosines_xy.x(), u.x(), 1e-9);
      EXPECT_NEAR(with.cosines_xy.y(), u.y(), 1e-9);
      // Prior offset 0.014 against sigma 0.02 (plus the fine sigma): chi-square ~0.5.
      EXPECT_LT(with.prior_chi2, 3.0) << "a right prior's innovation is small";
      ++checked;
    }
  }
  EXPECT_EQ(checked, 32);
}

TEST(CyclePrior, WrongPriorShowsInTheInnovation) {
  const auto g = ArrayGeometry::cross(0.3);
  const CycleResolver resolver(g, kF0, kC, aided());
  const Eigen::Vector3d u = direction(60.0, 45.0);
  const auto obs = noise_free(g, u);
  // Half an alias (0.16 in the diagonal) off with sigma 0.02: whichever cycle wins, its
  // direction is ~8 sigma from the prior, chi-square ~60, far beyond the 18.4 of a 1e-4 gate.
  const DirectionPrior wrong = prior_at(u + Eigen::Vector3d(0.113, 0.113, 0.0), 0.02);
  const auto sol = resolver.solve(obs, &wrong);
  EXPECT_GT(sol.prior_chi2, -2.0 * std::log(1e-4)) << "cost " << sol.best_cost;
}

TEST(CyclePrior, ProbabilityDecisionAgreesWithTheMarginWithoutPrior) {
  // Without a prior, P(wrong) < 1e-4 needs a gap of at least 2 ln(1e4) = 18.4 to the second
  // candidate: every fix it resolves the margin (13.8) also resolves.
  const auto g = ArrayGeometry::cross(0.3);
  const CycleResolver resolver(g, kF0, kC, aided());
  for (double snr_db : {20.0, 25.0, 30.0}) {
    ElementObservations obs = noise_free(g, direction(10.0, 40.0));
    const double scale = std::pow(10.0, -(snr_db - 14.0) / 20.0);
    obs.phase_sigma_rad *= scale;
    obs.arrival_sigma_s *= scale;
    const auto sol = resolver.solve(obs, nullptr);
    if (sol.status == CycleStatus::resolved) {
      EXPECT_TRUE(sol.single_ping_resolved) << snr_db << " dB";
      EXPECT_GE(sol.second_cost - sol.best_cost, -2.0 * std::log(1e-4)) << snr_db << " dB";
    }
    if (snr_db == 30.0) {
      EXPECT_EQ(sol.status, CycleStatus::resolved) << "30 dB resolves alone";
    }
  }
}

}  // namespace
