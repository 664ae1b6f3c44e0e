// Timing and phase of each reply waveform under Doppler: the matched filter of the sampled
// replica against the continuous reply received time-scaled, Re s(eta (t - t_i)), eta =
// 1 + v / c, evaluated at fractional lags (an ideal interpolation of the sampled output) and
// its peak found by golden-section search. Prints a markdown table and writes a CSV.
//   waveform_doppler [--csv out.csv] [--rate 96000]
#include <usbl/core/units.hpp>
#include <usbl/dsp/replica.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

namespace {

using usbl::dsp::ReplySpec;
using usbl::dsp::ReplyType;

constexpr double kC_mps = 1500.0;

ReplySpec sweep(ReplyType type, double f0, double f1, double duration_s) {
  ReplySpec s;
  s.type = type;
  s.f_start_hz = f0;
  s.f_end_hz = f1;
  s.duration_s = duration_s;
  return s;
}

ReplySpec code(int degree, double f_hz, double chip_rate_hz) {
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

struct Receiver {
  const ReplySpec& spec;
  std::vector<std::complex<float>> replica;
  double rate_hz;
  double eta;
  [[nodiscard]] std::complex<double> output(double lag, double t_i_s) const {
    std::complex<double> acc{};
    for (std::size_t k = 0; k < replica.size(); ++k) {
      const double t_s = (lag + static_cast<double>(k)) / rate_hz;
      acc += usbl::dsp::reply_real(spec, eta * (t_s - t_i_s)) * std::conj(std::complex<double>(replica[k]));
    }
    return acc;
  }
  // Coarse scan (quarter samples over +-span) then golden section on |output|.
  [[nodiscard]] double peak_lag(double guess, double span, double t_i_s) const {
    double best = guess, best_value = -1.0;
    for (double lag = guess - span; lag <= guess + span; lag += 0.25) {
      const double v = std::abs(output(lag, t_i_s));
      if (v > best_value) best_value = v, best = lag;
    }
    double a = best - 0.25, b = best + 0.25;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = std::abs(output(c, t_i_s)), fd = std::abs(output(d, t_i_s));
    while (b - a > 1e-7) {
      if (fc > fd) {
        b = d, d = c, fd = fc, c = b - g * (b - a), fc = std::abs(output(c, t_i_s));
      } else {
        a = c, c = d, fc = fd, d = a + g * (b - a), fd = std::abs(output(d, t_i_s));
      }
    }
    return 0.5 * (a + b);
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string csv_path = "waveform_doppler.csv";
  double rate_hz = 96000.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--csv") {
      csv_path = argv[i + 1];
    } else if (flag == "--rate") {
      rate_hz = std::stod(argv[i + 1]);
    } else {
      std::fprintf(stderr, "usage: waveform_doppler [--csv out.csv] [--rate 96000]\n");
      return 2;
    }
  }
  struct Named {
    std::string name;
    ReplySpec spec;
  };
  const std::vector<Named> waveforms = {
      {"lfm 20-24 kHz 4 ms", sweep(ReplyType::lfm, 20000.0, 24000.0, 0.004)},
      {"hfm 20-24 kHz 4 ms", sweep(ReplyType::hfm, 20000.0, 24000.0, 0.004)},
      {"lfm 18-30 kHz 40 ms", sweep(ReplyType::lfm, 18000.0, 30000.0, 0.040)},
      {"hfm 18-30 kHz 40 ms", sweep(ReplyType::hfm, 18000.0, 30000.0, 0.040)},
      {"bpsk 24 kHz 31 chips at 4 kHz", code(5, 24000.0, 4000.0)},
  };
  std::ofstream csv(csv_path);
  csv << "waveform,speed_mps,eta,bias_s,coupling_s,residual_after_linear_s,peak_loss_db,phase13_error_rad\n";
  std::printf(
      "| waveform | coupling (ms) | speed (m/s) | timing bias (us) | after `t -= coupling (eta - 1)` (ns) | peak loss "
      "(dB) | phase_13 error (rad) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& w : waveforms) {
    const double coupling_s = usbl::dsp::doppler_coupling_s(w.spec);
    const double f0_hz = w.spec.centre_frequency_hz();
    double reference_peak = 0.0;
    for (int step = 0; step <= 12; ++step) {
      // Zero speed first, for the loss reference.
      const int order[] = {6, 0, 1, 2, 3, 4, 5, 7, 8, 9, 10, 11, 12};
      const double speed_mps = -3.0 + 0.5 * order[step];
      const Receiver rx{w.spec, usbl::dsp::make_replica(w.spec, rate_hz), rate_hz, 1.0 + speed_mps / kC_mps};
      const double t_1_s = 0.05 + 0.37 / rate_hz;
      const double t_3_s = t_1_s - 0.3 * std::sin(40.0 * std::numbers::pi / 180.0) / kC_mps;
      const double predicted = (t_1_s + coupling_s * (rx.eta - 1.0)) * rate_hz;
      const double span = 2.0 + 2e-3 * w.spec.duration_s * rate_hz;
      const double lag_1 = rx.peak_lag(predicted, span, t_1_s);
      const double lag_3 = rx.peak_lag(predicted - (t_1_s - t_3_s) * rate_hz, span, t_3_s);
      const std::complex<double> y1 = rx.output(lag_1, t_1_s), y3 = rx.output(lag_3, t_3_s);
      const double phase_1 = std::arg(y1) - 2.0 * std::numbers::pi * f0_hz * lag_1 / rate_hz;
      const double phase_3 = std::arg(y3) - 2.0 * std::numbers::pi * f0_hz * lag_3 / rate_hz;
      const double phase_error =
          std::remainder(phase_1 - phase_3 + 2.0 * std::numbers::pi * f0_hz * (t_1_s - t_3_s), 2.0 * std::numbers::pi);
      if (speed_mps == 0.0) reference_peak = std::abs(y1);
      const double bias_s = lag_1 / rate_hz - t_1_s;
      const double residual_s = bias_s - coupling_s * (rx.eta - 1.0);
      const double loss_db = 20.0 * std::log10(std::abs(y1) / reference_peak);
      csv << '"' << w.name << "\"," << speed_mps << ',' << rx.eta << ',' << bias_s << ',' << coupling_s << ','
          << residual_s << ',' << loss_db << ',' << phase_error << '\n';
      std::printf("| %s | %.3f | %+.1f | %+.3f | %+.2f | %.4f | %.1e |\n", w.name.c_str(), 1e3 * coupling_s, speed_mps,
                  1e6 * bias_s, 1e9 * residual_s, loss_db, phase_error);
    }
  }
  return 0;
}
