// Monte Carlo through the real chain (ScenarioSimulator -> PingProcessor) against the analytic
// model. Seeds are fixed, so the runs are reproducible; the tolerances are the statistical
// uncertainties of the estimates (3 standard errors).
#include <usbl/design/analysis.hpp>
#include <usbl/design/monte_carlo.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace {

using usbl::array::ArrayGeometry;
using usbl::design::CandidateAnalyzer;
using usbl::design::MonteCarloRunner;
using usbl::design::MonteCarloSettings;
using usbl::design::TargetSpec;

constexpr double kC = 1500.0;

usbl::dsp::ReplySpec lfm(double f_start_hz, double f_end_hz) {
  usbl::dsp::ReplySpec r;
  r.type = usbl::dsp::ReplyType::lfm;
  r.f_start_hz = f_start_hz;
  r.f_end_hz = f_end_hz;
  r.duration_s = 0.004;
  return r;
}

MonteCarloSettings settings_for(const CandidateAnalyzer& a, int trials, double margin) {
  MonteCarloSettings s;
  s.trials = trials;
  s.range_m = 40.0;
  s.seed = 11;
  s.wrong_cycle_cosine = 0.5 * a.cycle_model().min_slip_cosine();
  s.front_end.cycles.decision_margin = margin;
  return s;
}

TEST(MonteCarlo, BearingErrorAgreesWithTheAnalyticModelWhereTheCycleIsResolved) {
  const TargetSpec target{30.0, 100.0, 30.0};
  const CandidateAnalyzer a(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, {});
  const MonteCarloRunner mc(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, target.direction_array(),
                            settings_for(a, 300, 13.815510557964274));
  for (const double snr_db : {28.0, 34.0}) {
    const auto m = mc.run(snr_db);
    const auto p = a.analyse(snr_db, target);
    ASSERT_GE(m.correct, 290) << "cycle resolved at " << snr_db << " dB (analytic P_lost " << p.cycle.unresolved << ")";
    EXPECT_EQ(m.wrong_cycle, 0);
    EXPECT_NEAR(m.bearing_rms_deg, p.bearing_std_noise_deg, 3.0 * m.bearing_rms_se_deg)
        << snr_db << " dB: Monte Carlo " << m.bearing_rms_deg << " +- " << m.bearing_rms_se_deg << " deg";
    // rms of n Gaussian errors: relative standard error 1/sqrt(2n).
    const double se_cos = p.sigma_cos_x_noise / std::sqrt(2.0 * m.correct);
    EXPECT_NEAR(m.sigma_cos_x, p.sigma_cos_x_noise, 3.0 * se_cos);
    EXPECT_NEAR(m.sigma_cos_y, p.sigma_cos_y_noise, 3.0 * se_cos);
    // Parabolic interpolation on a 24-sample envelope lobe is close to efficient; the front end
    // budgets 1.5 x the bound for it (FrontEndOptions::coarse_sigma_factor).
    EXPECT_GT(m.envelope_timing_factor, 0.8);
    EXPECT_LT(m.envelope_timing_factor, 1.5);
    EXPECT_NEAR(m.measured_snr_db, snr_db, 0.5) << "front end's SNR estimate";
  }
}

TEST(MonteCarlo, WrongCycleProbabilityAgreesWithTheModelAtMarginZero) {
  // Margin 0 takes the best candidate, so every cycle error becomes a wrong fix and the rate
  // is measurable; the model's union bound is tight where the probability is small.
  const TargetSpec target{30.0, 100.0, 30.0};
  usbl::design::FrontEndModel fe;
  fe.decision_margin = 0.0;
  const CandidateAnalyzer a(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, fe);
  const MonteCarloRunner mc(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, target.direction_array(),
                            settings_for(a, 400, 0.0));
  int previous = 1 << 30;
  for (const double snr_db : {20.0, 23.0}) {
    const auto m = mc.run(snr_db);
    const double p = a.analyse(snr_db, target).cycle.wrong_best;
    const double se = std::sqrt(p * (1.0 - p) / m.trials);
    EXPECT_NEAR(m.wrong_cycle_probability(), p, 3.0 * se + 1.0 / m.trials)
        << snr_db << " dB: " << m.wrong_cycle << " of " << m.trials << " wrong, model " << p;
    EXPECT_LT(m.wrong_cycle, previous) << "falls with SNR";
    previous = m.wrong_cycle;
  }
}

