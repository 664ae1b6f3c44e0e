// A moving reference sailed by the simulator: its truth rows solve the interrogation and the
// reply from its trajectory, its GNSS track is written beside system.yaml with the offset, and
// bad trajectory keys name their key.
#include "scenario_text.hpp"

#include <usbl/core/errors.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/simulation/outputs.hpp>
#include <usbl/simulation/reference_trajectory.hpp>
#include <usbl/simulation/simulator.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>

using namespace usbl::simulation;
using usbl::simulation::test::kScenario;
using usbl::simulation::test::replace;

namespace {

const std::string kTrajectory =
    "    trajectory: {type: circle, centre_enu_m: [30, 20], radius_m: 15, speed_mps: 2.0, "
    "antenna_up_m: 1.0, offset_m: [0.5, 0, -40], gnss_sigma_m: 0.02, gnss_rate_hz: 10}\n";

std::string moving_scenario() {
  return replace(kScenario, "    position_enu_m: [40.0, 25.0, -50.0]\n", kTrajectory);
}

std::string scenario_error(const std::string& text) {
  try {
    (void)parse_scenario(text, "s.yaml");
  } catch (const usbl::core::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ReferenceTrajectory, TruthRepliesFromWhereTheReferenceWasAtItsReplyTime) {
  const ScenarioSimulator sim(parse_scenario(moving_scenario(), "s.yaml"));
  const ReferenceTrajectory* moving = sim.reference_trajectory(0);
  ASSERT_NE(moving, nullptr);
  EXPECT_EQ(sim.reference_trajectory(1), nullptr) << "T2 keeps its fixed position";
  const double c = sim.scenario().sound_speed_mps;
  for (const auto& row : sim.truth()) {
    if (row.transponder != "T1") continue;
    // The interrogation reaches the transducer where it is then, the reply leaves a turnaround
    // later from where it is then: both equations hold to the fixed points' 1e-14 s (1e-11 m).
    const Eigen::Vector3d a_tx = sim.point_local_m(-1, row.t_tx_s);
    EXPECT_NEAR(c * (row.t_interrogated_s - row.t_tx_s),
                (moving->transducer_local_m(row.t_interrogated_s) - a_tx).norm(), 1e-8);
    EXPECT_NEAR(row.t_reply_s, row.t_interrogated_s + 0.010, 1e-12);
    EXPECT_LT((row.p_local_m - moving->transducer_local_m(row.t_reply_s)).norm(), 1e-12);
    EXPECT_NEAR(c * (row.t_rx_s - row.t_reply_s), (sim.point_local_m(-1, row.t_rx_s) - row.p_local_m).norm(), 1e-8);
    // At 2 m/s the reference moves 2 cm per 10 ms: the reply point differs from the t_rx one.
    EXPECT_GT((row.p_local_m - moving->transducer_local_m(row.t_rx_s)).norm(), 0.02);
  }
}

TEST(ReferenceTrajectory, SimulationWritesTheTrackAndAConfigurationThatReadsIt) {
  const auto dir = std::filesystem::temp_directory_path() / ("usbl_test_reference_" + std::to_string(::getpid()));
  const ScenarioSimulator sim(parse_scenario(moving_scenario(), "s.yaml"));
  const auto files = write_simulation(sim, dir);
  ASSERT_TRUE(std::filesystem::exists(dir / "T1_track.csv"));
  const auto config = usbl::io::load_system_config(files.system);
  ASSERT_TRUE(config.transponders[0].track);
  EXPECT_FALSE(config.transponders[0].position_local_m);
  EXPECT_DOUBLE_EQ(config.transponders[0].track_offset_m.z(), -40.0);
  EXPECT_TRUE(config.transponders[1].position_local_m);
  const auto& track = *config.transponders[0].track;
  ASSERT_FALSE(track.sigma_m.empty());
  EXPECT_DOUBLE_EQ(track.sigma_m[0].x(), 0.02);
  EXPECT_GE(track.path.last_time_s(), sim.duration_s()) << "the track covers the whole recording";
  // The logged antenna carries 2 cm of white error per axis: over the records, within 5 sigma.
  const auto moving = sim.reference_trajectory(0);
  for (const auto& r : track.path.records()) {
    EXPECT_LT((r.origin_local_m - moving->antenna_pose_at(r.time_s).origin_local_m).cwiseAbs().maxCoeff(), 0.1);
  }
  std::filesystem::remove_all(dir);
}

// A reference sailing straight away from a stationary vessel, 2.0-2.2 m/s along the line of
// sight (2.8 m/s at 45 deg below the array), practically noise-free (1e-7 of full scale against
// 0.03 at 30 m: exact zeros would read as a dropout), so the front end's range is only as far
// from the truth as its own modelling leaves it.
const char* kRadialScenario = R"(name: radial
seed: 3
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3
installation:
  heading_deg: 0.0
  pitch_deg: 0.0
  roll_deg: 0.0
  lever_arm_m: [0.0, 0.0, -2.0]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}
    turnaround_s: 0.010
    trajectory: {type: waypoints, points_enu_m: [[20, 0], [120, 0]], speed_mps: 2.8, heading: along_track,
                 antenna_up_m: 1.0, offset_m: [0, 0, -22], gnss_sigma_m: 0.0, gnss_rate_hz: 10}
pings:
  first_s: 0.05
  interval_s: 0.2
  count: 12
track:
  type: stationary
  position_enu_m: [0.0, 0.0]
  heading_deg: 0.0
recording:
  sample_rate_hz: 48000
  sample_format: float32
  tail_s: 0.05
noise:
  rms_fs: 1.0e-7
  amplitude_at_1m_fs: 1.0
navigation:
  rate_hz: 20
)";

