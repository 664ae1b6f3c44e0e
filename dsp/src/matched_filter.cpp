#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/replica.hpp>

#include <fftw3.h>

#include "cpu_features.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace usbl::dsp {
namespace {
// The two per-block loops of the baseband bank, written out in reals (std::complex<float>'s
// operator* checks for NaN/inf, C99 Annex G, and is not vectorised), with an AVX2 variant
// (no FMA: each product and sum rounds as in the default build, so the outputs are the same
// floats on every CPU).
// out[i] = x[i] * h[i] for `count` bins.
[[gnu::always_inline]] inline void multiply_bins_body(const fftwf_complex* __restrict x,
                                                      const std::complex<float>* __restrict h, std::size_t count,
                                                      fftwf_complex* __restrict out) {
  for (std::size_t i = 0; i < count; ++i) {
    const float xr = x[i][0], xi = x[i][1], hr = h[i].real(), hi = h[i].imag();
    out[i][0] = xr * hr - xi * hi;
    out[i][1] = xr * hi + xi * hr;
  }
}

// out[j] = z[j] * (rr + i ri) for `count` samples; written through the floats of `out`
// (std::complex<float> is an array of two floats) so the loop vectorises.
[[gnu::always_inline]] inline void rotate_body(const fftwf_complex* __restrict z, std::size_t count, float rr, float ri,
                                               std::complex<float>* out_complex) {
  float* __restrict out = reinterpret_cast<float*>(out_complex);
  for (std::size_t j = 0; j < count; ++j) {
    const float zr = z[j][0], zi = z[j][1];
    out[2 * j] = zr * rr - zi * ri;
    out[2 * j + 1] = zr * ri + zi * rr;
  }
}

#ifdef USBL_DSP_AVX2_VARIANTS
[[gnu::target("avx2")]] void multiply_bins_avx2(const fftwf_complex* x, const std::complex<float>* h, std::size_t count,
                                                fftwf_complex* out) {
  multiply_bins_body(x, h, count, out);
}
[[gnu::target("avx2")]] void rotate_avx2(const fftwf_complex* z, std::size_t count, float rr, float ri,
                                         std::complex<float>* out) {
  rotate_body(z, count, rr, ri, out);
}
#endif

void multiply_bins(const fftwf_complex* x, const std::complex<float>* h, std::size_t count, fftwf_complex* out) {
#ifdef USBL_DSP_AVX2_VARIANTS
  if (detail::cpu_has_avx2()) return multiply_bins_avx2(x, h, count, out);
#endif
  multiply_bins_body(x, h, count, out);
}

void rotate(const fftwf_complex* z, std::size_t count, float rr, float ri, std::complex<float>* out) {
#ifdef USBL_DSP_AVX2_VARIANTS
  if (detail::cpu_has_avx2()) return rotate_avx2(z, count, rr, ri, out);
#endif
  rotate_body(z, count, rr, ri, out);
}

// FFTW's planner is not thread-safe; plan creation and destruction are serialised.
std::mutex& planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

bool is_power_of_two(std::size_t n) {
  return n >= 2 && (n & (n - 1)) == 0;
}

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

std::int64_t positive_mod(std::int64_t a, std::int64_t n) {
  const std::int64_t r = a % n;
  return r < 0 ? r + n : r;
}

// exp(i sign 2 pi k0 m / n) with the phase reduced exactly in integers, so it does not lose
// precision however far into the recording m is.
std::complex<double> bin_rotation(std::int64_t k0, std::int64_t m, std::int64_t n, double sign) {
  const std::int64_t p = positive_mod(positive_mod(k0, n) * positive_mod(m, n), n);
  return std::polar(1.0, sign * 2.0 * std::numbers::pi * static_cast<double>(p) / static_cast<double>(n));
}

}  // namespace

