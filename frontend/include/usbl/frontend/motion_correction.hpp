#pragma once
/// \file
/// \brief Moving-array corrections of the front end's fixes (docs/front-end.md,
/// "Moving array").
///
/// A receiver moving toward a static transponder at radial speed s_closing_mps hears the
/// reply time-scaled by eta = 1 + s_closing / c. Four effects follow, all removed here:
///  1. the matched-filter peak moves by coupling x (eta - 1), an HFM's by coupling x (1 - 1/eta)
///     (dsp::doppler_coupling_s, dsp::doppler_peak_shift_s);
///  2. the wave crosses the moving aperture at c + s, so TDOAs and phase differences are
///     1/eta of the geometric ones: the cosines come out divided by eta;
///  3. Eq. 10 gives the mean of the outbound and return legs, the position at t_rx needs
///     the return leg (longer by range_rate x (t_rx - t_tx) / 2);
///  4. the phase differences average over the reply, so the direction is the one at the
///     reply's frequency-weighted energy centroid t_rx + epoch (2.595 ms for a 12-16 kHz
///     5 ms up-chirp: its later, higher frequencies count more), while the fix is
///     time-tagged t_rx: a turning vessel (0.05 rad/s) turns 0.007 deg in between. The
///     direction is moved from the attitude and position at t_rx + epoch to those at t_rx
///     with the navigation (the installation cancels to first order). The position step is
///     the vessel velocity (a straight-line fit over the navigation window) x epoch, not the
///     difference of two interpolated positions: with white 10 mm position noise at 20 Hz
///     that difference is 0.7 mm of noise for a 5 mm step, 7e-5 in a cosine at 10 m.
///
/// The radial speed is the navigation's (acoustic-centre velocity by a straight-line fit over
/// +-window/2, dotted with the measured direction rotated into G by the configured
/// installation) anchored to the fixes' own ranges where they allow: a quadratic fitted to the
/// same transponder's Eq. 10 ranges minus the integral of the navigation's rate within
/// +-window/2 (outliers removed) gives the navigation's error, which is removed. The
/// navigation supplies the shape (turns, heave), the ranges the level (immune to the
/// installation error that biases the navigation's projection by up to 5 % of the speed).
/// Without navigation rates in the window the quadratic fits the ranges alone; without enough
/// fixes the navigation's rate is used as it is. A tracked moving reference's velocity (its
/// track, io::ReferenceTrack) is left out of the aperture compression, enters the return leg
/// over the turnaround only and steps the epoch's position back to where its reply started
/// (docs/front-end.md, "A moving reference").

#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>

#include <cstddef>
#include <optional>
#include <vector>

namespace usbl::frontend {

/// \brief Where a fix's radial speed came from: `range_rate` = the same transponder's ranges
/// around the fix (anchoring the navigation's rate when it covers the window), `navigation` =
/// the navigation's rate alone (too few fixes in the window).
enum class RadialSpeedSource { range_rate, navigation };

/// \brief Tuning of the moving-array corrections.
struct MotionCorrectionSettings {
  /// Span of the same transponder's fixes fitted for the range rate (s, centred on the fix).
  double range_rate_window_s = 2.0;
  /// Fewest fixes (the fix itself included) in that span for a range-rate estimate.
  std::size_t min_range_rate_fixes = 3;
  /// Ranges further than this from the first fitted line are dropped before the refit (m).
  double range_rate_outlier_m = 0.05;
  /// Span of navigation fitted for the acoustic-centre velocity (s, centred on the fix).
  double navigation_velocity_window_s = 1.0;
};

/// \brief The corrections one fix received (for tests and reports).
struct MotionCorrectionRecord {
  double eta = 1.0;  ///< 1 + closing speed / c
  RadialSpeedSource source = RadialSpeedSource::navigation;
  double epoch_s = 0.0;  ///< direction epoch after t_rx
};

/// \brief Applies the corrections above to ok fixes; set up once per configuration.
class MotionCorrector {
 public:
  /// \brief Throws std::invalid_argument for non-positive windows or fewer than 2 range-rate fixes.
  explicit MotionCorrector(const io::SystemConfig& config, MotionCorrectionSettings settings = {});

