#pragma once
/// \file
/// \brief How good an installation is: the transponder re-positioned in G against its survey.

#include <usbl/calibration/observations.hpp>
#include <usbl/positioning/frames.hpp>

#include <optional>
#include <vector>

namespace usbl::calibration {

/// \brief Per observation: `|(P^G - P_T^G)_xy|` with `P^G = p^G + C_B^G (C_U^B P^U / k + l^B)`
/// (k: range scale; 1 for none), against the surveyed position, or the given positions
/// (estimated ones); empty for a transponder without a position. With a sound-velocity
/// profile in the set, P^G is the fix ray-traced again through the profile (scaled by 1/k)
/// with this installation.
[[nodiscard]] std::vector<std::optional<double>> horizontal_errors_m(
    const ObservationSet& set, const positioning::Installation& installation, double range_scale = 1.0,
    const std::vector<std::optional<Eigen::Vector3d>>* transponder_positions_local_m = nullptr);

/// \brief The observed transponder re-positioned in G with an installation and range scale:
/// `p^G + C_B^G (C_U^B P^U / k + l^B)`, or with a profile in the set the fix's ray traced
/// again through the profile scaled by 1/k. Empty when that ray turns.
[[nodiscard]] std::optional<Eigen::Vector3d> repositioned_local_m(const ObservationSet& set,
                                                                  const Observation& observation,
                                                                  const positioning::Installation& installation,
                                                                  double range_scale = 1.0);

/// \brief Root mean square of the non-empty values (0 when none).
[[nodiscard]] double rms(const std::vector<std::optional<double>>& values);

/// \brief Residual in U of one observation: `P^U - k C_B^U P^B` (empty without a prediction).
[[nodiscard]] std::optional<Eigen::Vector3d> residual_array_m(const Observation& observation,
                                                              const positioning::Installation& configured,
                                                              const positioning::Installation& estimated,
                                                              double range_scale = 1.0);

}  // namespace usbl::calibration
