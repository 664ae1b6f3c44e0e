#include <usbl/core/units.hpp>
#include <usbl/dsp/replica.hpp>

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace usbl::dsp {

double tukey_weight(double tau_s, double duration_s, double taper_fraction) {
  if (!(tau_s >= 0.0) || !(tau_s < duration_s)) return 0.0;
  const double ramp_s = 0.5 * taper_fraction * duration_s;
  if (ramp_s <= 0.0) return 1.0;
  if (tau_s < ramp_s) return 0.5 * (1.0 - std::cos(std::numbers::pi * tau_s / ramp_s));
  const double to_end_s = duration_s - tau_s;
  if (to_end_s < ramp_s) return 0.5 * (1.0 - std::cos(std::numbers::pi * to_end_s / ramp_s));
  return 1.0;
}

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// beta of the HFM: 1/f(tau) = 1/f_start + beta tau.
double hfm_beta_per_hz_s(const ReplySpec& spec) {
  return (1.0 / spec.f_end_hz - 1.0 / spec.f_start_hz) / spec.duration_s;
}

// Instantaneous phase psi(tau) and frequency psi'(tau)/(2 pi) of the swept and tone types.
double phase_rad(const ReplySpec& spec, double tau_s) {
  switch (spec.type) {
    case ReplyType::lfm: {
      const double sweep_hz_per_s = (spec.f_end_hz - spec.f_start_hz) / spec.duration_s;
      return kTwoPi * (spec.f_start_hz * tau_s + 0.5 * sweep_hz_per_s * tau_s * tau_s);
    }
    case ReplyType::hfm: {
      // psi = 2 pi int f = (2 pi / beta) ln(1 + beta f_start tau); log1p keeps it exact for
      // small beta tau.
      const double beta = hfm_beta_per_hz_s(spec);
      return kTwoPi / beta * std::log1p(beta * spec.f_start_hz * tau_s);
    }
    default:
      return kTwoPi * spec.f_hz * tau_s;
  }
}

bool has_instantaneous_frequency(const ReplySpec& spec) {
  return spec.type == ReplyType::lfm || spec.type == ReplyType::cw || spec.type == ReplyType::hfm;
}

double instantaneous_frequency_hz(const ReplySpec& spec, double tau_s) {
  switch (spec.type) {
    case ReplyType::lfm:
      return spec.f_start_hz + (spec.f_end_hz - spec.f_start_hz) * tau_s / spec.duration_s;
    case ReplyType::hfm:
      return 1.0 / (1.0 / spec.f_start_hz + hfm_beta_per_hz_s(spec) * tau_s);
    default:
      return spec.f_hz;
  }
}

double tukey_derivative_per_s(double tau_s, double duration_s, double taper_fraction) {
  if (!(tau_s >= 0.0) || !(tau_s < duration_s)) return 0.0;
  const double ramp_s = 0.5 * taper_fraction * duration_s;
  if (ramp_s <= 0.0) return 0.0;
  const double k = std::numbers::pi / ramp_s;
  if (tau_s < ramp_s) return 0.5 * k * std::sin(k * tau_s);
  const double to_end_s = duration_s - tau_s;
  if (to_end_s < ramp_s) return -0.5 * k * std::sin(k * to_end_s);
  return 0.0;
}

// BPSK baseband: rectangular chips convolved with a Gaussian of standard deviation
// sigma = kBpskEdgeSigmaChips chips, which is what a band-limited transmitter and the ADC's
// anti-alias filter deliver. Each reversal between chips k - 1 and k at k Tc becomes an erf
// edge, c(tau) = c_0 + sum_k (c_k - c_{k-1}) Phi((tau - k Tc) / sigma), so the spectrum is
// the chips' sinc times exp(-2 pi^2 sigma^2 f^2): it falls faster than any power, so a reply
// sampled without an anti-alias filter (the simulator's) aliases nothing that biases the
// sampled correlation, whose peak stays at the reply's first sample (a 13-chip code within
// 0.2 ns at 24 samples a chip, docs/front-end.md). A C1 edge, whose spectrum falls as 1/f^3,
// would leave enough energy at the sampling rate to pull that peak by 10 ns. Edges further
// than 8 sigma contribute below 1e-15 and are summed as complete.
double bpsk_code(const ReplySpec& spec, double tau_s) {
  const double x = tau_s * spec.chip_rate_hz;
  const auto last = static_cast<std::ptrdiff_t>(spec.chips.size()) - 1;
  const double reach = 8.0 * kBpskEdgeSigmaChips;
  const auto first_edge = std::clamp(static_cast<std::ptrdiff_t>(std::ceil(x - reach)), std::ptrdiff_t{1}, last + 1);
  const auto last_edge = std::clamp(static_cast<std::ptrdiff_t>(std::floor(x + reach)), std::ptrdiff_t{0}, last);
  const auto chip = [&](std::ptrdiff_t k) { return static_cast<double>(spec.chips[static_cast<std::size_t>(k)]); };
  double c = chip(first_edge - 1);
  const double scale = 1.0 / (std::numbers::sqrt2 * kBpskEdgeSigmaChips);
  for (std::ptrdiff_t k = first_edge; k <= last_edge; ++k) {
    const double step = chip(k) - chip(k - 1);
    if (step != 0.0) c += step * 0.5 * std::erfc((static_cast<double>(k) - x) * scale);
  }
  return c;
}

// The template's Fourier series at tau (inside [0, T)); the rotation is stepped by
// multiplication (error ~1e-14 over a few hundred bins).
std::complex<double> template_value(const WaveformTemplate& t, double tau_s) {
  const double cycles_per_bin = tau_s * t.sample_rate_hz / static_cast<double>(t.period_samples);
  const double first_cycles = cycles_per_bin * static_cast<double>(t.first_bin);
  std::complex<double> rotation = std::polar(1.0, kTwoPi * (first_cycles - std::floor(first_cycles)));
  const std::complex<double> step = std::polar(1.0, kTwoPi * (cycles_per_bin - std::floor(cycles_per_bin)));
  // Written out in reals: std::complex operator* checks for NaN/inf (C99 Annex G) and is
  // several times slower, and this loop is what simulating a template reply costs.
  double sum_re = 0.0, sum_im = 0.0, r_re = rotation.real(), r_im = rotation.imag();
  const double s_re = step.real(), s_im = step.imag();
  for (const auto& a : t.coefficient) {
    sum_re += a.real() * r_re - a.imag() * r_im;
    sum_im += a.real() * r_im + a.imag() * r_re;
    const double next_re = r_re * s_re - r_im * s_im;
    r_im = r_re * s_im + r_im * s_re;
    r_re = next_re;
  }
  return {sum_re, sum_im};
}

std::mutex& fftw_double_planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

std::complex<double> reply_analytic(const ReplySpec& spec, double tau_s) {
  if (spec.type == ReplyType::file) {
    // The taper is in the template's samples already (make_waveform_template).
    if (!(tau_s >= 0.0) || !(tau_s < spec.duration_s)) return {0.0, 0.0};
    return template_value(*spec.waveform, tau_s);
  }
  const double w = tukey_weight(tau_s, spec.duration_s, spec.taper_fraction);
  if (w == 0.0) return {0.0, 0.0};
  switch (spec.type) {
    case ReplyType::bpsk:
      return std::polar(w * bpsk_code(spec, tau_s), phase_rad(spec, tau_s));
    default:
      return std::polar(w, phase_rad(spec, tau_s));
  }
}

double reply_real(const ReplySpec& spec, double tau_s) {
  return reply_analytic(spec, tau_s).real();
}

std::size_t replica_length_samples(const ReplySpec& spec, double sample_rate_hz) {
  // Samples k with k/rate < duration; the 1e-9 guards against 0.004*96000 = 384.00000000000006.
  return static_cast<std::size_t>(std::ceil(core::seconds_to_samples(spec.duration_s, sample_rate_hz) - 1e-9));
}

std::vector<std::complex<float>> make_replica(const ReplySpec& spec, double sample_rate_hz) {
  spec.validate();
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    throw std::invalid_argument("replica sample rate must be positive, got " + std::to_string(sample_rate_hz));
  }
  const std::size_t n = replica_length_samples(spec, sample_rate_hz);
  std::vector<std::complex<float>> replica(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::complex<double> s =
        reply_analytic(spec, core::samples_to_seconds(static_cast<double>(k), sample_rate_hz));
    replica[k] = {static_cast<float>(s.real()), static_cast<float>(s.imag())};
  }
  return replica;
}

