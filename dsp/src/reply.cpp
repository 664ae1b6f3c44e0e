#include <usbl/dsp/reply.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace usbl::dsp {

std::string_view to_string(ReplyType type) {
  switch (type) {
    case ReplyType::lfm: return "lfm";
    case ReplyType::cw: return "cw";
    case ReplyType::hfm:
      return "hfm";
    case ReplyType::bpsk:
      return "bpsk";
    case ReplyType::file:
      return "file";
  }
  return "unknown";
}

namespace {

// Energy centroid of the Tukey-windowed HFM: the mean of f(tau) = 1 / (1/f1 + beta tau) under
// w^2. It sits below the mid-band (the sweep dwells longer at the low end, 1/f^2): 21.88 kHz
// for 20-24 kHz with a flat window. Midpoint rule on 4096 points, relative error ~1e-9.
double hfm_centroid_hz(const ReplySpec& s) {
  constexpr int kPoints = 4096;
  const double step_s = s.duration_s / kPoints;
  const double beta = (1.0 / s.f_end_hz - 1.0 / s.f_start_hz) / s.duration_s;
  const double ramp_s = 0.5 * s.taper_fraction * s.duration_s;
  double weighted = 0.0, energy = 0.0;
  for (int k = 0; k < kPoints; ++k) {
    const double tau_s = (k + 0.5) * step_s;
    double w = 1.0;
    const double edge_s = std::min(tau_s, s.duration_s - tau_s);
    if (edge_s < ramp_s) w = 0.5 * (1.0 - std::cos(std::numbers::pi * edge_s / ramp_s));
    weighted += w * w / (1.0 / s.f_start_hz + beta * tau_s);
    energy += w * w;
  }
  return weighted / energy;
}

}  // namespace

double ReplySpec::centre_frequency_hz() const {
  switch (type) {
    case ReplyType::lfm:
      return 0.5 * (f_start_hz + f_end_hz);
    case ReplyType::hfm:
      return hfm_centroid_hz(*this);
    case ReplyType::file:
      return waveform ? waveform->centroid_hz : 0.0;
    case ReplyType::cw:
    case ReplyType::bpsk:
      return f_hz;
  }
  return f_hz;
}

double ReplySpec::band_low_hz() const {
  switch (type) {
    case ReplyType::lfm:
    case ReplyType::hfm:
      return std::min(f_start_hz, f_end_hz);
    case ReplyType::cw:
      return f_hz - 1.0 / duration_s;
    case ReplyType::bpsk:
      return f_hz - chip_rate_hz;
    case ReplyType::file:
      return waveform ? waveform->band_low_hz : 0.0;
  }
  return 0.0;
}

double ReplySpec::band_high_hz() const {
  switch (type) {
    case ReplyType::lfm:
    case ReplyType::hfm:
      return std::max(f_start_hz, f_end_hz);
    case ReplyType::cw:
      return f_hz + 1.0 / duration_s;
    case ReplyType::bpsk:
      return f_hz + chip_rate_hz;
    case ReplyType::file:
      return waveform ? waveform->band_high_hz : 0.0;
  }
  return 0.0;
}

void ReplySpec::validate() const {
  auto fail = [](const std::string& what, double value) {
    throw std::invalid_argument("reply " + what + " got " + std::to_string(value));
  };
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) fail("duration_s must be positive,", duration_s);
  if (!(taper_fraction >= 0.0 && taper_fraction <= 1.0)) fail("taper_fraction must be in [0, 1],", taper_fraction);
  switch (type) {
    case ReplyType::lfm:
    case ReplyType::hfm:
      if (!(f_start_hz > 0.0) || !std::isfinite(f_start_hz)) fail("f_start_hz must be positive,", f_start_hz);
      if (!(f_end_hz > 0.0) || !std::isfinite(f_end_hz)) fail("f_end_hz must be positive,", f_end_hz);
      if (f_start_hz == f_end_hz)
        fail(std::string(to_string(type)) + " needs f_start_hz != f_end_hz, both", f_start_hz);
      break;
    case ReplyType::cw:
      if (!(f_hz > 0.0) || !std::isfinite(f_hz)) fail("f_hz must be positive,", f_hz);
      if (band_low_hz() <= 0.0) fail("cw band (f_hz - 1/duration_s) must stay above 0 Hz, f_hz", f_hz);
      break;
    case ReplyType::bpsk: {
      if (!(f_hz > 0.0) || !std::isfinite(f_hz)) fail("f_hz must be positive,", f_hz);
      if (!(chip_rate_hz > 0.0) || !std::isfinite(chip_rate_hz)) fail("chip_rate_hz must be positive,", chip_rate_hz);
      if (!(chip_rate_hz < f_hz))
        fail("bpsk band (f_hz - chip_rate_hz) must stay above 0 Hz, chip_rate_hz", chip_rate_hz);
      if (chips.size() < 2) fail("bpsk needs at least 2 chips,", static_cast<double>(chips.size()));
      for (std::size_t k = 0; k < chips.size(); ++k) {
        if (chips[k] != 1 && chips[k] != -1) fail("bpsk chip " + std::to_string(k) + " must be +1 or -1,", chips[k]);
      }
      const double expected_s = static_cast<double>(chips.size()) / chip_rate_hz;
      if (std::abs(duration_s - expected_s) > 1e-12 * expected_s) {
        fail("bpsk duration_s must be chips / chip_rate_hz = " + std::to_string(expected_s) + " s,", duration_s);
      }
      break;
    }
    case ReplyType::file:
      if (!waveform || waveform->samples == 0 || waveform->coefficient.empty()) {
        fail("file needs a template with samples,", 0.0);
      }
      if (std::abs(duration_s - static_cast<double>(waveform->samples) / waveform->sample_rate_hz) >
          1e-12 * duration_s) {
        fail("file duration_s must be the template's samples / rate,", duration_s);
      }
      break;
  }
}

