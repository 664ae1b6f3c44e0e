#pragma once
/// \file
/// \brief The acoustic simulator: interrogation, transponder reply and reception at every
/// element of the moving, rotating array, solved from geometry; the recording, the
/// navigation file (with errors) and the truth.
///
/// Physics (docs/simulator.md):
/// - The interrogation leaves the array's acoustic centre at t_tx from where the centre is
///   then; the (fixed) transponder hears it at `t_tx + |P_T - a(t_tx)|/c`, waits its
///   turnaround and starts its reply at t_reply. A moving reference (scenario key
///   `trajectory`, uniform water only) hears it where it is then (the same equation with
///   P_T(t), solved by fixed-point iteration) and replies from P_T(t_reply), held for the
///   reply's few milliseconds (3 m/s moves it 15 mm in 5 ms: its own Doppler is left out).
/// - The pressure at element e at time t is `A(r) * Re s(t - t_reply - r(t)/c)` with
///   `r(t) = |x_e(t) - P_T|` and x_e(t) the element's position in G from the true pose at t.
///   The waveform s is dsp::reply_analytic() evaluated at that exact (fractional) time, so
///   fractional delays are exact and the motion during the pulse appears as Doppler (time
///   compression) and as the change of the array's attitude while the pulse passes.
/// - The arrival time of the reply's first sample at a point (element or centre) solves
///   `t = t_reply + |x(t) - P_T|/c` by fixed-point iteration (a contraction, factor |v|/c).
/// - Amplitude: `A(r) = A_1m * (1/r if spherical spreading) * 10^(-alpha r / 20000)`.
/// - Optional surface reflection: image source mirrored in the sea surface, coefficient R.
/// - With a sound-velocity profile (scenario key `sound_velocity:`) both legs are eigenrays
///   (find_eigenray) between the transponder and the acoustic centre, and each element hears
///   the local plane wave of the arriving ray: `t = t_reply + T + s.(x(t) - a_ref)`, with T
///   the eigenray's travel time to the centre's position a_ref at t_rx and s its slowness
///   vector there (arrival direction / local speed). The neglected wavefront curvature is
///   about d^2/(8 R) of path over an aperture d (0.1 mm for 0.3 m at 100 m), and it is the
///   same on both elements of a symmetric pair, so the TDOAs keep it to far less.

#include <usbl/positioning/navigation.hpp>
#include <usbl/simulation/reference_trajectory.hpp>
#include <usbl/simulation/scenario.hpp>
#include <usbl/simulation/trajectory.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace usbl::simulation {

/// \brief The truth of one reply (one ping, one transponder). Times on the recording clock.
struct TruthRow {
  int ping = 0;
  std::string transponder;
  std::size_t transponder_index = 0;  ///< index in the scenario (not stored in truth.csv: 0 when read back)
  double t_tx_s = 0.0;            ///< interrogation leaves the acoustic centre
  double t_interrogated_s = 0.0;  ///< transponder hears the interrogation
  double t_reply_s = 0.0;         ///< transponder starts its reply (after turnaround)
  double t_rx_s = 0.0;            ///< reply's first sample reaches the acoustic centre
  double slant_range_m = 0.0;     ///< Eq. 10 from the true times: c (t_rx - t_tx - turnaround) / 2
  double range_at_tx_m = 0.0;     ///< |P_T - a(t_tx)|
  double range_at_rx_m = 0.0;     ///< |P_T - a(t_rx)|
  double cos_x = 0.0;             ///< direction from the centre to the transponder in U at t_rx
  double cos_y = 0.0;
  Eigen::Vector3d p_array_m = Eigen::Vector3d::Zero();  ///< transponder in U at t_rx
  Eigen::Vector3d p_local_m = Eigen::Vector3d::Zero();  ///< transponder in G
  std::vector<double> t_rx_element_s;  ///< reply's first sample at each element
  double doppler_factor = 1.0;  ///< d(emission time)/d(reception time) at the centre; > 1 closing
  double amplitude_fs = 0.0;    ///< direct-path amplitude at the centre at t_rx
  double expected_snr_db = 0.0; ///< post-matched-filter SNR of one element (E/N0); +inf without noise
  /// With a sound-velocity profile only: direction cosines in U at t_rx of the ARRIVING ray
  /// (pointing back along it), what an error-free front end measures; cos_x/cos_y above stay
  /// the geometric direction to the transponder.
  std::optional<double> arrival_cos_x;
  std::optional<double> arrival_cos_y;
};