struct MatchedFilterBank::Plans {
  std::size_t n = 0;
  float* time = nullptr;
  fftwf_complex* half_spectrum = nullptr;
  fftwf_complex* product = nullptr;
  fftwf_complex* correlation = nullptr;
  fftwf_plan forward = nullptr;
  fftwf_plan inverse = nullptr;
  std::vector<std::vector<std::complex<float>>> conj_replica_spectra;  // already divided by n
  // Baseband mode, per replica: W-point inverse of the kept bins shifted to zero frequency.
  std::vector<fftwf_complex*> small_in, small_out;
  std::vector<fftwf_plan> small_inverse;

  void add_small(std::size_t w) {
    std::lock_guard lock(planner_mutex());
    fftwf_complex* in = fftwf_alloc_complex(w);
    fftwf_complex* out = fftwf_alloc_complex(w);
    if (!in || !out) {
      fftwf_free(in);
      fftwf_free(out);
      throw std::bad_alloc();
    }
    std::fill_n(&in[0][0], 2 * w, 0.0f);  // unkept slots stay zero
    small_in.push_back(in);
    small_out.push_back(out);
    small_inverse.push_back(fftwf_plan_dft_1d(static_cast<int>(w), in, out, FFTW_BACKWARD, FFTW_ESTIMATE));
  }

  explicit Plans(std::size_t size) : n(size) {
    std::lock_guard lock(planner_mutex());
    time = fftwf_alloc_real(n);
    half_spectrum = fftwf_alloc_complex(n / 2 + 1);
    product = fftwf_alloc_complex(n);
    correlation = fftwf_alloc_complex(n);
    if (!time || !half_spectrum || !product || !correlation) {
      release();
      throw std::bad_alloc();
    }
    const int n_int = static_cast<int>(n);
    forward = fftwf_plan_dft_r2c_1d(n_int, time, half_spectrum, FFTW_ESTIMATE);
    inverse = fftwf_plan_dft_1d(n_int, product, correlation, FFTW_BACKWARD, FFTW_ESTIMATE);
  }
  ~Plans() {
    std::lock_guard lock(planner_mutex());
    release();
  }
  Plans(const Plans&) = delete;
  Plans& operator=(const Plans&) = delete;

  void release() {
    for (auto plan : small_inverse) fftwf_destroy_plan(plan);
    for (auto b : small_in) fftwf_free(b);
    for (auto b : small_out) fftwf_free(b);
    small_inverse.clear();
    small_in.clear();
    small_out.clear();
    if (forward) fftwf_destroy_plan(forward);
    if (inverse) fftwf_destroy_plan(inverse);
    fftwf_free(time);
    fftwf_free(half_spectrum);
    fftwf_free(product);
    fftwf_free(correlation);
    forward = inverse = nullptr;
    time = nullptr;
    half_spectrum = product = correlation = nullptr;
  }
};

std::size_t MatchedFilterBank::suggested_fft_size(std::size_t replica_length, std::size_t minimum) {
  std::size_t n = 2;
  while (n < 2 * replica_length || n < minimum) n *= 2;
  return n;
}

MatchedFilterBank::MatchedFilterBank(const std::vector<ReplySpec>& replies, double sample_rate_hz, std::size_t fft_size,
                                     std::optional<BasebandSettings> baseband) {
  if (replies.empty()) throw std::invalid_argument("matched filter bank needs at least one reply, got 0");
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    throw std::invalid_argument("matched filter sample rate must be positive, got " + std::to_string(sample_rate_hz));
  }
  const double nyquist_hz = 0.5 * sample_rate_hz;
  for (std::size_t r = 0; r < replies.size(); ++r) {
    replies[r].validate();
    if (replies[r].band_high_hz() >= nyquist_hz) {
      throw std::invalid_argument("reply " + std::to_string(r) + " band reaches " +
                                  std::to_string(replies[r].band_high_hz()) +
                                  " Hz, at or above the Nyquist frequency " + std::to_string(nyquist_hz) +
                                  " Hz of sample rate " + std::to_string(sample_rate_hz) + " Hz");
    }
    replicas_.push_back(make_replica(replies[r], sample_rate_hz));
  }
  build(fft_size, baseband);
}

