#include <usbl/dsp/reply.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace usbl::dsp {

std::string_view to_string(ReplyType type) {
  switch (type) {
    case ReplyType::lfm: return "lfm";
    case ReplyType::cw: return "cw";
  }
  return "unknown";
}

double ReplySpec::centre_frequency_hz() const {
  return type == ReplyType::lfm ? 0.5 * (f_start_hz + f_end_hz) : f_hz;
}

double ReplySpec::band_low_hz() const {
  return type == ReplyType::lfm ? std::min(f_start_hz, f_end_hz) : f_hz - 1.0 / duration_s;
}

double ReplySpec::band_high_hz() const {
  return type == ReplyType::lfm ? std::max(f_start_hz, f_end_hz) : f_hz + 1.0 / duration_s;
}

void ReplySpec::validate() const {
  auto fail = [](const std::string& what, double value) {
    throw std::invalid_argument("reply " + what + " got " + std::to_string(value));
  };
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) fail("duration_s must be positive,", duration_s);
  if (!(taper_fraction >= 0.0 && taper_fraction <= 1.0)) fail("taper_fraction must be in [0, 1],", taper_fraction);
  if (type == ReplyType::lfm) {
    if (!(f_start_hz > 0.0) || !std::isfinite(f_start_hz)) fail("f_start_hz must be positive,", f_start_hz);
    if (!(f_end_hz > 0.0) || !std::isfinite(f_end_hz)) fail("f_end_hz must be positive,", f_end_hz);
    if (f_start_hz == f_end_hz) fail("lfm needs f_start_hz != f_end_hz, both", f_start_hz);
  } else {
    if (!(f_hz > 0.0) || !std::isfinite(f_hz)) fail("f_hz must be positive,", f_hz);
    if (band_low_hz() <= 0.0) fail("cw band (f_hz - 1/duration_s) must stay above 0 Hz, f_hz", f_hz);
  }
}

}  // namespace usbl::dsp
