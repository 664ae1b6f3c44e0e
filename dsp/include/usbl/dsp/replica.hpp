#pragma once
/// \file
/// \brief Reply replicas: the analytic waveform of a ReplySpec and its sampled copy.
///
/// Waveform (tau = time since the reply's first sample, T = duration_s):
///   lfm: s(tau) = w(tau) * exp(j*2*pi*(f_start*tau + 0.5*k*tau^2)),  k = (f_end - f_start)/T
///   cw:  s(tau) = w(tau) * exp(j*2*pi*f*tau)
///   hfm: s(tau) = w(tau) * exp(j*(2*pi/beta)*ln(1 + beta*f_start*tau)),  beta = (1/f_end - 1/f_start)/T
///        (instantaneous frequency 1/(1/f_start + beta*tau): 1/f linear in time)
///   bpsk: s(tau) = w(tau) * c(tau) * exp(j*2*pi*f*tau), c the chips (+-1, chip k on
///        [k, k + 1)/chip_rate) convolved with a Gaussian of kBpskEdgeSigmaChips chips
///        (kBpskBandwidthTime): c = c_0 + sum_k (c_k - c_{k-1}) Phi((tau*chip_rate - k)/sigma)
///   file: s(tau) = the analytic band-limited interpolation of the template's samples times
///        w at each sample (WaveformTemplate, make_waveform_template)
/// and s = 0 outside [0, T). The transmitted (real) reply is Re(s).
///
/// Taper: a Tukey (tapered-cosine) window w with total tapered fraction a = taper_fraction,
/// i.e. a raised-cosine rise over the first a*T/2 seconds and a raised-cosine fall over the
/// last a*T/2 seconds:
///   w(tau) = 0.5*(1 - cos(pi*tau/r))        for 0 <= tau < r,   r = a*T/2
///          = 1                              for r <= tau <= T - r
///          = 0.5*(1 - cos(pi*(T - tau)/r))  for T - r < tau < T
/// a = 0 is rectangular, a = 1 is a Hann window. For lfm, cw and bpsk the baseband
/// autocorrelation is real (a symmetric window, a real code), so the matched-filter phase at
/// the peak is the carrier phase alone; hfm and file use their spectral centroid as the
/// carrier, which makes the phase flat across the peak (see docs/front-end.md).

#include <usbl/dsp/reply.hpp>

#include <complex>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace usbl::dsp {

/// \brief Bandwidth-time product of the Gaussian that shapes the bpsk chips: its -3 dB
/// (power) bandwidth is 0.5 x the chip rate, which keeps the code's main lobe (f +- chip
/// rate) and its autocorrelation's width close to those of rectangular chips.
inline constexpr double kBpskBandwidthTime = 0.5;
/// \brief The Gaussian's standard deviation in chips, sqrt(ln 2) / (2 pi BT) = 0.265.
inline constexpr double kBpskEdgeSigmaChips = 0.83255461115769776 / (2.0 * std::numbers::pi * kBpskBandwidthTime);

/// \brief The Tukey window above at `tau_s` (0 outside [0, duration_s)).
[[nodiscard]] double tukey_weight(double tau_s, double duration_s, double taper_fraction);

/// \brief The analytic reply s(tau) at `tau_s` seconds after its first sample.
[[nodiscard]] std::complex<double> reply_analytic(const ReplySpec& spec, double tau_s);

/// \brief The real transmitted reply Re(s(tau)).
[[nodiscard]] double reply_real(const ReplySpec& spec, double tau_s);

/// \brief Number of replica samples at a rate: ceil(duration_s * rate).
[[nodiscard]] std::size_t replica_length_samples(const ReplySpec& spec, double sample_rate_hz);

/// \brief The analytic replica sampled at k / sample_rate_hz, k = 0 .. length-1. Validates
/// the spec (std::invalid_argument).
[[nodiscard]] std::vector<std::complex<float>> make_replica(const ReplySpec& spec, double sample_rate_hz);

/// \brief Spectral moments of the analytic reply, from the time-domain identities
/// mean f = (1/2pi) int psi' w^2 / int w^2 and int f^2 |S|^2 = (1/4pi^2) int |s'|^2.
struct WaveformMoments {
  double centroid_hz = 0.0;       ///< energy-weighted mean frequency
  double rms_bandwidth_hz = 0.0;  ///< rms spread about the centroid (envelope timing)
  double rms_frequency_hz = 0.0;  ///< sqrt(mean f^2), about 0 Hz (carrier + envelope timing)
};

/// \brief Moments of the continuous waveform (numerical integration on a fine grid).
[[nodiscard]] WaveformMoments waveform_moments(const ReplySpec& spec);

/// \brief Instant after the reply's first sample whose geometry the matched filter's phase
/// differences describe: the energy centroid weighted by the instantaneous frequency,
/// int tau psi' |s|^2 / int psi' |s|^2 (psi' |s|^2 = Im(s* s') for a code or a template).
[[nodiscard]] double direction_epoch_s(const ReplySpec& spec);

/// \brief Longest template accepted (2^20 samples, 11 s at 96 kHz).
inline constexpr std::size_t kMaxTemplateSamples = std::size_t{1} << 20;

/// \brief The continuous analytic waveform of a recorded reply (WaveformTemplate): the
/// positive half of the DFT of the samples, scaled to a peak of 1 and windowed by the Tukey
/// taper (so the ends reach zero smoothly), zero-padded to a power of two >= 2 n, doubled.
/// Throws std::invalid_argument (naming the value) for a bad rate, fewer than 8 or more than
/// kMaxTemplateSamples samples, a sample that is not finite, or silence.
[[nodiscard]] std::shared_ptr<const WaveformTemplate> make_waveform_template(std::span<const double> samples,
                                                                             double sample_rate_hz,
                                                                             double taper_fraction, std::string source);

/// \brief Range-Doppler coupling: how far the matched-filter peak of a reply received
/// time-scaled, s(eta (t - t_i)), moves per unit of (eta - 1), in seconds. The apparent
/// arrival is t_i + coupling * (eta - 1). Computed numerically (8x oversampled correlation of
/// the scaled waveform against the replica, central difference at eta - 1 = +-1e-3); for an
/// up-chirp it is close to -(f_c T / B + T / 4), for a tone close to 0.
[[nodiscard]] double doppler_coupling_s(const ReplySpec& spec);

/// \brief How far the matched-filter peak of a reply received time-scaled by `eta` moves
/// from t_i, given its doppler_coupling_s(): the front end's known-speed correction. An
/// HFM received scaled is exactly the same HFM shifted by (1 - 1/eta) / (beta f_start), so
/// hfm uses coupling (1 - 1/eta); every other type the first-order coupling (eta - 1).
[[nodiscard]] double doppler_peak_shift_s(const ReplySpec& spec, double coupling_s, double eta);

}  // namespace usbl::dsp
