#include <usbl/core/units.hpp>
#include <usbl/dsp/detection.hpp>
#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/replica.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using usbl::dsp::ReplySpec;
using usbl::dsp::ReplyType;

constexpr double kRateHz = 96000.0;
constexpr double kC_mps = 1500.0;

ReplySpec sweep(ReplyType type, double f0, double f1, double duration_s) {
  ReplySpec s;
  s.type = type;
  s.f_start_hz = f0;
  s.f_end_hz = f1;
  s.duration_s = duration_s;
  return s;
}

ReplySpec bpsk(int degree, double f_hz, double chip_rate_hz) {
  ReplySpec s;
  s.type = ReplyType::bpsk;
  s.f_hz = f_hz;
  s.chip_rate_hz = chip_rate_hz;
  s.mseq_degree = degree;
  s.mseq_taps = usbl::dsp::default_m_sequence_taps(degree);
  s.chips = usbl::dsp::m_sequence(degree, s.mseq_taps);
  s.duration_s = static_cast<double>(s.chips.size()) / chip_rate_hz;
  return s;
}

// A given chip list (Barker 13) rather than a generated m-sequence.
ReplySpec barker13(double f_hz, double chip_rate_hz) {
  ReplySpec s;
  s.type = ReplyType::bpsk;
  s.f_hz = f_hz;
  s.chip_rate_hz = chip_rate_hz;
  s.chips = {1, 1, 1, 1, 1, -1, -1, 1, 1, -1, 1, -1, 1};
  s.duration_s = static_cast<double>(s.chips.size()) / chip_rate_hz;
  return s;
}

// A "recorded" template: an up-chirp 21-25 kHz with a slow amplitude ripple and a second
// harmonic-free distortion of its phase, sampled at 192 kHz (not the processing rate, so
// the replica is resampled from the template's band-limited interpolation).
ReplySpec file_reply() {
  const double rate_hz = 192000.0, duration_s = 0.005;
  std::vector<double> samples(static_cast<std::size_t>(duration_s * rate_hz));
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    const double phase = 2.0 * std::numbers::pi * (21000.0 * t + 0.5 * 4000.0 / duration_s * t * t) +
                         0.3 * std::sin(2.0 * std::numbers::pi * 450.0 * t);
    samples[k] = (1.0 + 0.2 * std::sin(2.0 * std::numbers::pi * 300.0 * t)) * std::cos(phase);
  }
  ReplySpec s;
  s.type = ReplyType::file;
  s.taper_fraction = 0.2;
  s.waveform = usbl::dsp::make_waveform_template(samples, rate_hz, s.taper_fraction, "synthetic");
  s.duration_s = duration_s;
  return s;
}

// The matched filter of the sampled replica against the continuous received reply
// Re s(eta (t - t_i)), at a fractional lag: what an ideal interpolation of the sampled
// output gives. It isolates the waveform's own timing and phase reference from the front
// end's interpolator (whose figures are in docs/front-end.md).
struct Receiver {
  ReplySpec spec;
  std::vector<std::complex<float>> replica;
  double eta = 1.0;
  double rate_hz = kRateHz;
  bool analytic = true;
  [[nodiscard]] std::complex<double> output(double lag_samples, double t_i_s) const {
    std::complex<double> acc{};
    for (std::size_t k = 0; k < replica.size(); ++k) {
      const double t_s = (lag_samples + static_cast<double>(k)) / rate_hz;
      acc += (analytic ? usbl::dsp::reply_analytic(spec, eta * (t_s - t_i_s))
                       : std::complex<double>(usbl::dsp::reply_real(spec, eta * (t_s - t_i_s)))) *
             std::conj(std::complex<double>(replica[k]));
    }
    return acc;
  }
  // Peak of |output| by golden-section search over +-1 sample of the predicted lag.
  [[nodiscard]] double peak_lag(double guess_samples, double t_i_s) const {
    double a = guess_samples - 1.0, b = guess_samples + 1.0;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = std::abs(output(c, t_i_s)), fd = std::abs(output(d, t_i_s));
    while (b - a > 1e-5) {
      if (fc > fd) {
        b = d, d = c, fd = fc, c = b - g * (b - a), fc = std::abs(output(c, t_i_s));
      } else {
        a = c, c = d, fc = fd, d = a + g * (b - a), fd = std::abs(output(d, t_i_s));
      }
    }
    return 0.5 * (a + b);
  }
};

