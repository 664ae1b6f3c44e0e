#include <usbl/design/study.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

usbl::design::DesignSpec small_spec() {
  const std::string text = R"(cross_spacings_m: [0.1, 0.3]
replies:
  - {type: lfm, f_start_hz: 10000, f_end_hz: 14000, duration_s: 0.004}
  - {type: lfm, f_start_hz: 18000, f_end_hz: 22000, duration_s: 0.004}
  - {type: lfm, f_start_hz: 26000, f_end_hz: 30000, duration_s: 0.004}
snr_db: {min: 10, max: 30, step: 5}
targets:
  - {horizontal_m: 100, depth_m: 100}
  - {horizontal_m: 300, depth_m: 100, azimuth_deg: 90}
monte_carlo: {enabled: false}
recommendation: {design_snr_db: 24, max_wrong_cycle_probability: 1e-3}
)";
  return usbl::design::parse_design(text, "small.yaml");
}

TEST(Study, RecommendsTheSmallestBearingErrorAmongCandidatesBelowTheLimit) {
  const auto result = usbl::design::DesignStudy(small_spec()).run();
  ASSERT_EQ(result.candidates.size(), 6u);
  ASSERT_TRUE(result.recommended.has_value()) << result.reason;
  const auto& best = result.candidates[*result.recommended];
  EXPECT_TRUE(best.eligible);
  EXPECT_LE(best.worst_wrong_cycle_at_design, 1e-3);
  for (const auto& c : result.candidates) {
    ASSERT_EQ(c.analytic.size(), 2u);
    EXPECT_EQ(c.analytic[0].size(), 5u);
    if (c.eligible) {
      EXPECT_GE(c.at_design_snr[0].bearing_std_budget_deg, best.at_design_snr[0].bearing_std_budget_deg)
          << c.array_name;
    }
  }
  // A higher carrier is finer but wraps more for the same 4 kHz envelope: at 24 dB the 26-30 kHz
  // band is not safe, 18-22 kHz is, and the longer baseline has the smaller bearing error.
  EXPECT_EQ(best.array_name, "cross_0.3m");
  EXPECT_EQ(best.reply_name, "lfm_18-22kHz");
  EXPECT_FALSE(result.candidates[5].eligible) << result.candidates[5].worst_wrong_cycle_at_design;
  EXPECT_TRUE(result.candidates[3].eligible) << result.candidates[3].worst_wrong_cycle_at_design;
  EXPECT_NE(result.reason.find(best.array_name), std::string::npos) << result.reason;
}

TEST(Study, NoRecommendationWhenNothingIsSafeEnough) {
  auto spec = small_spec();
  spec.recommendation.design_snr_db = 5.0;
  spec.recommendation.max_wrong_cycle_probability = 1e-12;
  const auto result = usbl::design::DesignStudy(spec).run();
  EXPECT_FALSE(result.recommended.has_value());
  EXPECT_NE(result.reason.find("no candidate"), std::string::npos) << result.reason;
}

TEST(Study, MonteCarloIsMappedToEveryTarget) {
  // The phase fit's cosine errors do not depend on range or direction, so the Monte Carlo run
  // at 40 m in the first target's direction, mapped to both targets (100 m and 300 m away), must match
  // the model there. 150 pings: the rms of n samples has relative standard error ~1/sqrt(2n)
  // = 6 %; the tolerance is 3 of those.
  auto spec = small_spec();
  spec.arrays.resize(1);
  spec.replies.resize(1);
  spec.monte_carlo.enabled = true;
  spec.monte_carlo.trials = 150;
  spec.monte_carlo.snr_db = {30.0};
  spec.monte_carlo.range_m = 40.0;
  const auto result = usbl::design::DesignStudy(spec).run();
  const auto& c = result.candidates.front();
  ASSERT_EQ(c.monte_carlo_at_target.size(), 2u);
  ASSERT_EQ(c.monte_carlo.front().correct, 150);
  const double tolerance = 3.0 / std::sqrt(2.0 * 150.0);
  for (std::size_t t = 0; t < 2; ++t) {
    const auto& mc = c.monte_carlo_at_target[t].front();
    const auto& model = c.analytic_at_mc_snr_by_target[t].front();
    EXPECT_NEAR(mc.horizontal_rms_m / model.horizontal_std_noise_m, 1.0, tolerance) << "target " << t;
    EXPECT_NEAR(mc.vertical_rms_m / model.vertical_std_noise_m, 1.0, tolerance) << "target " << t;
  }
}

TEST(Study, MonteCarloOverrulesTheModelBelowTheEnvelopeThreshold) {
  // At 10 dB the model trusts the 10-40 kHz sweep on the 0.3 m cross (~1e-4), but the real chain
  // has sidelobe jumps of the envelope (docs/geometry.md): the Monte Carlo at the design SNR
  // must take the candidate out of the running.
  const std::string text = R"(cross_spacings_m: [0.3]
replies:
  - {type: lfm, f_start_hz: 10000, f_end_hz: 40000, duration_s: 0.004}
snr_db: [10]
targets:
  - {horizontal_m: 100, depth_m: 100, azimuth_deg: 30}
monte_carlo: {trials: 150, snr_db: [10], range_m: 40}
recommendation: {design_snr_db: 10, max_wrong_cycle_probability: 1e-3}
)";
  const auto result = usbl::design::DesignStudy(usbl::design::parse_design(text, "t.yaml")).run();
  const auto& c = result.candidates.front();
  EXPECT_LE(c.worst_wrong_cycle_at_design, 1e-3) << "the model alone would accept it";
  EXPECT_GT(c.monte_carlo_best.front().wrong_cycle, 5) << "the chain does not";
  EXPECT_TRUE(c.monte_carlo_contradicts);
  EXPECT_FALSE(c.eligible);
  EXPECT_FALSE(result.recommended.has_value()) << result.reason;
  EXPECT_NE(result.reason.find("Monte Carlo"), std::string::npos) << result.reason;
}

TEST(Study, BadSpecIsRejected) {
  auto spec = small_spec();
  spec.targets.clear();
  EXPECT_THROW(usbl::design::DesignStudy{spec}, std::invalid_argument);
  spec = small_spec();
  spec.recommendation.max_wrong_cycle_probability = 0.0;
  EXPECT_THROW(usbl::design::DesignStudy{spec}, std::invalid_argument);
}

}  // namespace