  /// \brief Corrects every ok fix whose t_rx (and t_rx + epoch) the navigation covers within
  /// `max_gap_s`; other fixes are left as they are. `fixes` in any order. Returns one record
  /// per fix (empty where nothing was done).
  std::vector<std::optional<MotionCorrectionRecord>> apply(std::vector<positioning::Fix>& fixes,
                                                           const positioning::Navigation& navigation,
                                                           std::optional<double> max_gap_s = std::nullopt) const;

  /// \brief Direction epoch of transponder k's reply after its first sample (s): its energy
  /// centroid weighted by the instantaneous frequency (T/2 + 95 us for 12-16 kHz in 5 ms).
  [[nodiscard]] double epoch_s(std::size_t transponder) const { return epoch_s_[transponder]; }
  /// \brief Peak shift per unit (eta - 1) of transponder k's reply (s).
  [[nodiscard]] double coupling_s(std::size_t transponder) const { return coupling_s_[transponder]; }

 private:
  /// The two measures of a fix's range rate (m/s): the ranges' fit and the navigation's.
  struct MeasuredRates {
    std::optional<double> range_rate_mps;
    std::optional<double> navigation_rate_mps;
  };
  /// The speeds a fix is corrected with: the array's closing speed on the reply (m/s), a
  /// tracked reference's velocity in G and its share along the line of sight.
  struct RadialSpeeds {
    double closing_mps = 0.0;
    double reference_radial_mps = 0.0;
    std::optional<Eigen::Vector3d> v_reference_local_mps;
    RadialSpeedSource source = RadialSpeedSource::navigation;
  };
  /// Steps (1)-(3) of a fix: the corrected t_rx and Eq. 10 range, and the position in U at the
  /// direction epoch (empty when the corrected direction or range does not exist).
  struct EpochFix {
    double t_rx_s = 0.0;
    double slant_range_m = 0.0;
    std::optional<Eigen::Vector3d> p_array_m;
  };

  [[nodiscard]] std::optional<MotionCorrectionRecord> correct_fix(positioning::Fix& fix, std::size_t transponder,
                                                                  MeasuredRates rates,
                                                                  const positioning::Navigation& navigation,
                                                                  std::optional<double> max_gap_s) const;
  [[nodiscard]] std::optional<RadialSpeeds> radial_speeds(const positioning::Fix& fix, std::size_t transponder,
                                                          MeasuredRates rates,
                                                          const positioning::Navigation& navigation,
                                                          std::optional<double> max_gap_s) const;
  [[nodiscard]] EpochFix fix_at_epoch(const positioning::Fix& fix, std::size_t transponder, const RadialSpeeds& speeds,
                                      double eta) const;
  /// Step (4): the position at the epoch moved from the pose at t_rx + epoch to the pose at t_rx.
  [[nodiscard]] Eigen::Vector3d p_array_at_rx_m(const Eigen::Vector3d& p_epoch_array_m, double t_rx_s, double epoch_s,
                                                const std::optional<Eigen::Vector3d>& v_reference_local_mps,
                                                const positioning::Navigation& navigation,
                                                std::optional<double> max_gap_s) const;
  /// Each listed fix's range rate from the same transponder's ranges (`order`: per transponder,
  /// fix indices sorted by t_rx); empty where they do not give one.
  [[nodiscard]] std::vector<std::optional<double>> range_rates_mps(
      const std::vector<positioning::Fix>& fixes, const std::vector<std::vector<std::size_t>>& order,
      const std::vector<std::optional<double>>& navigation_rate_mps) const;
  [[nodiscard]] std::optional<double> range_rate_mps(const std::vector<const positioning::Fix*>& same_transponder,
                                                     const std::vector<std::optional<double>>& navigation_rate_mps,
                                                     std::size_t index) const;
  [[nodiscard]] std::optional<double> navigation_range_rate_mps(const positioning::Fix& fix,
                                                                const positioning::Navigation& navigation,
                                                                std::optional<double> max_gap_s) const;
  /// The point whose velocity velocity_local_mps() fits.
  enum class TrackedPoint { acoustic_centre, vessel_origin };
  [[nodiscard]] std::optional<Eigen::Vector3d> velocity_local_mps(const positioning::Navigation& navigation, double t_s,
                                                                  TrackedPoint point) const;

  io::SystemConfig config_;
  MotionCorrectionSettings settings_;
  std::vector<double> coupling_s_;
  std::vector<double> epoch_s_;
};

}  // namespace usbl::frontend
