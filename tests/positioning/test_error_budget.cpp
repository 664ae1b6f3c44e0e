#include <usbl/positioning/error_budget.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace usbl::positioning;

TEST(ErrorBudget, PhaseTermIsWavelengthOverBaseline) {
  ErrorBudgetInputs in;
  in.frequency_hz = 25000.0;
  in.sound_speed_mps = 1500.0;
  in.baseline_m = 0.3;
  in.round_trip_s = 0.2;
  in.direction_cosine = 0.5;
  in.sigma_phase_rad = 0.05;
  const auto b = relative_position_error(in);
  const double expected = (1500.0 / 25000.0) * 0.05 / (2 * std::numbers::pi * 0.3);
  EXPECT_NEAR(b.phase_term, expected, 1e-15);
  EXPECT_NEAR(b.relative_error, expected, 1e-15) << "only the phase error is non-zero";
}

TEST(ErrorBudget, TermsAddInQuadratureAsEq31) {
  ErrorBudgetInputs in{20000.0, 1500.0, 0.3, 0.8, 0.4, 0.02, 1.5, 1e-5, 1e-4};
  const auto b = relative_position_error(in);
  EXPECT_NEAR(b.sound_speed_term, 0.8 * 2 * 1.5 / 1500.0, 1e-15) << "2 dC/C: lambda and R both scale with C";
  EXPECT_NEAR(b.time_term, 0.8 * 1e-5 / 0.4, 1e-15);
  EXPECT_NEAR(b.baseline_term, 0.8 * 1e-4 / 0.3, 1e-15);
  EXPECT_NEAR(b.relative_error,
              std::sqrt(b.phase_term * b.phase_term + b.sound_speed_term * b.sound_speed_term +
                        b.time_term * b.time_term + b.baseline_term * b.baseline_term),
              1e-15);
}

TEST(ErrorBudget, BadInputsThrow) {
  ErrorBudgetInputs in{20000.0, 1500.0, 0.0, 0.5, 0.4, 0.01, 0, 0, 0};
  EXPECT_THROW((void)relative_position_error(in), std::invalid_argument);
  in.baseline_m = 0.3;
  in.frequency_hz = -1.0;
  EXPECT_THROW((void)relative_position_error(in), std::invalid_argument);
}