struct WaveformCase {
  std::string name;
  ReplySpec spec;
  double rate_hz = kRateHz;
};

class Waveform : public ::testing::TestWithParam<WaveformCase> {};

TEST_P(Waveform, NoiseFreeTimingAndPhaseAtThreeMetresPerSecond) {
  const ReplySpec& spec = GetParam().spec;
  const double f0_hz = spec.centre_frequency_hz();
  const double coupling_s = usbl::dsp::doppler_coupling_s(spec);
  for (const double speed_mps : {0.0, 3.0, -3.0}) {
    const double rate_hz = GetParam().rate_hz;
    Receiver rx{spec, usbl::dsp::make_replica(spec, rate_hz), 1.0 + speed_mps / kC_mps, rate_hz};
    // Two elements 0.3 m apart seen at 40 deg off broadside: 154 us, 3.1 carrier cycles.
    const double t_1_s = 0.0104 + 0.37 / rate_hz;
    const double t_3_s = t_1_s - 0.3 * std::sin(40.0 * std::numbers::pi / 180.0) / kC_mps;
    double phase[2] = {0.0, 0.0}, peak_s[2] = {0.0, 0.0};
    const double t_i[2] = {t_1_s, t_3_s};
    for (int e = 0; e < 2; ++e) {
      // A time-scaled reply is, to first order, the reply shifted by coupling (eta - 1); the
      // exact scaling of an HFM sweep is a shift by coupling (1 - 1/eta), which the others
      // follow to second order too.
      const double predicted_s = t_i[e] + coupling_s * (1.0 - 1.0 / rx.eta);
      const double lag = rx.peak_lag(predicted_s * rate_hz, t_i[e]);
      peak_s[e] = lag / rate_hz;
      // At rest the peak is the documented reference t_i to 1 ns (analytic input: the real
      // input's mirror image adds 1-5 ns, docs/front-end.md), the 13-chip list included (0.2
      // ns): its Gaussian-shaped chips put no energy at the sampling rate's offset from the
      // carrier, which this reading of the reply between samples would turn into a bias (a C1
      // chip shape, spectrum falling as 1/f^3, reads 10.7 ns here). Under Doppler the
      // envelope's own scaling adds a term in (eta - 1)^2: 10-20 ns for the sweeps and the
      // template, 0.15 us for the 31-chip code at 3 m/s (0.1 mm of range; the sweep -3..3 m/s
      // is in the docs).
      const double rest_tolerance_s = 1e-9;
      const double tolerance_s = speed_mps == 0.0 ? rest_tolerance_s : (spec.type == ReplyType::bpsk ? 2e-7 : 3e-8);
      EXPECT_NEAR(peak_s[e], predicted_s, tolerance_s)
          << GetParam().name << " at " << speed_mps << " m/s: peak at t_i + coupling (1 - 1/eta), coupling "
          << coupling_s << " s";
      // The front end's known-speed correction (dsp::doppler_peak_shift_s): exact for an HFM,
      // so it leaves the same as above; first order for the others, which leaves in addition
      // the second-order term coupling (eta - 1)^2 (75 ns for the 4 ms chirp at 3 m/s).
      const double front_end_s = t_i[e] + usbl::dsp::doppler_peak_shift_s(spec, coupling_s, rx.eta);
      const double second_order_s =
          spec.type == ReplyType::hfm ? 0.0 : std::abs(coupling_s) * (rx.eta - 1.0) * (rx.eta - 1.0);
      EXPECT_NEAR(peak_s[e], front_end_s, tolerance_s + second_order_s)
          << GetParam().name << " at " << speed_mps << " m/s: left after the front end's correction";
      const std::complex<double> y = rx.output(lag, t_i[e]);
      phase[e] = std::arg(y) - 2.0 * std::numbers::pi * f0_hz * lag / rate_hz;
      if (speed_mps == 0.0) {
        // The documented reference: phi = -2 pi f0 t_i at the peak (float replica: ~1e-6 rad).
        EXPECT_NEAR(std::remainder(phase[e] + 2.0 * std::numbers::pi * f0_hz * t_i[e], 2.0 * std::numbers::pi), 0.0,
                    1e-4)
            << GetParam().name << ": carrier phase at the peak is -2 pi f0 t_i";
      }
    }
    // Every element hears the same eta, so its reply is the same scaled copy shifted by its
    // own t_i: the envelope TDOA is exact to the search's 1e-5 sample (0.1 ns) at any speed.
    EXPECT_NEAR(peak_s[0] - peak_s[1], t_1_s - t_3_s, 1e-9)
        << GetParam().name << " at " << speed_mps << " m/s: tdoa_13";
    // Under Doppler each phase carries a common term (the same eta on every element), so the
    // difference is still -2 pi f0 (t_1 - t_3): that is what the direction is made of.
    const double expected = -2.0 * std::numbers::pi * f0_hz * (t_1_s - t_3_s);
    EXPECT_NEAR(std::remainder(phase[0] - phase[1] - expected, 2.0 * std::numbers::pi), 0.0, 1e-4)
        << GetParam().name << " at " << speed_mps << " m/s: phase_13 = -2 pi f0 tdoa_13";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryReplyType, Waveform,
                         ::testing::Values(WaveformCase{"lfm", sweep(ReplyType::lfm, 20000.0, 24000.0, 0.004)},
                                           WaveformCase{"hfm", sweep(ReplyType::hfm, 20000.0, 24000.0, 0.004)},
                                           WaveformCase{"hfm_down", sweep(ReplyType::hfm, 26000.0, 22000.0, 0.006)},
                                           WaveformCase{"bpsk", bpsk(5, 24000.0, 4000.0)},
                                           WaveformCase{"bpsk_chips", barker13(24000.0, 4000.0)},
                                           WaveformCase{"file", file_reply()}),
                         [](const ::testing::TestParamInfo<WaveformCase>& param_info) {
                           return param_info.param.name;
                         });

}  // namespace

