// Variance components of the least-squares calibration: the noise of each observation group
// recovered from the residuals when the priors are wrong, sigmas that are honest without
// tuning, groups held (zero prior, too little redundancy) and floored (noise-free data), and
// the bad settings.
#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/synthetic.hpp>
#include <usbl/calibration/variance_components.hpp>
#include <usbl/positioning/navigation.hpp>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

namespace usbl::calibration {
namespace {

// Section V geometry, shortened; noise 0.5x the priors below in the navigation, 2x in the
// direction (the priors are LeastSquaresConfig's defaults: cos 2e-4, range 0.01, RTK 0.01 / 0.02).
SyntheticScenarioConfig scenario(std::size_t pings = 600) {
  SyntheticScenarioConfig c;
  c.pings = pings;
  c.direction_cosine_sigma = 1e-4;
  c.slant_range_sigma_m = 0.005;
  c.rtk_horizontal_sigma_m = 0.005;
  c.rtk_vertical_sigma_m = 0.010;
  c.rtk_ppm = 0.0;
  return c;
}

ObservationSet observations_of(const SyntheticData& data) {
  const positioning::Navigation navigation(data.navigation);
  auto built = build_observations(data.config, navigation, data.fixes);
  EXPECT_EQ(built.status, ObservationStatus::ok) << built.message;
  return built.set;
}

LeastSquaresResult estimate(const ObservationSet& set, bool estimate_noise, const NoiseModel& prior = {}) {
  LeastSquaresConfig config;
  config.noise = prior;
  config.variance_components.enabled = estimate_noise;
  return LeastSquaresEstimator(config).estimate(set);
}

TEST(VarianceComponents, RecoversEachGroupsNoiseFromWrongPriors) {
  const auto c = scenario();
  const auto set = observations_of(SyntheticScenario(c).generate(17));
  const auto result = estimate(set, true);
  ASSERT_EQ(result.status, CalibrationStatus::ok) << result.message;
  ASSERT_EQ(result.noise_groups.size(), kNoiseGroups);
  EXPECT_TRUE(result.variance_components_converged);
  // The Newton step settles in a few re-solves; Foerstner's plain q / r took over 30 here.
  EXPECT_LE(result.variance_component_iterations, 6);
  const double simulated[kNoiseGroups] = {c.direction_cosine_sigma, c.slant_range_sigma_m, c.rtk_horizontal_sigma_m,
                                          c.rtk_vertical_sigma_m};
  double redundancy_sum = 0.0;
  for (const auto& g : result.noise_groups) {
    const auto k = static_cast<std::size_t>(g.group);
    redundancy_sum += g.redundancy;
    ASSERT_EQ(g.status, NoiseGroupStatus::estimated) << to_string(g.group);
    // A variance from r degrees of freedom: r s^2 / sigma^2 ~ chi^2(r), so s / sigma has a
    // relative sd of at least 1 / sqrt(2 r); groups that share fixes are less certain, which
    // the Helmert matrix's sd says. 4.5 sd: a false alarm about once in 1e5 per group.
    const double chi_square_sd = 1.0 / std::sqrt(2.0 * g.redundancy);
    EXPECT_GE(g.estimated_sigma_sd / g.estimated_sigma, 0.9 * chi_square_sd)
        << to_string(g.group) << ": the estimate cannot be surer than its own chi-square";
    if (g.group == NoiseGroup::range) continue;  // under the vertical RTK noise: its sd is ~20 %
    EXPECT_NEAR(g.estimated_sigma / simulated[k], 1.0, 4.5 * g.estimated_sigma_sd / g.estimated_sigma)
        << to_string(g.group) << ": estimated " << g.estimated_sigma << " against the simulated " << simulated[k]
        << " (prior " << g.prior_sigma << ", redundancy " << g.redundancy << ")";
  }
  // The groups' redundancy numbers add up to the degrees of freedom 3 n - u.
  EXPECT_NEAR(redundancy_sum, 3.0 * static_cast<double>(result.fixes_used) - 3.0, 1e-6 * redundancy_sum);
  // The final weights use the estimate: the residuals then match them (s0^2 = 1).
  EXPECT_NEAR(result.posterior_variance_factor, 1.0, 1e-2);
  EXPECT_NEAR(result.estimated_noise.direction_cosine_scale * result.estimated_noise.direction_cosine_sigma,
              result.noise_groups[0].estimated_sigma, 1e-12);
}

// The sum of (error / sigma)^2 over 8 runs x 3 angles is chi^2(24) when the sigmas are honest:
// within its 0.05 % and 99.95 % points, 7.0 and 51.2. With the direction prior 10x the noise
// and no estimation the sigmas are padded and the sum falls far below 7 (the test can fail).
TEST(VarianceComponents, SigmasHonestWithoutTuning) {
  const auto c = scenario(500);
  NoiseModel padded;
  padded.direction_cosine_sigma = 1e-3;  // 10x the simulated noise
  double sum_estimated = 0.0, sum_padded = 0.0;
  for (std::uint64_t seed = 100; seed < 108; ++seed) {
    const auto set = observations_of(SyntheticScenario(c).generate(seed));
    const auto with = estimate(set, true, padded);
    const auto without = estimate(set, false, padded);
    ASSERT_EQ(with.status, CalibrationStatus::ok) << with.message;
    const double e[3] = {with.angles.heading_rad - c.true_angles.heading_rad,
                         with.angles.pitch_rad - c.true_angles.pitch_rad,
                         with.angles.roll_rad - c.true_angles.roll_rad};
    const double s[3] = {with.angle_sigmas.heading_rad, with.angle_sigmas.pitch_rad, with.angle_sigmas.roll_rad};
    const double e0[3] = {without.angles.heading_rad - c.true_angles.heading_rad,
                          without.angles.pitch_rad - c.true_angles.pitch_rad,
                          without.angles.roll_rad - c.true_angles.roll_rad};
    const double s0[3] = {without.angle_sigmas.heading_rad, without.angle_sigmas.pitch_rad,
                          without.angle_sigmas.roll_rad};
    for (int a = 0; a < 3; ++a) {
      sum_estimated += (e[a] / s[a]) * (e[a] / s[a]);
      sum_padded += (e0[a] / s0[a]) * (e0[a] / s0[a]);
    }
  }
  EXPECT_GT(sum_estimated, 7.0) << "sigmas padded with the noise estimated";
  EXPECT_LT(sum_estimated, 51.2) << "sigmas optimistic with the noise estimated";
  EXPECT_LT(sum_padded, 7.0) << "without the estimate the 10x direction prior should pad the sigmas";
}

// The two transponders of a ping between the same two navigation records (a receiver's 20 Hz)
// share the vessel's error; their ranges, nearly along one line of sight, differ by their own
// noise alone. Fitted jointly the range noise (5 mm) is then determined under 40 mm of vertical
// RTK noise; with each fix's own record (the errors independent) it is not.
TEST(VarianceComponents, SharedNavigationRecordsDetermineTheRangeNoise) {
  auto c = scenario(600);
  c.rtk_horizontal_sigma_m = 0.020;
  c.rtk_vertical_sigma_m = 0.040;
  LeastSquaresConfig config;
  config.navigation_errors = NavigationErrors::per_record;
  const auto independent = LeastSquaresEstimator(config).estimate(observations_of(SyntheticScenario(c).generate(41)));
  c.navigation_record_interval_s = 0.05;
  const auto shared = LeastSquaresEstimator(config).estimate(observations_of(SyntheticScenario(c).generate(41)));
  ASSERT_EQ(independent.status, CalibrationStatus::ok) << independent.message;
  ASSERT_EQ(shared.status, CalibrationStatus::ok) << shared.message;
  ASSERT_EQ(shared.noise_groups.size(), kNoiseGroups);
  const auto& range_independent = independent.noise_groups[1];
  const auto& range_shared = shared.noise_groups[1];
  const double sd_independent = range_independent.estimated_sigma_sd / range_independent.estimated_sigma;
  const double sd_shared = range_shared.estimated_sigma_sd / range_shared.estimated_sigma;
  // Independent: the range's redundancy is a few % of the range residuals' (its share of their
  // variance); shared: about one per ping, from the difference of the two ranges.
  EXPECT_GT(range_shared.redundancy, 0.5 * static_cast<double>(c.pings)) << "redundancy of the range noise";
  EXPECT_LT(range_independent.redundancy, 0.2 * static_cast<double>(c.pings)) << "redundancy of the range noise";
  EXPECT_LT(sd_shared, 0.3 * sd_independent) << "the shared error should determine the range noise far better";
  // sd of a sigma from r degrees of freedom: at least 1 / sqrt(2 r).
  EXPECT_GE(sd_shared, 0.9 / std::sqrt(2.0 * range_shared.redundancy));
  EXPECT_NEAR(range_shared.estimated_sigma / c.slant_range_sigma_m, 1.0, 4.5 * sd_shared)
      << "range noise estimated " << range_shared.estimated_sigma << " m against the simulated 0.005";
  const double simulated[kNoiseGroups] = {c.direction_cosine_sigma, c.slant_range_sigma_m, c.rtk_horizontal_sigma_m,
                                          c.rtk_vertical_sigma_m};
  double redundancy_sum = 0.0;
  for (const auto& g : shared.noise_groups) {
    redundancy_sum += g.redundancy;
    EXPECT_NEAR(g.estimated_sigma / simulated[static_cast<std::size_t>(g.group)], 1.0,
                4.5 * g.estimated_sigma_sd / g.estimated_sigma)
        << to_string(g.group);
  }
  // With the cross blocks the redundancy numbers still add up to 3 n - u.
  EXPECT_NEAR(redundancy_sum, 3.0 * static_cast<double>(shared.fixes_used) - 3.0, 1e-6 * redundancy_sum);
}

// A cluster whose cross blocks are zero is two fixes added one by one.
TEST(VarianceComponents, ClusterWithoutCrossTermsIsTheFixesAlone) {
  const Eigen::Vector3d r1(1e-4, -2e-4, 0.01), r2(-3e-4, 1e-4, -0.02);
  Eigen::MatrixXd J1(3, 2), J2(3, 2);
  J1 << 1.0, 0.2, -0.3, 1.0, 0.1, 0.05;
  J2 << 0.8, -0.4, 0.2, 0.9, -0.1, 0.3;
  const auto parts_of = [](double s) {
    std::array<Eigen::Matrix3d, kNoiseGroups> p;
    p[0] = Eigen::Vector3d(4e-8, 4e-8, 0.0).asDiagonal();
    p[1] = Eigen::Vector3d(0.0, 0.0, 2.5e-5).asDiagonal();
    p[2] = s * Eigen::Matrix3d::Identity() * 1e-8;
    p[3] = Eigen::Matrix3d::Zero();
    p[3](2, 2) = s * 1e-4;
    return p;
  };
  VarianceComponentSums alone(2), together(2);
  alone.add(r1, J1, parts_of(1.0));
  alone.add(r2, J2, parts_of(2.0));
  std::array<Eigen::MatrixXd, kNoiseGroups> stacked;
  for (std::size_t g = 0; g < kNoiseGroups; ++g) {
    stacked[g] = Eigen::MatrixXd::Zero(6, 6);
    stacked[g].topLeftCorner<3, 3>() = parts_of(1.0)[g];
    stacked[g].bottomRightCorner<3, 3>() = parts_of(2.0)[g];
  }
  Eigen::VectorXd r(6);
  r << r1, r2;
  Eigen::MatrixXd J(6, 2);
  J << J1, J2;
  together.add_cluster(r, J, stacked);
  EXPECT_EQ(together.fixes(), 2U);
  for (std::size_t g = 0; g < kNoiseGroups; ++g) {
    EXPECT_NEAR(together.square_sums()[g], alone.square_sums()[g], 1e-9 * alone.square_sums()[g]) << g;
    EXPECT_NEAR(together.redundancies()[g], alone.redundancies()[g], 1e-9) << g;
    for (std::size_t h = 0; h < kNoiseGroups; ++h) {
      EXPECT_NEAR(together.helmert(g, h), alone.helmert(g, h), 1e-9 * (1.0 + std::abs(alone.helmert(g, h)))) << g << h;
    }
  }
}

TEST(VarianceComponents, ATrackedReferencesOwnErrorIsNotTakenByTheNavigationGroups) {
  const auto c = scenario();
  const auto data = SyntheticScenario(c).generate(23);
  auto set = observations_of(data);
  // Every transponder as if carried and logged: each fix predicts it at its surveyed position
  // plus a 2 cm GNSS error per axis, and carries that as the track's stated covariance.
  constexpr double kTrackSigma_m = 0.02;
  std::mt19937_64 rng(99);
  std::normal_distribution<double> gauss(0.0, kTrackSigma_m);
  for (std::size_t k = 0; k < set.transponder_moving.size(); ++k) set.transponder_moving[k] = true;
  std::size_t tracked = 0;
  for (auto& o : set.observations) {
    const auto& surveyed = data.config.transponders[o.transponder_index].position_local_m;
    if (!o.has_prediction || !surveyed) continue;
    o.reference_local_m = *surveyed + Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    o.reference_covariance_local = Eigen::Matrix3d::Identity() * (kTrackSigma_m * kTrackSigma_m);
    ++tracked;
  }
  ASSERT_GT(tracked, 100U);
  const auto result = estimate(set, true);
  ASSERT_EQ(result.status, CalibrationStatus::ok) << result.message;
  // The track's error is a known part of each fix's covariance: the navigation groups must
  // come out at the vessel's simulated noise, not at sqrt(0.005^2 + 0.02^2) = 4x it, and the
  // final weights (which add the track's term) must then match the residuals.
  for (const auto& g : result.noise_groups) {
    if (g.group != NoiseGroup::navigation_horizontal && g.group != NoiseGroup::navigation_vertical) continue;
    const double simulated =
        g.group == NoiseGroup::navigation_horizontal ? c.rtk_horizontal_sigma_m : c.rtk_vertical_sigma_m;
    EXPECT_NEAR(g.estimated_sigma / simulated, 1.0, 4.5 * g.estimated_sigma_sd / g.estimated_sigma)
        << to_string(g.group) << ": estimated " << g.estimated_sigma << " against the vessel's " << simulated
        << " beside the track's " << kTrackSigma_m;
  }
  // s0^2 from 3 n - u ~ 1800 degrees of freedom: sd sqrt(2 / 1800) = 0.033; 4.5 sd.
  EXPECT_NEAR(result.posterior_variance_factor, 1.0, 0.15) << "the track's error counted once";
}

TEST(VarianceComponents, HeldGroupsKeepTheirPrior) {
  const auto set = observations_of(SyntheticScenario(scenario(300)).generate(3));
  NoiseModel prior;
  prior.slant_range_sigma_m = 0.0;  // "noise-free ranges": nothing to scale
  const auto zero = estimate(set, true, prior);
  ASSERT_EQ(zero.status, CalibrationStatus::ok) << zero.message;
  EXPECT_EQ(zero.noise_groups[1].status, NoiseGroupStatus::prior_zero);
  EXPECT_EQ(zero.estimated_noise.slant_range_sigma_m, 0.0);
  EXPECT_EQ(zero.noise_groups[0].status, NoiseGroupStatus::estimated);

  // Every group below the redundancy asked for: the estimate is the one without the loop.
  LeastSquaresConfig config;
  config.variance_components.min_redundancy = 1e9;
  const auto held = LeastSquaresEstimator(config).estimate(set);
  const auto off = estimate(set, false);
  for (const auto& g : held.noise_groups) {
    EXPECT_EQ(g.status, NoiseGroupStatus::low_redundancy) << to_string(g.group);
    EXPECT_EQ(g.scale, 1.0) << to_string(g.group);
  }
  EXPECT_EQ(held.angles.heading_rad, off.angles.heading_rad);
  EXPECT_EQ(held.angle_sigmas.roll_rad, off.angle_sigmas.roll_rad);
  EXPECT_TRUE(off.noise_groups.empty());
}

TEST(VarianceComponents, NoiseFreeDataGoesToTheFloorAndKeepsTheTruth) {
  auto c = scenario(300);
  c.direction_cosine_sigma = 0.0;
  c.slant_range_sigma_m = 0.0;
  c.rtk_horizontal_sigma_m = 0.0;
  c.rtk_vertical_sigma_m = 0.0;
  const auto set = observations_of(SyntheticScenario(c).generate(5));
  const auto result = estimate(set, true);
  ASSERT_EQ(result.status, CalibrationStatus::ok) << result.message;
  for (const auto& g : result.noise_groups) {
    EXPECT_EQ(g.status, NoiseGroupStatus::at_floor) << to_string(g.group);
    EXPECT_NEAR(g.scale, VarianceComponentConfig{}.floor_fraction, 1e-12) << to_string(g.group);
  }
  // Noise-free fixes: the truth to rounding (1e-9 rad as in the other noise-free tests).
  EXPECT_NEAR(result.angles.heading_rad, c.true_angles.heading_rad, 1e-9);
  EXPECT_NEAR(result.angles.pitch_rad, c.true_angles.pitch_rad, 1e-9);
  EXPECT_NEAR(result.angles.roll_rad, c.true_angles.roll_rad, 1e-9);
}

TEST(VarianceComponents, BadSettingsThrowWithTheValue) {
  const auto throws_with = [](auto make, const char* text) {
    try {
      make();
      ADD_FAILURE() << "no exception for " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  const auto with = [](auto change) {
    return [change] {
      LeastSquaresConfig config;
      change(config.variance_components);
      (void)LeastSquaresEstimator(config);
    };
  };
  throws_with(with([](VarianceComponentConfig& v) { v.min_redundancy = 0.5; }), "min_redundancy");
  throws_with(with([](VarianceComponentConfig& v) { v.max_iterations = 0; }), "max_iterations");
  throws_with(with([](VarianceComponentConfig& v) { v.tolerance = 0.0; }), "tolerance");
  throws_with(with([](VarianceComponentConfig& v) { v.floor_fraction = 1.0; }), "floor_fraction");
  throws_with([] { (void)VarianceComponentSums(0); }, "n_params");
  throws_with(
      [] {
        SyntheticScenarioConfig c;
        c.navigation_record_interval_s = -0.05;
        (void)SyntheticScenario(c);
      },
      "navigation_record_interval_s");
  throws_with(
      [] {
        NoiseModel n;
        n.direction_cosine_scale = 0.0;
        n.validate();
      },
      "direction_cosine_scale");
}

}  // namespace
}  // namespace usbl::calibration