TEST(MonteCarlo, WrongCycleRisesWithSpacingOverWavelengthInTheRealChain) {
  // Same 4 kHz bandwidth (same envelope timing), carrier 14, 22, 30 kHz on the 0.3 m cross:
  // d/lambda = 2.8, 4.4, 6.0, and the real chain's wrong-cycle rate rises with it.
  const TargetSpec target{30.0, 100.0, 30.0};
  usbl::design::FrontEndModel fe;
  fe.decision_margin = 0.0;
  int previous = -1;
  for (const double f_start_hz : {12000.0, 20000.0, 28000.0}) {
    const auto reply = lfm(f_start_hz, f_start_hz + 4000.0);
    const CandidateAnalyzer a(ArrayGeometry::cross(0.3), reply, kC, {}, fe);
    const MonteCarloRunner mc(ArrayGeometry::cross(0.3), reply, kC, target.direction_array(),
                              settings_for(a, 200, 0.0));
    const auto m = mc.run(20.0);
    EXPECT_GT(m.wrong_cycle, previous) << "carrier " << a.centre_frequency_hz() << " Hz";
    previous = m.wrong_cycle;
  }
}

TEST(MonteCarlo, WrongCycleSaturatesInSpacingInTheRealChain) {
  // At a fixed band, 0.3 m and 0.45 m have the same nearest slips in TDOA terms.
  const TargetSpec target{30.0, 100.0, 30.0};
  usbl::design::FrontEndModel fe;
  fe.decision_margin = 0.0;
  std::vector<double> p;
  int trials = 0;
  for (const double d : {0.3, 0.45}) {
    const CandidateAnalyzer a(ArrayGeometry::cross(d), lfm(20000, 24000), kC, {}, fe);
    const MonteCarloRunner mc(ArrayGeometry::cross(d), lfm(20000, 24000), kC, target.direction_array(),
                              settings_for(a, 300, 0.0));
    const auto m = mc.run(20.0);
    p.push_back(m.wrong_cycle_probability());
    trials = m.trials;
  }
  const double mean = 0.5 * (p[0] + p[1]);
  ASSERT_GT(mean, 0.0);
  EXPECT_NEAR(p[0], p[1], 3.0 * std::sqrt(2.0 * mean * (1.0 - mean) / trials)) << "difference of two binomial rates";
}

TEST(MonteCarlo, AnyPlanarLayoutTriangle) {
  // Three elements on a 0.15 m circle: no phase redundancy (3 phases, 3 unknowns), so every
  // integer slip is consistent and only the coarse direction decides. The model's lattice and
  // the real chain must still agree: bearing where resolved, wrong-cycle rate at margin 0.
  Eigen::Matrix3Xd p(3, 3);
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 3.0;
    p.col(i) << 0.15 * std::cos(a), 0.15 * std::sin(a), 0.0;
  }
  const ArrayGeometry triangle(p);
  const TargetSpec target{30.0, 100.0, 30.0};
  usbl::design::FrontEndModel fe;
  fe.decision_margin = 0.0;
  const CandidateAnalyzer a(triangle, lfm(20000, 24000), kC, {}, fe);
  const MonteCarloRunner mc(triangle, lfm(20000, 24000), kC, target.direction_array(), settings_for(a, 300, 0.0));
  const auto resolved = mc.run(30.0);
  const auto model = a.analyse(30.0, target);
  EXPECT_EQ(resolved.wrong_cycle, 0);
  EXPECT_NEAR(resolved.bearing_rms_deg, model.bearing_std_noise_deg, 3.0 * resolved.bearing_rms_se_deg);
  const auto m = mc.run(23.0);
  const double pw = a.analyse(23.0, target).cycle.wrong_best;
  EXPECT_NEAR(m.wrong_cycle_probability(), pw, 3.0 * std::sqrt(pw * (1.0 - pw) / m.trials) + 1.0 / m.trials)
      << m.wrong_cycle << " of " << m.trials << " wrong, model " << pw;
}

