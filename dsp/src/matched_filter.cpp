#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/replica.hpp>

#include <fftw3.h>

#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <string>

namespace usbl::dsp {
namespace {

// FFTW's planner is not thread-safe; plan creation and destruction are serialised.
std::mutex& planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

bool is_power_of_two(std::size_t n) {
  return n >= 2 && (n & (n - 1)) == 0;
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

MatchedFilterBank::MatchedFilterBank(const std::vector<ReplySpec>& replies, double sample_rate_hz,
                                     std::size_t fft_size) {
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
  build(fft_size);
}

MatchedFilterBank::MatchedFilterBank(std::vector<std::vector<std::complex<float>>> replicas, std::size_t fft_size)
    : replicas_(std::move(replicas)) {
  if (replicas_.empty()) throw std::invalid_argument("matched filter bank needs at least one replica, got 0");
  build(fft_size);
}

MatchedFilterBank::~MatchedFilterBank() = default;

void MatchedFilterBank::build(std::size_t fft_size) {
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
}

void MatchedFilterBank::process(std::span<const float> input, std::span<const std::span<std::complex<float>>> outputs) {
  if (input.size() != fft_size_) {
    throw std::invalid_argument("MatchedFilterBank::process: input must hold fft_size = " + std::to_string(fft_size_) +
                                " samples, got " + std::to_string(input.size()));
  }
  if (outputs.size() != replicas_.size()) {
    throw std::invalid_argument("MatchedFilterBank::process: " + std::to_string(replicas_.size()) +
                                " outputs needed, got " + std::to_string(outputs.size()));
  }
  for (const auto& out : outputs) {
    if (out.size() < hop_samples_) {
      throw std::invalid_argument("MatchedFilterBank::process: each output needs " + std::to_string(hop_samples_) +
                                  " lags, got " + std::to_string(out.size()));
    }
  }
  Plans& p = *plans_;
  std::copy(input.begin(), input.end(), p.time);
  fftwf_execute(p.forward);
  const std::size_t n = fft_size_;
  const std::size_t half = n / 2;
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

}  // namespace usbl::dsp
