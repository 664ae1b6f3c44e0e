#include <usbl/core/errors.hpp>
#include <usbl/frontend/fix_placement.hpp>
#include <usbl/frontend/integrity.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>

#include <usbl/array/plane_wave.hpp>
#include <usbl/core/units.hpp>
#include <usbl/dsp/detection.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/positioning/fix_geometry.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace usbl::frontend {
namespace {

constexpr std::size_t kNoiseSampleCap = 16384;  // per channel; halved (decimated) when reached
constexpr std::int64_t kNoiseInitialStep = 8;   // every 8th lag: adjacent lags are correlated anyway
// Noise samples every 4th grid lag: the grid runs at about 3 to 6 times the reply's band, and
// |y|^2 of noise stays correlated over about fs / B lags (a 4 kHz sweep at 192 kHz: 48 lags),
// so the median of every 4th grid lag scatters only ~7 % more than that of every grid lag
// (4.8 % and 5.1 % relative sd of the median over a 0.19 s window) at a quarter of the cost.
constexpr std::int64_t kNoiseGridStride = 4;
constexpr std::size_t kMaxCandidates = 8;  // regional maxima kept per window (first-arrival mode)

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

std::int64_t ceil_div(std::int64_t a, std::int64_t b) {
  return -floor_div(-a, b);
}

// |x| >= level (x a finite float, level > 0 a double) as a compare of the magnitude's bit
// pattern with that of the smallest float at or above level: for non-negative floats the
// patterns, as signed integers, are in the values' order, and integer compares vectorise.
std::int32_t magnitude_bits_at_or_above(double level) {
  if (!(level <= std::numeric_limits<float>::max())) {
    return std::bit_cast<std::int32_t>(std::numeric_limits<float>::infinity());
  }
  float t = static_cast<float>(level);
  if (static_cast<double>(t) < level) t = std::nextafter(t, std::numeric_limits<float>::infinity());
  return std::bit_cast<std::int32_t>(t);
}

bool any_magnitude_bits_at_or_above(const float* x, std::size_t n, std::int32_t threshold_bits) {
  std::int32_t found = 0;
  for (std::size_t j = 0; j < n; ++j) {
    found |= static_cast<std::int32_t>((std::bit_cast<std::int32_t>(x[j]) & 0x7fffffff) >= threshold_bits);
  }
  return found != 0;
}

std::vector<double> ping_times(const io::PingSchedule& schedule, double duration_s) {
  std::vector<double> times;
  if (!schedule.times_s.empty()) return schedule.times_s;
  if (!(schedule.interval_s > 0.0)) {
    throw std::invalid_argument("pings.interval_s must be positive, got " + std::to_string(schedule.interval_s));
  }
  for (std::size_t i = 0;; ++i) {
    const double t = schedule.first_s + static_cast<double>(i) * schedule.interval_s;
    if (t >= duration_s) break;
    times.push_back(t);
  }
  return times;
}

// The lag beyond which the replica's autocorrelation stays below first_arrival_db of its
// peak, plus the element spread (element arrivals spread the combined statistic).
std::int64_t first_arrival_region_samples(const dsp::ReplySpec& reply, double sample_rate_hz, double first_arrival_db,
                                          std::int64_t spread_samples) {
  const auto replica = dsp::make_replica(reply, sample_rate_hz);
  const auto n = static_cast<std::int64_t>(replica.size());
  std::vector<double> autocorrelation(static_cast<std::size_t>(n));
  for (std::int64_t lag = 0; lag < n; ++lag) {
    std::complex<double> acc{};
    for (std::int64_t j = 0; j + lag < n; ++j) {
      acc += std::complex<double>(replica[static_cast<std::size_t>(j + lag)]) *
             std::conj(std::complex<double>(replica[static_cast<std::size_t>(j)]));
    }
    autocorrelation[static_cast<std::size_t>(lag)] = std::norm(acc);
  }
  const double floor_power = autocorrelation[0] * std::pow(10.0, -first_arrival_db / 10.0);
  std::int64_t region = n;
  while (region > 1 && autocorrelation[static_cast<std::size_t>(region - 1)] < floor_power) --region;
  return region + spread_samples;
}

// Largest |sum_n a(n + lag) conj(b(n))|^2 / (E_a E_b) over all lags: how strongly a reply of
// waveform a shows in the matched filter of b, relative to a's own peak in its own filter. A
// reply of post-filter SNR S therefore shows in b's filter at up to S times this (the
// estimate's definition is the same power ratio per element); every sample pair meets once.
double replica_isolation(const dsp::ReplySpec& a, const dsp::ReplySpec& b, double sample_rate_hz) {
  const auto ra = dsp::make_replica(a, sample_rate_hz);
  const auto rb = dsp::make_replica(b, sample_rate_hz);
  const auto na = static_cast<std::int64_t>(ra.size()), nb = static_cast<std::int64_t>(rb.size());
  std::vector<std::complex<double>> x(static_cast<std::size_t>(na + nb - 1));
  double energy_a = 0.0, energy_b = 0.0;
  for (std::int64_t i = 0; i < na; ++i) energy_a += std::norm(std::complex<double>(ra[static_cast<std::size_t>(i)]));
  for (std::int64_t j = 0; j < nb; ++j) {
    const std::complex<double> conj_b = std::conj(std::complex<double>(rb[static_cast<std::size_t>(j)]));
    energy_b += std::norm(conj_b);
    for (std::int64_t i = 0; i < na; ++i) {
      x[static_cast<std::size_t>(i - j + nb - 1)] += std::complex<double>(ra[static_cast<std::size_t>(i)]) * conj_b;
    }
  }
  double peak = 0.0;
  for (const auto& v : x) peak = std::max(peak, std::norm(v));
  return energy_a > 0.0 && energy_b > 0.0 ? peak / (energy_a * energy_b) : 0.0;
}

}  // namespace

// A peak of the detection statistic with the per-channel outputs around it.
struct PingProcessor::Candidate {
  std::int64_t lag = -1;
  double power = -1.0;  // sum over channels of |y|^2 at lag
  bool clipped = false;
  std::vector<std::complex<float>> capture;  // (2K+1) x channels around lag
  std::vector<unsigned char> have;           // (2K+1)
  // Baseband grid samples the capture is interpolated from: [channel][grid index - grid_first].
  std::int64_t grid_first = 0;
  std::vector<std::complex<float>> baseband;
  std::vector<unsigned char> baseband_have;
  bool ready = false;  // capture interpolated (every grid sample it needs has been seen)
  bool fresh = false;  // started in this block; grid samples and clipping not yet taken
};

struct PingProcessor::Window {
  int ping = 0;
  std::size_t transponder = 0;
  double t_tx_s = 0.0;
  std::int64_t lag_begin = 0;  // reply-start lags searched: [lag_begin, lag_end)
  std::int64_t lag_end = 0;
  bool outside = false;
  Candidate pending;                      // strongest lag of the current region
  std::vector<Candidate> confirmed;       // regional maxima (first-arrival mode), strongest kept
  std::vector<std::vector<float>> noise;  // per channel, |y|^2 every noise_step lags
  std::int64_t noise_step = kNoiseInitialStep;
};

