#pragma once
/// \file
/// \brief A simulation scenario (YAML, docs/simulator.md) as checked C++ values: the truth
/// of a survey (array, installation, transponders, track, motion, acoustics, recording,
/// navigation errors) from which `usbl simulate` makes the files a real system records.

#include <usbl/core/errors.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/io/config.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/ocean/sound_speed.hpp>
#include <usbl/positioning/frames.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace usbl::simulation {

/// \brief Shape of the vessel track in the horizontal plane of G.
enum class TrackType {
  stationary,    ///< the vessel holds one position (dynamic positioning)
  circle,        ///< circle of radius_m about centre
  lines,         ///< parallel survey lines (lawn-mower), then back to the start
  box,           ///< rectangle width_m x height_m about centre, rotated
  figure_eight,  ///< lemniscate of Gerono, half-width radius_m
  waypoints,     ///< polygon through the given points, back to the first
  wander,        ///< random smooth closed loop (random Fourier series) about centre
};

/// \brief How the heading is chosen.
enum class HeadingMode {
  along_track,  ///< bow along the direction of motion (plus crab_deg)
  fixed,        ///< constant heading_deg whatever the direction of motion
};

/// \brief The vessel track. All tracks are closed loops sailed at constant speed, repeated.
struct TrackSpec {
  TrackType type = TrackType::circle;
  Eigen::Vector2d centre_local_m = Eigen::Vector2d::Zero();  ///< circle, box, figure-eight, wander
  double radius_m = 100.0;           ///< circle radius; figure-eight half-width; wander mean radius
  bool clockwise = true;             ///< circle and figure-eight sense
  double width_m = 200.0;            ///< box extent along its first side (east before rotation)
  double height_m = 100.0;           ///< box extent along its second side
  double rotation_deg = 0.0;         ///< box rotation, clockwise from north like a heading
  Eigen::Vector2d start_local_m = Eigen::Vector2d::Zero();  ///< lines: start of the first line
  double line_direction_deg = 0.0;   ///< lines: direction of the first line, clockwise from north
  double line_length_m = 200.0;
  double line_spacing_m = 20.0;      ///< lines: offset between lines, to starboard of the first
  int line_count = 4;
  std::vector<Eigen::Vector2d> waypoints_local_m;  ///< waypoints (east, north)
  int wander_harmonics = 4;          ///< wander: number of Fourier terms
  double speed_mps = 2.0;            ///< speed over ground (0 only for stationary)
  double start_fraction = 0.0;       ///< where on the loop the vessel is at t = 0 (0..1)
  double turn_radius_m = 10.0;       ///< polygon corners are rounded with this radius; wander loops
                                     ///< are smoothed until no turn is tighter
  HeadingMode heading_mode = HeadingMode::along_track;
  double heading_deg = 0.0;          ///< fixed heading (HeadingMode::fixed)
  double crab_deg = 0.0;             ///< added to the along-track heading
};

/// \brief A moving reference (scenario key `transponders[k].trajectory`): the transponder hangs
/// below a boat or buoy that sails `track` (its along-track heading turns the offset) and logs
/// its GNSS antenna with white errors of `gnss_sigma_m` per axis, written as the reference track
/// a user would get (io/reference_track.hpp).
struct ReferenceTrajectorySpec {
  TrackSpec track;
  double antenna_up_m = 1.0;                                    ///< height of the antenna in G
  Eigen::Vector3d offset_m = Eigen::Vector3d(0.0, 0.0, -10.0);  ///< antenna to transducer, carrier frame
  double gnss_sigma_m = 0.02;                                   ///< 1-sigma per axis of the logged antenna position
  double gnss_rate_hz = 10.0;
};

/// \brief Sinusoidal ship motion added to the track's attitude and height.
struct MotionSpec {
  double roll_amplitude_deg = 0.0;
  double roll_period_s = 8.0;
  double pitch_amplitude_deg = 0.0;
  double pitch_period_s = 6.0;
  double yaw_amplitude_deg = 0.0;
  double yaw_period_s = 12.0;
  double heave_amplitude_m = 0.0;
  double heave_period_s = 7.0;
  double roll_mean_deg = 0.0;   ///< static list
  double pitch_mean_deg = 0.0;  ///< static trim
};

/// \brief The interrogation schedule: `count` pings from first_s every interval_s, or an explicit list.
struct PingSpec {
  double first_s = 0.05;
  double interval_s = 1.0;
  int count = 10;
  std::vector<double> times_s;  ///< when not empty, replaces first_s/interval_s/count

  /// \brief The interrogation times, increasing.
  [[nodiscard]] std::vector<double> transmit_times_s() const;
};

/// \brief Recording settings.
struct RecordingSpec {
  double sample_rate_hz = 96000.0;
  dsp::SampleFormat sample_format = dsp::SampleFormat::pcm16;
  double tail_s = 0.1;  ///< recording continues this long after the last reply has arrived
};

