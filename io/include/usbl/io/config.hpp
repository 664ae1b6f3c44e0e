#pragma once
/// \file
/// \brief The system configuration (YAML, formats.md) as checked C++ values.

#include <usbl/array/geometry.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/unknown_keys.hpp>
#include <usbl/dsp/reply.hpp>
#include <usbl/io/geodesy.hpp>
#include <usbl/io/reference_track.hpp>
#include <usbl/io/utc_time.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/frames.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace usbl::io {

/// \brief One transponder: its reply, fixed turnaround and (optionally) surveyed position in G.
struct TransponderConfig {
  std::string id;
  dsp::ReplySpec reply;
  double turnaround_s = 0.0;
  std::optional<Eigen::Vector3d> position_local_m;
  /// The surveyed WGS84 position when given as `position_geodetic` (position_local_m is then
  /// its exact conversion into G).
  std::optional<GeodeticPosition> position_geodetic;
  /// A moving reference (key `track_csv`, in place of a fixed position): the carrier's logged
  /// antenna track, read at load; position_local_m is then empty.
  std::optional<ReferenceTrack> track;
  std::string track_csv;  ///< as written in the file (relative to the configuration's folder)
  /// Key `track_offset_m`: antenna to transducer in the carrier's frame (x starboard, y bow,
  /// z up, like B), turned by the track's attitude; non-zero needs the attitude columns.
  Eigen::Vector3d track_offset_m = Eigen::Vector3d::Zero();
};

/// \brief When the transceiver interrogated: a fixed schedule or an explicit list.
struct PingSchedule {
  double first_s = 0.0;
  double interval_s = 1.0;
  /// Explicit interrogation times (from `times_csv`, column `t_tx_s`); when not empty it
  /// replaces first_s/interval_s.
  std::vector<double> times_s;
  std::string times_csv;  ///< as written in the file (relative to the configuration's folder)

  /// \brief Interrogation time of ping `index`, or empty past the explicit list.
  [[nodiscard]] std::optional<double> time_of_ping_s(std::size_t index) const;
};

/// \brief Default of processing.max_nav_gap_s (s).
inline constexpr double kDefaultMaxNavGap_s = 2.0;

/// \brief How the integer cycles of a fix may use what is known beyond its own ping
/// (key `processing.cycle_aid`; docs/front-end.md, "Prior-aided cycles and the tracker").
enum class CycleAid {
  automatic,  ///< `auto`: the navigation prior where the transponder's position is known, else the tracker
  prior,      ///< the surveyed (or tracked reference's) position with the navigation only
  tracker,    ///< the per-transponder tracker only
  off,        ///< every ping on its own (decision margin), no tracker, no filtered output
};
[[nodiscard]] std::string_view to_string(CycleAid aid);

/// \brief Uncertainties of the predicted direction of a transponder whose position is known
/// (key `processing.cycle_prior:`), 1-sigma.
struct CyclePriorConfig {
  double installation_sigma_deg = 2.0;  ///< each installation angle (an uncalibrated mounting)
  double attitude_sigma_deg = 0.1;      ///< the navigation's heading, pitch and roll
  double navigation_sigma_m = 0.05;     ///< the navigation's position, lever arm included
  double transponder_sigma_m = 0.5;     ///< the surveyed position (a track's own sigma when larger)
};

/// \brief The per-transponder constant-velocity Kalman filter (key `processing.tracker:`).
struct TrackerConfig {
  double accel_sigma_mps2 = 0.2;   ///< white acceleration, per axis (process noise)
  double max_gap_s = 10.0;         ///< longer without an accepted fix: the track restarts
  double gate_probability = 1e-4;  ///< innovation test: a right fix fails it this often
  double speed_sigma_mps = 2.0;    ///< per axis, of a new track's velocity
};

/// \brief Multi-ping cycle resolution without a known position (key `processing.cycle_chain:`;
/// docs/front-end.md, "Prior-aided cycles and the tracker"): per transponder, the cycle
/// aliases of consecutive pings are chained by direction and their envelope evidence summed.
struct CycleChainConfig {
  /// Association gate, in direction cosine: an alias continues the nearest alias of the
  /// previous ping within this distance. Well under half the alias spacing (0.36 for the
  /// 0.3 m cross at 19.5 kHz, 0.5 at 14 kHz) and above the direction's motion between pings.
  double gate = 0.1;
  /// Longer between two pings of a chain: the chain restarts (the direction may have moved
  /// by an alias spacing in between, which no gate would see).
  double max_gap_s = 2.0;
  /// The evidence of a fix: at most this many pings of its chain, the nearest in time.
  double window_pings = 40.0;
  /// Cap on one ping's chi-square of an alias above the ping's best (one outlier ping
  /// cannot decide alone beyond this).
  double max_ping_chi2 = 30.0;
};

