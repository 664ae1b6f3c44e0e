#include <usbl/frontend/detection_model.hpp>

#include <usbl/dsp/replica.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

namespace usbl::frontend {

double gamma_upper_tail(int n, double x) {
  if (n < 1) throw std::invalid_argument("gamma_upper_tail: n must be >= 1, got " + std::to_string(n));
  if (!(x > 0.0)) return 1.0;
  double term = 1.0, sum = 1.0;
  for (int k = 1; k < n; ++k) {
    term *= x / k;
    sum += term;
  }
  return std::exp(-x) * sum;
}

double detector_false_alarm_probability(double threshold_db, const DetectorFalseAlarmModel& model) {
  const double x = model.elements * (1.0 + std::pow(10.0, threshold_db / 10.0));
  const double per_lag =
      std::min(1.0, std::pow(model.element_peak_lags, model.elements - 1) * gamma_upper_tail(model.elements, x));
  if (per_lag >= 1.0) return 1.0;
  // 1 - (1 - q)^n without cancellation for a tiny q.
  return -std::expm1(model.independent_lags * std::log1p(-per_lag));
}

DetectorFalseAlarmModel detector_false_alarm_model(const io::SystemConfig& config, std::size_t transponder,
                                                   double sample_rate_hz, double window_s, std::size_t decimation) {
  if (transponder >= config.transponders.size()) {
    throw std::invalid_argument("detector_false_alarm_model: no transponder " + std::to_string(transponder));
  }
  if (!(window_s > 0.0)) {
    throw std::invalid_argument("detector_false_alarm_model: window must be positive, got " + std::to_string(window_s) +
                                " s");
  }
  // |y|^2 of filtered white noise is correlated over lags as |rho|^2, rho the replica's
  // normalised autocorrelation: a window of n lags holds n / sum_lag |rho(lag)|^2 independent ones.
  const auto replica = dsp::make_replica(config.transponders[transponder].reply, sample_rate_hz);
  const auto n = static_cast<std::ptrdiff_t>(replica.size());
  double zero_lag = 0.0, sum_rho2 = 0.0;
  std::vector<double> r2(static_cast<std::size_t>(n));
  for (std::ptrdiff_t lag = 0; lag < n; ++lag) {
    std::complex<double> acc{};
    for (std::ptrdiff_t j = 0; j + lag < n; ++j) {
      acc += std::complex<double>(replica[static_cast<std::size_t>(j + lag)]) *
             std::conj(std::complex<double>(replica[static_cast<std::size_t>(j)]));
    }
    r2[static_cast<std::size_t>(lag)] = std::norm(acc);
  }
  zero_lag = r2[0];
  for (std::ptrdiff_t lag = 0; lag < n; ++lag) sum_rho2 += (lag == 0 ? 1.0 : 2.0) * r2[static_cast<std::size_t>(lag)];
  const double correlation_lags = sum_rho2 / zero_lag;
  double max_radius_m = 0.0;
  const auto geometry = config.geometry();
  for (int i = 0; i < geometry.element_count(); ++i) {
    max_radius_m = std::max(max_radius_m, geometry.element_array_m(i).norm());
  }
  const double k_lags =
      std::ceil(2.0 * max_radius_m / config.sound_speed_mps * sample_rate_hz) + 4.0 + static_cast<double>(decimation);
  DetectorFalseAlarmModel model;
  model.elements = geometry.element_count();
  model.independent_lags = window_s * sample_rate_hz / correlation_lags;
  // The per-element search covers slots 1 .. 2K-1 around the grid lag.
  model.element_peak_lags = 1.0 + (2.0 * k_lags - 2.0) / correlation_lags;
  return model;
}

}  // namespace usbl::frontend
