#include <usbl/positioning/error_budget.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace usbl::positioning {
namespace {
void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("error budget: ") + name + " must be positive, got " +
                                std::to_string(value));
  }
}
}  // namespace

ErrorBudget relative_position_error(const ErrorBudgetInputs& in) {
  require_positive(in.frequency_hz, "frequency_hz");
  require_positive(in.sound_speed_mps, "sound_speed_mps");
  require_positive(in.baseline_m, "baseline_m");
  require_positive(in.round_trip_s, "round_trip_s");
  const double wavelength_m = in.sound_speed_mps / in.frequency_hz;
  ErrorBudget budget;
  budget.phase_term = wavelength_m * in.sigma_phase_rad / (2.0 * std::numbers::pi * in.baseline_m);
  budget.sound_speed_term = in.direction_cosine * 2.0 * in.sigma_sound_speed_mps / in.sound_speed_mps;
  budget.time_term = in.direction_cosine * in.sigma_time_s / in.round_trip_s;
  budget.baseline_term = in.direction_cosine * in.sigma_baseline_m / in.baseline_m;
  budget.relative_error = std::sqrt(budget.phase_term * budget.phase_term +
                                    budget.sound_speed_term * budget.sound_speed_term +
                                    budget.time_term * budget.time_term + budget.baseline_term * budget.baseline_term);
  return budget;
}

}  // namespace usbl::positioning