PingProcessor::PingProcessor(const io::SystemConfig& config, double sample_rate_hz, int channel_count,
                             std::int64_t frame_count, FrontEndOptions options)
    : config_(config),
      geometry_(config.geometry()),
      sample_rate_hz_(sample_rate_hz),
      channels_(channel_count),
      frame_count_(frame_count),
      options_(options),
      health_(channel_count, options.health) {
  if (channel_count != geometry_.element_count()) {
    throw std::invalid_argument("recording has " + std::to_string(channel_count) + " channels but the array has " +
                                std::to_string(geometry_.element_count()) + " elements");
  }
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    throw std::invalid_argument("sample rate must be positive, got " + std::to_string(sample_rate_hz) + " Hz");
  }
  if (frame_count <= 0) throw std::invalid_argument("recording has " + std::to_string(frame_count) + " frames");
  if (config.transponders.empty()) throw std::invalid_argument("configuration has 0 transponders");
  if (!(config.sound_speed_mps > 0.0)) {
    throw std::invalid_argument("sound_speed_mps must be positive, got " + std::to_string(config.sound_speed_mps));
  }
  if (!(options.coarse_sigma_factor >= 1.0)) {
    throw std::invalid_argument("coarse_sigma_factor must be >= 1, got " + std::to_string(options.coarse_sigma_factor));
  }
  if (!(options.clip_level > 0.0)) {
    throw std::invalid_argument("clip_level must be positive, got " + std::to_string(options.clip_level));
  }
  // A planar array's phases cannot tell the two sides of its plane apart: the mounting says
  // which side the transponders are on (a 3-D array's solver ignores this and finds the side).
  options.cycles.half_space =
      positioning::target_half_space(config.installation.mounting) == positioning::TargetHalfSpace::positive_z
          ? array::HalfSpace::above
          : array::HalfSpace::below;
  options_.cycles.half_space = options.cycles.half_space;
  std::vector<dsp::ReplySpec> replies;
  std::size_t longest = 0;
  for (const auto& t : config.transponders) {
    replies.push_back(t.reply);
    t.reply.validate();
    replica_length_.push_back(dsp::replica_length_samples(t.reply, sample_rate_hz));
    longest = std::max(longest, replica_length_.back());
    rms_bandwidth_hz_.push_back(dsp::waveform_moments(t.reply).rms_bandwidth_hz);
    resolvers_.emplace_back(geometry_, t.reply.centre_frequency_hz(), config.sound_speed_mps, options.cycles);
    array::CycleResolverSettings aided = options.cycles;
    aided.max_wrong_cycle_probability = config.processing.max_wrong_cycle_probability;
    aided_resolvers_.emplace_back(geometry_, t.reply.centre_frequency_hz(), config.sound_speed_mps, aided);
  }
  // Element arrivals spread by at most 2 max|p|/c around the combined peak; +4 samples for
  // the interpolation neighbours and rounding.
  double max_radius_m = 0.0;
  for (int i = 0; i < geometry_.element_count(); ++i) {
    max_radius_m = std::max(max_radius_m, geometry_.element_array_m(i).norm());
  }
  spread_samples_ = static_cast<std::int64_t>(std::ceil(
                        core::seconds_to_samples(2.0 * max_radius_m / config.sound_speed_mps, sample_rate_hz))) +
                    4;
  std::size_t fft_size = options.fft_size;
  if (fft_size == 0) fft_size = dsp::MatchedFilterBank::suggested_fft_size(2 * longest, 8192);
  // Decimated baseband outputs (docs/throughput.md): detection runs on the grid of every D-th
  // lag and the captures are interpolated back to full rate, so the grid maximum may sit up to
  // D lags from the per-element peaks: K grows by D.
  bank_ = std::make_unique<dsp::MatchedFilterBank>(replies, sample_rate_hz, fft_size, dsp::BasebandSettings{});
  std::int64_t max_decimation = 1;
  for (std::size_t k = 0; k < config.transponders.size(); ++k) {
    decimation_.push_back(static_cast<std::int64_t>(bank_->decimation(k)));
    max_decimation = std::max(max_decimation, decimation_.back());
  }
  spread_samples_ += max_decimation;
  if (static_cast<std::int64_t>(bank_->hop_samples()) <= spread_samples_) {
    throw std::invalid_argument("fft_size " + std::to_string(fft_size) + " leaves a hop of " +
                                std::to_string(bank_->hop_samples()) + " samples, not more than the element spread " +
                                std::to_string(spread_samples_));
  }
  for (std::size_t k = 0; k < config.transponders.size(); ++k) {
    const std::int64_t d = decimation_[k];
    tail_grid_.push_back(ceil_div(spread_samples_, d) + dsp::MatchedFilterBank::interpolation_half_width());
    if (tail_grid_.back() > static_cast<std::int64_t>(bank_->output_samples(k))) {
      throw std::invalid_argument(
          "fft_size " + std::to_string(fft_size) + " leaves " + std::to_string(bank_->output_samples(k)) +
          " baseband samples per block, fewer than the " + std::to_string(tail_grid_.back()) + " a capture needs");
    }
  }
  // First-arrival mode: a regional maximum is separated from the next by the lag beyond
  // which the replica's own autocorrelation stays below first_arrival_db, so a reply's own
  // sidelobes and slopes can never win over its peak.
  for (std::size_t k = 0; k < config.transponders.size(); ++k) {
    first_arrival_region_samples_.push_back(
        config.processing.first_arrival_db
            ? first_arrival_region_samples(config.transponders[k].reply, sample_rate_hz,
                                           *config.processing.first_arrival_db, spread_samples_)
            : 0);
  }
  const double duration_s = core::samples_to_seconds(static_cast<double>(frame_count), sample_rate_hz);
  pings_ = ping_times(config.pings, duration_s);
  schedule_windows(duration_s);
  allocate_stream();
}

PingProcessor::PingProcessor(const PingProcessor& prototype, std::int64_t lag_from, std::int64_t lag_to)
    : config_(prototype.config_),
      geometry_(prototype.geometry_),
      sample_rate_hz_(prototype.sample_rate_hz_),
      channels_(prototype.channels_),
      frame_count_(prototype.frame_count_),
      options_(prototype.options_),
      bank_(std::make_unique<dsp::MatchedFilterBank>(*prototype.bank_)),
      resolvers_(prototype.resolvers_),
      aided_resolvers_(prototype.aided_resolvers_),
      rms_bandwidth_hz_(prototype.rms_bandwidth_hz_),
      first_arrival_region_samples_(prototype.first_arrival_region_samples_),
      replica_length_(prototype.replica_length_),
      pings_(prototype.pings_),
      spread_samples_(prototype.spread_samples_),
      decimation_(prototype.decimation_),
      tail_grid_(prototype.tail_grid_),
      health_(prototype.channels_, prototype.options_.health) {
  if (prototype.next_waiting_ != 0 || !prototype.active_.empty()) {
    throw std::logic_error("PingProcessor: a segment's prototype must not have searched a window");
  }
  // The prototype's windows are sorted by start lag: the segment's are one run of them.
  const auto by_lag = [](const auto& w, std::int64_t lag) { return w->lag_begin < lag; };
  const auto first = std::lower_bound(prototype.waiting_.begin(), prototype.waiting_.end(), lag_from, by_lag);
  const auto last = std::lower_bound(first, prototype.waiting_.end(), lag_to, by_lag);
  for (auto it = first; it != last; ++it) waiting_.push_back(std::make_unique<Window>(**it));
  allocate_stream();
  start_segment();
}

void PingProcessor::allocate_stream() {
  // One fix (and at most one reply span and one piece of evidence) per window: reserved once,
  // so that neither growing nor adopting segments copies them again.
  fixes_.reserve(waiting_.size());
  reply_spans_.reserve(waiting_.size());
  evidence_.reserve(waiting_.size());
  const std::size_t n_tr = config_.transponders.size();
  pending_.assign(static_cast<std::size_t>(channels_), {});
  for (auto& p : pending_) p.reserve(bank_->fft_size() * 2);
  outputs_.resize(n_tr);
  tails_.resize(n_tr);
  for (std::size_t k = 0; k < n_tr; ++k) {
    outputs_[k].assign(static_cast<std::size_t>(channels_), std::vector<std::complex<float>>(bank_->output_samples(k)));
    tails_[k].assign(static_cast<std::size_t>(channels_),
                     std::vector<std::complex<float>>(static_cast<std::size_t>(tail_grid_[k])));
  }
}

// One search window per ping and transponder: from the reply's earliest start to the next
// ping's (or max_range_m), within the lags the recording can fill; sorted by start lag.
void PingProcessor::schedule_windows(double duration_s) {
  const auto& config = config_;
  const std::int64_t frame_count = frame_count_;
  const double sample_rate_hz = sample_rate_hz_;
  const std::size_t n_tr = config.transponders.size();
  for (std::size_t p = 0; p < pings_.size(); ++p) {
    for (std::size_t k = 0; k < n_tr; ++k) {
      const auto& tr = config.transponders[k];
      auto w = std::make_unique<Window>();
      w->ping = static_cast<int>(p);
      w->transponder = k;
      w->t_tx_s = pings_[p];
      const double start_s = pings_[p] + tr.turnaround_s;
      double end_s = duration_s;
      if (const auto next = config.pings.time_of_ping_s(p + 1)) {
        end_s = *next + tr.turnaround_s;
      } else if (p > 0) {
        end_s = start_s + (pings_[p] - pings_[p - 1]);
      }
      if (config.processing.max_range_m) {
        end_s = std::min(end_s, start_s + 2.0 * *config.processing.max_range_m / config.sound_speed_mps);
      }
      const std::int64_t last_full_lag = frame_count - static_cast<std::int64_t>(replica_length_[k]);
      w->lag_begin = std::max<std::int64_t>(0, core::first_sample_at_or_after(start_s, sample_rate_hz));
      w->lag_end = std::min(core::first_sample_at_or_after(end_s, sample_rate_hz), last_full_lag + 1);
      w->outside = w->lag_begin >= w->lag_end;
      w->noise_step = std::max(kNoiseInitialStep, kNoiseGridStride * decimation_[k]);  // a multiple of D (powers of 2)
      waiting_.push_back(std::move(w));
    }
  }
  std::stable_sort(waiting_.begin(), waiting_.end(),
                   [](const auto& a, const auto& b) { return a->lag_begin < b->lag_begin; });
}