WaveformMoments waveform_moments(const ReplySpec& spec) {
  spec.validate();
  double energy = 0.0, first = 0.0, second = 0.0;
  if (has_instantaneous_frequency(spec)) {
    // Midpoint rule on 200k points: the integrands are smooth (C1 window), so the error is
    // far below anything the estimates depend on.
    constexpr int kPoints = 200000;
    const double step_s = spec.duration_s / kPoints;
    for (int k = 0; k < kPoints; ++k) {
      const double tau_s = (k + 0.5) * step_s;
      const double w = tukey_weight(tau_s, spec.duration_s, spec.taper_fraction);
      const double dw = tukey_derivative_per_s(tau_s, spec.duration_s, spec.taper_fraction);
      const double f_hz = instantaneous_frequency_hz(spec, tau_s);
      energy += w * w;
      first += w * w * f_hz;
      // |s'|^2 / (4 pi^2) = (w'/(2 pi))^2 + w^2 f^2
      second += dw * dw / (4.0 * std::numbers::pi * std::numbers::pi) + w * w * f_hz * f_hz;
    }
  } else {
    // Codes and templates: Im(s* s') / (2 pi) and |s'|^2 / (4 pi^2) with s' from a central
    // difference of 1 ns (truncation ~(2 pi f h)^2 / 6 = 3e-8 relative at 30 kHz, rounding
    // 1e-16 / (2 pi f h) = 5e-13). 5 points per us, at least 20k: a chip or a template sample
    // spans several of them, and the integrands are smooth.
    const int points = static_cast<int>(std::clamp(spec.duration_s * 5e6, 20000.0, 400000.0));
    const double step_s = spec.duration_s / points;
    constexpr double kH = 1e-9;
    for (int k = 0; k < points; ++k) {
      const double tau_s = (k + 0.5) * step_s;
      const std::complex<double> v = reply_analytic(spec, tau_s);
      const std::complex<double> dv =
          (reply_analytic(spec, tau_s + kH) - reply_analytic(spec, tau_s - kH)) / (2.0 * kH);
      energy += std::norm(v);
      first += (std::conj(v) * dv).imag() / kTwoPi;
      second += std::norm(dv) / (kTwoPi * kTwoPi);
    }
  }
  WaveformMoments moments;
  moments.centroid_hz = first / energy;
  moments.rms_frequency_hz = std::sqrt(second / energy);
  moments.rms_bandwidth_hz = std::sqrt(std::max(0.0, second / energy - moments.centroid_hz * moments.centroid_hz));
  return moments;
}

