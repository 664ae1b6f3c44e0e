#pragma once
/// \file
/// \brief Streaming sample-health monitor of a multichannel recording: runs of
/// exact zeros (dropouts), runs of one repeated non-zero value (a stuck converter), a DC
/// level over a window and dead channels (rms far below the other channels' over a window).
///
/// The monitor only records where the faults are, as spans of sample indices per channel;
/// what a fault means for a fix is the caller's decision (frontend::PingProcessor marks
/// the fixes whose reply overlaps a fault). Memory grows with the number of fault episodes,
/// not with the recording: adjacent windows with the same fault on a channel merge into one
/// span, so a channel dead for three hours is one record.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace usbl::dsp {

/// \brief What is wrong with a stretch of one channel.
enum class ChannelFault {
  dropout,    ///< at least min_zero_run_samples consecutive exact zeros
  stuck,      ///< at least min_stuck_run_samples consecutive equal non-zero values
  dc_offset,  ///< |mean| over a window above dc_limit (full scale = 1)
  dead,       ///< rms over a window below dead_ratio x the median rms of the other channels
};

[[nodiscard]] std::string_view to_string(ChannelFault fault);

/// \brief Thresholds of the monitor; validate() throws std::invalid_argument naming the value.
struct ChannelHealthSettings {
  std::int64_t min_zero_run_samples = 16;   ///< noise never gives 16 exact zeros in a row
  std::int64_t min_stuck_run_samples = 16;  ///< nor 16 equal non-zero values
  std::int64_t window_samples = 2048;       ///< window of the DC and rms statistics
  double dc_limit = 0.01;                   ///< |mean| in full-scale units
  double dead_ratio = 0.0316;               ///< -30 dB in amplitude
  /// Every sample is a 16-bit code k / 32768 (a PCM16 file): the sums over a window of at
  /// most 2^23 samples are then exact in doubles in any order, so they may be split into
  /// independent partial sums (the same doubles, fewer latency-bound steps). Must be false
  /// for any other samples; the default is the general path.
  bool samples_are_16_bit_codes = false;
  void validate() const;
};

/// \brief One fault on one channel over samples [first, last] (inclusive).
struct FaultSpan {
  ChannelFault fault = ChannelFault::dropout;
  int channel = 0;
  std::int64_t first = 0;
  std::int64_t last = 0;
};

/// \brief Feed interleaved frames in order with push(), call finish() after the last one,
/// then ask faults_in() which faults touch a stretch of samples.
class ChannelHealthMonitor {
 public:
  /// \brief Throws std::invalid_argument for fewer than 1 channel or invalid settings.
  ChannelHealthMonitor(int channel_count, ChannelHealthSettings settings = {});

  /// \brief Interleaved frames (a whole number of frames), continuing the stream.
  void push(std::span<const float> interleaved);
  /// \brief Closes open runs and evaluates the last (partial) window if it holds at least
  /// half a window; further push() calls are an error.
  void finish();

  /// \brief Faults on `channel` (or any channel when channel < 0) overlapping samples
  /// [first, last]; only faults already closed (or closed by finish()) are seen.
  [[nodiscard]] std::vector<FaultSpan> faults_in(std::int64_t first, std::int64_t last, int channel = -1) const;
  /// \brief Every recorded fault, in the order they were closed.
  [[nodiscard]] const std::vector<FaultSpan>& faults() const { return faults_; }
  [[nodiscard]] std::int64_t frames_seen() const { return frames_seen_; }

 private:
  struct Run {
    std::int64_t start = -1;  // first sample of the current run of equal values
    float value = 0.0f;
  };
  void close_run(int channel, std::int64_t end_exclusive);
  void track_runs(std::size_t channel, const float* x, std::int64_t from, std::int64_t to, std::int64_t first_frame);
  template <std::size_t C>
  void push_segment(const float* x, std::int64_t segment, std::int64_t history);
  void close_window(std::int64_t end_exclusive);
  void record(ChannelFault fault, int channel, std::int64_t first, std::int64_t last);

  int channels_;
  ChannelHealthSettings settings_;
  bool exact_in_any_order_ = false;  // 16-bit codes in windows short enough for exact sums
  std::int64_t frames_seen_ = 0;
  bool finished_ = false;
  std::vector<Run> runs_;
  std::vector<double> sum_, sum_squares_;
  std::int64_t window_start_ = 0;
  std::vector<FaultSpan> faults_;
};

}  // namespace usbl::dsp
