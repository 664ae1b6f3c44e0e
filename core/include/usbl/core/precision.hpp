#pragma once
/// \file
/// \brief The precision every written file states its numbers at: what the physics supports,
/// not the 15 digits of a double (docs/formats.md).

#include <usbl/core/json.hpp>

#include <string>

namespace usbl::core {

inline constexpr int time_decimals = 9;           ///< seconds to 1 ns
inline constexpr int length_decimals = 4;         ///< metres to 0.1 mm
inline constexpr int snr_decimals = 2;            ///< decibels to 0.01 dB
inline constexpr int angle_decimals = 6;          ///< degrees to 1e-6 deg
inline constexpr int unit_decimals = 9;           ///< direction cosines, gains and factors near 1 to 1e-9
inline constexpr int element_time_decimals = 12;  ///< per-element arrival times and TDOAs to 1 ps

/// \brief `value` with at most `decimals` decimals and no trailing zeros ("0.05", "12", "-3.1416");
/// negative zero is "0"; non-finite values are "nan", "inf" or "-inf".
[[nodiscard]] std::string fixed_text(double value, int decimals);

/// \brief The same value as a JSON number (null when not finite).
[[nodiscard]] Json json_fixed(double value, int decimals);

}  // namespace usbl::core
