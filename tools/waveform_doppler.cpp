// Timing and phase of each reply waveform under Doppler: the matched filter of the replica
// against the reply received time-scaled, Re s(eta (t - t_i)), eta = 1 + v / c, at fractional
// lags (an ideal interpolation of the sampled output), its peak found by golden-section
// search. Noise-free: the raw peak shift (from t_i, and from the reply's centre), what is left
// after the front end's known-speed correction (dsp::doppler_peak_shift_s) and after either
// model (first order, coupling (eta - 1); exact for an HFM, coupling (1 - 1/eta)), the peak
// loss and the phase difference of two elements. With --trials N: the same at --snr-db
// (post-matched-filter SNR of the element) over N noise draws.
//   waveform_doppler [--csv out.csv] [--noise-csv noise.csv] [--rate 96000] [--snr-db 20]
//                    [--trials 0] [--seed 1] [--speeds -15,-3,0,3,15] [--noise-speeds 0,3,15]
//                    [--analytic]
#include <usbl/core/units.hpp>
#include <usbl/dsp/replica.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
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

ReplySpec code(std::vector<std::int8_t> chips, int degree, double f_hz, double chip_rate_hz) {
  ReplySpec s;
  s.type = ReplyType::bpsk;
  s.f_hz = f_hz;
  s.chip_rate_hz = chip_rate_hz;
  s.mseq_degree = degree;
  if (degree > 0) {
    s.mseq_taps = usbl::dsp::default_m_sequence_taps(degree);
    chips = usbl::dsp::m_sequence(degree, s.mseq_taps);
  }
  s.chips = std::move(chips);
  s.duration_s = static_cast<double>(s.chips.size()) / chip_rate_hz;
  return s;
}

// The received real samples x_k = Re s(eta (t_k - t_i)) (+ noise) at the recording's rate,
// correlated with the continuous replica delayed by a fractional lag: the same analytic
// correlation as the sampled replica's output interpolated ideally.
struct Receiver {
  const ReplySpec& spec;
  double rate_hz;
  std::size_t first = 0;  // sample index of x[0]
  std::vector<double> x;
  std::vector<double> x_imag;  // the quadrature part, with --analytic only
  Receiver(const ReplySpec& s, double rate, double eta, double t_i_s, double noise_sigma, std::mt19937_64* rng,
           bool analytic = false)
      : spec(s), rate_hz(rate) {
    const double span_s = 1.2 * s.duration_s + 4e-3;
    first = static_cast<std::size_t>(std::floor((t_i_s - 0.1 * s.duration_s - 2e-3) * rate));
    x.resize(static_cast<std::size_t>(std::ceil(span_s * rate)));
    std::normal_distribution<double> normal(0.0, 1.0);
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double t_s = static_cast<double>(first + k) / rate;
      const std::complex<double> v = usbl::dsp::reply_analytic(s, eta * (t_s - t_i_s));
      x[k] = v.real() + (rng ? noise_sigma * normal(*rng) : 0.0);
      if (analytic) x_imag.push_back(v.imag());
    }
  }
  [[nodiscard]] std::complex<double> output(double lag) const {
    std::complex<double> acc{};
    const double start = lag - static_cast<double>(first);
    const auto k0 = static_cast<std::ptrdiff_t>(std::ceil(start));
    const auto k1 = static_cast<std::ptrdiff_t>(std::ceil(start + spec.duration_s * rate_hz));
    for (std::ptrdiff_t k = std::max<std::ptrdiff_t>(k0, 0); k < std::min<std::ptrdiff_t>(k1, std::ssize(x)); ++k) {
      const double tau_s = (static_cast<double>(k) - start) / rate_hz;
      const auto i = static_cast<std::size_t>(k);
      acc += (x_imag.empty() ? std::complex<double>(x[i]) : std::complex<double>(x[i], x_imag[i])) *
             std::conj(usbl::dsp::reply_analytic(spec, tau_s));
    }
    return acc;
  }
  // Coarse scan (quarter samples over +-span) then golden section on |output|.
  [[nodiscard]] double peak_lag(double guess, double span) const {
    double best = guess, best_value = -1.0;
    for (double lag = guess - span; lag <= guess + span; lag += 0.25) {
      const double v = std::abs(output(lag));
      if (v > best_value) best_value = v, best = lag;
    }
    double a = best - 0.25, b = best + 0.25;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = std::abs(output(c)), fd = std::abs(output(d));
    while (b - a > 1e-6) {
      if (fc > fd) {
        b = d, d = c, fd = fc, c = b - g * (b - a), fc = std::abs(output(c));
      } else {
        a = c, c = d, fc = fd, d = a + g * (b - a), fd = std::abs(output(d));
      }
    }
    return 0.5 * (a + b);
  }
};

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) values.push_back(std::stod(item));
  return values;
}

struct Named {
  std::string name;
  ReplySpec spec;
};

}  // namespace

