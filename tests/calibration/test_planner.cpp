// The survey planner: predicted sigmas against a small Monte Carlo, unobservable and shallow
// patterns reported as such, bad plans refused, and `usbl plan` end to end.
#include "../apps/run_program.hpp"

#include <usbl/calibration/planner.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/plan_file.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

namespace usbl::calibration {
namespace {

namespace fs = std::filesystem;

io::SystemConfig planner_config(double depth_m = 30.0) {
  io::SystemConfig c;
  c.elements_array_m.resize(3, 4);
  c.elements_array_m << 0.15, 0.0, -0.15, 0.0, 0.0, 0.15, 0.0, -0.15, 0.0, 0.0, 0.0, 0.0;
  c.installation.lever_arm_vessel_m = Eigen::Vector3d(0.4, 1.2, -2.5);
  c.installation.angles = {core::deg_to_rad(1.0), core::deg_to_rad(-0.5), core::deg_to_rad(0.7)};
  io::TransponderConfig t1;
  t1.id = "T1";
  t1.reply.type = dsp::ReplyType::lfm;
  t1.reply.f_start_hz = 20000.0;
  t1.reply.f_end_hz = 24000.0;
  t1.reply.duration_s = 0.004;
  t1.position_local_m = Eigen::Vector3d(0.0, 0.0, -depth_m);
  io::TransponderConfig t2 = t1;
  t2.id = "T2";
  t2.reply.f_start_hz = 27000.0;
  t2.reply.f_end_hz = 31000.0;
  t2.position_local_m = Eigen::Vector3d(20.0, -10.0, -depth_m - 5.0);
  c.transponders = {t1, t2};
  return c;
}

io::PlanPattern crossing(double length_m) {
  io::PlanPattern p;
  p.name = "cross";
  p.type = io::PlanPatternType::crossing_lines;
  p.length_m = length_m;
  p.heading_deg = 30.0;
  p.passes = 2;
  p.speed_mps = 2.0;
  return p;
}

TEST(Planner, PredictedSigmasMatchASmallMonteCarloWithinChiSquareBounds) {
  io::PlanFile plan;
  plan.roll_motion_deg = 3.0;
  plan.pitch_motion_deg = 1.5;
  plan.patterns = {crossing(120.0)};
  const auto config = planner_config();
  const SurveyPlanner planner(config, plan);
  const auto predicted = planner.predict(plan.patterns[0]);
  ASSERT_EQ(predicted.status, CalibrationStatus::ok) << predicted.message;
  const auto track = pattern_track(plan.patterns[0], plan);
  const LeastSquaresEstimator estimator(planner_estimator_config(plan));
  constexpr int runs = 40;
  double sum_sq[3] = {0, 0, 0};
  const auto& truth = config.installation.angles;
  for (int r = 0; r < runs; ++r) {
    std::mt19937_64 rng(101 + r);
    const auto result = estimator.estimate(pattern_observations(config, plan, plan.patterns[0], track, &rng));
    ASSERT_EQ(result.status, CalibrationStatus::ok) << result.message;
    const double e[3] = {result.angles.heading_rad - truth.heading_rad, result.angles.pitch_rad - truth.pitch_rad,
                         result.angles.roll_rad - truth.roll_rad};
    for (int a = 0; a < 3; ++a) sum_sq[a] += e[a] * e[a];
  }
  const double sigma[3] = {predicted.angle_sigmas.heading_rad, predicted.angle_sigmas.pitch_rad,
                           predicted.angle_sigmas.roll_rad};
  // sum(e^2) / sigma^2 is chi-square with `runs` degrees of freedom when the prediction is the
  // estimator's true covariance (zero-mean errors); 0.05 % and 99.95 % quantiles for 40 dof,
  // from scipy: /usr/bin/python3 -c "from scipy.stats import chi2; print(chi2.ppf([5e-4, 0.9995], 40))".
  constexpr double lower = 16.906, upper = 76.095;
  for (int a = 0; a < 3; ++a) {
    const double chi2 = sum_sq[a] / (sigma[a] * sigma[a]);
    EXPECT_GT(chi2, lower) << "angle " << a << ": scatter far below the predicted sigma " << sigma[a];
    EXPECT_LT(chi2, upper) << "angle " << a << ": scatter far above the predicted sigma " << sigma[a];
  }
}

TEST(Planner, CircleAroundASingleTransponderIsReportedUnobservable) {
  // Heading on the tangent of a circle about the transponder: it stays at one bearing and one
  // depression in the vessel frame, so the rotation about that line of sight is not seen.
  io::PlanFile plan;
  io::PlanPattern circle;
  circle.name = "orbit";
  circle.type = io::PlanPatternType::circle;
  circle.radius_m = 40.0;
  circle.transponders = {"T1"};
  plan.patterns = {circle};
  const auto result = SurveyPlanner(planner_config(), plan).process();
  ASSERT_EQ(result.patterns.size(), 1U);
  const auto& p = result.patterns[0];
  EXPECT_NE(p.status, CalibrationStatus::ok) << "a constant line of sight cannot give three angles";
  EXPECT_FALSE(p.message.empty());
  EXPECT_FALSE(result.best.has_value());
  EXPECT_NE(survey_plan_table_text(result).find("not determined"), std::string::npos);
}

TEST(Planner, OneWayLineCannotSeparateTransponderPositionsFromTheLeverArm) {
  // One heading only: a shift of the transponders along the vessel's x axis and the lever
  // arm's x change every fix the same way.
  io::PlanFile plan;
  plan.estimate_transponder_positions = true;
  plan.estimate_horizontal_lever_arm = true;
  io::PlanPattern line;
  line.type = io::PlanPatternType::line;
  line.name = "one way";
  line.length_m = 200.0;
  plan.patterns = {line, crossing(200.0)};
  const auto result = SurveyPlanner(planner_config(), plan).process();
  EXPECT_EQ(result.patterns[0].status, CalibrationStatus::unobservable) << result.patterns[0].message;
  EXPECT_NE(result.patterns[0].message.find("lever arm x"), std::string::npos) << result.patterns[0].message;
  EXPECT_EQ(result.patterns[1].status, CalibrationStatus::ok)
      << "four headings separate them: " << result.patterns[1].message;
  EXPECT_GT(result.patterns[1].condition_number, 1.0);
  EXPECT_EQ(result.best, std::optional<std::size_t>(1));
}

TEST(Planner, LongLinesInShallowWaterLoseFixesNearTheArrayPlaneAndSaySo) {
  io::PlanFile plan;
  plan.patterns = {crossing(1200.0)};
  const auto p = SurveyPlanner(planner_config(10.0), plan).process().patterns[0];
  // 10 m down and up to 600 m away: beyond 10 / tan(2 deg) = 290 m the fixes are within the
  // estimator's near-plane band (sqrt(6 x 2e-4) = 2 deg), beyond 570 m within 1 deg (lost).
  EXPECT_GT(p.fixes_near_plane, 0U);
  EXPECT_GT(p.fixes_above_plane, 0U);
  ASSERT_FALSE(p.warnings.empty());
  EXPECT_NE(p.warnings[0].find("too shallow"), std::string::npos) << p.warnings[0];
}

TEST(Planner, RefractionWarningNamesTheFarthestFixAndADistanceToKeepWithin) {
  auto config = planner_config(50.0);
  ocean::SoundVelocityConfig sv;
  sv.array_depth_m = 2.5;
  sv.profile = ocean::SoundSpeedProfile({{0.0, 1500.0}, {20.0, 1499.6}, {45.0, 1499.0}, {300.0, 1498.5}});
  config.sound_velocity = sv;
  io::PlanFile plan;
  plan.patterns = {crossing(400.0)};
  const auto p = SurveyPlanner(config, plan).process().patterns[0];
  ASSERT_TRUE(p.refraction.has_value());
  // Speed falling with depth bends the rays down: they arrive steeper than the chord.
  EXPECT_GT(p.refraction->bending_rad, p.refraction->direction_noise_rad);
  ASSERT_TRUE(p.refraction->max_horizontal_within_noise_m.has_value());
  EXPECT_LT(*p.refraction->max_horizontal_within_noise_m, p.refraction->horizontal_m);
  ASSERT_FALSE(p.warnings.empty());
  EXPECT_NE(p.warnings.back().find("keep within"), std::string::npos) << p.warnings.back();
}

TEST(Planner, BadPlansAreRefusedNamingTheProblem) {
  io::PlanFile plan;
  EXPECT_THROW((void)SurveyPlanner(planner_config(), plan), std::invalid_argument);
  auto pattern = crossing(100.0);
  pattern.transponders = {"T9"};
  plan.patterns = {pattern};
  try {
    (void)SurveyPlanner(planner_config(), plan);
    FAIL() << "an unknown transponder must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'T9'"), std::string::npos) << e.what();
  }
  plan.patterns = {crossing(100.0)};
  plan.direction_cosine_sigma = -1.0;
  EXPECT_THROW((void)SurveyPlanner(planner_config(), plan), std::invalid_argument);
}