namespace {

TEST(MSequence, EveryDefaultDegreeIsMaximalAndBalanced) {
  for (int degree = 2; degree <= 16; ++degree) {
    const auto chips = usbl::dsp::m_sequence(degree, usbl::dsp::default_m_sequence_taps(degree));
    const std::size_t n = (std::size_t{1} << degree) - 1;
    ASSERT_EQ(chips.size(), n) << "degree " << degree;
    // An m-sequence has one more -1 (a one bit) than +1, and a two-valued periodic
    // autocorrelation: n at 0, -1 at every other shift.
    long sum = 0;
    for (const auto c : chips) sum += c;
    EXPECT_EQ(sum, -1) << "degree " << degree;
    if (degree <= 10) {
      for (std::size_t shift = 1; shift < n; shift += 7) {
        long acc = 0;
        for (std::size_t k = 0; k < n; ++k) acc += chips[k] * chips[(k + shift) % n];
        EXPECT_EQ(acc, -1) << "degree " << degree << " shift " << shift;
      }
    }
  }
}

TEST(MSequence, BadDegreeOrTapsAreRejectedWithTheValue) {
  auto message = [](int degree, std::vector<int> taps) {
    try {
      (void)usbl::dsp::m_sequence(degree, taps);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message(1, {1}).find("got 1"), std::string::npos);
  EXPECT_NE(message(21, {21}).find("got 21"), std::string::npos);
  EXPECT_NE(message(5, {5, 7}).find("got 7"), std::string::npos);
  EXPECT_NE(message(5, {3}).find("include the degree 5"), std::string::npos);
  // x^4 + x^2 + 1 = (x^2 + x + 1)^2 is not primitive: period 6.
  EXPECT_NE(message(4, {4, 2}).find("not primitive"), std::string::npos);
  EXPECT_THROW((void)usbl::dsp::default_m_sequence_taps(1), std::invalid_argument);
}

TEST(Waveforms, HfmSweepsOneOverFLinearlyAndItsCarrierIsTheCentroid) {
  const auto spec = sweep(ReplyType::hfm, 20000.0, 24000.0, 0.004);
  // Instantaneous frequency from the phase of the analytic waveform at the middle: 2 f1 f2 /
  // (f1 + f2) = 21818 Hz where 1/f is half way.
  const double h = 1e-8, tau = 0.002;
  const double f_mid =
      std::arg(usbl::dsp::reply_analytic(spec, tau + h) * std::conj(usbl::dsp::reply_analytic(spec, tau - h))) /
      (4.0 * std::numbers::pi * h);
  EXPECT_NEAR(f_mid, 2.0 * 20000.0 * 24000.0 / 44000.0, 0.01) << "harmonic mean at mid-sweep";
  const auto m = usbl::dsp::waveform_moments(spec);
  EXPECT_NEAR(spec.centre_frequency_hz(), m.centroid_hz, 1e-3) << "carrier = spectral centroid";
  // Flat-window value f1 f2 ln(f2/f1) / (f2 - f1) = 21879 Hz; the taper moves it by < 20 Hz.
  EXPECT_NEAR(spec.centre_frequency_hz(), 20000.0 * 24000.0 * std::log(1.2) / 4000.0, 20.0);
}

TEST(Waveforms, BpskIsGaussianShapedRectangularChipsOnTheCarrier) {
  const auto spec = bpsk(3, 24000.0, 2000.0);
  ASSERT_EQ(spec.chips.size(), 7u);
  const double tc_s = 1.0 / spec.chip_rate_hz;
  const double sigma_s = usbl::dsp::kBpskEdgeSigmaChips * tc_s;
  EXPECT_NEAR(sigma_s * 2.0 * std::numbers::pi * usbl::dsp::kBpskBandwidthTime / tc_s, std::sqrt(std::log(2.0)), 1e-12)
      << "sigma = sqrt(ln 2) / (2 pi BT) chips: the Gaussian's power halves at BT x the chip rate";
  // The definition, computed independently: the rectangular chips (chip k on [k, k+1) Tc,
  // the first and last held beyond the code) convolved with the Gaussian, as a sum over the
  // chips of the kernel's integral over each, by Simpson's rule on 2000 intervals (error
  // ~1e-12: the kernel is smooth inside a chip) within +-10 sigma.
  auto convolved = [&](double tau_s) {
    const auto kernel = [&](double u_s) {
      return std::exp(-0.5 * u_s * u_s / (sigma_s * sigma_s)) / (std::sqrt(2.0 * std::numbers::pi) * sigma_s);
    };
    const auto n = static_cast<long>(spec.chips.size());
    double acc = 0.0;
    for (long k = 0; k < n; ++k) {
      // Chip k occupies tau - u in [k, k+1) Tc (the end chips extended to infinity).
      const double lo_s = std::max(k == n - 1 ? -1.0 : tau_s - static_cast<double>(k + 1) * tc_s, -10.0 * sigma_s);
      const double hi_s = std::min(k == 0 ? 1.0 : tau_s - static_cast<double>(k) * tc_s, 10.0 * sigma_s);
      if (!(hi_s > lo_s)) continue;
      constexpr int kIntervals = 2000;
      const double h_s = (hi_s - lo_s) / kIntervals;
      double sum = kernel(lo_s) + kernel(hi_s);
      for (int i = 1; i < kIntervals; ++i) sum += (i % 2 ? 4.0 : 2.0) * kernel(lo_s + i * h_s);
      acc += spec.chips[static_cast<std::size_t>(k)] * sum * h_s / 3.0;
    }
    return acc;
  };
  for (double tau_s = 0.013e-3; tau_s < spec.duration_s; tau_s += 0.0731e-3) {
    const auto s = usbl::dsp::reply_analytic(spec, tau_s);
    const double w = usbl::dsp::tukey_weight(tau_s, spec.duration_s, spec.taper_fraction);
    const auto carrier = std::polar(1.0, 2.0 * std::numbers::pi * 24000.0 * tau_s);
    EXPECT_NEAR(std::abs(s - w * convolved(tau_s) * carrier), 0.0, 1e-9) << "at " << tau_s * 1e3 << " ms";
  }
  // Inside a run of three equal chips the middle one is flat (its edges 1.5 chips = 5.7
  // sigma away contribute 3e-8): the m-sequence's first three bits are the register's ones.
  ASSERT_TRUE(spec.chips[0] == spec.chips[1] && spec.chips[1] == spec.chips[2]);
  const double mid_s = 1.5 * tc_s;
  EXPECT_NEAR(usbl::dsp::reply_analytic(spec, mid_s).real(),
              spec.chips[1] * usbl::dsp::tukey_weight(mid_s, spec.duration_s, spec.taper_fraction) *
                  std::cos(2.0 * std::numbers::pi * 24000.0 * mid_s),
              1e-7)
      << "the middle of a run of three chips";
  EXPECT_NEAR(spec.centre_frequency_hz(), usbl::dsp::waveform_moments(spec).centroid_hz, 0.5)
      << "a real code's spectrum is centred on the carrier";
}

TEST(Waveforms, FileTemplateReproducesItsSamplesAndResamples) {
  const double rate_hz = 96000.0;
  const auto chirp = sweep(ReplyType::lfm, 20000.0, 24000.0, 0.004);
  std::vector<double> samples(usbl::dsp::replica_length_samples(chirp, rate_hz));
  for (std::size_t k = 0; k < samples.size(); ++k)
    samples[k] = usbl::dsp::reply_real(chirp, static_cast<double>(k) / rate_hz);
  // The chirp's samples already carry its 0.2 taper: template taper_fraction must then be
  // small not to window twice; 0.05 changes only the first and last 4 samples.
  ReplySpec spec;
  spec.type = ReplyType::file;
  spec.taper_fraction = 0.05;
  spec.waveform = usbl::dsp::make_waveform_template(samples, rate_hz, spec.taper_fraction, "chirp");
  spec.duration_s = static_cast<double>(samples.size()) / rate_hz;
  spec.validate();
  double worst = 0.0;
  for (std::size_t k = 10; k + 10 < samples.size(); ++k) {
    worst = std::max(worst, std::abs(usbl::dsp::reply_analytic(spec, static_cast<double>(k) / rate_hz) -
                                     usbl::dsp::reply_analytic(chirp, static_cast<double>(k) / rate_hz)));
  }
  // The analytic signal of a tapered chirp from its samples: the negative-frequency leakage
  // of the 20 kHz chirp (its spectrum at 0 Hz and 48 kHz) is below 1e-4 of the peak.
  EXPECT_LT(worst, 1e-3) << "template's analytic signal against the chirp's";
  EXPECT_NEAR(spec.centre_frequency_hz(), 22000.0, 20.0);
  // 99 % of the energy inside: the 0.2 taper's spectral skirts put 0.5 % beyond each end.
  EXPECT_NEAR(spec.band_low_hz(), 20000.0, 2000.0);
  EXPECT_NEAR(spec.band_high_hz(), 24000.0, 2000.0);
}

TEST(Waveforms, BadTemplatesAndCodesAreRejectedWithTheValue) {
  const std::vector<double> few(4, 1.0), silent(64, 0.0);
  EXPECT_THROW((void)usbl::dsp::make_waveform_template(few, 96000.0, 0.2, "x"), std::invalid_argument);
  EXPECT_THROW((void)usbl::dsp::make_waveform_template(silent, 96000.0, 0.2, "x"), std::invalid_argument);
  std::vector<double> ok(64, 0.0);
  ok[10] = 1.0;
  try {
    (void)usbl::dsp::make_waveform_template(ok, -5.0, 0.2, "x");
    ADD_FAILURE() << "negative rate accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-5"), std::string::npos) << e.what();
  }
  auto spec = bpsk(3, 24000.0, 2000.0);
  spec.chips[2] = 0;
  EXPECT_THROW(spec.validate(), std::invalid_argument);
  spec = bpsk(3, 24000.0, 2000.0);
  spec.duration_s *= 2.0;
  EXPECT_THROW(spec.validate(), std::invalid_argument) << "duration must be chips / chip rate";
  spec = bpsk(3, 3000.0, 4000.0);
  try {
    spec.validate();
    ADD_FAILURE() << "chip rate above the carrier accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("4000"), std::string::npos) << e.what();
  }
  ReplySpec missing;
  missing.type = ReplyType::file;
  missing.duration_s = 0.004;
  EXPECT_THROW(missing.validate(), std::invalid_argument);
  auto same = sweep(ReplyType::hfm, 20000.0, 20000.0, 0.004);
  EXPECT_THROW(same.validate(), std::invalid_argument);
}

}  // namespace
