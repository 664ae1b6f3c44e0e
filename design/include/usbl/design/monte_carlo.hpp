#pragma once
/// \file
/// \brief Monte Carlo through the real chain: simulation::ScenarioSimulator renders the
/// element signals (exact fractional delays, white noise at a set post-matched-filter SNR)
/// and frontend::PingProcessor (matched filters, detection, envelope and phase estimates,
/// array::CycleResolver, Eq. 10-20) turns each ping into a Fix, which is compared with the
/// simulator's truth.
///
/// The vessel is stationary with zero installation angles, so U = B and, with heading 0, U is
/// parallel to G; the transponder sits at `range_m` in the target's direction. The range is
/// short to keep the recording small: direction-cosine errors at a given SNR do not depend on
/// the range in the far field, so the study scales them to the ranges asked for (the range
/// error is a timing error and does not scale).

#include <usbl/array/geometry.hpp>
#include <usbl/design/design_spec.hpp>
#include <usbl/dsp/reply.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/simulation/simulator.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

namespace usbl::design {

/// \brief How the Monte Carlo runs.
struct MonteCarloSettings {
  int trials = 200;       ///< pings
  double range_m = 50.0;  ///< simulated slant range
  double sample_rate_hz = 96000.0;
  std::uint64_t seed = 1;
  /// Cycle-slip threshold: a resolved fix whose (cos_x, cos_y) error exceeds this (and 6 sigma of
  /// the fine phase noise at the SNR) is a wrong cycle; normally half the smallest slip shift,
  /// CycleErrorModel::min_slip_cosine().
  double wrong_cycle_cosine = 0.0;
  frontend::FrontEndOptions front_end;
  /// Also draw the Eq. 31 error sources: each realisation gets its own true element positions
  /// (element-position error, channel phase error as a delay), sound speed and turnaround
  /// error, while the front end keeps the nominal values; the pings are split over
  /// `realisations` draws, so the statistics cover the sources as the budget treats them.
  bool with_error_sources = false;
  ErrorSources errors;
  int realisations = 30;
};

/// \brief Outcome at one SNR. Errors are relative to the simulator's truth.
struct MonteCarloPoint {
  double snr_db = 0.0;              ///< as set in the simulator
  double wrong_cycle_cosine = 0.0;  ///< the slip threshold used at this SNR
  int trials = 0;
  int resolved = 0;              ///< status ok
  int wrong_cycle = 0;           ///< ok, but the direction is a cycle slip away
  int ambiguous = 0;             ///< status ambiguous
  int lost = 0;                  ///< any other status (no detection, low SNR, ...)
  double measured_snr_db = 0.0;  ///< mean of the front end's SNR estimates
  int correct = 0;               ///< resolved and not wrong: the samples of the statistics below
  double sigma_cos_x = 0.0;      ///< rms error over correct fixes
  double sigma_cos_y = 0.0;
  double cov_cos_xy = 0.0;          ///< mean product of the two cosine errors
  double bearing_rms_deg = 0.0;     ///< rms angle between estimated and true direction
  double bearing_rms_se_deg = 0.0;  ///< its standard error (delta method on the mean square)
  double range_rms_m = 0.0;
  double horizontal_rms_m = 0.0;  ///< at range_m
  double vertical_rms_m = 0.0;
  /// rms error of the envelope TDOA of the cross pairs (or of pair (1, 0) otherwise) over
  /// sqrt(2) x the timing Cramer-Rao bound at the set SNR: the front end's timing efficiency.
  double envelope_timing_factor = 0.0;
  [[nodiscard]] double wrong_cycle_probability() const;
  /// \brief Binomial standard error of wrong_cycle_probability() (0 when no trial).
  [[nodiscard]] double wrong_cycle_se() const;
  [[nodiscard]] double unresolved_probability() const;  ///< (wrong + ambiguous + lost) / trials
};

/// \brief Runs the real chain for one candidate and direction; set-up once, run() per SNR.
class MonteCarloRunner {
 public:
  /// \brief Throws std::invalid_argument for an invalid reply, non-unit direction, direction
  /// not below the array, or invalid settings (fewer than 1 trial, range < 1 m, reply band at
  /// or above Nyquist).
  MonteCarloRunner(const array::ArrayGeometry& geometry, const dsp::ReplySpec& reply, double sound_speed_mps,
                   const Eigen::Ref<const Eigen::Vector3d>& u_array, MonteCarloSettings settings);

  [[nodiscard]] MonteCarloPoint run(double snr_db) const;

 private:
  [[nodiscard]] std::vector<std::pair<positioning::Fix, simulation::TruthRow>> simulate(double snr_db, int realisation,
                                                                                        int pings) const;
  array::ArrayGeometry geometry_;
  dsp::ReplySpec reply_;
  double sound_speed_mps_;
  Eigen::Vector3d u_array_;
  MonteCarloSettings settings_;
  double rms_bandwidth_hz_ = 0.0;
  double fine_cosine_var_per_rad2_ = 0.0;  // largest (cos_x, cos_y) variance per rad^2 of element phase noise
};

}  // namespace usbl::design