std::vector<int> default_m_sequence_taps(int degree) {
  // Primitive polynomials 1 + sum x^t, one per degree (Xilinx XAPP052's maximal-length
  // taps); m_sequence() checks the period, and tests/dsp runs every degree.
  static const std::vector<std::vector<int>> kTaps = {{},
                                                      {},
                                                      {2, 1},
                                                      {3, 2},
                                                      {4, 3},
                                                      {5, 3},
                                                      {6, 5},
                                                      {7, 6},
                                                      {8, 6, 5, 4},
                                                      {9, 5},
                                                      {10, 7},
                                                      {11, 9},
                                                      {12, 6, 4, 1},
                                                      {13, 4, 3, 1},
                                                      {14, 5, 3, 1},
                                                      {15, 14},
                                                      {16, 15, 13, 4},
                                                      {17, 14},
                                                      {18, 11},
                                                      {19, 6, 2, 1},
                                                      {20, 17}};
  if (degree < 2 || degree > 20) {
    throw std::invalid_argument("m-sequence degree must be in 2..20, got " + std::to_string(degree));
  }
  return kTaps[static_cast<std::size_t>(degree)];
}

std::vector<std::int8_t> m_sequence(int degree, const std::vector<int>& taps) {
  if (degree < 2 || degree > 20) {
    throw std::invalid_argument("m-sequence degree must be in 2..20, got " + std::to_string(degree));
  }
  bool has_degree = false;
  for (const int t : taps) {
    if (t < 1 || t > degree) {
      throw std::invalid_argument("m-sequence tap must be in 1.." + std::to_string(degree) + ", got " +
                                  std::to_string(t));
    }
    has_degree = has_degree || t == degree;
  }
  if (!has_degree) {
    throw std::invalid_argument("m-sequence taps must include the degree " + std::to_string(degree) +
                                " (the polynomial's leading term)");
  }
  // a(k + n) = a(k) xor a(k + t) for every tap t < n: the recurrence of 1 + sum x^t.
  const std::size_t n = static_cast<std::size_t>(degree);
  const std::size_t length = (std::size_t{1} << n) - 1;
  std::vector<std::uint8_t> a(length + n, 1);
  for (std::size_t k = 0; k + n < a.size(); ++k) {
    std::uint8_t next = a[k];
    for (const int t : taps) {
      if (static_cast<std::size_t>(t) < n) next ^= a[k + static_cast<std::size_t>(t)];
    }
    a[k + n] = next;
  }
  // Maximal length: the register's state (n consecutive bits) first returns to all ones
  // after exactly 2^n - 1 steps.
  for (std::size_t k = 1; k < length; ++k) {
    if (std::all_of(a.begin() + static_cast<std::ptrdiff_t>(k), a.begin() + static_cast<std::ptrdiff_t>(k + n),
                    [](std::uint8_t b) { return b == 1; })) {
      std::string list;
      for (const int t : taps) list += (list.empty() ? "" : ", ") + std::to_string(t);
      throw std::invalid_argument("m-sequence taps [" + list + "] of degree " + std::to_string(degree) +
                                  " repeat after " + std::to_string(k) + " chips, not " + std::to_string(length) +
                                  ": the polynomial is not primitive");
    }
  }
  std::vector<std::int8_t> chips(length);
  for (std::size_t k = 0; k < length; ++k) chips[k] = a[k] ? std::int8_t{-1} : std::int8_t{1};
  return chips;
}

}  // namespace usbl::dsp
