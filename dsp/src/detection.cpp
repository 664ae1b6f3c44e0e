#include <usbl/dsp/detection.hpp>

#include "cpu_features.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace usbl::dsp {
namespace {
// |y|^2 written out in reals: std::norm of a complex<float> may go through abs() and is not
// vectorised.
[[gnu::always_inline]] inline float power_of(const std::complex<float>& y) {
  const float re = y.real(), im = y.imag();
  return re * re + im * im;
}

// Lags are independent: each adds its channels in channel order, the loop over lags is the
// one that vectorises. Four channels (the cross) with the count fixed at compile time.
template <std::size_t C>
[[gnu::always_inline]] inline void channel_powers_body(const std::complex<float>* const* rows, std::size_t count,
                                                       double* powers) {
  if constexpr (C == 0) {
    return;
  } else {
    std::array<const std::complex<float>*, C> r{};
    for (std::size_t ch = 0; ch < C; ++ch) r[ch] = rows[ch];
    for (std::size_t i = 0; i < count; ++i) {
      double p = 0.0;
      for (std::size_t ch = 0; ch < C; ++ch) p += static_cast<double>(power_of(r[ch][i]));
      powers[i] = p;
    }
  }
}

[[gnu::always_inline]] inline void channel_powers_any(std::span<const std::complex<float>* const> rows,
                                                      std::size_t count, double* powers) {
  if (rows.size() == 4) return channel_powers_body<4>(rows.data(), count, powers);
  std::fill_n(powers, count, 0.0);
  for (const auto* row : rows) {
    for (std::size_t i = 0; i < count; ++i) powers[i] += static_cast<double>(power_of(row[i]));
  }
}

#ifdef USBL_DSP_AVX2_VARIANTS
[[gnu::target("avx2")]] void channel_powers_avx2(std::span<const std::complex<float>* const> rows, std::size_t count,
                                                 double* powers) {
  channel_powers_any(rows, count, powers);
}
#endif
}  // namespace

void sum_channel_powers(std::span<const std::complex<float>* const> rows, std::size_t count, double* powers) {
#ifdef USBL_DSP_AVX2_VARIANTS
  if (detail::cpu_has_avx2()) return channel_powers_avx2(rows, count, powers);
#endif
  channel_powers_any(rows, count, powers);
}

double noise_power_from_median(std::span<float> powers) {
  if (powers.empty()) return 0.0;
  const std::size_t rank = powers.size() / 2;
  // The same element std::nth_element picks, found with fewer passes: a histogram of the
  // top 12 bits (8 buckets per octave) names the bucket holding the rank, and only that
  // bucket (a few percent of exponential noise powers) is selected. The median of every
  // fix's noise floor is a noticeable part of a whole run.
  constexpr std::size_t kDirect = 1024;
  if (powers.size() < kDirect) {
    const auto middle = powers.begin() + static_cast<std::ptrdiff_t>(rank);
    std::nth_element(powers.begin(), middle, powers.end());
    return static_cast<double>(*middle) / std::numbers::ln2;
  }
  // The histogram counts the raw bit patterns' top 12 bits (no order map per sample); the
  // walk visits those buckets in the floats' order instead: negative patterns from the most
  // negative (all top bits set) up to -0, then positive ones from +0 up.
  constexpr int kShift = 20;
  constexpr std::size_t kBuckets = std::size_t{1} << (32 - kShift);
  std::array<std::uint32_t, kBuckets> counts{};
  for (const float x : powers) ++counts[std::bit_cast<std::uint32_t>(x) >> kShift];
  auto pattern_bucket = [](std::size_t ordered) {
    return ordered < kBuckets / 2 ? kBuckets - 1 - ordered : ordered - kBuckets / 2;
  };
  // The walk in steps of 16 buckets while a whole step stays below the rank (a step's buckets
  // are contiguous patterns, descending for negative values and ascending for positive ones),
  // then bucket by bucket: noise powers leave the 2048 negative buckets and most of the low
  // positive ones empty.
  constexpr std::size_t kStep = 16;
  std::size_t below = 0, ordered = 0;
  while (true) {
    const std::size_t first = ordered < kBuckets / 2 ? kBuckets - kStep - ordered : ordered - kBuckets / 2;
    std::uint32_t step_total = 0;
    for (std::size_t b = 0; b < kStep; ++b) step_total += counts[first + b];
    if (below + step_total > rank) break;
    below += step_total;
    ordered += kStep;
  }
  while (below + counts[pattern_bucket(ordered)] <= rank) below += counts[pattern_bucket(ordered++)];
  const auto wanted = static_cast<std::uint32_t>(pattern_bucket(ordered));
  // The bucket's members packed to the front without a branch: every sample is written at
  // the next free slot (at or before its own index, so nothing unread is overwritten) and the
  // slot advances only for a member. The values outside the bucket are not needed after this.
  std::size_t members = 0;
  for (std::size_t j = 0; j < powers.size(); ++j) {
    const float x = powers[j];
    powers[members] = x;
    members += static_cast<std::size_t>((std::bit_cast<std::uint32_t>(x) >> kShift) == wanted);
  }
  const auto middle = powers.begin() + static_cast<std::ptrdiff_t>(rank - below);
  std::nth_element(powers.begin(), middle, powers.begin() + static_cast<std::ptrdiff_t>(members));
  return static_cast<double>(*middle) / std::numbers::ln2;
}