MatchedFilterBank::MatchedFilterBank(std::vector<std::vector<std::complex<float>>> replicas, std::size_t fft_size,
                                     std::optional<BasebandSettings> baseband)
    : replicas_(std::move(replicas)) {
  if (replicas_.empty()) throw std::invalid_argument("matched filter bank needs at least one replica, got 0");
  build(fft_size, baseband);
}

MatchedFilterBank::MatchedFilterBank(const MatchedFilterBank& other)
    : fft_size_(other.fft_size_),
      hop_samples_(other.hop_samples_),
      max_replica_length_(other.max_replica_length_),
      replicas_(other.replicas_),
      replica_energy_(other.replica_energy_),
      baseband_(other.baseband_),
      bands_(other.bands_),
      carrier_table_(other.carrier_table_),
      plans_(std::make_unique<Plans>(other.fft_size_)) {
  plans_->conj_replica_spectra = other.plans_->conj_replica_spectra;
  if (!baseband_) return;
  for (const Band& band : bands_) plans_->add_small(fft_size_ / band.decimation);
}

MatchedFilterBank::~MatchedFilterBank() = default;

void MatchedFilterBank::build(std::size_t fft_size, std::optional<BasebandSettings> baseband) {
  if (baseband && !(baseband->out_of_band_energy > 0.0 && baseband->out_of_band_energy <= 0.01)) {
    throw std::invalid_argument("matched filter baseband out_of_band_energy must be in (0, 0.01], got " +
                                std::to_string(baseband->out_of_band_energy));
  }
  baseband_ = baseband.has_value();
  for (std::size_t r = 0; r < replicas_.size(); ++r) {
    if (replicas_[r].empty()) throw std::invalid_argument("replica " + std::to_string(r) + " has 0 samples");
    max_replica_length_ = std::max(max_replica_length_, replicas_[r].size());
  }
  if (!is_power_of_two(fft_size) || fft_size < 2 * max_replica_length_) {
    throw std::invalid_argument("matched filter fft_size must be a power of two >= 2 x the longest replica (" +
                                std::to_string(2 * max_replica_length_) + " samples), got " + std::to_string(fft_size));
  }
  fft_size_ = fft_size;
  hop_samples_ = fft_size_ - max_replica_length_ + 1;
  plans_ = std::make_unique<Plans>(fft_size_);

  // Replica spectra: forward c2c of the zero-padded replica, conjugated and scaled by 1/n
  // (FFTW's inverse is unnormalised). Planned once here on scratch buffers.
  const int n_int = static_cast<int>(fft_size_);
  fftwf_complex* scratch_in = fftwf_alloc_complex(fft_size_);
  fftwf_complex* scratch_out = fftwf_alloc_complex(fft_size_);
  fftwf_plan replica_plan = nullptr;
  {
    std::lock_guard lock(planner_mutex());
    replica_plan = fftwf_plan_dft_1d(n_int, scratch_in, scratch_out, FFTW_FORWARD, FFTW_ESTIMATE);
  }
  const float scale = 1.0f / static_cast<float>(fft_size_);
  for (const auto& replica : replicas_) {
    double energy = 0.0;
    for (std::size_t k = 0; k < fft_size_; ++k) {
      const std::complex<float> v = k < replica.size() ? replica[k] : std::complex<float>{};
      scratch_in[k][0] = v.real();
      scratch_in[k][1] = v.imag();
      energy += std::norm(std::complex<double>(v));
    }
    fftwf_execute(replica_plan);
    std::vector<std::complex<float>> spectrum(fft_size_);
    for (std::size_t k = 0; k < fft_size_; ++k) spectrum[k] = {scratch_out[k][0] * scale, -scratch_out[k][1] * scale};
    plans_->conj_replica_spectra.push_back(std::move(spectrum));
    replica_energy_.push_back(energy);
  }
  {
    std::lock_guard lock(planner_mutex());
    fftwf_destroy_plan(replica_plan);
  }
  fftwf_free(scratch_in);
  fftwf_free(scratch_out);

  bands_.assign(replicas_.size(), Band{});
  if (!baseband_) return;
  const auto n = static_cast<std::int64_t>(fft_size_);
  // The carrier depends on k0 lag mod n only: one rotation per residue, each the value
  // bin_rotation gives for it, so carrier() returns the same floats without a sin and cos
  // for every lag of every capture.
  carrier_table_.resize(fft_size_);
  for (std::int64_t p = 0; p < n; ++p) {
    carrier_table_[static_cast<std::size_t>(p)] = std::complex<float>(bin_rotation(1, p, n, 1.0));
  }
  std::size_t max_decimation = 1;
  for (std::size_t r = 0; r < replicas_.size(); ++r) {
    // Smallest contiguous (circular) bin range holding all but out_of_band_energy of the
    // replica's energy, grown from the strongest bin toward the stronger neighbour.
    const auto& h = plans_->conj_replica_spectra[r];
    std::vector<double> power(fft_size_);
    double total = 0.0;
    for (std::size_t k = 0; k < fft_size_; ++k) total += power[k] = std::norm(std::complex<double>(h[k]));
    const auto peak = static_cast<std::int64_t>(std::max_element(power.begin(), power.end()) - power.begin());
    std::int64_t lo = peak, hi = peak;
    double inside = power[static_cast<std::size_t>(peak)];
    auto at = [&](std::int64_t k) { return power[static_cast<std::size_t>(positive_mod(k, n))]; };
    while (total - inside > baseband->out_of_band_energy * total && hi - lo + 1 < n) {
      if (at(lo - 1) >= at(hi + 1))
        inside += at(--lo);
      else
        inside += at(++hi);
    }
    const std::int64_t kept = hi - lo + 1;
    if (2 * kept > n) {
      throw std::invalid_argument(
          "replica " + std::to_string(r) + " needs " + std::to_string(kept) + " of " + std::to_string(n) +
          " bins for the baseband output, more than half the band (its window is too abrupt: raise the "
          "reply's taper_fraction)");
    }
    // Largest D with W = n / D >= 2 x the kept bins (the interpolator's passband is W / 2)
    // and W >= 64, so the kernel and the bookkeeping stay small against a block.
    std::size_t d = 1;
    while (fft_size_ / (2 * d) >= 64 && static_cast<std::int64_t>(fft_size_ / (2 * d)) >= 2 * kept) d *= 2;
    Band& band = bands_[r];
    band.decimation = d;
    band.centre_bin = positive_mod(lo + kept / 2, n);
    // Polyphase windowed-sinc kernel: phase p interpolates at grid position j0 + p / D.
    constexpr double kBeta = 10.0;
    const double norm = std::cyl_bessel_i(0.0, kBeta);
    band.kernel.resize(d * 2 * static_cast<std::size_t>(kHalfTaps));
    for (std::size_t phase = 0; phase < d; ++phase) {
      const double frac = static_cast<double>(phase) / static_cast<double>(d);
      for (std::int64_t t = -kHalfTaps + 1; t <= kHalfTaps; ++t) {
        const double x = static_cast<double>(t) - frac;
        const double sinc = x == 0.0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x);
        const double u = x / static_cast<double>(kHalfTaps);
        const double window = std::cyl_bessel_i(0.0, kBeta * std::sqrt(std::max(0.0, 1.0 - u * u))) / norm;
        band.kernel[phase * 2 * kHalfTaps + static_cast<std::size_t>(t + kHalfTaps - 1)] =
            static_cast<float>(sinc * window);
      }
    }
    plans_->add_small(fft_size_ / d);
    max_decimation = std::max(max_decimation, d);
  }
  // Every replica's decimated grid must land on the next block's grid.
  hop_samples_ -= hop_samples_ % max_decimation;
}