double direction_epoch_s(const ReplySpec& spec) {
  spec.validate();
  // The weight is the instantaneous frequency times the energy, psi' |s|^2 / (2 pi) =
  // Im(s* s') / (2 pi) for a code or a template. A 1 us midpoint rule (the chirps' epochs
  // are smooth in it to < 1 ns).
  constexpr double kStep_s = 1e-6;
  constexpr double kH = 1e-9;
  const bool analytic = has_instantaneous_frequency(spec);
  double weighted = 0.0, weight_sum = 0.0;
  for (double tau_s = 0.5 * kStep_s; tau_s < spec.duration_s; tau_s += kStep_s) {
    double weight = 0.0;
    if (analytic) {
      const double envelope = tukey_weight(tau_s, spec.duration_s, spec.taper_fraction);
      weight = envelope * envelope * instantaneous_frequency_hz(spec, tau_s);
    } else {
      const std::complex<double> v = reply_analytic(spec, tau_s);
      const std::complex<double> dv =
          (reply_analytic(spec, tau_s + kH) - reply_analytic(spec, tau_s - kH)) / (2.0 * kH);
      weight = (std::conj(v) * dv).imag() / kTwoPi;
    }
    weighted += tau_s * weight;
    weight_sum += weight;
  }
  return weight_sum > 0.0 ? weighted / weight_sum : 0.5 * spec.duration_s;
}