PingProcessor::~PingProcessor() = default;

std::size_t PingProcessor::fft_size() const {
  return bank_->fft_size();
}

std::size_t PingProcessor::memory_bound_bytes() const {
  const std::size_t n = bank_->fft_size(), hop = bank_->hop_samples(), c = static_cast<std::size_t>(channels_);
  const std::size_t t = config_.transponders.size(), k = static_cast<std::size_t>(spread_samples_);
  const std::size_t fft_bytes =
      n * 4 + (n / 2 + 1) * 8 + 2 * n * 8 + t * n * 8 + t * n * 8 + n * 8;  // buffers, spectra, replicas, carrier
  std::size_t stream_bytes = 2 * n * c * 4;
  std::size_t grid_bytes = 0;  // a candidate's baseband samples, largest over transponders
  for (std::size_t j = 0; j < t; ++j) {
    const auto d = static_cast<std::size_t>(decimation_[j]);
    stream_bytes += c * (hop / d + static_cast<std::size_t>(tail_grid_[j])) * 8 + 2 * (n / d) * 8;
    grid_bytes =
        std::max(grid_bytes, (2 * k / d + 2 + 2 * dsp::MatchedFilterBank::interpolation_half_width()) * (c * 8 + 1));
  }
  const std::size_t candidates = config_.processing.first_arrival_db ? kMaxCandidates + 2 : 1;
  const std::size_t window_bytes =
      2 * t * (candidates * ((2 * k + 1) * (c * 8 + 1) + grid_bytes) + 2 * kNoiseSampleCap * c * 4);
  return fft_bytes + stream_bytes + window_bytes;
}

void PingProcessor::push(std::span<const float> interleaved) {
  const auto c = static_cast<std::size_t>(channels_);
  if (interleaved.size() % c != 0) {
    throw std::invalid_argument("PingProcessor::push: " + std::to_string(interleaved.size()) +
                                " samples is not a whole number of " + std::to_string(c) + "-channel frames");
  }
  std::size_t frames = interleaved.size() / c;
  const auto room = static_cast<std::size_t>(std::max<std::int64_t>(0, frame_count_ - frames_seen_));
  frames = std::min(frames, room);
  if (role_ == StreamRole::health_only) {
    health_.push(interleaved.first(frames * c));
    frames_seen_ += static_cast<std::int64_t>(frames);
    return;
  }
  std::size_t offset = 0;
  while (offset < frames) {
    const std::size_t take = std::min(frames - offset, bank_->fft_size());
    // Deinterleave in one pass over the frames into buffers sized up front: a push_back per
    // sample and channel costs a noticeable part of a whole run.
    std::vector<float*> dst(c);
    for (std::size_t ch = 0; ch < c; ++ch) {
      auto& p = pending_[ch];
      const std::size_t before = p.size();
      p.resize(before + take);
      dst[ch] = p.data() + before;
    }
    const float* src = interleaved.data() + offset * c;
    if (c == 4) {
      // The usual cross: a fixed channel count lets the compiler turn this into shuffles.
      float* __restrict d0 = dst[0];
      float* __restrict d1 = dst[1];
      float* __restrict d2 = dst[2];
      float* __restrict d3 = dst[3];
      for (std::size_t f = 0; f < take; ++f) {
        d0[f] = src[4 * f];
        d1[f] = src[4 * f + 1];
        d2[f] = src[4 * f + 2];
        d3[f] = src[4 * f + 3];
      }
    } else {
      for (std::size_t f = 0; f < take; ++f, src += c) {
        for (std::size_t ch = 0; ch < c; ++ch) dst[ch][f] = src[ch];
      }
    }
    // Before run_block(): every sample a finalised reply can span has been seen.
    if (role_ == StreamRole::whole) health_.push(interleaved.subspan(offset * c, take * c));
    offset += take;
    frames_seen_ += static_cast<std::int64_t>(take);
    while (pending_[0].size() >= bank_->fft_size()) run_block();
  }
}

void PingProcessor::activate_windows(std::int64_t upto_lag) {
  while (next_waiting_ < waiting_.size() && waiting_[next_waiting_]->lag_begin - spread_samples_ < upto_lag) {
    auto& w = waiting_[next_waiting_++];
    if (w->outside) {
      fixes_.push_back(finalise(*w));
      continue;
    }
    const auto span = static_cast<std::size_t>(2 * spread_samples_ + 1);
    w->pending.capture.assign(span * static_cast<std::size_t>(channels_), {});
    w->pending.have.assign(span, 0);
    w->noise.assign(static_cast<std::size_t>(channels_), {});
    // Room for every noise sample up to the cap at once: one allocation per window.
    const auto noise_samples = static_cast<std::size_t>(std::min<std::int64_t>(
        static_cast<std::int64_t>(kNoiseSampleCap), (w->lag_end - w->lag_begin) / w->noise_step + 2));
    for (auto& v : w->noise) v.reserve(noise_samples);
    active_.push_back(std::move(w));
  }
}

void PingProcessor::run_block() {
  const std::size_t n = bank_->fft_size(), hop = bank_->hop_samples();
  const std::size_t n_tr = config_.transponders.size();
  std::vector<std::span<std::complex<float>>> spans(n_tr);
  for (std::size_t ch = 0; ch < static_cast<std::size_t>(channels_); ++ch) {
    for (std::size_t k = 0; k < n_tr; ++k) spans[k] = outputs_[k][ch];
    bank_->process(std::span<const float>(pending_[ch].data(), n), spans, block_start_);
  }
  const std::int64_t s = block_start_;
  activate_windows(s + static_cast<std::int64_t>(hop));
  for (auto it = active_.begin(); it != active_.end();) {
    Window& w = **it;
    update_window(w, w.transponder, s);
    const std::int64_t block_end = s + static_cast<std::int64_t>(hop);
    const bool scanned = block_end >= w.lag_end;
    bool captured = w.pending.lag < 0 || w.pending.ready;
    for (const auto& cand : w.confirmed) captured = captured && cand.ready;
    if (scanned && captured) {
      fixes_.push_back(finalise(w));
      it = active_.erase(it);
    } else {
      ++it;
    }
  }
  for (std::size_t k = 0; k < n_tr; ++k) {
    const auto k_tail = static_cast<std::size_t>(tail_grid_[k]);
    for (std::size_t ch = 0; ch < static_cast<std::size_t>(channels_); ++ch) {
      std::copy(outputs_[k][ch].end() - static_cast<std::ptrdiff_t>(k_tail), outputs_[k][ch].end(),
                tails_[k][ch].begin());
    }
  }
  for (auto& p : pending_) p.erase(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(hop));
  block_start_ += static_cast<std::int64_t>(hop);
}

// One block's view of a transponder's baseband outputs, and what a candidate takes from it.
struct PingProcessor::BlockView {
  using Grid = std::vector<std::vector<std::complex<float>>>;  // [channel][grid index]
  const PingProcessor& processor;
  std::size_t k;     // transponder
  std::int64_t s;    // block start lag
  std::int64_t hop;  // lags the block advances
  std::int64_t K, D, T;
  std::size_t c;                   // channels
  const Grid& out;                 // grid index g_block + j = lag s + j D
  const Grid& tail;                // grid indices g_tail .. g_block - 1
  std::int64_t g_block, g_end, g_tail;

  BlockView(const PingProcessor& p, std::size_t transponder, std::int64_t block_start)
      : processor(p),
        k(transponder),
        s(block_start),
        hop(static_cast<std::int64_t>(p.bank_->hop_samples())),
        K(p.spread_samples_),
        D(p.decimation_[transponder]),
        T(dsp::MatchedFilterBank::interpolation_half_width()),
        c(static_cast<std::size_t>(p.channels_)),
        out(p.outputs_[transponder]),
        tail(p.tails_[transponder]),
        g_block(block_start / D),
        g_end((block_start + hop) / D),
        g_tail(g_block - p.tail_grid_[transponder]) {}

  // Copies the grid samples a candidate needs that this block and the previous tail hold.
  void fill(Candidate& cand) const {
    const auto count = static_cast<std::int64_t>(cand.baseband_have.size());
    const std::int64_t from = std::max({cand.grid_first, g_tail, std::int64_t{0}});
    const std::int64_t to = std::min(cand.grid_first + count - 1, g_end - 1);
    for (std::int64_t g = from; g <= to; ++g) {
      const auto slot = static_cast<std::size_t>(g - cand.grid_first);
      for (std::size_t ch = 0; ch < c; ++ch) {
        cand.baseband[ch * static_cast<std::size_t>(count) + slot] =
            g >= g_block ? out[ch][static_cast<std::size_t>(g - g_block)]
                         : tail[ch][static_cast<std::size_t>(g - g_tail)];
      }
      cand.baseband_have[slot] = 1;
    }
  }