void MatchedFilterBank::process(std::span<const float> input, std::span<const std::span<std::complex<float>>> outputs,
                                std::int64_t first_lag) {
  if (input.size() != fft_size_) {
    throw std::invalid_argument("MatchedFilterBank::process: input must hold fft_size = " + std::to_string(fft_size_) +
                                " samples, got " + std::to_string(input.size()));
  }
  if (outputs.size() != replicas_.size()) {
    throw std::invalid_argument("MatchedFilterBank::process: " + std::to_string(replicas_.size()) +
                                " outputs needed, got " + std::to_string(outputs.size()));
  }
  for (std::size_t r = 0; r < outputs.size(); ++r) {
    if (outputs[r].size() < output_samples(r)) {
      throw std::invalid_argument("MatchedFilterBank::process: output " + std::to_string(r) + " needs " +
                                  std::to_string(output_samples(r)) + " values, got " +
                                  std::to_string(outputs[r].size()));
    }
    if (baseband_ && first_lag % static_cast<std::int64_t>(bands_[r].decimation) != 0) {
      throw std::invalid_argument("MatchedFilterBank::process: first_lag " + std::to_string(first_lag) +
                                  " is not a multiple of the decimation " + std::to_string(bands_[r].decimation));
    }
  }
  Plans& p = *plans_;
  // FFTW may run a plan on other arrays of the same SIMD alignment; an out-of-place r2c keeps
  // its input (FFTW_PRESERVE_INPUT is the default), so aligned input is transformed in place
  // of a copy, with the same result bit for bit.
  float* source = const_cast<float*>(input.data());  // NOLINT: read only, see above
  if (fftwf_alignment_of(source) == fftwf_alignment_of(p.time)) {
    fftwf_execute_dft_r2c(p.forward, source, p.half_spectrum);
  } else {
    std::copy(input.begin(), input.end(), p.time);
    fftwf_execute(p.forward);
  }
  const std::size_t n = fft_size_;
  const std::size_t half = n / 2;
  if (baseband_) {
    const auto n_int = static_cast<std::int64_t>(n);
    for (std::size_t r = 0; r < replicas_.size(); ++r) {
      const Band& band = bands_[r];
      const auto w = static_cast<std::int64_t>(n / band.decimation);
      const auto& h = p.conj_replica_spectra[r];
      fftwf_complex* small = p.small_in[r];
      // Kept bins k0 - W/4 .. k0 + W/4 - 1 into slots (k - k0) mod W. Products written out in
      // reals: std::complex<float> operator* checks for NaN/inf (C99 Annex G) and is not
      // vectorised.
      const auto product = [&](std::int64_t q, const std::complex<float>& x) {
        const auto k = static_cast<std::size_t>(positive_mod(band.centre_bin + q, n_int));
        const float hr = h[k].real(), hi = h[k].imag();
        const auto slot = static_cast<std::size_t>(positive_mod(q, w));
        small[slot][0] = x.real() * hr - x.imag() * hi;
        small[slot][1] = x.real() * hi + x.imag() * hr;
      };
      const std::int64_t k_first = band.centre_bin - w / 4, k_last = band.centre_bin + w / 4 - 1;
      if (k_first >= 0 && k_last <= static_cast<std::int64_t>(half)) {
        // The usual case, a band inside the positive half: bins straight from the r2c output.
        // Two straight runs (below the centre into the top slots, from it into the bottom
        // ones) instead of a slot test per bin, so each loop vectorises.
        const auto multiply = [&](std::size_t k_begin, std::size_t k_end, std::size_t slot_begin) {
          multiply_bins(p.half_spectrum + k_begin, h.data() + k_begin, k_end - k_begin, small + slot_begin);
        };
        const auto centre = static_cast<std::size_t>(band.centre_bin);
        multiply(static_cast<std::size_t>(k_first), centre, static_cast<std::size_t>(k_first - band.centre_bin + w));
        multiply(centre, static_cast<std::size_t>(k_last) + 1, 0);
      } else {
        for (std::int64_t q = -w / 4; q < w / 4; ++q) {
          const auto k = static_cast<std::size_t>(positive_mod(band.centre_bin + q, n_int));
          product(q, k <= half ? std::complex<float>(p.half_spectrum[k][0], p.half_spectrum[k][1])
                               : std::complex<float>(p.half_spectrum[n - k][0], -p.half_spectrum[n - k][1]));
        }
      }
      fftwf_execute(p.small_inverse[r]);
      // The W-point inverse demodulates by the block's own lag; refer it to the absolute lag.
      const auto rotation = std::complex<float>(bin_rotation(band.centre_bin, first_lag, n_int, -1.0));
      const fftwf_complex* z = p.small_out[r];
      auto out = outputs[r];
      const std::size_t count = output_samples(r);
      rotate(z, count, rotation.real(), rotation.imag(), out.data());
    }
    return;
  }
  for (std::size_t r = 0; r < replicas_.size(); ++r) {
    const auto& h = p.conj_replica_spectra[r];
    // Bins 0..n/2 from the r2c output, n/2+1..n-1 from Hermitian symmetry X(n-k) = conj X(k).
    for (std::size_t k = 0; k <= half; ++k) {
      const std::complex<float> x(p.half_spectrum[k][0], p.half_spectrum[k][1]);
      const std::complex<float> y = x * h[k];
      p.product[k][0] = y.real();
      p.product[k][1] = y.imag();
    }
    for (std::size_t k = half + 1; k < n; ++k) {
      const std::complex<float> x(p.half_spectrum[n - k][0], -p.half_spectrum[n - k][1]);
      const std::complex<float> y = x * h[k];
      p.product[k][0] = y.real();
      p.product[k][1] = y.imag();
    }
    fftwf_execute(p.inverse);
    auto out = outputs[r];
    for (std::size_t m = 0; m < hop_samples_; ++m) out[m] = {p.correlation[m][0], p.correlation[m][1]};
  }
}