/// \brief Additive white Gaussian noise and the source level.
///
/// The source level is given either directly (`amplitude_at_1m_fs`, the reply's peak amplitude
/// one metre from the transponder, in full-scale units) or through `snr_db`: the
/// post-matched-filter SNR of one element (E/N0, the definition of dsp/detection.hpp) for a
/// transponder at `reference_range_m`, with spreading and absorption applied.
struct NoiseSpec {
  double rms_fs = 0.01;  ///< noise standard deviation per channel, full scale = 1
  std::optional<double> snr_db;
  double reference_range_m = 100.0;
  std::optional<double> amplitude_at_1m_fs;
};

/// \brief Propagation losses and paths.
struct PropagationSpec {
  bool spherical_spreading = true;               ///< amplitude ~ 1/r
  bool absorption = true;                        ///< amplitude ~ 10^(-alpha r / 20 000)
  std::optional<double> absorption_db_per_km;    ///< empty: Thorp's formula at each reply's centre frequency
  bool surface_reflection = false;               ///< add the path reflected at the sea surface (image source)
  double surface_reflection_coefficient = -1.0;  ///< pressure release surface: -1
  double surface_up_m = 0.0;                     ///< height of the sea surface in G
};

/// \brief Layered water (scenario key `sound_velocity:`): the simulator renders every arrival
/// through this profile by eigenray search instead of straight lines at sound_speed_mps.
struct SoundVelocitySpec {
  ocean::SoundSpeedProfile profile;        ///< depth positive down from the sea surface (propagation.surface_up_m)
  std::string profile_csv;                 ///< as written in the scenario (empty for an inline profile)
  ocean::SoundSpeedEquation equation = ocean::SoundSpeedEquation::unesco;  ///< for T/S profiles
  double latitude_deg = 45.0;  ///< for the pressure-depth conversion of T/S profiles
};

/// \brief Errors of the navigation file (the truth drives the acoustics; nav.csv carries errors).
///
/// RTK accuracy `sigma = a + b * D` with D the horizontal distance from the RTK base station;
/// the sigmas are 1-sigma per axis (east, north; up). Errors are first-order Gauss-Markov with
/// `correlation_time_s` (0 = independent from record to record).
struct NavigationSpec {
  double rate_hz = 20.0;
  double horizontal_sigma_m = 0.010;
  double horizontal_ppm = 1.0;
  double vertical_sigma_m = 0.020;
  double vertical_ppm = 1.0;
  Eigen::Vector3d rtk_base_local_m = Eigen::Vector3d::Zero();
  double heading_sigma_deg = 0.0;
  double pitch_sigma_deg = 0.0;
  double roll_sigma_deg = 0.0;
  double correlation_time_s = 0.0;
};

/// \brief A complete scenario. Transponders must have a position (the truth).
struct Scenario {
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  /// \brief Negate every error draw of the seed (acoustic noise, navigation errors, GNSS of the
  /// moving references) and nothing else (geometry, motion phases): a run and its antithetic
  /// twin have exactly opposite first-order errors, so the mean of the pair is the bias.
  bool antithetic = false;
  double sound_speed_mps = 1500.0;
  Eigen::Matrix3Xd elements_array_m;         ///< column k = element k+1 = WAV channel k
  positioning::Installation installation;    ///< the TRUE installation
  std::vector<io::TransponderConfig> transponders;
  /// Per transponder: its trajectory when it is a moving reference (position_local_m then holds
  /// the transducer at t = 0, for the checks).
  std::vector<std::optional<ReferenceTrajectorySpec>> reference_trajectories;
  PingSpec pings;
  TrackSpec track;
  MotionSpec motion;
  RecordingSpec recording;
  NoiseSpec noise;
  PropagationSpec propagation;
  NavigationSpec navigation;
  io::ProcessingConfig processing;  ///< copied to system.yaml
  /// Layered water; empty = uniform water at sound_speed_mps (which is then still the speed
  /// written to system.yaml, the one a processor without ray bending uses).
  std::optional<SoundVelocitySpec> sound_velocity;
  std::vector<std::string> warnings;         ///< unknown keys and other remarks
  std::string source;                        ///< file it came from
  std::string yaml_text;                     ///< the file's text, echoed into truth.json
};

/// \brief Load and check a scenario. Throws core::InputError whose message names the
/// file, the line and the key, e.g. `s.yaml:12: track.radius_m: must be positive, got -3`.
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& path);
/// \brief The same from text; `source_name` is used in messages.
[[nodiscard]] Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name);

/// \brief The configuration a user has before calibration: installation angles zero, the lever
/// arm, sound speed, array, transponders (with surveyed positions) and processing true; the
/// ping times in `times_csv` (a file written beside it, see write_ping_times_csv()); a moving
/// reference gets `track_csv` reference_track_file_name() and its offset instead of a position.
[[nodiscard]] io::SystemConfig system_config_for(const Scenario& scenario, const std::string& times_csv);

/// \brief The track file a moving reference's GNSS log is written to, beside system.yaml.
[[nodiscard]] std::string reference_track_file_name(const io::TransponderConfig& transponder);

/// \brief `t_tx_s` CSV (header row) as read by the configuration's `pings.times_csv`.
void write_ping_times_csv(const std::filesystem::path& path, const std::vector<double>& times_s);

[[nodiscard]] std::string_view to_string(TrackType type);
[[nodiscard]] std::string_view to_string(dsp::SampleFormat format);

}  // namespace usbl::simulation
