#pragma once
/// \file
/// \brief The false-alarm probability of the PingProcessor's detector on a window that holds
/// no reply (method and measurements in docs/front-end.md, "Detection, noise floor, SNR").

#include <usbl/io/config.hpp>

#include <cstddef>

namespace usbl::frontend {

/// \brief What the false-alarm probability of one search window depends on.
///
/// Under white Gaussian noise |y_i|^2 / P_n at one lag of one element is Exp(1), so the
/// detection statistic D / P_n at a lag is Gamma(N, 1). The reported SNR is the element mean
/// of each element's own peak within +-K lags of the strongest grid lag (minus 1): each peak
/// is the largest of about `element_peak_lags` independent lags, whose tail is that many times
/// e^-x, so the sum of the N peaks has the tail element_peak_lags^N Q(N, x), and the window
/// holds independent_lags / element_peak_lags such neighbourhoods.
struct DetectorFalseAlarmModel {
  int elements = 4;                ///< N, channels summed in D
  double independent_lags = 0.0;   ///< window length x the replica's correlation bandwidth
  double element_peak_lags = 1.0;  ///< independent lags in one element's +-K peak search
};

/// \brief Q(n, x) = P(Gamma(n, 1) > x) = e^-x sum_{k<n} x^k / k! for an integer n >= 1.
[[nodiscard]] double gamma_upper_tail(int n, double x);

/// \brief Probability that a window without a reply reports an SNR estimate >= threshold_db:
/// 1 - (1 - element_peak_lags^(N-1) Q(N, N (1 + 10^(threshold/10))))^independent_lags.
[[nodiscard]] double detector_false_alarm_probability(double threshold_db, const DetectorFalseAlarmModel& model);

/// \brief The model for transponder `transponder` of `config` at `sample_rate_hz` on a
/// window of `window_s`: the correlation bandwidth from the replica's own autocorrelation
/// (1 / sum over lags of |rho|^2, which is the band B for a flat spectrum), K as the
/// PingProcessor sets it (element spread + 4 + the grid step D of `decimation`).
/// Throws std::invalid_argument for a window that is not positive or an unknown transponder.
[[nodiscard]] DetectorFalseAlarmModel detector_false_alarm_model(const io::SystemConfig& config,
                                                                 std::size_t transponder, double sample_rate_hz,
                                                                 double window_s, std::size_t decimation);

}  // namespace usbl::frontend
