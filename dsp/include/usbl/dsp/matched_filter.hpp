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
///
/// Baseband mode (docs/throughput.md): a reply occupies a few kHz of the band, so
/// its correlation spectrum is negligible outside a few hundred bins. Per replica the bank
/// keeps W/2 bins around a centre bin k0 (W = fft_size / D, D a power of two), shifts them to
/// zero frequency and inverts them with a W-point c2c transform: the output is
///   z_r(j) = y_r(m) * exp(-i 2 pi k0 m / fft_size),  m = first_lag + j D,
/// the analytic correlation at the decimated lags, demodulated with a phase referred to the
/// absolute lag m so consecutive blocks join. The complex rate fs / D is twice the kept band,
/// so interpolate() restores y_r at any full-rate lag (carrier included) from a short
/// windowed-sinc kernel.

#include <usbl/dsp/reply.hpp>

#include <complex>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace usbl::dsp {

/// \brief Settings of the bank's decimated baseband output.
struct BasebandSettings {
  /// Fraction of a replica's energy that may lie outside the bins kept; sets the kept band and
  /// so the decimation. In (0, 0.01]: the output loses this fraction of the peak and of the
  /// noise, identically on every element.
  double out_of_band_energy = 1e-5;
};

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
  /// With `baseband` the outputs are decimated baseband (file comment); throws when its
  /// out_of_band_energy is outside (0, 0.01].
  MatchedFilterBank(const std::vector<ReplySpec>& replies, double sample_rate_hz, std::size_t fft_size,
                    std::optional<BasebandSettings> baseband = std::nullopt);
  /// \brief Raw replicas (for tests and golden vectors); same rules.
  MatchedFilterBank(std::vector<std::vector<std::complex<float>>> replicas, std::size_t fft_size,
                    std::optional<BasebandSettings> baseband = std::nullopt);
  ~MatchedFilterBank();
  /// \brief The same filters (replicas, spectra, baseband kernels) with work buffers and
  /// plans of its own, so the copy and the original may run on different threads; the
  /// replicas are not sampled and transformed again. Outputs identical bit for bit.
  MatchedFilterBank(const MatchedFilterBank& other);
  MatchedFilterBank& operator=(const MatchedFilterBank&) = delete;

  [[nodiscard]] std::size_t fft_size() const { return fft_size_; }
  /// \brief Full-rate lags per call; in baseband mode a multiple of every decimation.
  [[nodiscard]] std::size_t hop_samples() const { return hop_samples_; }
  [[nodiscard]] bool baseband() const { return baseband_; }
  /// \brief D of replica `index` (1 in full-rate mode).
  [[nodiscard]] std::size_t decimation(std::size_t index) const { return bands_[index].decimation; }
  /// \brief k0 of replica `index`: the bin shifted to zero frequency (0 in full-rate mode).
  [[nodiscard]] std::int64_t centre_bin(std::size_t index) const { return bands_[index].centre_bin; }
  /// \brief Output samples per call for replica `index`: hop_samples() / decimation(index).
  [[nodiscard]] std::size_t output_samples(std::size_t index) const { return hop_samples_ / bands_[index].decimation; }
  /// \brief Baseband samples each side of a lag that interpolate() reads: it needs grid
  /// indices floor(lag / D) - half_width + 1 .. floor(lag / D) + half_width.
  [[nodiscard]] static constexpr std::int64_t interpolation_half_width() { return kHalfTaps; }
  [[nodiscard]] std::size_t replica_count() const { return replicas_.size(); }
  [[nodiscard]] std::size_t max_replica_length_samples() const { return max_replica_length_; }
  [[nodiscard]] const std::vector<std::complex<float>>& replica(std::size_t index) const { return replicas_[index]; }
  /// \brief sum |r(k)|^2 of a replica: the output noise power is this times the input variance.
  [[nodiscard]] double replica_energy(std::size_t index) const { return replica_energy_[index]; }

  /// \brief One overlap-save step. `input` holds fft_size() samples; `outputs[r]` receives
  /// output_samples(r) values of replica r: lags 0 .. hop - 1 at full rate, or in baseband
  /// mode z_r(j) for m = first_lag + j D (first_lag = absolute lag of input[0], a multiple of
  /// D; ignored at full rate). Throws std::invalid_argument on wrong sizes or first_lag.
  void process(std::span<const float> input, std::span<const std::span<std::complex<float>>> outputs,
               std::int64_t first_lag = 0);

  /// \brief Baseband mode: y_r at full-rate lag `lag` (carrier restored) from baseband samples
  /// `z`, z[i] being grid index `z_first` + i (lag (z_first + i) D). Throws
  /// std::invalid_argument when z does not cover the kernel (interpolation_half_width()).
  [[nodiscard]] std::complex<float> interpolate(std::size_t index, std::span<const std::complex<float>> z,
                                                std::int64_t z_first, std::int64_t lag) const;
  /// \brief interpolate() without the carrier: z_r at a full-rate lag (same checks).
  [[nodiscard]] std::complex<float> interpolate_baseband(std::size_t index, std::span<const std::complex<float>> z,
                                                         std::int64_t z_first, std::int64_t lag) const;
  /// \brief interpolate_baseband() of several series at one lag: `z` holds `series` rows of
  /// `row_length` samples each (row s's sample i is grid index z_first + i), `out[s]` receives
  /// row s's value, the same float as interpolate_baseband() on that row (same checks).
  void interpolate_baseband_rows(std::size_t index, std::span<const std::complex<float>> z, std::size_t row_length,
                                 std::int64_t z_first, std::int64_t lag, std::span<std::complex<float>> out) const;
  /// \brief exp(i 2 pi k0 lag / fft_size): y_r(lag) = carrier x z_r(lag) (1 in full-rate mode).
  [[nodiscard]] std::complex<float> carrier(std::size_t index, std::int64_t lag) const;

  /// \brief Smallest power of two >= 2 * replica_length and >= minimum.
  [[nodiscard]] static std::size_t suggested_fft_size(std::size_t replica_length, std::size_t minimum = 4096);

 private:
  struct Plans;
  // Kernel taps each side of the interpolated point: 16 Kaiser-windowed sinc taps pass
  // |f| <= 1/4 of the decimated rate and reject the images beyond 3/4 by > 100 dB.
  static constexpr std::int64_t kHalfTaps = 8;
  struct Band {
    std::size_t decimation = 1;
    std::int64_t centre_bin = 0;
    std::vector<float> kernel;  // [phase 0..D-1][2 kHalfTaps taps]
  };
  void build(std::size_t fft_size, std::optional<BasebandSettings> baseband);

  std::size_t fft_size_ = 0;
  std::size_t hop_samples_ = 0;
  std::size_t max_replica_length_ = 0;
  std::vector<std::vector<std::complex<float>>> replicas_;
  std::vector<double> replica_energy_;
  bool baseband_ = false;
  std::vector<Band> bands_;
  std::vector<std::complex<float>> carrier_table_;  // baseband mode: exp(i 2 pi p / fft_size), p = 0 .. fft_size - 1
  std::unique_ptr<Plans> plans_;
};

}  // namespace usbl::dsp
