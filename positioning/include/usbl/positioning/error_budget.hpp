#pragma once
/// \file
/// \brief The paper's positioning error budget (Eq. 21-31).

namespace usbl::positioning {

/// \brief Inputs of Eq. 31 for one cross baseline (1-sigma errors, independent).
struct ErrorBudgetInputs {
  double frequency_hz = 0.0;         ///< carrier f0
  double sound_speed_mps = 1500.0;   ///< C
  double baseline_m = 0.0;           ///< element spacing d
  double direction_cosine = 0.0;     ///< cos(theta_x) of the transponder
  double round_trip_s = 0.0;         ///< T, the two-way travel time
  double sigma_phase_rad = 0.0;      ///< delta phi_13
  double sigma_sound_speed_mps = 0.0;///< delta C
  double sigma_time_s = 0.0;         ///< delta T
  double sigma_baseline_m = 0.0;     ///< delta d
};

/// \brief Each term of Eq. 31 and their root sum square, all as fractions of the slant range.
struct ErrorBudget {
  double phase_term = 0.0;        ///< lambda * dphi / (2 pi d)
  double sound_speed_term = 0.0;  ///< cos * 2 dC/C
  double time_term = 0.0;         ///< cos * dT/T
  double baseline_term = 0.0;     ///< cos * dd/d
  double relative_error = 0.0;    ///< delta_x = dx/R, Eq. 31
};

/// \brief Eq. 31: `(dx/R)^2 = (lambda dphi/(2 pi d))^2 + cos^2 [4 (dC/C)^2 + (dT/T)^2 + (dd/d)^2]`
/// (the paper writes cos as `lambda phi/(2 pi d)`). Throws std::invalid_argument on a
/// non-positive frequency, sound speed, baseline or round-trip time.
[[nodiscard]] ErrorBudget relative_position_error(const ErrorBudgetInputs& inputs);

}  // namespace usbl::positioning
