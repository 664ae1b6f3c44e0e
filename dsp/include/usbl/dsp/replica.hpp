#pragma once
/// \file
/// \brief Reply replicas: the analytic waveform of a ReplySpec and its sampled copy.
///
/// Waveform (tau = time since the reply's first sample, T = duration_s):
///   lfm: s(tau) = w(tau) * exp(j*2*pi*(f_start*tau + 0.5*k*tau^2)),  k = (f_end - f_start)/T
///   cw:  s(tau) = w(tau) * exp(j*2*pi*f*tau)
/// and s = 0 outside [0, T). The transmitted (real) reply is Re(s).
///
/// Taper: a Tukey (tapered-cosine) window w with total tapered fraction a = taper_fraction,
/// i.e. a raised-cosine rise over the first a*T/2 seconds and a raised-cosine fall over the
/// last a*T/2 seconds:
///   w(tau) = 0.5*(1 - cos(pi*tau/r))        for 0 <= tau < r,   r = a*T/2
///          = 1                              for r <= tau <= T - r
///          = 0.5*(1 - cos(pi*(T - tau)/r))  for T - r < tau < T
/// a = 0 is rectangular, a = 1 is a Hann window. The window is symmetric about T/2, which
/// makes the baseband autocorrelation real, so the matched-filter phase at the peak is the
/// carrier phase alone (see docs/front-end.md).

#include <usbl/dsp/reply.hpp>

#include <complex>
#include <vector>

namespace usbl::dsp {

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

/// \brief Range-Doppler coupling: how far the matched-filter peak of a reply received
/// time-scaled, s(eta (t - t_i)), moves per unit of (eta - 1), in seconds. The apparent
/// arrival is t_i + coupling * (eta - 1). Computed numerically (8x oversampled correlation of
/// the scaled waveform against the replica, central difference at eta - 1 = +-1e-3); for an
/// up-chirp it is close to -(f_c T / B + T / 4), for a tone close to 0.
[[nodiscard]] double doppler_coupling_s(const ReplySpec& spec);

}  // namespace usbl::dsp