double threshold_power(double noise_power, double threshold_db) {
  return noise_power * std::pow(10.0, threshold_db / 10.0);
}

std::optional<std::size_t> find_peak(std::span<const std::complex<float>> y, std::size_t begin, std::size_t end) {
  end = std::min(end, y.size());
  if (begin >= end) return std::nullopt;
  std::size_t best = begin;
  float best_power = std::norm(y[begin]);
  for (std::size_t m = begin + 1; m < end; ++m) {
    const float power = std::norm(y[m]);
    if (power > best_power) {
      best_power = power;
      best = m;
    }
  }
  return best;
}

std::optional<double> parabolic_peak_offset(double magnitude_left, double magnitude_centre, double magnitude_right) {
  if (!(magnitude_centre >= magnitude_left && magnitude_centre >= magnitude_right)) return std::nullopt;
  const double curvature = magnitude_left - 2.0 * magnitude_centre + magnitude_right;
  if (!(curvature < 0.0)) return 0.0;  // flat top: the sample itself is the best estimate
  const double offset = 0.5 * (magnitude_left - magnitude_right) / curvature;
  return std::clamp(offset, -0.5, 0.5);
}

double carrier_phase_rad(std::complex<double> value, std::int64_t lag_samples, double centre_frequency_hz,
                         double sample_rate_hz) {
  // Reduce f0*lag/rate to a fraction of a cycle first: hours of samples would otherwise
  // cost the phase its precision.
  const double cycles = centre_frequency_hz * static_cast<double>(lag_samples) / sample_rate_hz;
  const double fraction = cycles - std::floor(cycles);
  double phase = std::arg(value) - 2.0 * std::numbers::pi * fraction;
  phase = std::remainder(phase, 2.0 * std::numbers::pi);
  if (phase <= -std::numbers::pi) phase += 2.0 * std::numbers::pi;
  return phase;
}

double carrier_phase_slope_rad(std::complex<double> left, std::complex<double> right, double centre_frequency_hz,
                               double sample_rate_hz) {
  const double carrier_rad = 2.0 * 2.0 * std::numbers::pi * centre_frequency_hz / sample_rate_hz;
  const double turn_rad = std::remainder(std::arg(right * std::conj(left)) - carrier_rad, 2.0 * std::numbers::pi);
  return 0.5 * turn_rad;
}

double snr_db(double peak_power, double noise_power) {
  if (!(noise_power > 0.0)) return peak_power > 0.0 ? 300.0 : -30.0;
  const double ratio = (peak_power - noise_power) / noise_power;
  return ratio > 1e-3 ? 10.0 * std::log10(ratio) : -30.0;
}

}  // namespace usbl::dsp