  // Once the last grid sample has gone by: the full-rate capture lag - K .. lag + K by
  // band-limited interpolation (carrier restored), so finalise() sees full-rate lags.
  void convert(Candidate& cand) const {
    const auto count = static_cast<std::int64_t>(cand.baseband_have.size());
    if (cand.lag < 0 || cand.ready || cand.grid_first + count > g_end) return;
    for (std::int64_t slot = 0; slot <= 2 * K; ++slot) {
      const std::int64_t m = cand.lag - K + slot;
      const std::int64_t first = floor_div(m, D) - T + 1 - cand.grid_first;
      bool complete = true;
      for (std::int64_t t = 0; t < 2 * T && complete; ++t)
        complete = cand.baseband_have[static_cast<std::size_t>(first + t)] != 0;
      cand.have[static_cast<std::size_t>(slot)] = complete ? 1 : 0;
      if (!complete) continue;
      const std::complex<float> carrier = processor.bank_->carrier(k, m);
      const std::span<std::complex<float>> row(cand.capture.data() + static_cast<std::size_t>(slot) * c, c);
      processor.bank_->interpolate_baseband_rows(k, cand.baseband, static_cast<std::size_t>(count), cand.grid_first, m,
                                                 row);
      for (auto& v : row) v = carrier * v;
    }
    cand.ready = true;
  }

  // A candidate started in this block: grid samples from the tail and the block, and a check
  // of the raw samples of the reply for clipping. They are still in the pending buffer
  // (lag < s + hop, so lag + L <= s + fft_size); widened by D, as the grid lag is within D of
  // the peaks.
  void settle(Candidate& cand) const {
    if (cand.lag < 0 || !cand.fresh) return;
    cand.fresh = false;
    const std::int64_t m = cand.lag;
    cand.grid_first = floor_div(m - K, D) - T + 1;
    const auto count = static_cast<std::size_t>(floor_div(m + K, D) + T - cand.grid_first + 1);
    cand.baseband.resize(count * c);
    cand.baseband_have.assign(count, 0);
    std::fill(cand.have.begin(), cand.have.end(), 0);
    fill(cand);
    const auto& pending = processor.pending_;
    const auto first = static_cast<std::size_t>(std::max<std::int64_t>(0, m - D - s));
    const std::size_t last =
        std::min(static_cast<std::size_t>(m - s + D) + processor.replica_length_[k], pending[0].size());
    cand.clipped = false;
    const std::int32_t clip_bits = magnitude_bits_at_or_above(processor.options_.clip_level);
    for (std::size_t ch = 0; ch < c && !cand.clipped; ++ch) {
      cand.clipped = any_magnitude_bits_at_or_above(pending[ch].data() + first, last - first, clip_bits);
    }
  }
};

void PingProcessor::update_window(Window& w, std::size_t k, std::int64_t s) {
  const BlockView view(*this, k, s);
  const std::int64_t hop = view.hop, D = view.D;
  const std::size_t c = view.c;
  const auto& out = view.out;
  // Starts a candidate at grid lag m (in this block). On a rising slope the maximum moves
  // lag by lag, so the copying and the clipping check wait for settle() at the end of the
  // block (or before the candidate is confirmed).
  auto start = [&](Candidate& cand, std::int64_t m, double power) {
    cand.lag = m;
    cand.power = power;
    cand.ready = false;
    cand.fresh = true;
  };
  if (w.pending.lag >= 0 && !w.pending.ready) view.fill(w.pending);
  for (auto& cand : w.confirmed) {
    if (!cand.ready) view.fill(cand);
  }

  // Without first-arrival mode the region never ends: pending is the window's maximum.
  // Detection and the noise samples run on the grid lags (multiples of D); noise samples
  // every noise_step (a multiple of D) from the first grid lag of the window.
  const std::int64_t region = first_arrival_region_samples_[k];
  const std::int64_t lo = std::max(s, w.lag_begin), hi = std::min(s + hop, w.lag_end);
  const std::int64_t noise_origin = ceil_div(w.lag_begin, D) * D;
  const std::int64_t first_m = ceil_div(lo, D) * D;
  // Detection runs for every grid lag of every active window: the channel sum of |y|^2 of a
  // chunk of lags first (independent lags, each adding its channels in channel order, so it
  // vectorises), then the scan for the peak.
  constexpr std::size_t kChunk = 256;
  std::array<double, kChunk> powers{};
  std::vector<const std::complex<float>*> rows(c);
  for (std::int64_t chunk_m = first_m; chunk_m < hi; chunk_m += static_cast<std::int64_t>(kChunk) * D) {
    const auto idx0 = static_cast<std::size_t>((chunk_m - s) / D);
    const auto count = std::min(kChunk, static_cast<std::size_t>(ceil_div(hi - chunk_m, D)));
    for (std::size_t ch = 0; ch < c; ++ch) rows[ch] = out[ch].data() + idx0;
    dsp::sum_channel_powers(rows, count, powers.data());
    if (region <= 0) {
      // The pending candidate is the window's running maximum: the lag-by-lag scan ends on the
      // chunk's first largest lag if that beats it, so only that lag is offered.
      std::size_t best = 0;
      for (std::size_t i = 1; i < count; ++i) best = powers[i] > powers[best] ? i : best;
      if (w.pending.lag < 0 || powers[best] > w.pending.power) {
        start(w.pending, chunk_m + static_cast<std::int64_t>(best) * D, powers[best]);
      }
      continue;
    }
    for (std::size_t i = 0; i < count; ++i) {
      const std::int64_t m = chunk_m + static_cast<std::int64_t>(i) * D;
      const double power = powers[i];
      if (region > 0 && w.pending.lag >= 0 && m - w.pending.lag > region) {
        // No stronger lag within `region` after the pending peak: it is a regional maximum.
        view.settle(w.pending);
        w.confirmed.push_back(w.pending);
        if (w.confirmed.size() > kMaxCandidates) {
          const auto weakest = std::min_element(w.confirmed.begin(), w.confirmed.end(),
                                                [](const auto& a, const auto& b) { return a.power < b.power; });
          w.confirmed.erase(weakest);
        }
        w.pending.lag = -1;
      }
      if (w.pending.lag < 0 || power > w.pending.power) start(w.pending, m, power);
    }
  }
  // Noise samples: every noise_step lags from noise_origin, appended a run at a time up to the
  // cap; at the cap (bounded memory for long windows) every other sample is kept and the
  // step doubles from the next lag on.
  std::int64_t m = noise_origin + ceil_div(first_m - noise_origin, w.noise_step) * w.noise_step;
  while (m < hi) {
    const std::size_t room = kNoiseSampleCap - w.noise[0].size();
    const auto count = std::min(room, static_cast<std::size_t>(ceil_div(hi - m, w.noise_step)));
    const auto idx0 = static_cast<std::size_t>((m - s) / D), stride = static_cast<std::size_t>(w.noise_step / D);
    for (std::size_t ch = 0; ch < c; ++ch) {
      auto& v = w.noise[ch];
      const std::size_t before = v.size();
      v.resize(before + count);
      const std::complex<float>* row = out[ch].data() + idx0;
      for (std::size_t i = 0; i < count; ++i) v[before + i] = std::norm(row[i * stride]);
    }
    const std::int64_t last = m + static_cast<std::int64_t>(count - 1) * w.noise_step;
    m = last + w.noise_step;
    if (w.noise[0].size() >= kNoiseSampleCap) {
      for (auto& v : w.noise) {
        for (std::size_t j = 0; 2 * j < v.size(); ++j) v[j] = v[2 * j];
        v.resize((v.size() + 1) / 2);
      }
      w.noise_step *= 2;
      m = noise_origin + ceil_div(last + 1 - noise_origin, w.noise_step) * w.noise_step;
    }
  }
  view.settle(w.pending);
  // Interpolate only once the window is scanned: until then a stronger lag may replace the
  // candidate, and a capture costs (2K+1) x channels x 16 taps.
  if (s + hop >= w.lag_end) {
    view.convert(w.pending);
    for (auto& cand : w.confirmed) view.convert(cand);
  }
}

