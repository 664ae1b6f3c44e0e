// Any mounting: the three estimators recover the misalignment on top of a nominal mounting
// from fixes in that mounting's array frame, and Wahba's closed form leaves out the least
// squares' outliers.
#include <usbl/calibration/calibration_run.hpp>
#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/paper_method.hpp>
#include <usbl/calibration/synthetic.hpp>
#include <usbl/calibration/wahba.hpp>
#include <usbl/core/units.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace usbl::calibration {
namespace {

using core::deg_to_rad;
using core::rad_to_deg;
using positioning::InstallationAngles;

ObservationSet observations_of(const SyntheticData& data) {
  const positioning::Navigation navigation(data.navigation);
  auto built = build_observations(data.config, navigation, data.fixes);
  EXPECT_EQ(built.status, ObservationStatus::ok) << built.message;
  return built.set;
}

SyntheticScenarioConfig mounted(const char* preset, std::size_t pings) {
  SyntheticScenarioConfig c;
  c.pings = pings;
  c.true_angles = {deg_to_rad(2.0), deg_to_rad(-1.3), deg_to_rad(0.7)};
  c.mounting.preset = preset;
  c.mounting.nominal = *positioning::mounting_preset(preset);
  return c;
}

SyntheticScenarioConfig noise_free(SyntheticScenarioConfig c) {
  c.direction_cosine_sigma = 0.0;
  c.slant_range_sigma_m = 0.0;
  c.rtk_horizontal_sigma_m = 0.0;
  c.rtk_vertical_sigma_m = 0.0;
  c.rtk_ppm = 0.0;
  return c;
}

double axis(const InstallationAngles& a, int k) {
  return k == 0 ? a.heading_rad : k == 1 ? a.pitch_rad : a.roll_rad;
}

// The generator's outlier flag of each observation (its flags are per fix, and fixes without
// a position are not observations).
std::vector<bool> outlier_of_observations(const SyntheticData& data, const ObservationSet& set) {
  std::map<std::pair<int, std::string>, bool> by_fix;
  for (std::size_t i = 0; i < data.fixes.size() && i < data.outlier.size(); ++i) {
    by_fix[{data.fixes[i].ping, data.fixes[i].transponder}] = data.outlier[i];
  }
  std::vector<bool> out;
  for (const auto& o : set.observations) out.push_back(by_fix.at({o.ping, set.transponder_ids[o.transponder_index]}));
  return out;
}

LeastSquaresConfig section_v_lsq() {
  LeastSquaresConfig config;
  config.noise.horizontal_position_sigma_m = 0.011;  // 10 mm + 1 ppm of ~1.05 km
  config.noise.vertical_position_sigma_m = 0.021;
  return config;
}

class EveryMounting : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryMounting, NoiseFreeFixesGiveTheMisalignmentExactly) {
  const auto scenario = noise_free(mounted(GetParam(), 300));
  const auto set = observations_of(SyntheticScenario(scenario).generate(1));
  ASSERT_GT(set.observations.size(), 200U) << "the transponders are on the array's side for much of the track";
  // Exact directions: floating point and the stopping rule only (as the standard mounting's
  // noise-free test), 1e-9 rad.
  constexpr double kTol = 1e-9;
  const auto wahba = WahbaEstimator(WahbaConfig{}).estimate(set);
  ASSERT_EQ(wahba.status, CalibrationStatus::ok) << wahba.message;
  const auto lsq = LeastSquaresEstimator(LeastSquaresConfig{}).estimate(set);
  ASSERT_EQ(lsq.status, CalibrationStatus::ok) << lsq.message;
  PaperMethodConfig paper_config;
  paper_config.roll_threshold_deg = paper_config.pitch_threshold_deg = paper_config.heading_threshold_deg = 1e-12;
  paper_config.max_iterations = 500;
  const auto paper = PaperMethod(paper_config).estimate(set);
  ASSERT_EQ(paper.status, CalibrationStatus::ok) << paper.message;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(axis(wahba.angles, k), axis(scenario.true_angles, k), kTol) << GetParam() << " wahba axis " << k;
    EXPECT_NEAR(axis(lsq.angles, k), axis(scenario.true_angles, k), kTol) << GetParam() << " lsq axis " << k;
    EXPECT_NEAR(axis(paper.angles, k), axis(scenario.true_angles, k), kTol) << GetParam() << " paper axis " << k;
  }
  EXPECT_LT(lsq.fixes_near_horizon, set.observations.size() / 4)
      << "the near-plane band is taken on the transponders' side of the plane, not the other";
}