/// \brief Front-end settings (project extension, key `processing:`; every key optional).
struct ProcessingConfig {
  double detection_threshold_db = 10.0;  ///< per-element SNR estimate needed to report a detection
  double min_snr_db = 15.0;              ///< below this a detection is reported low_snr
  std::optional<double> max_range_m;     ///< narrows the search window
  /// Navigation gap around t_rx beyond which a fix is no_navigation. Default 2 s: one missing
  /// record of 1 Hz navigation passes, a longer outage (a vessel turns at a few deg/s) does not.
  std::optional<double> max_nav_gap_s = kDefaultMaxNavGap_s;
  // Front-end tuning (docs/front-end.md); unset keeps the PingProcessor's defaults.
  std::optional<double> fft_size;               ///< matched-filter FFT size (power of two)
  std::optional<double> coarse_sigma_factor;    ///< safety factor on the envelope-timing sigma (>= 1)
  std::optional<double> cycle_decision_margin;  ///< chi-square gap best vs second-best cycle (>= 0)
  /// With navigation, correct ok fixes for the array's motion (frontend::MotionCorrector:
  /// range-Doppler coupling, aperture compression, return leg, direction epoch; transponders
  /// assumed static). On by default; false keeps the fixes as the matched filter measured them.
  bool motion_correction = true;
  /// Report the earliest arrival within this many dB of the strongest instead of the
  /// strongest (multipath); unset = strongest.
  std::optional<double> first_arrival_db;
  CycleAid cycle_aid = CycleAid::automatic;
  /// A fix is ok only when the posterior probability of a wrong cycle is below this (aided modes).
  double max_wrong_cycle_probability = 1e-4;
  CyclePriorConfig cycle_prior;
  TrackerConfig tracker;
  CycleChainConfig cycle_chain;
};

/// \brief Everything `usbl process` and `usbl calibrate` need to know about the system.
struct SystemConfig {
  double sound_speed_mps = 1500.0;
  Eigen::Matrix3Xd elements_array_m;  ///< column k = element k+1 = WAV channel k
  positioning::Installation installation;
  std::vector<TransponderConfig> transponders;
  PingSchedule pings;
  ProcessingConfig processing;
  /// Optional measured sound-velocity profile (project extension, key `sound_velocity:`):
  /// `usbl process` ray-traces the fixes through it and `usbl calibrate` predicts with its
  /// eigenrays (docs/sound-velocity.md). Unset: uniform water at sound_speed_mps.
  std::optional<ocean::SoundVelocityConfig> sound_velocity;
  /// WGS84 origin of G (key `geodesy.origin`, survey data); unset: G is only a local frame.
  std::optional<GeodeticPosition> geodesy_origin;
  /// UTC of sample 0 of the recording (key `recording.start_utc`); unset: from the WAV's BWF
  /// time reference where a reader needs it.
  std::optional<UtcTime> recording_start_utc;
  std::vector<std::string> warnings;  ///< unknown keys and other non-fatal remarks
  std::string source;                 ///< file it came from, for messages

  /// \brief The checked array geometry (throws std::invalid_argument when invalid).
  [[nodiscard]] array::ArrayGeometry geometry() const { return array::ArrayGeometry(elements_array_m); }
  /// \brief Index of the transponder with this id, or empty.
  [[nodiscard]] std::optional<std::size_t> transponder_index(const std::string& id) const;
  /// \brief The local frame about geodesy.origin, or empty when no origin is configured.
  [[nodiscard]] std::optional<LocalFrame> local_frame() const;
};

/// \brief Load and check a configuration file. Throws InputError (navigation.hpp) whose
/// message names the file, the line and the key at fault, e.g.
/// `system.yaml:7: array.elements_m[2]: expected a list of 3 numbers`.
/// Unknown keys are errors with "did you mean" unless `unknown_keys` is warn.
[[nodiscard]] SystemConfig load_system_config(const std::filesystem::path& path,
                                              core::UnknownKeyPolicy unknown_keys = core::UnknownKeyPolicy::error);
/// \brief The same from text; `source_name` is used in messages, `base_dir` resolves times_csv.
[[nodiscard]] SystemConfig parse_system_config(const std::string& yaml_text, const std::string& source_name,
                                               const std::filesystem::path& base_dir = ".",
                                               core::UnknownKeyPolicy unknown_keys = core::UnknownKeyPolicy::error);
/// \brief Write a configuration (atomically) that load_system_config() reads back to the same values.
void write_system_config(const std::filesystem::path& path, const SystemConfig& config);
/// \brief The YAML text of a configuration.
[[nodiscard]] std::string system_config_to_yaml(const SystemConfig& config);

}  // namespace usbl::io