const PingProcessor::Candidate& PingProcessor::choose_candidate(const Window& w) const {
  // The strongest candidate, or in first-arrival mode the earliest within
  // first_arrival_db of it.
  const Candidate* strongest = w.pending.lag >= 0 ? &w.pending : &w.confirmed.front();
  for (const auto& cand : w.confirmed) {
    if (cand.power > strongest->power) strongest = &cand;
  }
  if (config_.processing.first_arrival_db) {
    const double floor_power = strongest->power * std::pow(10.0, -*config_.processing.first_arrival_db / 10.0);
    const Candidate* first = strongest;
    auto consider = [&](const Candidate& cand) {
      if (cand.lag >= 0 && cand.power >= floor_power && cand.lag < first->lag) first = &cand;
    };
    for (const auto& cand : w.confirmed) consider(cand);
    consider(w.pending);
    strongest = first;
  }
  return *strongest;
}

// Each element's arrival, phase and SNR at its own peak of the capture.
struct PingProcessor::ElementTiming {
  std::vector<double> arrival_s, phase_rad, snr_ratio, peak_offset_samples;
  double mean_ratio = 0.0;  // of the SNRs over the elements
};

std::optional<PingProcessor::ElementTiming> PingProcessor::time_elements(const Window& w,
                                                                         const Candidate& chosen) const {
  const auto& tr = config_.transponders[w.transponder];
  const auto c = static_cast<std::size_t>(channels_);
  const std::int64_t K = spread_samples_;
  const double fs = sample_rate_hz_;
  ElementTiming e;
  e.arrival_s.resize(c);
  e.phase_rad.resize(c);
  e.snr_ratio.resize(c);
  e.peak_offset_samples.resize(c);
  // Phase slope across lags, power-weighted over the elements (they share the Doppler shift).
  double power_weighted_slope_sum = 0.0, slope_power_sum = 0.0;
  std::vector<float> noise_samples;
  for (std::size_t ch = 0; ch < c; ++ch) {
    // Noise from the window minus the reply's own correlation (+-(L + K) lags around the
    // peak), so short windows (small max_range_m) are not biased by the reply's sidelobes.
    // The excluded samples are one stretch of indices: copied around it, not tested one by one.
    const auto exclusion = static_cast<std::int64_t>(replica_length_[w.transponder]) + K;
    const auto& all = w.noise[ch];
    const auto total = static_cast<std::int64_t>(all.size());
    const std::int64_t cut_first = std::clamp<std::int64_t>(
        floor_div(chosen.lag - exclusion - w.lag_begin - 1, w.noise_step) + 1, 0, total);
    const std::int64_t cut_end =
        std::clamp<std::int64_t>(floor_div(chosen.lag + exclusion - w.lag_begin, w.noise_step) + 1, cut_first, total);
    noise_samples.assign(all.begin(), all.begin() + cut_first);
    noise_samples.insert(noise_samples.end(), all.begin() + cut_end, all.end());
    if (noise_samples.size() < 16) noise_samples = all;  // window too short to exclude
    double noise_power = dsp::noise_power_from_median(noise_samples);
    auto value = [&](std::int64_t slot) { return chosen.capture[static_cast<std::size_t>(slot) * c + ch]; };
    std::int64_t best_slot = -1;
    float best = -1.0f;
    for (std::int64_t slot = 1; slot < 2 * K; ++slot) {
      if (!chosen.have[static_cast<std::size_t>(slot)]) continue;
      const float power = std::norm(value(slot));
      if (power > best) {
        best = power;
        best_slot = slot;
      }
    }
    if (best_slot < 0 || !chosen.have[static_cast<std::size_t>(best_slot - 1)] ||
        !chosen.have[static_cast<std::size_t>(best_slot + 1)]) {
      return std::nullopt;  // peak at the edge of what the recording holds
    }
    const auto offset = dsp::parabolic_peak_offset(std::abs(value(best_slot - 1)), std::abs(value(best_slot)),
                                                   std::abs(value(best_slot + 1)));
    const std::int64_t lag = chosen.lag - K + best_slot;
    e.peak_offset_samples[ch] = offset.value_or(0.0);
    e.arrival_s[ch] = core::samples_to_seconds(static_cast<double>(lag) + e.peak_offset_samples[ch], fs);
    e.phase_rad[ch] =
        dsp::carrier_phase_rad(std::complex<double>(value(best_slot)), lag, tr.reply.centre_frequency_hz(), fs);
    power_weighted_slope_sum +=
        static_cast<double>(best) * dsp::carrier_phase_slope_rad(std::complex<double>(value(best_slot - 1)),
                                                                 std::complex<double>(value(best_slot + 1)),
                                                                 tr.reply.centre_frequency_hz(), fs);
    slope_power_sum += static_cast<double>(best);
    // Noise-free input (simulations, digital silence): float rounding is the only noise, so
    // floor the noise at -120 dB of the peak; SNRs above that carry no extra information.
    noise_power = std::max(noise_power, 1e-12 * static_cast<double>(best));
    if (!(noise_power > 0.0)) noise_power = 1e-300;
    e.snr_ratio[ch] = static_cast<double>(best) / noise_power;
    e.mean_ratio += e.snr_ratio[ch] / static_cast<double>(c);
  }
  // Each element's phase at its sub-sample peak rather than at its peak sample: a Doppler
  // shift tilts the phase across the lobe, and the peaks of the elements fall at different
  // fractions of a sample (a cosine error of up to 6.8e-5 at 2 m/s on the paper's array
  // when the phase is read at the peak sample).
  if (slope_power_sum > 0.0) {
    const double slope_rad = power_weighted_slope_sum / slope_power_sum;
    for (std::size_t ch = 0; ch < c; ++ch) e.phase_rad[ch] += slope_rad * e.peak_offset_samples[ch];
  }
  return e;
}

void PingProcessor::note_reply_span(const Window& w, const std::vector<double>& arrival_s) {
  // Where the reply lies on each channel, for the sample-health check in finish(): the
  // untapered middle, so the near-zero samples of the taper next to digital silence
  // (noise-free simulations) never count as part of it.
  const auto& tr = config_.transponders[w.transponder];
  const double fs = sample_rate_hz_;
  const double rise_s = 0.5 * tr.reply.taper_fraction * tr.reply.duration_s;
  ReplySpan span;
  for (std::size_t ch = 0; ch < arrival_s.size(); ++ch) {
    const auto first = static_cast<std::int64_t>(std::ceil((arrival_s[ch] + rise_s) * fs)) + 2;
    const auto last = static_cast<std::int64_t>(std::floor((arrival_s[ch] + tr.reply.duration_s - rise_s) * fs)) - 2;
    span.samples.emplace_back(first, std::max(first, last));
  }
  reply_spans_.emplace_back(static_cast<std::int64_t>(w.ping) * static_cast<std::int64_t>(config_.transponders.size()) +
                                static_cast<std::int64_t>(w.transponder),
                            std::move(span));
}

double PingProcessor::centre_arrival_s(const std::vector<double>& arrival_s, const Eigen::Vector3d& u) const {
  // Arrival at the acoustic centre for a direction u: t0 = mean_i(t_i + p_i . u / c).
  const double c_mps = config_.sound_speed_mps;
  double sum = 0.0;
  for (std::size_t ch = 0; ch < arrival_s.size(); ++ch) {
    sum += arrival_s[ch] + geometry_.element_array_m(static_cast<int>(ch)).dot(u) / c_mps;
  }
  return sum / static_cast<double>(arrival_s.size());
}

void PingProcessor::set_range(positioning::Fix& f, std::size_t transponder, double t_rx_s) const {
  f.t_rx_s = t_rx_s;
  f.slant_range_m = positioning::slant_range_m(config_.sound_speed_mps, f.t_tx_s, t_rx_s,
                                               config_.transponders[transponder].turnaround_s);
}

