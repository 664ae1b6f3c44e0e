#pragma once
/// \file
/// \brief Detection on matched-filter output: noise floor, threshold, peak, sub-sample
/// interpolation, carrier phase and SNR.
///
/// SNR definition (used everywhere in the project): the post-matched-filter SNR of one
/// channel is the signal's peak power |y_s(m_peak)|^2 over the noise power E|y_n|^2 of the
/// same complex filter output. For a real reply of energy E in white noise of two-sided
/// density N0/2 this equals E/N0. It is estimated as (|y(m_peak)|^2 - P_n) / P_n.

#include <complex>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace usbl::dsp {

/// \brief Noise power E|y_n|^2 from output powers |y|^2 by the median: for complex
/// Gaussian noise |y|^2 is exponential, whose median is P_n ln 2, so P_n = median / ln 2.
/// Robust: a reply occupying a few percent of the samples moves the median very little.
/// `powers` is scratch: its contents afterwards are unspecified. Returns 0 for an empty input.
[[nodiscard]] double noise_power_from_median(std::span<float> powers);

/// \brief The detection statistic of `count` lags: powers[i] = sum over the rows (channels),
/// in row order and in double, of |rows[ch][i]|^2 (each |y|^2 in float). The same doubles on
/// every CPU (an AVX2 variant where available only widens the loop over lags).
void sum_channel_powers(std::span<const std::complex<float>* const> rows, std::size_t count, double* powers);

/// \brief Power threshold `threshold_db` above a noise power.
[[nodiscard]] double threshold_power(double noise_power, double threshold_db);

/// \brief Index of the largest |y|^2 in [begin, end) (clamped to the span), empty if empty.
[[nodiscard]] std::optional<std::size_t> find_peak(std::span<const std::complex<float>> y, std::size_t begin,
                                                   std::size_t end);

/// \brief Sub-sample peak position by a parabola through the magnitudes |y| at the peak
/// sample and its two neighbours; returns the vertex offset in samples, in [-0.5, 0.5]
/// (empty when the centre is not a local maximum). On the analytic output the magnitude is
/// the baseband envelope, which is smooth (no carrier ripple), so the fit is accurate: for
/// an envelope main lobe spanning W samples the bias is of order 1/W^2 of a sample
/// (measured in tests/dsp: < 0.01 sample for W >= 16).
[[nodiscard]] std::optional<double> parabolic_peak_offset(double magnitude_left, double magnitude_centre,
                                                          double magnitude_right);

/// \brief Carrier phase phi = -2*pi*f0*t of a reply whose matched-filter output at integer
/// lag `lag_samples` is `value`: arg(value) - 2*pi*f0*lag/rate, wrapped into (-pi, pi].
/// Exact anywhere in the main lobe when the reply arrives as sent (its baseband
/// autocorrelation is real and positive there). A Doppler-shifted reply (or any reply whose
/// spectrum is not centred on f0) gives the baseband output a phase slope across the lobe, so
/// the phase then depends on where the integer lag falls: see carrier_phase_slope_rad.
[[nodiscard]] double carrier_phase_rad(std::complex<double> value, std::int64_t lag_samples, double centre_frequency_hz,
                                       double sample_rate_hz);

/// \brief Slope of carrier_phase_rad across lags, in rad per sample, from the matched-filter
/// outputs one lag before (`left`) and after (`right`) the peak sample: the residual of
/// arg(right / left) after the 2*2*pi*f0/rate the carrier turns in two samples, halved,
/// wrapped into (-pi/2, pi/2]. It is 2*pi*(f_eff - f0)/rate for a reply received at
/// effective centre frequency f_eff (f0 x the Doppler factor): 4.8e-3 rad per sample for a
/// 14 kHz reply closing at 2 m/s sampled at 48 kHz, so a phase read at the peak sample
/// instead of the sub-sample peak is off by up to 2.4e-3 rad, and by a different amount on
/// each element (the peaks fall at different fractions of a sample).
[[nodiscard]] double carrier_phase_slope_rad(std::complex<double> left, std::complex<double> right,
                                             double centre_frequency_hz, double sample_rate_hz);

/// \brief Estimated post-matched-filter SNR in dB: 10 log10((peak_power - P_n)/P_n),
/// floored at -30 dB when the peak is not above the noise.
[[nodiscard]] double snr_db(double peak_power, double noise_power);

}  // namespace usbl::dsp