std::complex<float> MatchedFilterBank::carrier(std::size_t index, std::int64_t lag) const {
  if (index >= bands_.size()) {
    throw std::invalid_argument("MatchedFilterBank::carrier: replica " + std::to_string(index) + " of " +
                                std::to_string(bands_.size()));
  }
  const auto n = static_cast<std::int64_t>(fft_size_);
  if (carrier_table_.empty()) return std::complex<float>(bin_rotation(bands_[index].centre_bin, lag, n, 1.0));
  const std::int64_t p = positive_mod(positive_mod(bands_[index].centre_bin, n) * positive_mod(lag, n), n);
  return carrier_table_[static_cast<std::size_t>(p)];
}

std::complex<float> MatchedFilterBank::interpolate(std::size_t index, std::span<const std::complex<float>> z,
                                                   std::int64_t z_first, std::int64_t lag) const {
  const std::complex<float> value = interpolate_baseband(index, z, z_first, lag);
  return std::complex<float>(std::complex<double>(value) * std::complex<double>(carrier(index, lag)));
}

std::complex<float> MatchedFilterBank::interpolate_baseband(std::size_t index, std::span<const std::complex<float>> z,
                                                            std::int64_t z_first, std::int64_t lag) const {
  if (!baseband_) throw std::invalid_argument("MatchedFilterBank::interpolate needs the baseband mode");
  if (index >= bands_.size()) {
    throw std::invalid_argument("MatchedFilterBank::interpolate: replica " + std::to_string(index) + " of " +
                                std::to_string(bands_.size()));
  }
  const Band& band = bands_[index];
  const auto d = static_cast<std::int64_t>(band.decimation);
  const std::int64_t j0 = floor_div(lag, d);
  const std::int64_t first = j0 - kHalfTaps + 1 - z_first;
  if (first < 0 || first + 2 * kHalfTaps > static_cast<std::int64_t>(z.size())) {
    throw std::invalid_argument("MatchedFilterBank::interpolate: lag " + std::to_string(lag) + " needs grid samples " +
                                std::to_string(j0 - kHalfTaps + 1) + " .. " + std::to_string(j0 + kHalfTaps) +
                                ", have " + std::to_string(z_first) + " .. " +
                                std::to_string(z_first + static_cast<std::int64_t>(z.size()) - 1));
  }
  const float* taps = band.kernel.data() + static_cast<std::size_t>(lag - j0 * d) * 2 * kHalfTaps;
  float re = 0.0f, im = 0.0f;
  for (std::int64_t t = 0; t < 2 * kHalfTaps; ++t) {
    const std::complex<float> v = z[static_cast<std::size_t>(first + t)];
    re += taps[t] * v.real();
    im += taps[t] * v.imag();
  }
  return {re, im};
}