/// \brief Simulates one scenario. Construction solves every arrival (cheap); the recording is
/// rendered block by block, so memory stays constant for hours of recording.
class ScenarioSimulator {
 public:
  /// \brief Frames per rendered block; noise of block k comes from its own seeded stream, so
  /// the recording does not depend on the order blocks are rendered in.
  static constexpr std::int64_t kBlockFrames = 65536;

  /// \brief Throws std::invalid_argument when the scenario cannot be simulated (a transponder
  /// above the sea surface, a reply that ends before the recording starts, ...).
  explicit ScenarioSimulator(Scenario scenario);

  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  [[nodiscard]] const VesselTrajectory& trajectory() const { return trajectory_; }
  /// \brief The trajectory of transponder `j` when it is a moving reference, else nullptr.
  [[nodiscard]] const ReferenceTrajectory* reference_trajectory(std::size_t j) const {
    return j < references_.size() && references_[j] ? &*references_[j] : nullptr;
  }
  [[nodiscard]] const std::vector<TruthRow>& truth() const { return truth_; }
  /// \brief Remarks about the simulated data (replies overlapping the next ping, ...).
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }
  [[nodiscard]] int channel_count() const { return static_cast<int>(scenario_.elements_array_m.cols()); }
  [[nodiscard]] double sample_rate_hz() const { return scenario_.recording.sample_rate_hz; }
  [[nodiscard]] std::int64_t frame_count() const { return frame_count_; }
  [[nodiscard]] std::int64_t block_count() const { return (frame_count_ + kBlockFrames - 1) / kBlockFrames; }
  [[nodiscard]] double duration_s() const;
  /// \brief Amplitude one metre from each transponder (full scale), after the SNR setting.
  [[nodiscard]] const std::vector<double>& amplitude_at_1m_fs() const { return amplitude_at_1m_fs_; }
  /// \brief Absorption used for each transponder in dB/km.
  [[nodiscard]] const std::vector<double>& absorption_db_per_km() const { return absorption_db_per_km_; }

  /// \brief Position in G of element `element` (0-based) or, for -1, of the acoustic centre.
  [[nodiscard]] Eigen::Vector3d point_local_m(int element, double time_s) const;
  /// \brief Time at which a wavefront leaving the fixed `source_local_m` at `t_emit_s` reaches
  /// the moving element (or centre, -1): solves `t = t_emit + |x(t) - source|/c`.
  [[nodiscard]] double solve_arrival_s(int element, const Eigen::Ref<const Eigen::Vector3d>& source_local_m,
                                       double t_emit_s) const;
  /// \brief Depth below the sea surface (propagation.surface_up_m) of a point of G.
  [[nodiscard]] double depth_m(const Eigen::Ref<const Eigen::Vector3d>& point_local_m) const;
  /// \brief Mean depth of the acoustic centre at the replies' arrival times (the nominal
  /// array depth written to system.yaml with a profile).
  [[nodiscard]] double mean_array_depth_m() const { return mean_array_depth_m_; }

  /// \brief A ray through the profile from a fixed source to a point, linearised there.
  struct RayArrival {
    double travel_time_s = 0.0;
    Eigen::Vector3d reference_local_m = Eigen::Vector3d::Zero();  ///< where the eigenray ends
    Eigen::Vector3d slowness_s_per_m = Eigen::Vector3d::Zero();   ///< propagation direction / c there
  };
  /// \brief Eigenray between `source_local_m` and `point_local_m` through the scenario's profile
  /// (either end may be the deeper). Throws std::invalid_argument when no ray joins them.
  [[nodiscard]] RayArrival eigen_arrival(const Eigen::Ref<const Eigen::Vector3d>& source_local_m,
                                         const Eigen::Ref<const Eigen::Vector3d>& point_local_m) const;
  /// \brief Like solve_arrival_s() with a profile: the centre's arrival converged on eigenrays,
  /// returned with the ray it ends on.
  [[nodiscard]] std::pair<double, RayArrival> solve_ray_arrival_s(
      const Eigen::Ref<const Eigen::Vector3d>& source_local_m, double t_emit_s) const;
  /// \brief Arrival at an element (or the centre, -1) of the plane wave `ray` emitted at t_emit_s.
  [[nodiscard]] double solve_plane_wave_arrival_s(int element, const RayArrival& ray, double t_emit_s) const;

  /// \brief Noise-free pressure at an element at any time (sum over all replies and paths).
  [[nodiscard]] double signal_fs(int element, double time_s) const;
  /// \brief Frames of block `block_index`, interleaved (frame-major), signal plus noise when
  /// `with_noise`. The last block is shorter.
  void render_block(std::int64_t block_index, std::vector<double>& interleaved, bool with_noise = true) const;

  /// \brief Navigation records at navigation.rate_hz over the whole recording: the true pose
  /// plus the configured RTK and attitude errors (deterministic from the seed).
  [[nodiscard]] std::vector<positioning::NavRecord> navigation_records() const;
  /// \brief The same without errors.
  [[nodiscard]] std::vector<positioning::NavRecord> true_navigation_records() const;

  /// \brief Writes the recording (format of the scenario) atomically; `progress(fraction)` is
  /// called after every block when given.
  void write_recording(const std::filesystem::path& path,
                       const std::function<void(double)>& progress = nullptr) const;

 private:
  struct Path {
    std::size_t truth_index = 0;
    Eigen::Vector3d source_local_m;  // transponder or its surface image
    double coefficient = 1.0;        // 1 direct, R reflected
    double t_first_s = 0.0;          // earliest arrival at any element (reply start)
    double t_last_s = 0.0;           // latest end of the reply at any element
    bool has_ray = false;            // with a profile: rendered as the plane wave of `ray`
    RayArrival ray;
    // A moving reference emits the reply while it moves: the source at emission time
    // t_reply + d is source_local_m + d source_velocity_mps + d^2 / 2 source_acceleration_mps2
    // (the trajectory through the reply's start, middle and end; zero for a fixed one).
    bool moving_source = false;
    Eigen::Vector3d source_velocity_mps = Eigen::Vector3d::Zero();
    Eigen::Vector3d source_acceleration_mps2 = Eigen::Vector3d::Zero();
    [[nodiscard]] Eigen::Vector3d source_at_m(double since_reply_s) const {
      return source_local_m + since_reply_s * source_velocity_mps +
             (0.5 * since_reply_s * since_reply_s) * source_acceleration_mps2;
    }
  };

  void set_up_levels();
  [[nodiscard]] TruthRow simulate_reply(std::size_t ping, double t_tx_s, std::size_t transponder,
                                        RayArrival& ray) const;
  void add_paths(const TruthRow& row, const RayArrival& ray);
  void check_schedule(const std::vector<double>& t_tx_list);
  [[nodiscard]] double amplitude_fs(std::size_t transponder, double range_m) const;
  [[nodiscard]] double path_contribution(const Path& path, const Eigen::Vector3d& x_local_m, double time_s) const;
  [[nodiscard]] std::vector<positioning::NavRecord> navigation(bool with_errors) const;

  Scenario scenario_;
  VesselTrajectory trajectory_;
  std::vector<std::optional<ReferenceTrajectory>> references_;  // per transponder: moving references
  Eigen::Matrix3Xd points_vessel_m_;  // column 0: acoustic centre (lever arm); k+1: element k, in B
  std::vector<double> amplitude_at_1m_fs_;
  std::vector<double> absorption_db_per_km_;
  std::vector<TruthRow> truth_;
  std::vector<Path> paths_;  // sorted by t_first_s
  std::vector<std::string> warnings_;
  std::int64_t frame_count_ = 0;
  double mean_array_depth_m_ = 0.0;
};

/// \brief Thorp's absorption formula (dB/km) at a frequency: with f in kHz,
/// `0.11 f^2/(1+f^2) + 44 f^2/(4100+f^2) + 2.75e-4 f^2 + 0.003`.
[[nodiscard]] double thorp_absorption_db_per_km(double frequency_hz);

/// \brief truth.csv columns (see docs/simulator.md); `element_count` columns t_rx_e<k>_s.
[[nodiscard]] std::vector<std::string> truth_csv_columns(int element_count);
/// \brief Writes truth.csv atomically.
void write_truth_csv(const std::filesystem::path& path, const std::vector<TruthRow>& rows, int element_count);
/// \brief Reads truth.csv back (the element count follows from the columns present).
[[nodiscard]] std::vector<TruthRow> read_truth_csv(const std::filesystem::path& path);

}  // namespace usbl::simulation