TEST(ReferenceTrajectory, FrontEndRangeOfAReferenceMovingRadiallyMatchesTheTruth) {
  const auto dir = std::filesystem::temp_directory_path() / ("usbl_test_radial_" + std::to_string(::getpid()));
  const ScenarioSimulator sim(parse_scenario(kRadialScenario, "s.yaml"));
  const auto files = write_simulation(sim, dir);
  const auto config = usbl::io::load_system_config(files.system);
  const auto navigation = usbl::io::read_navigation_csv(files.navigation_true);
  usbl::dsp::WavReader reader(files.recording);
  const auto fixes = usbl::frontend::process_recording(config, reader, &navigation);
  std::map<int, const TruthRow*> truth;
  for (const auto& row : sim.truth()) truth[row.ping] = &row;
  const double c_mps = sim.scenario().sound_speed_mps;
  // Noise-free, what is left is the sub-sample peak interpolation (< 0.5 us of t_rx, 0.4 mm
  // of range, CommittedSample) and the range rate's fit (exact for this straight track):
  // 0.5 mm. Without the reference's own Doppler in the recording, the front end's coupling
  // correction for the relative range rate is off by 17.5 ms x v / c, 1.2 cm of Eq. 10 at
  // 2 m/s; a return leg stepped by the relative range rate over the whole round trip is off
  // by v R / c, 4 cm at 30 m.
  constexpr double kRangeTolerance_m = 0.5e-3;
  // The direction is measured at the reply's energy centroid, 2.6 ms after its first sample,
  // when the reference is v x 2.6 ms further on (7 mm here, 5 of them along the line of sight); the fix
  // must be where the reply started (what the calibration predicts): 1 mm, a fifth of that.
  constexpr double kPositionTolerance_m = 1e-3;
  std::size_t compared = 0;
  for (const auto& fix : fixes) {
    ASSERT_EQ(fix.status, usbl::positioning::FixStatus::ok) << "ping " << fix.ping;
    const TruthRow& row = *truth.at(fix.ping);
    const double radial_mps = (1.0 - row.doppler_factor) * c_mps;  // opening speed
    ASSERT_TRUE(fix.slant_range_m && fix.p_array_m);
    EXPECT_GT(radial_mps, 1.9) << "the reference opens at about 2 m/s (truth.csv's Doppler includes its motion)";
    EXPECT_NEAR(*fix.slant_range_m, row.slant_range_m, kRangeTolerance_m)
        << "ping " << fix.ping << " at " << radial_mps << " m/s: Eq. 10 after the range-Doppler coupling";
    EXPECT_NEAR(fix.p_array_m->norm(), row.range_at_rx_m, kRangeTolerance_m)
        << "ping " << fix.ping << " at " << radial_mps << " m/s: the return leg from P(t_reply) to a(t_rx)";
    EXPECT_LT((*fix.p_array_m - row.p_array_m).norm(), kPositionTolerance_m)
        << "ping " << fix.ping << ": the fix is the reference where its reply started";
    ++compared;
  }
  EXPECT_EQ(compared, sim.truth().size());
  std::filesystem::remove_all(dir);
}

