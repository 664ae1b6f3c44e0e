#include <usbl/dsp/channel_health.hpp>

#include "cpu_features.hpp"

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace usbl::dsp {
namespace {
// The smallest multiple of `step` (> 0) at or above `value`.
std::int64_t ceil_multiple(std::int64_t value, std::int64_t step) {
  const std::int64_t q = value / step;
  return (q * step < value ? q + 1 : q) * step;
}

// Non-zero when some channel c has now[c] == p[c] == q[c] == r[c] (float equality: -0 equals
// +0, NaN equals nothing). Four floats at a time in SSE2 (every x86-64 has it); the scalar
// form compiles to a compare and two flag tests per sample.
template <std::size_t C>
int all_three_equal(const float* now, const float* p, const float* q, const float* r) {
#ifdef __SSE2__
  if constexpr (C % 4 == 0) {
    int found = 0;
    for (std::size_t c = 0; c < C; c += 4) {
      const __m128 v = _mm_loadu_ps(now + c);
      const __m128 same =
          _mm_and_ps(_mm_and_ps(_mm_cmpeq_ps(v, _mm_loadu_ps(p + c)), _mm_cmpeq_ps(v, _mm_loadu_ps(q + c))),
                     _mm_cmpeq_ps(v, _mm_loadu_ps(r + c)));
      found |= _mm_movemask_ps(same);
    }
    return found;
  }
#endif
  int found = 0;
  for (std::size_t c = 0; c < C; ++c) {
    const float v = now[c];
    found |= static_cast<int>(v == p[c]) & static_cast<int>(v == q[c]) & static_cast<int>(v == r[c]);
  }
  return found;
}

// Sums of k / 2^15 and k^2 / 2^30 over at most 2^23 samples are multiples of 2^-30 below
// 2^23: every partial sum is exact, so partial sums per slot of a flat group of 16 samples
// (16 / C frames; a contiguous loop that vectorises) give the same doubles in any order and
// on any vector width. Returns the frames summed (whole groups); the rest is the caller's.
template <std::size_t C>
[[gnu::always_inline]] inline std::int64_t code_sums_body(const float* x, std::int64_t frames,
                                                          std::array<double, C>& sum, std::array<double, C>& squares) {
  constexpr std::size_t kGroup = 16;
  static_assert(kGroup % C == 0);
  constexpr auto kFrames = static_cast<std::int64_t>(kGroup / C);
  std::array<double, kGroup> sum_g{}, squares_g{};
  std::int64_t f = 0;
  for (; f + kFrames <= frames; f += kFrames) {
    const float* group = x + static_cast<std::size_t>(f) * C;
    for (std::size_t i = 0; i < kGroup; ++i) {
      const auto v = static_cast<double>(group[i]);
      sum_g[i] += v;
      squares_g[i] += v * v;
    }
  }
  for (std::size_t i = 0; i < kGroup; ++i) {
    sum[i % C] += sum_g[i];
    squares[i % C] += squares_g[i];
  }
  return f;
}

#ifdef USBL_DSP_AVX2_VARIANTS
// The same loop compiled for AVX2 (four doubles a step instead of two), used when the CPU has
// it; FMA is not enabled, so every product and sum is the one of the default build.
template <std::size_t C>
[[gnu::target("avx2")]] std::int64_t code_sums_avx2(const float* x, std::int64_t frames, std::array<double, C>& sum,
                                                    std::array<double, C>& squares) {
  return code_sums_body<C>(x, frames, sum, squares);
}
#endif

template <std::size_t C>
std::int64_t add_16_bit_code_sums(const float* x, std::int64_t frames, std::array<double, C>& sum,
                                  std::array<double, C>& squares) {
#ifdef USBL_DSP_AVX2_VARIANTS
  if (detail::cpu_has_avx2()) return code_sums_avx2<C>(x, frames, sum, squares);
#endif
  return code_sums_body<C>(x, frames, sum, squares);
}
}  // namespace

std::string_view to_string(ChannelFault fault) {
  switch (fault) {
    case ChannelFault::dropout:
      return "dropout";
    case ChannelFault::stuck:
      return "stuck";
    case ChannelFault::dc_offset:
      return "dc_offset";
    case ChannelFault::dead:
      return "dead";
  }
  return "unknown";
}

void ChannelHealthSettings::validate() const {
  if (min_zero_run_samples < 2) {
    throw std::invalid_argument("min_zero_run_samples must be >= 2, got " + std::to_string(min_zero_run_samples));
  }
  if (min_stuck_run_samples < 2) {
    throw std::invalid_argument("min_stuck_run_samples must be >= 2, got " + std::to_string(min_stuck_run_samples));
  }
  if (window_samples < 16) {
    throw std::invalid_argument("window_samples must be >= 16, got " + std::to_string(window_samples));
  }
  if (!(dc_limit > 0.0) || !std::isfinite(dc_limit)) {
    throw std::invalid_argument("dc_limit must be positive, got " + std::to_string(dc_limit));
  }
  if (!(dead_ratio > 0.0 && dead_ratio < 1.0)) {
    throw std::invalid_argument("dead_ratio must be in (0, 1), got " + std::to_string(dead_ratio));
  }
}

ChannelHealthMonitor::ChannelHealthMonitor(int channel_count, ChannelHealthSettings settings)
    : channels_(channel_count), settings_(settings) {
  if (channel_count < 1)
    throw std::invalid_argument("channel count must be >= 1, got " + std::to_string(channel_count));
  settings_.validate();
  exact_in_any_order_ = settings_.samples_are_16_bit_codes && settings_.window_samples <= (std::int64_t{1} << 23);
  runs_.assign(static_cast<std::size_t>(channels_), {});
  sum_.assign(static_cast<std::size_t>(channels_), 0.0);
  sum_squares_.assign(static_cast<std::size_t>(channels_), 0.0);
}

void ChannelHealthMonitor::record(ChannelFault fault, int channel, std::int64_t first, std::int64_t last) {
  // Window faults of consecutive windows merge; look back over the few faults the last
  // window can have added (at most two per channel).
  const std::size_t look_back = std::min<std::size_t>(faults_.size(), 4 * static_cast<std::size_t>(channels_));
  for (std::size_t k = 0; k < look_back; ++k) {
    FaultSpan& f = faults_[faults_.size() - 1 - k];
    if (f.fault == fault && f.channel == channel && f.last + 1 >= first) {
      f.last = std::max(f.last, last);
      return;
    }
  }
  faults_.push_back({fault, channel, first, last});
}

void ChannelHealthMonitor::close_run(int channel, std::int64_t end_exclusive) {
  Run& run = runs_[static_cast<std::size_t>(channel)];
  if (run.start < 0) return;
  const std::int64_t length = end_exclusive - run.start;
  if (run.value == 0.0f) {
    if (length >= settings_.min_zero_run_samples) record(ChannelFault::dropout, channel, run.start, end_exclusive - 1);
  } else if (length >= settings_.min_stuck_run_samples) {
    record(ChannelFault::stuck, channel, run.start, end_exclusive - 1);
  }
}

void ChannelHealthMonitor::close_window(std::int64_t end_exclusive) {
  const auto n = static_cast<double>(end_exclusive - window_start_);
  std::vector<double> rms(static_cast<std::size_t>(channels_));
  for (int ch = 0; ch < channels_; ++ch) {
    const auto c = static_cast<std::size_t>(ch);
    const double mean = sum_[c] / n;
    // rms about the mean: a DC offset is reported as such, not as a live channel.
    rms[c] = std::sqrt(std::max(0.0, sum_squares_[c] / n - mean * mean));
    if (std::abs(mean) > settings_.dc_limit) record(ChannelFault::dc_offset, ch, window_start_, end_exclusive - 1);
  }
  if (channels_ >= 3) {
    // Dead: far below the median of the others (a median, so one loud channel does not
    // make the rest look dead). Needs at least two others to compare with.
    for (int ch = 0; ch < channels_; ++ch) {
      std::vector<double> others;
      for (int j = 0; j < channels_; ++j) {
        if (j != ch) others.push_back(rms[static_cast<std::size_t>(j)]);
      }
      const auto mid = others.begin() + static_cast<std::ptrdiff_t>(others.size() / 2);
      std::nth_element(others.begin(), mid, others.end());
      double median = *mid;
      if (others.size() % 2 == 0) median = 0.5 * (median + *std::max_element(others.begin(), mid));
      if (median > 0.0 && rms[static_cast<std::size_t>(ch)] < settings_.dead_ratio * median) {
        record(ChannelFault::dead, ch, window_start_, end_exclusive - 1);
      }
    }
  }
  std::fill(sum_.begin(), sum_.end(), 0.0);
  std::fill(sum_squares_.begin(), sum_squares_.end(), 0.0);
  window_start_ = end_exclusive;
}

// One channel's run tracking over frames [from, to) of a segment, sample by sample: a run
// that reaches shortest_run samples is handed to close_run() when it ends.
void ChannelHealthMonitor::track_runs(std::size_t ch, const float* x, std::int64_t from, std::int64_t to,
                                      std::int64_t first_frame) {
  const auto c = static_cast<std::size_t>(channels_);
  const std::int64_t shortest_run = std::min(settings_.min_zero_run_samples, settings_.min_stuck_run_samples);
  Run& run = runs_[ch];
  std::int64_t start = run.start;
  float value = run.value;
  for (std::int64_t f = from; f < to; ++f) {
    const float v = x[static_cast<std::size_t>(f) * c + ch];
    if (v != value || start < 0) {
      const std::int64_t n = first_frame + f;
      if (start >= 0 && n - start >= shortest_run) {
        run.start = start;
        run.value = value;
        close_run(static_cast<int>(ch), n);
      }
      start = n;
      value = v;
    }
  }
  run.start = start;
  run.value = value;
}

// A segment of C interleaved channels (C known at compile time), frame by frame so the C
// channels' sums are independent chains in vector lanes; each channel still adds its samples
// in frame order, so the sums are the same doubles as a channel-by-channel loop's for any
// sample format. Runs: with P = S / 2 (S = shortest_run, so 2P <= S), a run of at least S
// equal samples whose last frame is r1 holds frames r1 - 2P + 1 .. r1, and some multiple j of
// P lies in r1 - P + 1 .. r1, where x[j] == x[j-1] == x[j-h] == x[j-P] (h = P / 2). So testing
// only every P-th frame still finds every such run ending at or after frame a: where the test
// passes nowhere, no run reaching S samples ends in [a, b), only frames up to a (which may end
// the run carried in) need the sample-by-sample logic, and the run state at b is the last
// value change. When the test passes somewhere (a real run, or, rarely, three equalities in
// noise) every channel takes the sample-by-sample loop for the segment.
template <std::size_t C>
void ChannelHealthMonitor::push_segment(const float* x, std::int64_t segment, std::int64_t history) {
  const std::int64_t shortest_run = std::min(settings_.min_zero_run_samples, settings_.min_stuck_run_samples);
  const std::int64_t stride = std::max<std::int64_t>(1, shortest_run / 2), mid = std::max<std::int64_t>(1, stride / 2);
  std::array<double, C> sum{}, squares{};
  std::int64_t f = 0;
  if (exact_in_any_order_) f = add_16_bit_code_sums<C>(x, segment, sum, squares);
  for (; f < segment; ++f) {
    const float* frame = x + static_cast<std::size_t>(f) * C;
    for (std::size_t ch = 0; ch < C; ++ch) {
      sum[ch] += frame[ch];
      squares[ch] += static_cast<double>(frame[ch]) * frame[ch];
    }
  }
  for (std::size_t ch = 0; ch < C; ++ch) {
    sum_[ch] += sum[ch];
    sum_squares_[ch] += squares[ch];
  }
  // The frames before a (S - 1 frames into the stream or the push) are followed sample by sample.
  const std::int64_t far = shortest_run - 1;
  std::int64_t a = std::max<std::int64_t>(0, far - history);
  for (std::size_t ch = 0; ch < C; ++ch) {
    if (runs_[ch].start < 0) a = std::max<std::int64_t>(a, 1);
  }
  a = std::min(a, segment);
  // One flag for all channels (C lanes of a frame at once): when it is set, every channel of
  // the segment takes the sample-by-sample loop. The tested frames j from a - P + 1 on look
  // back to j - P >= a - 2P + 1 >= -history: within the push. A segment shorter than a goes
  // sample by sample anyway (and a, cut to its length, no longer bounds the look-back).
  int suspect = 0;
  const std::int64_t first_tested = a < segment ? ceil_multiple(a - stride + 1, stride) : segment;
  for (std::int64_t j = first_tested; j < segment; j += stride) {
    const float* now = x + j * static_cast<std::ptrdiff_t>(C);
    suspect |= all_three_equal<C>(now, now - static_cast<std::ptrdiff_t>(C), now - mid * static_cast<std::ptrdiff_t>(C),
                                  now - stride * static_cast<std::ptrdiff_t>(C));
  }
  for (std::size_t ch = 0; ch < C; ++ch) {
    if (suspect != 0 || a >= segment) {
      track_runs(ch, x, 0, segment, frames_seen_);
      continue;
    }
    track_runs(ch, x, 0, a + 1, frames_seen_);
    // From a + 1 on every run is shorter than S: the run state at the end is the last change.
    std::int64_t g = segment - 1;
    while (g > a && x[static_cast<std::size_t>(g) * C + ch] == x[static_cast<std::size_t>(g - 1) * C + ch]) --g;
    Run& run = runs_[ch];
    if (g > a) run.start = frames_seen_ + g;
    run.value = x[static_cast<std::size_t>(segment - 1) * C + ch];
  }
}

void ChannelHealthMonitor::push(std::span<const float> interleaved) {
  if (finished_) throw std::logic_error("ChannelHealthMonitor::push after finish");
  const auto c = static_cast<std::size_t>(channels_);
  if (interleaved.size() % c != 0) {
    throw std::invalid_argument("ChannelHealthMonitor::push: " + std::to_string(interleaved.size()) +
                                " samples is not a whole number of " + std::to_string(c) + "-channel frames");
  }
  const auto frames = static_cast<std::int64_t>(interleaved.size() / c);
  std::int64_t done = 0;
  // Segments that end at a window boundary.
  while (done < frames) {
    const std::int64_t segment = std::min(frames - done, window_start_ + settings_.window_samples - frames_seen_);
    const float* x = interleaved.data() + static_cast<std::size_t>(done) * c;
    if (c == 4) {
      push_segment<4>(x, segment, done);
    } else if (c == 8) {
      push_segment<8>(x, segment, done);
    } else {
      for (std::size_t ch = 0; ch < c; ++ch) {
        double sum = 0.0, squares = 0.0;
        for (std::int64_t f = 0; f < segment; ++f) {
          const float v = x[static_cast<std::size_t>(f) * c + ch];
          sum += v;
          squares += static_cast<double>(v) * v;
        }
        sum_[ch] += sum;
        sum_squares_[ch] += squares;
        track_runs(ch, x, 0, segment, frames_seen_);
      }
    }
    done += segment;
    frames_seen_ += segment;
    if (frames_seen_ - window_start_ >= settings_.window_samples) close_window(frames_seen_);
  }
}

void ChannelHealthMonitor::finish() {
  if (finished_) return;
  finished_ = true;
  for (int ch = 0; ch < channels_; ++ch) close_run(ch, frames_seen_);
  if (2 * (frames_seen_ - window_start_) >= settings_.window_samples) close_window(frames_seen_);
}

std::vector<FaultSpan> ChannelHealthMonitor::faults_in(std::int64_t first, std::int64_t last, int channel) const {
  std::vector<FaultSpan> found;
  for (const auto& f : faults_) {
    if ((channel < 0 || f.channel == channel) && f.first <= last && f.last >= first) found.push_back(f);
  }
  return found;
}

}  // namespace usbl::dsp