TEST_P(EveryMounting, NoisyFixesGiveTheMisalignmentWithinItsSigma) {
  const auto scenario = mounted(GetParam(), 600);
  const auto set = observations_of(SyntheticScenario(scenario).generate(21));
  const auto lsq = LeastSquaresEstimator(section_v_lsq()).estimate(set);
  ASSERT_EQ(lsq.status, CalibrationStatus::ok) << lsq.message;
  EXPECT_NEAR(lsq.posterior_variance_factor, 1.0, 0.2) << GetParam() << ": the noise model holds in every mounting";
  for (int k = 0; k < 3; ++k) {
    // 5 sigma: a correct estimator fails with probability 6e-7 per angle; the seed is fixed.
    EXPECT_LT(std::abs(axis(lsq.angles, k) - axis(scenario.true_angles, k)), 5.0 * axis(lsq.angle_sigmas, k))
        << GetParam() << " axis " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, EveryMounting,
                         ::testing::Values("standard", "upside_down", "sideways_starboard", "sideways_port"));

TEST(Mounting, UpsideDownIsAsAccurateAsStandardOnTheSameTrack) {
  // Turned over about the bow axis, the array measures -cos_x and cos_y of the same lines of
  // sight with the same isotropic noise: the information, hence every sigma, is the same.
  const auto standard = observations_of(SyntheticScenario(mounted("standard", 600)).generate(4));
  const auto upside_down = observations_of(SyntheticScenario(mounted("upside_down", 600)).generate(4));
  ASSERT_EQ(standard.observations.size(), upside_down.observations.size());
  const auto a = LeastSquaresEstimator(section_v_lsq()).estimate(standard);
  const auto b = LeastSquaresEstimator(section_v_lsq()).estimate(upside_down);
  ASSERT_EQ(a.status, CalibrationStatus::ok) << a.message;
  ASSERT_EQ(b.status, CalibrationStatus::ok) << b.message;
  for (int k = 0; k < 3; ++k) {
    // The sigmas scale with the posterior variance factor, whose scatter over ~1200 fixes is
    // sqrt(2 / 3600) = 2.4 %: 10 % is four of its sigmas.
    EXPECT_NEAR(axis(b.angle_sigmas, k) / axis(a.angle_sigmas, k), 1.0, 0.10) << "axis " << k;
  }
}

TEST(Mounting, ExplicitHalfSpaceOverridesTheImpliedOne) {
  // A standard mounting with the targets declared above the array: every fix is placed on the
  // far side, the band test sees none on the transponders' side, and the least squares says so.
  auto scenario = noise_free(mounted("standard", 100));
  auto data = SyntheticScenario(scenario).generate(2);
  data.config.installation.mounting.half_space = positioning::TargetHalfSpace::positive_z;
  const auto set = observations_of(data);
  const auto lsq = LeastSquaresEstimator(LeastSquaresConfig{}).estimate(set);
  EXPECT_EQ(lsq.status, CalibrationStatus::too_few_fixes);
  EXPECT_NE(lsq.message.find("off the array plane on the transponders' side"), std::string::npos) << lsq.message;
}

TEST(WahbaRobust, WrongCycleFixesNoLongerPullTheClosedForm) {
  auto scenario = mounted("standard", 600);
  scenario.outlier_fraction = 0.15;
  const auto data = SyntheticScenario(scenario).generate(7);
  const auto set = observations_of(data);
  const auto replaced = outlier_of_observations(data, set);
  WahbaConfig plain;
  plain.rejection_threshold = 0.0;
  const auto pulled = WahbaEstimator(plain).estimate(set);
  const LeastSquaresConfig lsq_config = section_v_lsq();
  const auto lsq = LeastSquaresEstimator(lsq_config).estimate(set);
  const auto robust = wahba_on_least_squares_inliers(set, WahbaConfig{}, lsq_config, &lsq);
  ASSERT_EQ(pulled.status, CalibrationStatus::ok) << pulled.message;
  ASSERT_EQ(lsq.status, CalibrationStatus::ok) << lsq.message;
  ASSERT_EQ(robust.status, CalibrationStatus::ok) << robust.message;
  EXPECT_EQ(robust.rejection, WahbaRejection::least_squares_inliers);
  const auto sigma = angle_sigmas_at(set, scenario.true_angles, lsq_config.noise);
  ASSERT_TRUE(sigma);
  double worst_pulled_deg = 0.0;
  for (int k = 0; k < 3; ++k) {
    worst_pulled_deg =
        std::max(worst_pulled_deg, rad_to_deg(std::abs(axis(pulled.angles, k) - axis(scenario.true_angles, k))));
    // The closed form weighs every kept fix alike, so its scatter exceeds the weighted least
    // squares' bound (the sigma at the truth); 10 bound-sigmas leaves room for that and the
    // outliers' tail of small multipath errors that stay inside the threshold, and is still
    // far below what one kept wrong cycle per hundred fixes would pull.
    EXPECT_LT(std::abs(axis(robust.angles, k) - axis(scenario.true_angles, k)), 10.0 * axis(*sigma, k))
        << "axis " << k << ": error " << rad_to_deg(axis(robust.angles, k) - axis(scenario.true_angles, k))
        << " deg, bound sigma " << rad_to_deg(axis(*sigma, k)) << " deg";
  }
  EXPECT_GT(worst_pulled_deg, 0.05) << "without rejection the 15 % outliers pull it by tenths of a degree";
  // The closed form keeps exactly the least squares' inliers: no outlier the least squares
  // rejected, and no good fix dropped by a rejection of its own.
  ASSERT_EQ(robust.inlier.size(), set.observations.size());
  std::size_t differ = 0, outliers_kept = 0, outliers = 0;
  for (std::size_t i = 0; i < set.observations.size(); ++i) {
    differ += robust.inlier[i] != lsq.inlier[i] ? 1U : 0U;
    outliers += replaced[i] ? 1U : 0U;
    outliers_kept += replaced[i] && robust.inlier[i] ? 1U : 0U;
  }
  EXPECT_EQ(differ, 0U) << "the closed form's fixes are the least squares' inliers";
  EXPECT_EQ(robust.fixes_used, lsq.fixes_used);
  // A wrong cycle is lambda / d = 0.2 in cosine and a multipath reply 0.5-10 m long in range,
  // hundreds of sigmas of the 2e-4 / 2 mm noise; only a multipath direction error that happens
  // to be small together with a short extra path can pass, a few per cent at most.
  EXPECT_LE(outliers_kept, outliers / 20) << outliers_kept << " of " << outliers << " replaced fixes kept";
}

TEST(WahbaRobust, WithoutALeastSquaresResultItRunsTheLeastSquaresRejection) {
  auto scenario = mounted("upside_down", 300);
  scenario.outlier_fraction = 0.15;
  const auto set = observations_of(SyntheticScenario(scenario).generate(11));
  const LeastSquaresConfig lsq_config = section_v_lsq();
  const auto lsq = LeastSquaresEstimator(lsq_config).estimate(set);
  const auto given = wahba_on_least_squares_inliers(set, WahbaConfig{}, lsq_config, &lsq);
  const auto alone = wahba_on_least_squares_inliers(set, WahbaConfig{}, lsq_config);
  ASSERT_EQ(alone.status, CalibrationStatus::ok) << alone.message;
  EXPECT_EQ(alone.rejection, WahbaRejection::least_squares_inliers);
  EXPECT_EQ(alone.inlier, given.inlier) << "the same rejection as the least squares run beside it";
  EXPECT_EQ(alone.angles.heading_rad, given.angles.heading_rad);
  const auto own = WahbaEstimator(WahbaConfig{}).estimate(set);
  EXPECT_EQ(own.rejection, WahbaRejection::own_loop);
}

TEST(WahbaRobust, InlierFlagsOfTheWrongSizeAreRefused) {
  const auto set = observations_of(SyntheticScenario(mounted("standard", 50)).generate(3));
  try {
    (void)WahbaEstimator(WahbaConfig{}).estimate(set, std::vector<bool>(3, true));
    FAIL() << "three flags for " << set.observations.size() << " observations were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("3 flags"), std::string::npos) << e.what();
  }
  const auto none = WahbaEstimator(WahbaConfig{}).estimate(set, std::vector<bool>(set.observations.size(), false));
  EXPECT_EQ(none.status, CalibrationStatus::too_few_fixes) << none.message;
}

TEST(WahbaRobust, BadSettingsAreRejectedWithTheValue) {
  WahbaConfig config;
  config.rejection_threshold = -1.0;
  try {
    WahbaEstimator estimator(config);
    FAIL() << "a negative threshold was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
  config.rejection_threshold = 5.0;
  config.max_rejection_rounds = -2;
  EXPECT_THROW({ WahbaEstimator estimator(config); }, std::invalid_argument);
}

TEST(MethodAll, EveryMethodIsInTheRequestAndLsqStaysAtTheTop) {
  CalibrationOptionValues values;
  values.method = "all";
  const auto request = request_from_options(values);
  EXPECT_TRUE(request.all_methods);
  EXPECT_EQ(request.method, CalibrationMethod::lsq);
  values.method = "every";
  try {
    (void)request_from_options(values);
    FAIL() << "an unknown method was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("all"), std::string::npos) << "the message lists all: " << e.what();
  }
}

}  // namespace
}  // namespace usbl::calibration
