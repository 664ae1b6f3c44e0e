#include <usbl/core/precision.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/io/reference_track.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/simulation/outputs.hpp>

#include <usbl/core/json.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/sound_profile_file.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

namespace usbl::simulation {

namespace {

core::Json json_vector(const Eigen::Vector3d& v) {
  using core::json_fixed;
  using core::length_decimals;
  return core::Json::array(
      {json_fixed(v.x(), length_decimals), json_fixed(v.y(), length_decimals), json_fixed(v.z(), length_decimals)});
}

core::Json truth_json(const ScenarioSimulator& simulator, const SimulationFiles& files) {
  using core::json_fixed;
  using core::json_number;
  using core::rad_to_deg;
  // Physical precision (core/precision.hpp); gains and absorptions to 10 significant digits.
  const auto deg = [](double rad) { return json_fixed(rad_to_deg(rad), core::angle_decimals); };
  const auto metres = [](double m) { return json_fixed(m, core::length_decimals); };
  const auto& s = simulator.scenario();
  core::Json out;
  out["scenario"] = {{"name", s.name}, {"description", s.description}, {"source", s.source}, {"seed", s.seed}};
  out["installation"] = {{"heading_deg", deg(s.installation.angles.heading_rad)},
                         {"pitch_deg", deg(s.installation.angles.pitch_rad)},
                         {"roll_deg", deg(s.installation.angles.roll_rad)},
                         {"lever_arm_m", json_vector(s.installation.lever_arm_vessel_m)}};
  out["sound_speed_mps"] = json_number(s.sound_speed_mps);
  if (s.sound_velocity) {
    core::Json profile = core::Json::array();
    for (const auto& point : s.sound_velocity->profile.points()) {
      profile.push_back({metres(point.depth_m), metres(point.speed_mps)});
    }
    out["sound_velocity"] = {{"profile_csv", s.sound_velocity->profile_csv},
                             {"array_depth_m", metres(simulator.mean_array_depth_m())},
                             {"profile", profile}};
  }
  out["recording"] = {{"sample_rate_hz", json_number(simulator.sample_rate_hz())},
                      {"sample_format", std::string(to_string(s.recording.sample_format))},
                      {"channels", simulator.channel_count()},
                      {"frames", simulator.frame_count()},
                      {"duration_s", json_fixed(simulator.duration_s(), core::time_decimals)},
                      {"noise_rms_fs", json_number(s.noise.rms_fs)}};
  core::Json transponders = core::Json::array();
  for (std::size_t j = 0; j < s.transponders.size(); ++j) {
    const auto& t = s.transponders[j];
    const ReferenceTrajectory* moving = simulator.reference_trajectory(j);
    transponders.push_back({{"id", t.id},
                            {moving ? "position_enu_m_at_0_s" : "position_enu_m", json_vector(*t.position_local_m)},
                            {"moving", moving != nullptr},
                            {"turnaround_s", json_fixed(t.turnaround_s, core::time_decimals)},
                            {"centre_frequency_hz", json_number(t.reply.centre_frequency_hz())},
                            {"amplitude_at_1m_fs", json_number(simulator.amplitude_at_1m_fs()[j], 10)},
                            {"absorption_db_per_km", json_number(simulator.absorption_db_per_km()[j], 10)}});
  }
  out["transponders"] = transponders;
  out["track"] = {{"type", std::string(to_string(s.track.type))},
                  {"loop_length_m", metres(simulator.trajectory().loop_length_m())},
                  {"speed_mps", json_number(s.track.speed_mps)}};
  out["pings"] = s.pings.transmit_times_s().size();
  out["replies"] = simulator.truth().size();
  out["files"] = {{"recording", files.recording.filename().string()},
                  {"navigation", files.navigation.filename().string()},
                  {"navigation_true", files.navigation_true.filename().string()},
                  {"system", files.system.filename().string()},
                  {"ping_times", files.ping_times.filename().string()},
                  {"truth", files.truth_csv.filename().string()}};
  out["warnings"] = simulator.warnings();
  out["scenario_yaml"] = s.yaml_text;
  return out;
}

}  // namespace

std::optional<ocean::SoundVelocityConfig> system_sound_velocity(const ScenarioSimulator& simulator,
                                                                const std::string& profile_csv) {
  const auto& sv = simulator.scenario().sound_velocity;
  if (!sv) return std::nullopt;
  ocean::SoundVelocityConfig out;
  out.profile_csv = profile_csv;
  // Speeds are written as such (T/S profiles already converted), so the equation and the
  // latitude only record where they came from.
  out.equation = sv->equation;
  out.latitude_deg = sv->latitude_deg;
  // With the surface at up = 0 the processor takes each ping's array depth from the
  // navigation (-up of the acoustic centre), which follows heave and roll; otherwise it
  // needs the depth given, the mean over the replies.
  if (simulator.scenario().propagation.surface_up_m != 0.0) out.array_depth_m = simulator.mean_array_depth_m();
  out.profile = sv->profile;
  return out;
}

SimulationFiles write_simulation(const ScenarioSimulator& simulator, const std::filesystem::path& directory,
                                 const std::function<void(double)>& progress) {
  std::filesystem::create_directories(directory);
  SimulationFiles files;
  files.recording = directory / "recording.wav";
  files.navigation = directory / "nav.csv";
  files.navigation_true = directory / "nav_true.csv";
  files.system = directory / "system.yaml";
  files.ping_times = directory / "pings.csv";
  files.truth_csv = directory / "truth.csv";
  files.truth_json = directory / "truth.json";

  const auto& s = simulator.scenario();
  write_ping_times_csv(files.ping_times, s.pings.transmit_times_s());
  auto config = system_config_for(s, files.ping_times.filename().string());
  if (s.sound_velocity) {
    files.profile = directory / "svp.csv";
    io::write_sound_speed_profile_csv(files.profile, s.sound_velocity->profile);
    config.sound_velocity = system_sound_velocity(simulator, files.profile.filename().string());
  }
  io::write_system_config(files.system, config);
  for (std::size_t j = 0; j < s.transponders.size(); ++j) {
    if (const ReferenceTrajectory* moving = simulator.reference_trajectory(j)) {
      // What the carrier's GNSS logged: the antenna with its errors, over the whole recording.
      io::write_reference_track_csv(directory / reference_track_file_name(s.transponders[j]),
                                    moving->gnss_records(simulator.duration_s(), s.antithetic));
    }
  }
  io::write_navigation_csv(files.navigation, simulator.navigation_records());
  io::write_navigation_csv(files.navigation_true, simulator.true_navigation_records());
  write_truth_csv(files.truth_csv, simulator.truth(), simulator.channel_count());
  simulator.write_recording(files.recording, progress);
  core::write_json_file(files.truth_json, truth_json(simulator, files));
  return files;
}

}  // namespace usbl::simulation