void MatchedFilterBank::interpolate_baseband_rows(std::size_t index, std::span<const std::complex<float>> z,
                                                  std::size_t row_length, std::int64_t z_first, std::int64_t lag,
                                                  std::span<std::complex<float>> out) const {
  if (!baseband_) throw std::invalid_argument("MatchedFilterBank::interpolate needs the baseband mode");
  if (index >= bands_.size()) {
    throw std::invalid_argument("MatchedFilterBank::interpolate: replica " + std::to_string(index) + " of " +
                                std::to_string(bands_.size()));
  }
  const std::size_t series = out.size();
  if (z.size() < series * row_length) {
    throw std::invalid_argument("MatchedFilterBank::interpolate_baseband_rows: " + std::to_string(series) +
                                " rows of " + std::to_string(row_length) + " need " +
                                std::to_string(series * row_length) + " samples, got " + std::to_string(z.size()));
  }
  const Band& band = bands_[index];
  const auto d = static_cast<std::int64_t>(band.decimation);
  const std::int64_t j0 = floor_div(lag, d);
  const std::int64_t first = j0 - kHalfTaps + 1 - z_first;
  if (first < 0 || first + 2 * kHalfTaps > static_cast<std::int64_t>(row_length)) {
    throw std::invalid_argument("MatchedFilterBank::interpolate: lag " + std::to_string(lag) + " needs grid samples " +
                                std::to_string(j0 - kHalfTaps + 1) + " .. " + std::to_string(j0 + kHalfTaps) +
                                ", have " + std::to_string(z_first) + " .. " +
                                std::to_string(z_first + static_cast<std::int64_t>(row_length) - 1));
  }
  const float* taps = band.kernel.data() + static_cast<std::size_t>(lag - j0 * d) * 2 * kHalfTaps;
  // Rows in groups whose accumulators are independent chains; each row adds its taps in the
  // order of interpolate_baseband(), so its value is the same float.
  constexpr std::size_t kGroup = 4;
  for (std::size_t s0 = 0; s0 < series; s0 += kGroup) {
    const std::size_t g = std::min(kGroup, series - s0);
    std::array<float, kGroup> re{}, im{};
    for (std::int64_t t = 0; t < 2 * kHalfTaps; ++t) {
      const float tap = taps[t];
      for (std::size_t r = 0; r < g; ++r) {
        const std::complex<float> v = z[(s0 + r) * row_length + static_cast<std::size_t>(first + t)];
        re[r] += tap * v.real();
        im[r] += tap * v.imag();
      }
    }
    for (std::size_t r = 0; r < g; ++r) out[s0 + r] = {re[r], im[r]};
  }
}

}  // namespace usbl::dsp