void PingProcessor::refine_near_field(const array::CycleResolver& resolver, const array::DirectionPrior* prior,
                                      std::size_t transponder, const array::ElementObservations& obs,
                                      PlaneWaveDirection& d, positioning::Fix& f) const {
  // Near field: the wavefront is a sphere of radius ~ the slant range, not a plane. Each
  // element's arrival and phase lose the curvature's extra path (from the plane-wave
  // direction and range), and the plane-wave solve is repeated; two passes converge to 1e-9
  // of a cosine (the correction is 1e-4 at 10 m and changes with u by less than that). The
  // repeated solve searches the cycles again; a 1e-5 m correction against a 0.1 m wavelength
  // leaves its choice alone, and a pass that does not resolve is not used.
  const auto c = static_cast<std::size_t>(channels_);
  const double c_mps = config_.sound_speed_mps;
  const double k_rad_per_m =
      2.0 * std::numbers::pi * config_.transponders[transponder].reply.centre_frequency_hz() / c_mps;
  for (int pass = 0; pass < 2 && *f.slant_range_m > 0.0; ++pass) {
    array::ElementObservations plane = obs;
    std::vector<double> pass_phase_rad(c);
    for (std::size_t ch = 0; ch < c; ++ch) {
      const double extra_m =
          array::wavefront_curvature_m(geometry_.element_array_m(static_cast<int>(ch)), d.u, *f.slant_range_m);
      plane.arrival_s[ch] -= extra_m / c_mps;
      pass_phase_rad[ch] = k_rad_per_m * extra_m;  // phi = -2 pi f0 t: a later arrival lowers it
      plane.phase_rad[ch] += pass_phase_rad[ch];
    }
    const array::DirectionSolution refined = resolver.solve(plane, prior);
    if (refined.status != array::CycleStatus::resolved || !refined.u_array) break;
    d.solution = refined;
    d.u = *refined.u_array;
    d.curvature_phase_rad = pass_phase_rad;
    d.arrival_s = plane.arrival_s;
    set_range(f, transponder, centre_arrival_s(d.arrival_s, d.u));
  }
}

positioning::Fix PingProcessor::finalise(Window& w) {
  const auto& tr = config_.transponders[w.transponder];
  positioning::Fix f;
  f.ping = w.ping;
  f.transponder = tr.id;
  f.t_tx_s = w.t_tx_s;
  if (w.outside || (w.pending.lag < 0 && w.confirmed.empty())) {
    f.status = positioning::FixStatus::outside_recording;
    return f;
  }
  const Candidate& chosen = choose_candidate(w);
  const auto timing = time_elements(w, chosen);
  if (!timing) {
    f.status = positioning::FixStatus::no_detection;  // peak at the edge of what the recording holds
    return f;
  }
  note_reply_span(w, timing->arrival_s);
  const double snr_linear = std::max(timing->mean_ratio - 1.0, 1e-3);
  f.snr_db = 10.0 * std::log10(snr_linear);
  if (*f.snr_db < config_.processing.detection_threshold_db) {
    f.status = positioning::FixStatus::no_detection;
    return f;
  }
  const auto& arrival_s = timing->arrival_s;
  const auto& cross = geometry_.cross_pairs();
  if (cross) {
    f.tdoa_13_s =
        arrival_s[static_cast<std::size_t>(cross->pair_13.i)] - arrival_s[static_cast<std::size_t>(cross->pair_13.j)];
    f.tdoa_24_s =
        arrival_s[static_cast<std::size_t>(cross->pair_24.i)] - arrival_s[static_cast<std::size_t>(cross->pair_24.j)];
  }

  array::ElementObservations obs;
  obs.phase_rad = timing->phase_rad;
  obs.arrival_s = arrival_s;
  // Sigmas from the SNR, capped at 60 dB: beyond it float32 rounding and model errors
  // (interpolation bias ~0.01 sample), not noise, limit the estimates.
  const double snr_for_sigmas = std::min(snr_linear, 1e6);
  obs.phase_sigma_rad = 1.0 / std::sqrt(2.0 * snr_for_sigmas);
  obs.arrival_sigma_s = options_.coarse_sigma_factor /
                        (2.0 * std::numbers::pi * rms_bandwidth_hz_[w.transponder] * std::sqrt(2.0 * snr_for_sigmas));
  PlaneWaveDirection d;
  d.solution = resolvers_[w.transponder].solve(obs);
  d.arrival_s = arrival_s;
  d.curvature_phase_rad.assign(arrival_s.size(), 0.0);
  set_range(f, w.transponder, centre_arrival_s(d.arrival_s, d.solution.coarse_u_array));

  if (chosen.clipped) {
    f.status = positioning::FixStatus::clipped;
    return f;
  }
  const PeakShape shape = peak_shape(w.transponder, chosen, *f.snr_db);
  if (config_.processing.cycle_aid != io::CycleAid::off) {
    evidence_.emplace_back(static_cast<std::int64_t>(w.ping) * static_cast<std::int64_t>(config_.transponders.size()) +
                               static_cast<std::int64_t>(w.transponder),
                           FixEvidence(obs, d.solution, shape));
  }
  if (*f.snr_db < config_.processing.min_snr_db) {
    f.status = positioning::FixStatus::low_snr;
    return f;
  }
  if (d.solution.status != array::CycleStatus::resolved) {
    f.status = positioning::FixStatus::ambiguous;
    return f;
  }
  complete_fix(f, resolvers_[w.transponder], nullptr, w.transponder, obs, d, shape, false);
  return f;
}

void PingProcessor::complete_fix(positioning::Fix& f, const array::CycleResolver& resolver,
                                 const array::DirectionPrior* prior, std::size_t transponder,
                                 const array::ElementObservations& obs, PlaneWaveDirection& d, PeakShape shape,
                                 bool position_prior) const {
  const auto& u = d.solution.u_array;
  if (!u) {
    f.status = positioning::FixStatus::degenerate_geometry;
    return;
  }
  d.u = *u;
  set_range(f, transponder, centre_arrival_s(d.arrival_s, d.u));
  refine_near_field(resolver, prior, transponder, obs, d, f);
  const auto& cross = geometry_.cross_pairs();
  if (cross) {
    // The measured phase differences (curvature put back), unwrapped by the solve.
    auto measured = [&](const array::ElementPair& pair) {
      const auto i = static_cast<std::size_t>(pair.i), j = static_cast<std::size_t>(pair.j);
      return (d.solution.unwrapped_phase_rad[i] - d.curvature_phase_rad[i]) -
             (d.solution.unwrapped_phase_rad[j] - d.curvature_phase_rad[j]);
    };
    f.phase_13_rad = measured(cross->pair_13);
    f.phase_24_rad = measured(cross->pair_24);
  }
  f.cos_x = d.u.x();
  f.cos_y = d.u.y();
  if (!(*f.slant_range_m > 0.0)) {
    f.status = positioning::FixStatus::degenerate_geometry;
    return;
  }
  f.p_array_m = *f.slant_range_m * d.u;  // u carries its half-space (3-D arrays: either)
  f.status = integrity_status(transponder, shape, position_prior, obs, d);
  if (f.status == positioning::FixStatus::ambiguous) {
    f.phase_13_rad.reset();
    f.phase_24_rad.reset();
    f.cos_x.reset();
    f.cos_y.reset();
    f.p_array_m.reset();
  }
}

PingProcessor::PeakShape PingProcessor::peak_shape(std::size_t transponder, const Candidate& chosen,
                                                   double snr_db) const {
  const auto& reply = config_.transponders[transponder].reply;
  // Half the first null of the reply's autocorrelation: 1 / (2B) for a sweep, a tone or a
  // template. A code's first null is one chip while its band (f +- chip rate) is two chip
  // rates wide, so 1 / (2B) would fall a quarter chip from the peak, where a code's peak is
  // still flat (0.79-0.81 of the peak power for 13-31 chips, against the 0.8 limit).
  const double half_null_s = reply.type == dsp::ReplyType::bpsk ? 0.5 / reply.chip_rate_hz
                                                                : 0.5 / (reply.band_high_hz() - reply.band_low_hz());
  const auto half_null = std::lround(sample_rate_hz_ * half_null_s);
  if (!(peak_flatness(chosen.capture, chosen.have, channels_, half_null) > max_peak_flatness)) {
    return PeakShape::compressed;
  }
  // A flat peak is either a waveform the replica does not compress or a second arrival inside
  // the main lobe (a surface image). For a sweep the two differ across the capture: a
  // mismatched sweep is spread smoothly over twice its duration and stays near its peak,
  // while two compressed arrivals still fall away. A wrong code's output is rough on the
  // scale of a chip, so for codes and templates the flatness alone decides.
  const bool sweep = reply.type == dsp::ReplyType::lfm || reply.type == dsp::ReplyType::hfm;
  return sweep && snr_db >= min_broadened_snr_db &&
                 capture_floor(chosen.capture, chosen.have, channels_) <= min_mismatch_capture_floor
             ? PeakShape::broadened
             : PeakShape::uncompressed;
}