TEST(ReferenceTrajectory, BadKeysNameTheirKey) {
  const std::string both = replace(moving_scenario(), kTrajectory, kTrajectory + "    position_enu_m: [0, 0, -10]\n");
  EXPECT_NE(scenario_error(both).find("transponders[0].position_enu_m: give position_enu_m or trajectory"),
            std::string::npos)
      << scenario_error(both);
  const std::string rate = replace(moving_scenario(), "gnss_rate_hz: 10", "gnss_rate_hz: 0");
  EXPECT_NE(scenario_error(rate).find("transponders[0].trajectory.gnss_rate_hz"), std::string::npos)
      << scenario_error(rate);
  const std::string radius = replace(moving_scenario(), "radius_m: 15", "radius_m: -1");
  EXPECT_NE(scenario_error(radius).find("transponders[0].trajectory.radius_m"), std::string::npos)
      << scenario_error(radius);
  const std::string unknown = replace(moving_scenario(), "gnss_rate_hz: 10", "gnss_rte_hz: 10");
  // Unknown scenario keys are warnings with their line (docs/simulator.md).
  std::string warnings = scenario_error(unknown);
  if (warnings.empty()) {
    for (const auto& w : parse_scenario(unknown, "s.yaml").warnings) warnings += w;
  }
  EXPECT_NE(warnings.find("gnss_rte_hz"), std::string::npos) << warnings;
}

// The antithetic twin of a seed (docs/simulator.md, "antithetic"): every error draw negated, the
// rest identical, so that the mean of a run and its twin holds no first-order error. Checked
// on each stream: the recording's noise, the vessel's navigation and the reference's GNSS.
TEST(ReferenceTrajectory, TheAntitheticTwinNegatesEveryErrorAndNothingElse) {
  const std::string text = replace(moving_scenario(), "navigation:\n  rate_hz: 20\n",
                                   "navigation:\n  rate_hz: 20\n  rtk: {horizontal_m: 0.01, vertical_m: 0.02}\n"
                                   "  attitude_sigma_deg: {heading: 0.05, pitch: 0.02, roll: 0.02}\n");
  const ScenarioSimulator run(parse_scenario(text, "s.yaml"));
  const ScenarioSimulator twin(parse_scenario("antithetic: true\n" + text, "s.yaml"));
  ASSERT_FALSE(run.scenario().antithetic);
  ASSERT_TRUE(twin.scenario().antithetic);

  // Recording: noise + signal, and the twin -noise + signal; signal and noise are each 0.01
  // full scale or less, so 1e-12 is rounding only.
  std::vector<double> a, b, clean;
  run.render_block(0, a);
  twin.render_block(0, b);
  run.render_block(0, clean, false);
  ASSERT_EQ(a.size(), b.size());
  double noise_sum2 = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_NEAR(a[k] + b[k], 2.0 * clean[k], 1e-12) << "sample " << k;
    noise_sum2 += (a[k] - clean[k]) * (a[k] - clean[k]);
  }
  EXPECT_GT(noise_sum2, 0.0) << "the scenario has noise, or the check above cannot fail";

  // Navigation: position and attitude errors opposite, the truth the same.
  const auto truth = run.true_navigation_records();
  const auto nav_a = run.navigation_records();
  const auto nav_b = twin.navigation_records();
  ASSERT_EQ(nav_a.size(), nav_b.size());
  double position_error_sum2 = 0.0;
  for (std::size_t k = 0; k < nav_a.size(); ++k) {
    const Eigen::Vector3d ea = nav_a[k].origin_local_m - truth[k].origin_local_m;
    const Eigen::Vector3d eb = nav_b[k].origin_local_m - truth[k].origin_local_m;
    EXPECT_LT((ea + eb).norm(), 1e-12) << "record " << k;
    EXPECT_NEAR(std::remainder(nav_a[k].heading_deg - truth[k].heading_deg, 360.0),
                -std::remainder(nav_b[k].heading_deg - truth[k].heading_deg, 360.0), 1e-9);
    EXPECT_NEAR(nav_a[k].roll_deg + nav_b[k].roll_deg, 2.0 * truth[k].roll_deg, 1e-12);
    position_error_sum2 += ea.squaredNorm();
  }
  EXPECT_GT(position_error_sum2, 0.0);

  // The reference's GNSS log: antenna errors opposite about the same true antenna.
  const auto gnss_a = run.reference_trajectory(0)->gnss_records(1.0, run.scenario().antithetic);
  const auto gnss_b = twin.reference_trajectory(0)->gnss_records(1.0, twin.scenario().antithetic);
  ASSERT_EQ(gnss_a.size(), gnss_b.size());
  for (std::size_t k = 0; k < gnss_a.size(); ++k) {
    const Eigen::Vector3d antenna = run.reference_trajectory(0)->antenna_pose_at(gnss_a[k].time_s).origin_local_m;
    EXPECT_LT((gnss_a[k].antenna_local_m + gnss_b[k].antenna_local_m - 2.0 * antenna).norm(), 1e-12);
    EXPECT_GT((gnss_a[k].antenna_local_m - antenna).norm(), 0.0);
  }
  // The geometry is the seed's: same replies at the same times.
  ASSERT_EQ(run.truth().size(), twin.truth().size());
  for (std::size_t k = 0; k < run.truth().size(); ++k) EXPECT_EQ(run.truth()[k].t_rx_s, twin.truth()[k].t_rx_s);
}