int main(int argc, char** argv) {
  std::string csv_path = "waveform_doppler.csv", noise_csv_path = "waveform_doppler_noise.csv";
  double rate_hz = 96000.0, snr_db = 20.0;
  int trials = 0;
  bool analytic = false;
  std::uint64_t seed = 1;
  std::vector<double> speeds = {-15, -10, -5, -3, -1, 0, 1, 3, 5, 10, 15};
  std::vector<double> noise_speeds = {-15, -3, 0, 3, 15};
  for (int i = 1; i < argc; i += 2) {
    std::string flag = argv[i];
    if (flag == "--analytic") {
      // The received reply as its analytic signal: without the real input's mirror image.
      analytic = true;
      --i;
      continue;
    }
    if (i + 1 >= argc) flag.clear();
    const std::string value = i + 1 < argc ? argv[i + 1] : "";
    if (flag == "--csv") {
      csv_path = value;
    } else if (flag == "--noise-csv") {
      noise_csv_path = value;
    } else if (flag == "--rate") {
      rate_hz = std::stod(value);
    } else if (flag == "--snr-db") {
      snr_db = std::stod(value);
    } else if (flag == "--trials") {
      trials = std::stoi(value);
    } else if (flag == "--seed") {
      seed = std::stoull(value);
    } else if (flag == "--speeds") {
      speeds = parse_list(value);
    } else if (flag == "--noise-speeds") {
      noise_speeds = parse_list(value);
    } else {
      std::fprintf(stderr,
                   "usage: waveform_doppler [--csv out.csv] [--noise-csv noise.csv] [--rate 96000] [--snr-db 20] "
                   "[--trials 0] [--seed 1] [--speeds a,b,..] [--noise-speeds a,b,..] [--analytic]\n");
      return 2;
    }
  }
  // Barker 13, a given chip list (the m-sequences are generated).
  const std::vector<std::int8_t> barker13 = {1, 1, 1, 1, 1, -1, -1, 1, 1, -1, 1, -1, 1};
  const std::vector<Named> waveforms = {
      {"lfm 20-24 kHz 4 ms", sweep(ReplyType::lfm, 20000.0, 24000.0, 0.004)},
      {"hfm 20-24 kHz 4 ms", sweep(ReplyType::hfm, 20000.0, 24000.0, 0.004)},
      {"lfm 20-24 kHz 40 ms", sweep(ReplyType::lfm, 20000.0, 24000.0, 0.040)},
      {"hfm 20-24 kHz 40 ms", sweep(ReplyType::hfm, 20000.0, 24000.0, 0.040)},
      {"lfm 18-30 kHz 40 ms", sweep(ReplyType::lfm, 18000.0, 30000.0, 0.040)},
      {"hfm 18-30 kHz 40 ms", sweep(ReplyType::hfm, 18000.0, 30000.0, 0.040)},
      {"lfm 10-30 kHz 40 ms", sweep(ReplyType::lfm, 10000.0, 30000.0, 0.040)},
      {"hfm 10-30 kHz 40 ms", sweep(ReplyType::hfm, 10000.0, 30000.0, 0.040)},
      {"bpsk 24 kHz 31 chips at 4 kHz", code({}, 5, 24000.0, 4000.0)},
      {"bpsk 24 kHz Barker 13 at 4 kHz", code(barker13, 0, 24000.0, 4000.0)},
  };
  std::ofstream csv(csv_path);
  csv << "waveform,speed_mps,eta,coupling_s,bias_s,bias_from_centre_s,first_order_s,residual_linear_s,"
         "residual_exact_s,residual_front_end_s,peak_loss_db,phase13_error_rad\n";
  std::printf(
      "| waveform | coupling (ms) | speed (m/s) | raw shift from t_i (us) | from the centre (us) | left after "
      "coupling (eta - 1) (ns) | left after coupling (1 - 1/eta) (ns) | peak loss (dB) | phase_13 error (rad) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::ofstream noise_csv;
  if (trials > 0) {
    noise_csv.open(noise_csv_path);
    noise_csv << "waveform,speed_mps,snr_db,trials,mean_bias_s,se_bias_s,sd_s,mean_residual_front_end_s,"
                 "noise_free_bias_s,mean_peak_loss_db\n";
  }
  std::mt19937_64 rng(seed);
  for (const auto& w : waveforms) {
    const double coupling_s = usbl::dsp::doppler_coupling_s(w.spec);
    const double f0_hz = w.spec.centre_frequency_hz();
    const double t_1_s = 0.05 + 0.37 / rate_hz;
    const double t_3_s = t_1_s - 0.3 * std::sin(40.0 * std::numbers::pi / 180.0) / kC_mps;
    const double span = 2.0 + 2e-3 * w.spec.duration_s * rate_hz;
    auto guess = [&](double eta, double t_i_s) { return (t_i_s + coupling_s * (1.0 - 1.0 / eta)) * rate_hz; };
    const Receiver at_rest(w.spec, rate_hz, 1.0, t_1_s, 0.0, nullptr, analytic);
    const double reference_peak = std::abs(at_rest.output(at_rest.peak_lag(guess(1.0, t_1_s), span)));
    for (std::size_t i = 0; i < speeds.size(); ++i) {
      const double speed_mps = speeds[i];
      const double eta = 1.0 + speed_mps / kC_mps;
      const Receiver rx1(w.spec, rate_hz, eta, t_1_s, 0.0, nullptr, analytic),
          rx3(w.spec, rate_hz, eta, t_3_s, 0.0, nullptr, analytic);
      const double lag_1 = rx1.peak_lag(guess(eta, t_1_s), span);
      const double lag_3 = rx3.peak_lag(guess(eta, t_3_s), span);
      const std::complex<double> y1 = rx1.output(lag_1), y3 = rx3.output(lag_3);
      const double phase_1 = std::arg(y1) - 2.0 * std::numbers::pi * f0_hz * lag_1 / rate_hz;
      const double phase_3 = std::arg(y3) - 2.0 * std::numbers::pi * f0_hz * lag_3 / rate_hz;
      const double phase_error =
          std::remainder(phase_1 - phase_3 + 2.0 * std::numbers::pi * f0_hz * (t_1_s - t_3_s), 2.0 * std::numbers::pi);
      const double bias_s = lag_1 / rate_hz - t_1_s;
      // The replica's centre is at lag + T/2, the received reply's at t_i + T / (2 eta).
      const double from_centre_s = bias_s + 0.5 * w.spec.duration_s * (1.0 - 1.0 / eta);
      // (v/c) T f_c / B with f_c the mid-band: the first-order shift of any sweep from its centre
      // (docs/front-end.md); not defined for a code.
      const double first_order_s = w.spec.type == ReplyType::bpsk ? 0.0
                                                                  : -(eta - 1.0) * w.spec.duration_s * 0.5 *
                                                                        (w.spec.f_start_hz + w.spec.f_end_hz) /
                                                                        std::abs(w.spec.f_end_hz - w.spec.f_start_hz);
      const double residual_linear_s = bias_s - coupling_s * (eta - 1.0);
      const double residual_exact_s = bias_s - coupling_s * (1.0 - 1.0 / eta);
      const double residual_front_end_s = bias_s - usbl::dsp::doppler_peak_shift_s(w.spec, coupling_s, eta);
      const double loss_db = 20.0 * std::log10(std::abs(y1) / reference_peak);
      csv << '"' << w.name << "\"," << speed_mps << ',' << eta << ',' << coupling_s << ',' << bias_s << ','
          << from_centre_s << ',' << first_order_s << ',' << residual_linear_s << ',' << residual_exact_s << ','
          << residual_front_end_s << ',' << loss_db << ',' << phase_error << '\n';
      std::printf("| %s | %.3f | %+.1f | %+.3f | %+.3f | %+.1f | %+.1f | %.3f | %.1e |\n", w.name.c_str(),
                  1e3 * coupling_s, speed_mps, 1e6 * bias_s, 1e6 * from_centre_s, 1e9 * residual_linear_s,
                  1e9 * residual_exact_s, loss_db, phase_error);
      std::fflush(stdout);
    }
    if (trials <= 0) continue;
    // Noise of the real samples for a post-matched-filter SNR of snr_db at rest:
    // E|y_n|^2 = sigma^2 sum |s_k|^2.
    double energy = 0.0;
    for (std::size_t k = 0; k < static_cast<std::size_t>(w.spec.duration_s * rate_hz); ++k)
      energy += std::norm(usbl::dsp::reply_analytic(w.spec, static_cast<double>(k) / rate_hz));
    const double sigma = reference_peak / std::sqrt(energy * std::pow(10.0, snr_db / 10.0));
    for (const double speed_mps : noise_speeds) {
      const double eta = 1.0 + speed_mps / kC_mps;
      const Receiver clean(w.spec, rate_hz, eta, t_1_s, 0.0, nullptr);
      const double clean_bias_s = clean.peak_lag(guess(eta, t_1_s), span) / rate_hz - t_1_s;
      double sum = 0.0, sum2 = 0.0, sum_loss = 0.0;
      for (int trial = 0; trial < trials; ++trial) {
        const Receiver rx(w.spec, rate_hz, eta, t_1_s, sigma, &rng);
        const double lag = rx.peak_lag(guess(eta, t_1_s), span);
        const double b = lag / rate_hz - t_1_s;
        sum += b, sum2 += b * b;
        sum_loss += 20.0 * std::log10(std::abs(rx.output(lag)) / reference_peak);
      }
      const double n = trials, mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
      noise_csv << '"' << w.name << "\"," << speed_mps << ',' << snr_db << ',' << trials << ',' << mean << ','
                << sd / std::sqrt(n) << ',' << sd << ','
                << mean - usbl::dsp::doppler_peak_shift_s(w.spec, coupling_s, eta) << ',' << clean_bias_s << ','
                << sum_loss / n << '\n';
      std::fprintf(stderr, "%s %+.1f m/s at %.0f dB: mean %+.3f us (se %.3f), sd %.3f us, noise-free %+.3f us\n",
                   w.name.c_str(), speed_mps, snr_db, 1e6 * mean, 1e6 * sd / std::sqrt(n), 1e6 * sd,
                   1e6 * clean_bias_s);
    }
  }
  return 0;
}
