#pragma once
/// \file
/// \brief The signal front end: a multichannel recording becomes one Fix per ping and
/// transponder (issue 3; method in docs/front-end.md).
///
/// Per ping p and transponder k the search window covers reply start times (at the
/// acoustic centre) from `t_tx + turnaround` (range 0) to where the next ping's reply could
/// begin (`t_tx(p+1) + turnaround`; for the last ping of an explicit list, one previous
/// interval later, or the end of the recording), narrowed by `processing.max_range_m`
/// (`t_tx + turnaround + 2 R_max / c`). Lags whose full reply would not fit in the
/// recording are excluded; a window with no such lag is `outside_recording`.
///
/// Memory: the recording is streamed in blocks of `fft_size` frames. The state is
/// O(fft_size x channels x (1 + 2 x transponders)) samples for the filter bank, plus per open
/// window (at most two per transponder) a (2K+1) x channels capture around the best peak
/// (around up to 10 regional peaks with `processing.first_arrival_db`)
/// (K = element spread in samples) and at most 2 x 16384 noise-power samples per channel; it does
/// not grow with the length of the recording or of the ping interval. memory_bound_bytes()
/// states it for a configuration. The fixes themselves (one small struct per ping and
/// transponder) are the only thing that grows.

#include <usbl/array/cycle_resolution.hpp>
#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/positioning/config.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>

#include <complex>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace usbl::positioning {

/// \brief Tuning of the front end beyond the configuration file.
struct FrontEndOptions {
  /// FFT size of the matched filter (power of two); 0 picks the smallest power of two
  /// >= max(8192, 4 x the longest replica).
  std::size_t fft_size = 0;
  /// Envelope-timing std used by the cycle search = this factor x the Cramer-Rao value
  /// 1/(2 pi B_rms sqrt(2 SNR)); covers the inefficiency of 3-point interpolation
  /// (measured ratio 0.97-1.04 at >= 30 dB, docs/front-end.md; 1.2 leaves room for the
  /// low-SNR threshold region).
  double coarse_sigma_factor = 1.2;
  array::CycleResolverSettings cycles;
  /// |sample| at or above this inside a reply marks the fix `clipped`.
  double clip_level = 0.9999;
};

/// \brief Streams a recording through the matched filters and turns each ping's search
/// window into a Fix.
class PingProcessor {
 public:
  /// \brief Throws std::invalid_argument when the channel count differs from the number of
  /// array elements, a reply band reaches Nyquist, or the settings are invalid (the message
  /// names the value).
  PingProcessor(const SystemConfig& config, double sample_rate_hz, int channel_count, std::int64_t frame_count,
                FrontEndOptions options = {});
  ~PingProcessor();
  PingProcessor(const PingProcessor&) = delete;
  PingProcessor& operator=(const PingProcessor&) = delete;

  /// \brief Feeds interleaved frames (any count, in order); frames beyond frame_count are ignored.
  void push(std::span<const float> interleaved);
  /// \brief Completes the stream (missing frames count as silence) and returns one fix per
  /// ping and transponder, ping-major. With navigation, fixes get p_local_m at t_rx (or status
  /// no_navigation when the navigation does not cover t_rx), and with
  /// `processing.doppler_from_navigation` ok fixes are corrected for the acoustic centre's
  /// radial speed (transponders static): the range-Doppler coupling of the matched-filter
  /// peak is removed from t_rx and the moving-aperture scaling 1/eta from the cosines.
  [[nodiscard]] std::vector<Fix> finish(const Navigation* navigation = nullptr);

  [[nodiscard]] std::size_t fft_size() const;
  [[nodiscard]] std::size_t ping_count() const { return pings_.size(); }
  /// \brief Upper bound of the front end's working memory in bytes (see file comment).
  [[nodiscard]] std::size_t memory_bound_bytes() const;

 private:
  struct Candidate;
  struct Window;
  struct TransponderState;
  void run_block();
  void update_window(Window& w, std::size_t transponder, std::int64_t block_start);
  Fix finalise(Window& w) const;
  void correct_doppler(Fix& f, const Navigation& navigation, const VesselPose& pose) const;
  void activate_windows(std::int64_t upto_lag);

  SystemConfig config_;
  array::ArrayGeometry geometry_;
  double sample_rate_hz_;
  int channels_;
  std::int64_t frame_count_;
  FrontEndOptions options_;
  std::unique_ptr<dsp::MatchedFilterBank> bank_;
  std::vector<array::CycleResolver> resolvers_;
  std::vector<double> rms_bandwidth_hz_;
  std::vector<double> doppler_coupling_s_;                  // per transponder, when doppler_from_navigation
  std::vector<std::int64_t> first_arrival_region_samples_;  // per transponder; 0 = strongest peak only
  std::vector<std::size_t> replica_length_;
  std::vector<double> pings_;        // t_tx per ping
  std::int64_t spread_samples_ = 0;  // K
  // Streaming state.
  std::vector<std::vector<float>> pending_;  // per channel, samples from block_start_
  std::int64_t block_start_ = 0;
  std::int64_t frames_seen_ = 0;
  std::vector<std::vector<std::vector<std::complex<float>>>> outputs_;  // [transponder][channel][lag]
  std::vector<std::vector<std::vector<std::complex<float>>>> tails_;    // last K lags of previous block
  std::deque<std::pair<std::int64_t, std::int64_t>> clipped_runs_;      // [first, last] sample index
  std::vector<std::unique_ptr<Window>> waiting_;                        // sorted by start lag
  std::size_t next_waiting_ = 0;
  std::vector<std::unique_ptr<Window>> active_;
  std::vector<Fix> fixes_;
};

/// \brief The defaults, overridden by the configuration's optional `processing:` keys
/// (fft_size, coarse_sigma_factor, cycle_decision_margin).
[[nodiscard]] FrontEndOptions front_end_options(const ProcessingConfig& processing);

/// \brief Reads a whole recording block by block through a PingProcessor configured with
/// front_end_options(config.processing). Throws dsp::WavError, or InputError naming the file
/// when its channel count or sample rate does not suit the configuration. `progress`
/// (optional) receives the fraction done.
[[nodiscard]] std::vector<Fix> process_recording(const SystemConfig& config, dsp::WavReader& reader,
                                                 const Navigation* navigation,
                                                 const std::function<void(double)>& progress = {});

}  // namespace usbl::positioning
