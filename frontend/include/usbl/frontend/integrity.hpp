#pragma once
/// \file
/// \brief Integrity checks that use the array's redundancy and the samples themselves to turn
/// wiring faults into statuses instead of confident wrong directions: the phase closure of
/// the cross (an element with inverted polarity, a reversed sweep), identical channels (a
/// copied channel), and absurd samples (a single huge finite value).

#include <usbl/array/geometry.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>

#include <Eigen/Core>

#include <complex>

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace usbl::frontend {

/// \brief Closure of the cross, wrapped to (-pi, pi]: phi_1 + phi_3 - phi_2 - phi_4 minus the
/// plane wave's k (p_1 + p_3 - p_2 - p_4) . u (zero for a cross symmetric about its centre).
/// For a plane wave it is noise only (sigma 2 sigma_phase); one inverted element makes it pi.
[[nodiscard]] double cross_phase_closure_rad(const array::ArrayGeometry& geometry, const array::CrossPairs& cross,
                                             const std::vector<double>& plane_phase_rad,
                                             const Eigen::Ref<const Eigen::Vector3d>& u_array, double k_rad_per_m);

/// \brief |closure| beyond which the phases fit no plane wave: pi/2, which is 6 sigma of the
/// closure at the 15 dB minimum SNR (sigma_phase 0.13 rad) and half of an inverted element's pi.
inline constexpr double max_cross_closure_rad = 1.5707963267948966;

/// \brief How flat the matched-filter output is around each channel's peak: the mean over
/// channels of (|y(b - m)|^2 + |y(b + m)|^2) / (2 |y(b)|^2), b the channel's peak slot in a
/// capture of `slots` x `channels` values, m = `offset_slots` (half the first null, fs / 2B).
/// A compressed pulse gives about 0.4 there; a reply that is not the replica (a reversed
/// sweep) is not compressed and gives about 1. NaN when no channel has both slots.
[[nodiscard]] double peak_flatness(std::span<const std::complex<float>> capture, std::span<const unsigned char> have,
                                   int channels, std::int64_t offset_slots);

/// \brief peak_flatness() above which the reply may not be the configured one (see
/// min_mismatch_capture_floor for sweeps).
inline constexpr double max_peak_flatness = 0.8;

/// \brief How far the matched-filter output falls anywhere in the capture: the mean over
/// channels of min |y|^2 / max |y|^2 over the slots held (`have`). NaN when no channel has a
/// non-zero slot.
[[nodiscard]] double capture_floor(std::span<const std::complex<float>> capture, std::span<const unsigned char> have,
                                   int channels);

/// \brief capture_floor() at or below which a sweep's flat peak is taken as compressed after
/// all. A second arrival inside the main lobe (the surface image of a grazing path) can make
/// the peak flat at +-1 / (2B), up to 0.95 of the peak, but the sum of two compressed pulses
/// still falls away within the capture (+-(2 x array radius / c + 4 samples + decimation),
/// +-0.3 ms for the 0.3 m cross at 96 kHz): 0.05-0.15 for the image 0.2-0.3 ms behind on the
/// shallow 200 m circle. A reversed sweep is spread smoothly over twice its duration and
/// stays near its strongest lag across the capture: 0.70-0.80 on the paper scenario's 4 kHz,
/// 5 ms sweeps. Two arrivals 0.4 ms apart can reach 0.62 without noise; they stay
/// replica_mismatch, on the side of losing a fix rather than passing a wrong waveform.
inline constexpr double min_mismatch_capture_floor = 0.4;

/// \brief Reported SNR (dB) from which a flat sweep peak may be taken as broadened. Noise
/// lowers the minimum of a flat output over the capture's ~60 lags by about 2.5 noise
/// amplitudes: at 24 dB (amplitude 0.063 of the peak) a reversed sweep's floor keeps about
/// 0.7 of its noise-free 0.70-0.80, above min_mismatch_capture_floor; lower, noise alone could
/// pass it. The surface-image floors were measured at 25-31 dB.
inline constexpr double min_broadened_snr_db = 24.0;

/// \brief Watches the samples of a recording block by block: replaces absurd samples (finite
/// but beyond `absurd_limit` times full scale) by zero and remembers where they were, and
/// remembers the blocks in which two channels are identical (and not silent).
class SampleIntegrityMonitor {
 public:
  static constexpr float kDefaultAbsurdLimit = 1000.0f;  ///< times full scale
  /// \brief Throws std::invalid_argument for channel_count < 2, a non-positive rate or limit.
  /// `within_full_scale`: every sample is known to be within [-1, 1] (integer PCM as read by
  /// dsp::WavReader), so with a limit of at least 1 no sample can be absurd and the scan for
  /// them is skipped; the identical-channel check still runs.
  SampleIntegrityMonitor(int channel_count, double sample_rate_hz, float absurd_limit = kDefaultAbsurdLimit,
                         bool within_full_scale = false);
  /// \brief `interleaved` holds frames from `first_frame` on; absurd samples are zeroed in place.
  void observe(std::span<float> interleaved, std::int64_t first_frame);
  /// \brief Gives duplicate_channel / bad_sample to the ok (and otherwise usable) fixes whose
  /// reply, from t_tx_s to t_rx_s + `reply_duration_s`, touches an identical block or an absurd
  /// sample, and returns one warning per fault naming the channels.
  [[nodiscard]] std::vector<std::string> apply(std::vector<positioning::Fix>& fixes,
                                               const io::SystemConfig& config) const;

  [[nodiscard]] std::size_t absurd_sample_count() const { return absurd_frames_.size(); }

 private:
  struct IdenticalBlock {
    std::int64_t first_frame = 0;
    std::int64_t frame_count = 0;
    int channel_a = 0;  ///< 0-based
    int channel_b = 0;
  };
  int channels_;
  double sample_rate_hz_;
  float absurd_limit_;
  bool skip_absurd_scan_;
  std::vector<std::pair<std::int64_t, int>> absurd_frames_;  ///< (frame, 0-based channel)
  std::vector<IdenticalBlock> identical_;
  std::int64_t blocks_seen_ = 0;
};

/// \brief The warning for a recording whose pings often fail the cross closure (none below 3
/// pings and 5 % of the detected ones); it names the element pair whose phase disagrees with
/// its time difference, the suspect channels.
[[nodiscard]] std::vector<std::string> closure_warnings(const std::vector<positioning::Fix>& fixes,
                                                        const io::SystemConfig& config);

}  // namespace usbl::frontend