TEST(PlanCli, ComparesThePatternsAndWritesTableJsonAndPlot) {
  const fs::path dir = fs::temp_directory_path() / ("usbl_plan_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto config = planner_config();
  config.pings.interval_s = 1.0;
  io::write_system_config(dir / "system.yaml", config);
  std::ofstream(dir / "plan.yaml") << "patterns:\n"
                                      "  - {name: line, type: line, length_m: 100, passes: 2}\n"
                                      "  - {name: star, type: star, length_m: 100, legs: 3}\n";
  const auto r = test::run_usbl("plan --config " + (dir / "system.yaml").string() + " --track " +
                                (dir / "plan.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.out.find("star"), std::string::npos) << r.out;
  const auto doc = nlohmann::json::parse(test::read_file(dir / "out" / "plan.json"));
  ASSERT_EQ(doc["patterns"].size(), 2U);
  EXPECT_GT(doc["patterns"][1]["sigma_deg"]["heading"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(dir / "out" / "plan.csv"));
  std::ofstream(dir / "bad.yaml") << "patterns:\n  - {type: lines}\n";
  const auto bad =
      test::run_usbl("plan --config " + (dir / "system.yaml").string() + " --track " + (dir / "bad.yaml").string());
  EXPECT_EQ(bad.exit_status, 1);
  EXPECT_NE(bad.err.find("bad.yaml:2: patterns[0].type"), std::string::npos) << bad.err;
  if (std::getenv("USBL_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir);
}

}  // namespace
}  // namespace usbl::calibration