// The checks a wiring fault or a wrong replica fails although the solve went through: the
// cross's phase closure on the plane-wave phases (curvature put back), and a matched-filter
// peak that the replica did not compress.
positioning::FixStatus PingProcessor::integrity_status(std::size_t transponder, PeakShape shape, bool position_prior,
                                                       const array::ElementObservations& obs,
                                                       const PlaneWaveDirection& d) const {
  const auto& reply = config_.transponders[transponder].reply;
  const auto c = static_cast<std::size_t>(channels_);
  std::vector<double> plane_phase_rad(c);
  for (std::size_t ch = 0; ch < c; ++ch) plane_phase_rad[ch] = obs.phase_rad[ch] + d.curvature_phase_rad[ch];
  const double k_rad_per_m = 2.0 * std::numbers::pi * reply.centre_frequency_hz() / config_.sound_speed_mps;
  const auto& cross = geometry_.cross_pairs();
  const bool closes = !cross || std::abs(cross_phase_closure_rad(geometry_, *cross, plane_phase_rad, d.u,
                                                                 k_rad_per_m)) <= max_cross_closure_rad;
  if (!closes) return positioning::FixStatus::inconsistent_phases;
  if (shape == PeakShape::uncompressed) return positioning::FixStatus::replica_mismatch;
  // Two arrivals inside the lobe leave a peak with two humps: noise decides, channel by
  // channel, which hump is the highest, and the coarse arrivals the cycles are chosen from
  // can be a whole image delay apart. Neither they nor the alias chains (built from the same
  // envelopes) decide the cycles; a known position's prior with navigation may.
  if (shape == PeakShape::broadened && !position_prior) return positioning::FixStatus::ambiguous;
  return positioning::FixStatus::ok;
}

std::int64_t PingProcessor::hop_samples() const {
  return static_cast<std::int64_t>(bank_->hop_samples());
}

std::int64_t PingProcessor::segment_lead_in_frames() const {
  return spread_samples_ + 3 * hop_samples();
}

void PingProcessor::restrict_to_segment(std::int64_t lag_from, std::int64_t lag_to) {
  if (frames_seen_ != 0 || role_ != StreamRole::whole) {
    throw std::logic_error("PingProcessor::restrict_to_segment after a push or a change of role");
  }
  std::erase_if(waiting_, [&](const auto& w) { return w->lag_begin < lag_from || w->lag_begin >= lag_to; });
  start_segment();
}

void PingProcessor::start_segment() {
  role_ = StreamRole::segment;
  if (waiting_.empty()) return;
  // A window is activated by the block whose hop reaches lag_begin - K; starting two hops
  // before that block fills the tails its first captures may read from.
  const std::int64_t hop = hop_samples();
  const std::int64_t first = floor_div(waiting_.front()->lag_begin - spread_samples_ - 2 * hop, hop) * hop;
  block_start_ = frames_seen_ = std::clamp<std::int64_t>(first, 0, frame_count_ / hop * hop);
}

void PingProcessor::monitor_health_only() {
  if (frames_seen_ != 0 || role_ != StreamRole::whole) {
    throw std::logic_error("PingProcessor::monitor_health_only after a push or a change of role");
  }
  // The windows stay, never searched here: the segments are copied from this processor
  // while it is pushed, and a health-only push touches only the monitor and frames_seen_.
  role_ = StreamRole::health_only;
}

bool PingProcessor::segment_done() const {
  return next_waiting_ == waiting_.size() && active_.empty();
}

void PingProcessor::finish_segment() {
  drain(false);
}

void PingProcessor::adopt_segment(PingProcessor& segment) {
  fixes_.insert(fixes_.end(), std::make_move_iterator(segment.fixes_.begin()),
                std::make_move_iterator(segment.fixes_.end()));
  reply_spans_.insert(reply_spans_.end(), std::make_move_iterator(segment.reply_spans_.begin()),
                      std::make_move_iterator(segment.reply_spans_.end()));
  evidence_.insert(evidence_.end(), std::make_move_iterator(segment.evidence_.begin()),
                   std::make_move_iterator(segment.evidence_.end()));
  segment.fixes_.clear();
  segment.reply_spans_.clear();
  segment.evidence_.clear();
}

// Silence after the last frame until every lag of the recording (whole stream) or every
// window of the segment has been filtered.
void PingProcessor::drain(bool whole_stream) {
  while ((whole_stream && block_start_ < frame_count_) || next_waiting_ < waiting_.size() || !active_.empty()) {
    for (auto& p : pending_) p.resize(bank_->fft_size(), 0.0f);
    run_block();
    if (block_start_ > frame_count_ + static_cast<std::int64_t>(2 * bank_->fft_size())) {
      // Everything left is beyond the recording.
      for (; next_waiting_ < waiting_.size(); ++next_waiting_) {
        waiting_[next_waiting_]->outside = true;
        fixes_.push_back(finalise(*waiting_[next_waiting_]));
      }
      for (auto& w : active_) fixes_.push_back(finalise(*w));
      active_.clear();
    }
  }
}

std::vector<positioning::Fix> PingProcessor::finish(const positioning::Navigation* navigation, std::size_t threads) {
  if (role_ == StreamRole::segment) throw std::logic_error("PingProcessor::finish on a segment: use finish_segment");
  if (role_ == StreamRole::whole) drain(true);
  std::sort(fixes_.begin(), fixes_.end(), [&](const positioning::Fix& a, const positioning::Fix& b) {
    if (a.ping != b.ping) return a.ping < b.ping;
    return *config_.transponder_index(a.transponder) < *config_.transponder_index(b.transponder);
  });
  health_.finish();
  reject_crosstalk(fixes_);
  apply_health(fixes_);
  // After the health checks (a damaged reply is never aided or fed to a track) and before
  // the placement (which corrects the motion of the ok fixes the aid may add).
  if (config_.processing.cycle_aid != io::CycleAid::off) aid_cycles(navigation, threads);
  // The estimates are in the array frame; placing them in the vessel and local frames is
  // its own step.
  FixPlacer(config_).place(fixes_, navigation);
  return std::move(fixes_);
}

