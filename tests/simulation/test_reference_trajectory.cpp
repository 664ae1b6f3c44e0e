// A moving reference sailed by the simulator: its truth rows solve the interrogation and the
// reply from its trajectory, its GNSS track is written beside system.yaml with the offset, and
// bad trajectory keys name their key.
#include "scenario_text.hpp"

#include <usbl/core/errors.hpp>
#include <usbl/io/config.hpp>
#include <usbl/simulation/outputs.hpp>
#include <usbl/simulation/reference_trajectory.hpp>
#include <usbl/simulation/simulator.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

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