std::shared_ptr<const WaveformTemplate> make_waveform_template(std::span<const double> samples, double sample_rate_hz,
                                                               double taper_fraction, std::string source) {
  if (!(taper_fraction >= 0.0 && taper_fraction <= 1.0)) {
    throw std::invalid_argument("template taper_fraction must be in [0, 1], got " + std::to_string(taper_fraction));
  }
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    throw std::invalid_argument("template sample rate must be positive, got " + std::to_string(sample_rate_hz));
  }
  if (samples.size() < 8 || samples.size() > kMaxTemplateSamples) {
    throw std::invalid_argument("template must hold 8 to " + std::to_string(kMaxTemplateSamples) + " samples, got " +
                                std::to_string(samples.size()));
  }
  double peak = 0.0;
  for (const double v : samples) {
    if (!std::isfinite(v)) throw std::invalid_argument("template holds a sample that is not finite");
    peak = std::max(peak, std::abs(v));
  }
  if (!(peak > 0.0)) throw std::invalid_argument("template is silent (every sample 0)");
  // Zero-padded to a power of two >= 2 n, so the trigonometric interpolation has the template
  // on [0, T) and silence after it, not the template's start wrapped around.
  std::size_t period = 16;
  while (period < 2 * samples.size()) period *= 2;
  std::vector<double> in(period, 0.0);
  const double duration_s = core::samples_to_seconds(static_cast<double>(samples.size()), sample_rate_hz);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    in[k] = samples[k] / peak *
            tukey_weight(core::samples_to_seconds(static_cast<double>(k), sample_rate_hz), duration_s, taper_fraction);
  }
  std::vector<std::complex<double>> out(period / 2 + 1);
  {
    std::lock_guard lock(fftw_double_planner_mutex());
    fftw_plan plan = fftw_plan_dft_r2c_1d(static_cast<int>(period), in.data(),
                                          reinterpret_cast<fftw_complex*>(out.data()), FFTW_ESTIMATE);
    fftw_execute(plan);
    fftw_destroy_plan(plan);
  }
  // Analytic signal: positive bins doubled, DC and Nyquist dropped (a reply carries no DC).
  const std::size_t half = period / 2;
  std::vector<double> power(half, 0.0);
  double total = 0.0;
  for (std::size_t k = 1; k < half; ++k) total += power[k] = std::norm(out[k]);
  if (!(total > 0.0)) throw std::invalid_argument("template has no energy above 0 Hz");
  // Kept bins: all but 1e-12 of the energy (the series is evaluated per sample by the
  // simulator); band edges: 0.5 % each side, 99 % inside, as the sweeps' nominal bands hold
  // (a 99.9 % band of a tapered chirp reaches 1 kHz past each end and would make neighbouring
  // transponders overlap).
  auto edge = [&](double fraction, bool from_top) {
    double sum = 0.0;
    for (std::size_t i = 1; i < half; ++i) {
      const std::size_t k = from_top ? half - i : i;
      sum += power[k];
      if (sum > fraction * total) return k;
    }
    return from_top ? std::size_t{1} : half - 1;
  };
  const std::size_t keep_lo = edge(0.5e-12, false), keep_hi = edge(0.5e-12, true);
  auto t = std::make_shared<WaveformTemplate>();
  t->sample_rate_hz = sample_rate_hz;
  t->samples = samples.size();
  t->period_samples = period;
  t->first_bin = static_cast<std::int64_t>(keep_lo);
  t->source = std::move(source);
  const double bin_hz = sample_rate_hz / static_cast<double>(period);
  double weighted = 0.0;
  for (std::size_t k = keep_lo; k <= keep_hi; ++k) {
    t->coefficient.push_back(2.0 * out[k] / static_cast<double>(period));
    weighted += power[k] * static_cast<double>(k) * bin_hz;
  }
  double kept = 0.0;
  for (std::size_t k = keep_lo; k <= keep_hi; ++k) kept += power[k];
  t->centroid_hz = weighted / kept;
  t->band_low_hz = static_cast<double>(edge(5e-3, false)) * bin_hz;
  t->band_high_hz = static_cast<double>(edge(5e-3, true)) * bin_hz;
  return t;
}

double doppler_coupling_s(const ReplySpec& spec) {
  spec.validate();
  // Sample well above the highest frequency so the peak search is not limited by the grid.
  const double rate_hz = 8.0 * 2.0 * spec.band_high_hz();
  const auto n = static_cast<std::size_t>(std::ceil(spec.duration_s * rate_hz));
  std::vector<std::complex<double>> replica(n);
  for (std::size_t k = 0; k < n; ++k) replica[k] = reply_analytic(spec, static_cast<double>(k) / rate_hz);
  auto peak_s = [&](double eta) {
    // Received copy starting at sample `lead`, so negative shifts stay inside the record.
    const auto lead = static_cast<std::ptrdiff_t>(std::ceil(0.2 * spec.duration_s * rate_hz));
    const std::size_t total = n + 2 * static_cast<std::size_t>(lead);
    std::vector<std::complex<double>> x(total);
    for (std::size_t k = 0; k < total; ++k) {
      x[k] = reply_analytic(spec, eta * (static_cast<double>(static_cast<std::ptrdiff_t>(k) - lead) / rate_hz));
    }
    std::vector<double> magnitude(total - n + 1);
    for (std::size_t m = 0; m < magnitude.size(); ++m) {
      std::complex<double> acc{};
      for (std::size_t k = 0; k < n; ++k) acc += x[m + k] * std::conj(replica[k]);
      magnitude[m] = std::abs(acc);
    }
    const auto best =
        static_cast<std::size_t>(std::max_element(magnitude.begin(), magnitude.end()) - magnitude.begin());
    double offset = 0.0;
    if (best > 0 && best + 1 < magnitude.size()) {
      const double a = magnitude[best - 1], b = magnitude[best], c = magnitude[best + 1];
      const double curvature = a - 2.0 * b + c;
      if (curvature < 0.0) offset = 0.5 * (a - c) / curvature;
    }
    return (static_cast<double>(best) + offset - static_cast<double>(lead)) / rate_hz;
  };
  constexpr double kStep = 1e-3;
  return (peak_s(1.0 + kStep) - peak_s(1.0 - kStep)) / (2.0 * kStep);
}

double doppler_peak_shift_s(const ReplySpec& spec, double coupling_s, double eta) {
  return spec.type == ReplyType::hfm ? coupling_s * (1.0 - 1.0 / eta) : coupling_s * (eta - 1.0);
}

}  // namespace usbl::dsp
