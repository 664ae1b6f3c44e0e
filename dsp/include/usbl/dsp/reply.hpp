#pragma once
/// \file
/// \brief Description of a transponder's reply signal (from the system configuration).

#include <complex>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace usbl::dsp {

/// \brief Reply waveform family.
enum class ReplyType {
  lfm,   ///< linear frequency sweep from f_start_hz to f_end_hz
  cw,    ///< constant-frequency tone burst at f_hz
  hfm,   ///< hyperbolic sweep (1/f linear in time) from f_start_hz to f_end_hz
  bpsk,  ///< binary phase code (chips of +-1) on a carrier f_hz at chip_rate_hz
  file,  ///< a recorded template (WAV) of the real transponder's reply
};

[[nodiscard]] std::string_view to_string(ReplyType type);

/// \brief A recorded reply as a continuous analytic waveform: the band-limited
/// (trigonometric) interpolation of the template's samples, zero-padded to `period_samples`,
/// kept as the positive-frequency Fourier coefficients that hold all but 1e-12 of its energy.
/// s(tau) = sum_k coefficient[k] exp(j 2 pi (first_bin + k) tau sample_rate / period) on
/// [0, n / sample_rate). Made by make_waveform_template() (dsp/replica.hpp).
struct WaveformTemplate {
  double sample_rate_hz = 0.0;
  std::size_t samples = 0;         ///< template length (its duration is samples / rate)
  std::size_t period_samples = 0;  ///< the zero-padded length whose DFT the coefficients are
  std::int64_t first_bin = 0;
  std::vector<std::complex<double>> coefficient;
  double centroid_hz = 0.0;   ///< energy-weighted mean frequency of the (windowed) template
  double band_low_hz = 0.0;   ///< 0.5 % of the energy below
  double band_high_hz = 0.0;  ///< 0.5 % of the energy above
  std::string source;         ///< the file it came from (absolute path), for messages and write-back
  int channel = 1;            ///< the file's channel it came from (1 = first)
};

/// \brief A reply as configured. Every type carries a Tukey (tapered-cosine) window whose
/// total tapered fraction is `taper_fraction` (half at each end; 0 = rectangular).
struct ReplySpec {
  ReplyType type = ReplyType::lfm;
  double f_start_hz = 0.0;  ///< lfm, hfm: sweep start
  double f_end_hz = 0.0;    ///< lfm, hfm: sweep end
  double f_hz = 0.0;        ///< cw: tone frequency; bpsk: carrier
  double duration_s = 0.0;  ///< bpsk: chips / chip_rate_hz; file: template samples / its rate
  double taper_fraction = 0.2;
  double chip_rate_hz = 0.0;       ///< bpsk: chips per second
  std::vector<std::int8_t> chips;  ///< bpsk: the code, each +1 or -1
  int mseq_degree = 0;             ///< bpsk: the m-sequence's degree when the code is one (0: a chip list)
  std::vector<int> mseq_taps;      ///< bpsk: its feedback taps (exponents of the polynomial)
  std::shared_ptr<const WaveformTemplate> waveform;  ///< file: the template

  /// \brief Carrier used for phase differences: lfm, cw and bpsk the mid-band (carrier)
  /// frequency; hfm and file the spectral centroid (docs/front-end.md: the matched-filter
  /// phase is then flat across the peak).
  [[nodiscard]] double centre_frequency_hz() const;
  /// \brief Lowest and highest frequency of the occupied band (cw: f +- 1/duration; bpsk:
  /// f +- chip_rate, the chip spectrum's main lobe; file: 99 % of the template's energy).
  [[nodiscard]] double band_low_hz() const;
  [[nodiscard]] double band_high_hz() const;
  /// \brief Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

/// \brief The +-1 chips of the maximal-length sequence of `degree` (2..20) from the
/// Fibonacci register with feedback taps `taps` (exponents of x in the polynomial, each in
/// 1..degree, `degree` among them), started from all ones: 2^degree - 1 chips. Throws
/// std::invalid_argument when the degree or a tap is out of range or the taps do not give a
/// maximal length (the period is shorter than 2^degree - 1).
[[nodiscard]] std::vector<std::int8_t> m_sequence(int degree, const std::vector<int>& taps);

/// \brief Taps of a primitive polynomial of `degree` (2..20), for m_sequence() when the
/// configuration gives only the degree. Throws std::invalid_argument outside 2..20.
[[nodiscard]] std::vector<int> default_m_sequence_taps(int degree);

}  // namespace usbl::dsp