TEST(MonteCarlo, ThreeDimensionalPyramid) {
  // The 5-element pyramid through the simulator and the front end: where resolved, the bearing
  // is the model's (3 standard errors), and no fix has a wrong cycle at 30 dB.
  Eigen::Matrix3Xd p(3, 5);
  p << 0.0223, -0.0223, -0.0223, 0.0223, 0.0,  //
      0.0223, 0.0223, -0.0223, -0.0223, 0.0,   //
      -0.0147, -0.0147, -0.0147, -0.0147, 0.0588;
  const ArrayGeometry pyramid(p);
  const TargetSpec target{60.0, 100.0, 30.0};
  const CandidateAnalyzer a(pyramid, lfm(20000, 24000), kC, {}, {});
  const MonteCarloRunner mc(pyramid, lfm(20000, 24000), kC, target.direction_array(),
                            settings_for(a, 150, usbl::design::FrontEndModel{}.decision_margin));
  const auto m = mc.run(30.0);
  EXPECT_EQ(m.wrong_cycle, 0);
  EXPECT_GE(m.correct, 148) << "30 dB resolves the pyramid's short baselines";
  EXPECT_NEAR(m.bearing_rms_deg, a.analyse(30.0, target).bearing_std_noise_deg, 3.0 * m.bearing_rms_se_deg);
}

TEST(MonteCarlo, ErrorSourceBudgetAgreesWithTheRealChain) {
  // Eq. 31's sources drawn 150 times (2 pings each): true element positions off by 1 mm per
  // coordinate, 0.03 rad channel phase errors, 3 m/s sound-speed and 20 us turnaround errors
  // that the front end does not know. At 35 dB the budget, not the noise, dominates. The rms
  // over 150 independent draws has a relative standard error of about 1/sqrt(2 x 150) = 6 % for
  // the range (one number per draw) and less for the 2-D direction; tolerance 3 of those.
  usbl::design::ErrorSources e;
  e.element_position_sigma_m = 0.001;
  e.phase_sigma_rad = 0.03;
  e.sound_speed_sigma_mps = 3.0;
  e.time_sigma_s = 2e-5;
  const CandidateAnalyzer a(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, e, {});
  const TargetSpec direction{30.0, 100.0, 30.0};
  const double range_m = 40.0, scale = range_m / direction.slant_range_m();
  const TargetSpec target{direction.horizontal_m * scale, direction.depth_m * scale, direction.azimuth_deg};
  auto s = settings_for(a, 300, 13.815510557964274);
  s.range_m = range_m;
  s.with_error_sources = true;
  s.errors = e;
  s.realisations = 150;
  const MonteCarloRunner mc(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, target.direction_array(), s);
  const auto m = mc.run(35.0);
  const auto p = a.analyse(35.0, target);
  ASSERT_EQ(m.correct, 300);
  ASSERT_GT(p.bearing_std_budget_deg, 3.0 * p.bearing_std_noise_deg) << "the sources dominate";
  const double tolerance = 3.0 / std::sqrt(2.0 * 150.0);
  EXPECT_NEAR(m.bearing_rms_deg / p.bearing_std_budget_deg, 1.0, tolerance);
  EXPECT_NEAR(m.horizontal_rms_m / p.horizontal_std_m, 1.0, tolerance);
  EXPECT_NEAR(m.vertical_rms_m / p.vertical_std_m, 1.0, tolerance);
  EXPECT_NEAR(m.range_rms_m / p.range_std_m, 1.0, tolerance);
}

TEST(MonteCarlo, BadConfiguration) {
  const CandidateAnalyzer a(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, {});
  auto s = settings_for(a, 10, 13.8);
  const Eigen::Vector3d down(0, 0, -1);
  EXPECT_THROW(MonteCarloRunner(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, Eigen::Vector3d(0, 0, 1), s),
               std::invalid_argument);
  EXPECT_THROW(MonteCarloRunner(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, Eigen::Vector3d(0, 0, -2), s),
               std::invalid_argument);
  auto zero = s;
  zero.trials = 0;
  EXPECT_THROW(MonteCarloRunner(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, down, zero), std::invalid_argument);
  auto slow = s;
  slow.sample_rate_hz = 40000.0;
  EXPECT_THROW(MonteCarloRunner(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, down, slow), std::invalid_argument);
  auto no_draws = s;
  no_draws.with_error_sources = true;
  no_draws.realisations = 0;
  EXPECT_THROW(MonteCarloRunner(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, down, no_draws),
               std::invalid_argument);
  auto negative = s;
  negative.errors.time_sigma_s = -1.0;
  EXPECT_THROW(MonteCarloRunner(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, down, negative),
               std::invalid_argument);
  auto no_threshold = s;
  no_threshold.wrong_cycle_cosine = 0.0;
  EXPECT_THROW(MonteCarloRunner(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, down, no_threshold),
               std::invalid_argument);
}

}  // namespace