void PingProcessor::apply_health(std::vector<positioning::Fix>& fixes) {
  // A data fault is the reason a detection is unusable, so it replaces the statuses that
  // follow from the estimate (ok, low_snr, ambiguous, degenerate_geometry). no_detection,
  // clipped and outside_recording stay: without a detection there is no reply to damage
  // (and digital silence where a transponder did not reply is not a fault).
  auto replaceable = [](positioning::FixStatus s) {
    return s == positioning::FixStatus::ok || s == positioning::FixStatus::low_snr ||
           s == positioning::FixStatus::ambiguous || s == positioning::FixStatus::degenerate_geometry;
  };
  std::sort(reply_spans_.begin(), reply_spans_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const auto n_tr = static_cast<std::int64_t>(config_.transponders.size());
  for (auto& f : fixes) {
    const std::size_t k = *config_.transponder_index(f.transponder);
    const std::int64_t key = static_cast<std::int64_t>(f.ping) * n_tr + static_cast<std::int64_t>(k);
    const auto it = std::lower_bound(reply_spans_.begin(), reply_spans_.end(), key,
                                     [](const auto& entry, std::int64_t v) { return entry.first < v; });
    if (it == reply_spans_.end() || it->first != key) continue;
    bool dead = false, stuck = false, dropout = false, dc = false;
    for (std::size_t ch = 0; ch < it->second.samples.size(); ++ch) {
      const auto [first, last] = it->second.samples[ch];
      for (const auto& fault : health_.faults_in(first, last, static_cast<int>(ch))) {
        dead = dead || fault.fault == dsp::ChannelFault::dead;
        stuck = stuck || fault.fault == dsp::ChannelFault::stuck;
        dropout = dropout || fault.fault == dsp::ChannelFault::dropout;
        dc = dc || fault.fault == dsp::ChannelFault::dc_offset;
      }
    }
    // The matched filter is band-pass (its replica has no DC), so an offset leaves the fix
    // as it is; it is noted because it eats headroom and often comes with other faults.
    if (dc) f.flags = "dc_offset";
    if (!replaceable(f.status)) continue;
    // Most specific first: a zero run or a stuck value also makes the window rms look dead.
    if (stuck) {
      f.status = positioning::FixStatus::stuck_channel;
    } else if (dropout) {
      f.status = positioning::FixStatus::dropout;
    } else if (dead) {
      f.status = positioning::FixStatus::dead_channel;
    }
  }
  // A reply that runs into the next ping's search window (or over its interrogation) cannot
  // be told from an early reply to that ping; both fixes are marked.
  const double spread_s = core::samples_to_seconds(static_cast<double>(spread_samples_), sample_rate_hz_);
  std::vector<const positioning::Fix*> previous(config_.transponders.size(), nullptr);
  for (auto& f : fixes) {
    const std::size_t k = *config_.transponder_index(f.transponder);
    const auto& tr = config_.transponders[k];
    const positioning::Fix* before = previous[k];
    previous[k] = &f;
    if (!f.t_rx_s || !replaceable(f.status)) continue;
    const double reply_end_s = *f.t_rx_s + tr.reply.duration_s + spread_s;
    bool overlap = false;
    if (const auto next_tx = config_.pings.time_of_ping_s(static_cast<std::size_t>(f.ping) + 1)) {
      overlap =
          reply_end_s > *next_tx + tr.turnaround_s || (*f.t_rx_s - spread_s <= *next_tx && reply_end_s >= *next_tx);
    }
    if (before != nullptr && before->t_rx_s && before->ping + 1 == f.ping &&
        before->status != positioning::FixStatus::no_detection) {
      overlap = overlap || *f.t_rx_s - spread_s < *before->t_rx_s + tr.reply.duration_s + spread_s;
    }
    if (overlap) f.status = positioning::FixStatus::reply_overlap;
  }
}

void PingProcessor::reject_crosstalk(std::vector<positioning::Fix>& fixes) const {
  // A transponder that did not answer still sees the others' replies through its own filter,
  // at their SNR times the replicas' isolation (about -38 dB for the 12-16 and 17.5-21.5 kHz
  // chirps at 48 kHz). A detection that such a reply explains -- the other's detection lies
  // within the two replies' lengths of it, and its SNR is at most kMargin above what the
  // other's reply puts into its filter -- is no_detection: a real reply that weak under
  // another's crosstalk would carry its phases anyway.
  constexpr double kMargin = 4.0;  // 6 dB: the estimate's scatter near threshold
  const std::size_t n_tr = config_.transponders.size();
  if (n_tr < 2) return;
  std::vector<double> isolation(n_tr * n_tr, 0.0);  // [from * n_tr + to]
  for (std::size_t a = 0; a < n_tr; ++a) {
    for (std::size_t b = a + 1; b < n_tr; ++b) {
      const double v = replica_isolation(config_.transponders[a].reply, config_.transponders[b].reply, sample_rate_hz_);
      isolation[a * n_tr + b] = isolation[b * n_tr + a] = v;
    }
  }
  std::vector<std::size_t> detected;  // fixes with an arrival, in t_rx order
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    if (fixes[i].t_rx_s && fixes[i].snr_db) detected.push_back(i);
  }
  std::sort(detected.begin(), detected.end(),
            [&](std::size_t a, std::size_t b) { return *fixes[a].t_rx_s < *fixes[b].t_rx_s; });
  double longest_s = 0.0;
  for (const auto& t : config_.transponders) longest_s = std::max(longest_s, t.reply.duration_s);
  std::vector<std::size_t> explained;
  for (std::size_t n = 0; n < detected.size(); ++n) {
    const auto& f = fixes[detected[n]];
    const std::size_t k = *config_.transponder_index(f.transponder);
    const double snr = std::pow(10.0, *f.snr_db / 10.0);
    auto explains = [&](std::size_t m) {
      const auto& g = fixes[detected[m]];
      const std::size_t j = *config_.transponder_index(g.transponder);
      const double span_s = config_.transponders[j].reply.duration_s + config_.transponders[k].reply.duration_s;
      return j != k && std::abs(*g.t_rx_s - *f.t_rx_s) <= span_s &&
             snr <= kMargin * isolation[j * n_tr + k] * std::pow(10.0, *g.snr_db / 10.0);
    };
    bool found = false;
    for (std::size_t m = n; m-- > 0 && *f.t_rx_s - *fixes[detected[m]].t_rx_s <= 2.0 * longest_s && !found;) {
      found = explains(m);
    }
    for (std::size_t m = n + 1;
         m < detected.size() && *fixes[detected[m]].t_rx_s - *f.t_rx_s <= 2.0 * longest_s && !found; ++m) {
      found = explains(m);
    }
    if (found) explained.push_back(detected[n]);
  }
  for (const std::size_t i : explained) {
    positioning::Fix& f = fixes[i];
    positioning::Fix cleared;
    cleared.ping = f.ping;
    cleared.transponder = f.transponder;
    cleared.t_tx_s = f.t_tx_s;
    cleared.snr_db = f.snr_db;
    cleared.status = positioning::FixStatus::no_detection;
    f = std::move(cleared);
  }
}

FrontEndOptions front_end_options(const io::ProcessingConfig& processing) {
  FrontEndOptions options;
  if (processing.fft_size) options.fft_size = static_cast<std::size_t>(*processing.fft_size);
  if (processing.coarse_sigma_factor) options.coarse_sigma_factor = *processing.coarse_sigma_factor;
  if (processing.cycle_decision_margin) options.cycles.decision_margin = *processing.cycle_decision_margin;
  return options;
}

void check_recording_fits(const io::SystemConfig& config, const std::string& name, int channels,
                          double sample_rate_hz, std::int64_t frames) {
  const int elements = static_cast<int>(config.elements_array_m.cols());
  if (channels != elements) {
    throw core::InputError(name + ": recording has " + std::to_string(channels) +
                           " channels but the configuration's array has " + std::to_string(elements) + " elements");
  }
  for (const auto& t : config.transponders) {
    if (t.reply.band_high_hz() >= 0.5 * sample_rate_hz) {
      throw core::InputError(name + ": sample rate " + std::to_string(sample_rate_hz) + " Hz puts transponder " + t.id +
                             "'s band edge " + std::to_string(t.reply.band_high_hz()) + " Hz at or above Nyquist");
    }
  }
  // Pings: a schedule with no interrogation inside the recording is a configuration that
  // does not belong to this recording (an error); single pings outside it are statuses.
  const double duration_s = core::samples_to_seconds(static_cast<double>(frames), sample_rate_hz);
  const auto inside = [&](double t_s) { return t_s >= 0.0 && t_s < duration_s; };
  const bool any_inside = config.pings.times_s.empty()
                              ? inside(config.pings.first_s)
                              : std::any_of(config.pings.times_s.begin(), config.pings.times_s.end(), inside);
  if (!any_inside) {
    const std::string key = config.pings.times_s.empty() ? "pings.first_s" : "pings.times_csv";
    throw core::InputError(config.source + ": " + key + ": no ping inside the recording " + name + " (0 to " +
                           std::to_string(duration_s) + " s)");
  }
}

std::vector<positioning::Fix> process_recording(const io::SystemConfig& config, dsp::WavReader& reader,
                                                const positioning::Navigation* navigation,
                                                const std::function<void(double)>& progress,
                                                std::vector<std::string>* warnings, std::size_t threads) {
  FrontEndOptions options = front_end_options(config.processing);
  options.health.samples_are_16_bit_codes = reader.is_pcm16();
  const std::string file = reader.path().string();
  check_recording_fits(config, file, reader.channel_count(), reader.sample_rate_hz(), reader.frame_count());
  PingProcessor processor(config, reader.sample_rate_hz(), reader.channel_count(), reader.frame_count(), options);
  constexpr std::size_t kBlockFrames = 65536;
  const auto channels = static_cast<std::size_t>(reader.channel_count());
  std::vector<float> block(kBlockFrames * channels);
  std::int64_t done = 0;
  SampleIntegrityMonitor integrity(reader.channel_count(), reader.sample_rate_hz(),
                                   SampleIntegrityMonitor::kDefaultAbsurdLimit, reader.is_integer_pcm());
  // With several threads this loop only checks the samples and feeds the health monitor;
  // the segments filter and search on their own threads.
  std::optional<SplitRecording> split;
  if (threads > 1) split.emplace(reader, processor, threads);
  while (const std::int64_t got = reader.read(block)) {
    // NaN or Inf (float recordings only) would poison every FFT block they touch: refuse
    // the file, naming the first bad sample. Integer PCM cannot hold them.
    const std::size_t n = static_cast<std::size_t>(got) * channels;
    for (std::size_t j = 0; j < n && !reader.is_integer_pcm(); ++j) {
      if (!std::isfinite(block[j])) {
        throw core::InputError(file + ": frame " + std::to_string(done + static_cast<std::int64_t>(j / channels)) +
                               ", channel " + std::to_string(j % channels + 1) + ": sample is " +
                               (std::isnan(block[j]) ? "NaN" : "infinite") + "; a recording must hold finite samples");
      }
    }
    integrity.observe(std::span<float>(block.data(), n), done);
    const std::span<const float> checked(block.data(), n);
    processor.push(checked);
    if (split) split->push_reading(checked, done, reader.channel_count());
    done += got;
    if (progress) progress(static_cast<double>(done) / static_cast<double>(reader.frame_count()));
  }
  if (split) split->join();
  auto fixes = processor.finish(navigation, threads);
  auto found = integrity.apply(fixes, config);
  for (auto& w : closure_warnings(fixes, config)) found.push_back(std::move(w));
  if (warnings != nullptr) {
    for (auto& w : found) warnings->push_back(file + ": " + w);
  }
  return fixes;
}

}  // namespace usbl::frontend
