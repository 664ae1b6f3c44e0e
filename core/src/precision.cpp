#include <usbl/core/precision.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace usbl::core {

std::string fixed_text(double value, int decimals) {
  if (decimals < 0 || decimals > 17) {
    throw std::invalid_argument("fixed_text: decimals must be 0..17, got " + std::to_string(decimals));
  }
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0.0 ? "inf" : "-inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  std::string text(buffer);
  if (text.find('.') != std::string::npos) {
    text.erase(text.find_last_not_of('0') + 1);
    if (text.back() == '.') text.pop_back();
  }
  return text == "-0" ? "0" : text;
}

Json json_fixed(double value, int decimals) {
  if (!std::isfinite(value)) return nullptr;
  return std::strtod(fixed_text(value, decimals).c_str(), nullptr);
}

}  // namespace usbl::core
