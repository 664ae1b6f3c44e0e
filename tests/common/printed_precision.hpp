#pragma once
// Tolerance of a number as printed in the paper: half a unit in its last printed digit.
#include <cmath>
#include <cstdlib>
#include <string>

namespace usbl::test {

/// \brief Value and half-unit-in-last-place of a printed number such as "1.5231e-006" or "0.0015".
struct Printed {
  double value = 0.0;
  double half_ulp = 0.0;
};

inline Printed parse_printed(const std::string& text) {
  Printed p;
  p.value = std::strtod(text.c_str(), nullptr);
  const auto e_pos = text.find_first_of("eE");
  const std::string mantissa = text.substr(0, e_pos);
  const int exponent = e_pos == std::string::npos ? 0 : std::atoi(text.c_str() + e_pos + 1);
  const auto dot = mantissa.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  p.half_ulp = 0.5 * std::pow(10.0, exponent - decimals);
  return p;
}

}  // namespace usbl::test
