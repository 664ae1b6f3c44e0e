#pragma once
/// \file
/// \brief Matched-filter bank: every transponder's replica from one forward FFT per block.
///
/// Output for replica r (length L) at lag m is the complex correlation
///   y_r(m) = sum_k x(m + k) * conj(r(k)),
/// i.e. the replica placed with its first sample on input sample m. Because r is analytic
/// the output is complex and carries the carrier phase (docs/front-end.md).
///
/// Overlap-save: each call takes `fft_size()` consecutive input samples starting at some
/// sample s and returns `hop_samples() = fft_size - L_max + 1` lags s .. s + hop - 1 for
/// every replica; the next call starts at s + hop. The real input is transformed once
/// (r2c); the full spectrum is rebuilt from Hermitian symmetry and multiplied by each
/// replica's conjugate spectrum, so the result equals the direct correlation (no
/// negative-frequency truncation), then one c2c inverse per replica.

#include <usbl/dsp/reply.hpp>

#include <complex>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace usbl::dsp {

/// \brief A bank of complex matched filters sharing one forward transform.
///
/// FFT plans are made once in the constructor with FFTW_ESTIMATE: the sizes are powers of
/// two, for which FFTW's estimated plans are close to measured ones, planning costs
/// nothing, and the plan (hence the output, bit for bit) does not depend on machine timing
/// as FFTW_MEASURE plans do. Float precision: 24-bit mantissas keep the transform's
/// rounding noise ~1e-7 of full scale, far below the noise of any recording (PCM24 is
/// -144 dB only in theory; real front ends are above -120 dB).
class MatchedFilterBank {
 public:
  /// \brief Replicas sampled at `sample_rate_hz` from the specs. Throws std::invalid_argument
  /// when a spec is invalid, a band reaches the Nyquist frequency, or `fft_size` is not a
  /// power of two at least twice the longest replica.
  MatchedFilterBank(const std::vector<ReplySpec>& replies, double sample_rate_hz, std::size_t fft_size);
  /// \brief Raw replicas (for tests and golden vectors); same fft_size rule.
  MatchedFilterBank(std::vector<std::vector<std::complex<float>>> replicas, std::size_t fft_size);
  ~MatchedFilterBank();
  MatchedFilterBank(const MatchedFilterBank&) = delete;
  MatchedFilterBank& operator=(const MatchedFilterBank&) = delete;

  [[nodiscard]] std::size_t fft_size() const { return fft_size_; }
  [[nodiscard]] std::size_t hop_samples() const { return hop_samples_; }
  [[nodiscard]] std::size_t replica_count() const { return replicas_.size(); }
  [[nodiscard]] std::size_t max_replica_length_samples() const { return max_replica_length_; }
  [[nodiscard]] const std::vector<std::complex<float>>& replica(std::size_t index) const { return replicas_[index]; }
  /// \brief sum |r(k)|^2 of a replica: the output noise power is this times the input variance.
  [[nodiscard]] double replica_energy(std::size_t index) const { return replica_energy_[index]; }

  /// \brief One overlap-save step. `input` holds fft_size() samples; `outputs[r]` receives
  /// hop_samples() lags of replica r. Throws std::invalid_argument on wrong sizes.
  void process(std::span<const float> input, std::span<const std::span<std::complex<float>>> outputs);

  /// \brief Smallest power of two >= 2 * replica_length and >= minimum.
  [[nodiscard]] static std::size_t suggested_fft_size(std::size_t replica_length, std::size_t minimum = 4096);

 private:
  struct Plans;
  void build(std::size_t fft_size);

  std::size_t fft_size_ = 0;
  std::size_t hop_samples_ = 0;
  std::size_t max_replica_length_ = 0;
  std::vector<std::vector<std::complex<float>>> replicas_;
  std::vector<double> replica_energy_;
  std::unique_ptr<Plans> plans_;
};

}  // namespace usbl::dsp
