// False-alarm probability of the front end's detector (docs/front-end.md, "Detection, noise
// floor, SNR"), measured through the PingProcessor itself on windows that hold no reply of
// their transponder, beside the analytic approximation.
//
//   detection_false_alarm [--runs R] [--seconds S] [--seed N] [--max-range M ...]
//                         [--interferer-snr DB] [--multipath-db DB]
//
// Array: the paper's cross (0.3 m). Transponders: the two 4 kHz chirps of
// scenarios/cycle_snr_sweep.yaml (T1 12-16 kHz, T2 17.5-21.5 kHz, 5 ms, 48 kHz), pings every
// 0.2 s. Without --interferer-snr neither replies: every window of both is noise only. With
// it, T2 replies in every ping at that post-matched-filter SNR (plus, with --multipath-db, a
// copy that many dB down 4 ms later) and only T1's windows are counted: noise, the other
// transponder's reply and its multipath.
//
// (The configuration refuses transponders whose bands overlap, so the other transponder's
// reply reaches this filter only through its spectral skirts.)
//
// The table's "after the crosstalk rule" column counts only the windows the front end still
// reports as a detection once a detection explained by the other transponder's reply is
// dropped (PingProcessor::finish).
//
// Per window the detector takes the strongest grid lag of D = sum_i |y_i|^2 and estimates the
// SNR there (snr_db of the fix, reported also for no_detection); a false alarm at threshold
// T is a window whose estimate is >= T. Analytic: under noise alone |y_i|^2 / P_n at one lag
// is Exp(1), so D / P_n is Gamma(N, 1) (N elements). The estimate is the element mean of each
// element's own peak within +-K lags of the grid peak, minus 1: each element's peak is the
// largest of about M = 1 + (2K - 2) B / fs independent lags, whose tail is ~ M e^-x, so the
// sum of the N peaks has the tail M^N Q(N, x), Q(N, x) = e^-x sum_{k<N} x^k / k!, and a window
// of n_ind = window length x B independent lags holds n_ind / M such neighbourhoods:
//   P_fa(T) ~ 1 - (1 - M^(N-1) Q(N, N (1 + 10^(T/10))))^n_ind
// (the plain "strongest of n_ind Gamma(N) lags" model, M = 1, is printed beside it).
#include <usbl/core/units.hpp>
#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/frontend/detection_model.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace usbl;

std::string config_text(double max_range_m) {
  return R"(sound_speed_mps: 1500.0
array:
  elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]
installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}
    turnaround_s: 0.010
  - id: T2
    reply: {type: lfm, f_start_hz: 17500, f_end_hz: 21500, duration_s: 0.005}
    turnaround_s: 0.010
pings: {first_s: 0.05, interval_s: 0.2}
processing: {detection_threshold_db: -100, min_snr_db: 15.0, cycle_aid: off, max_range_m: )" +
         std::to_string(max_range_m) + "}\n";
}

double replica_energy(const dsp::ReplySpec& spec, double rate_hz) {
  double e = 0.0;
  for (const auto& v : dsp::make_replica(spec, rate_hz)) e += std::norm(std::complex<double>(v));
  return e;
}

// Adds one reply on every element (a broadside arrival: the element delays do not matter for
// what the other transponder's filter sees) at amplitude `a`, starting at t_s.
void add_reply(std::vector<double>& acc, const dsp::ReplySpec& reply, double rate_hz, std::int64_t frames, double t_s,
               double a) {
  const auto first = core::first_sample_at_or_after(t_s, rate_hz);
  const auto last = std::min(frames, core::first_sample_at_or_after(t_s + reply.duration_s, rate_hz) + 1);
  for (std::int64_t n = first; n < last; ++n) {
    const double v = a * dsp::reply_real(reply, core::samples_to_seconds(static_cast<double>(n), rate_hz) - t_s);
    for (std::size_t ch = 0; ch < 4; ++ch) acc[static_cast<std::size_t>(n) * 4 + ch] += v;
  }
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 4;
  double seconds = 60.0;
  unsigned seed = 17;
  std::vector<double> max_ranges_m;
  double interferer_snr_db = NAN;
  double multipath_db = NAN;
  for (int i = 1; i < argc; i += 2) {
    const std::string key = argv[i];
    if (i + 1 >= argc) {
      std::cerr << "detection_false_alarm: " << key << " needs a value\n";
      return 2;
    }
    const char* v = argv[i + 1];
    if (key == "--runs")
      runs = std::atoi(v);
    else if (key == "--seconds")
      seconds = std::atof(v);
    else if (key == "--seed")
      seed = static_cast<unsigned>(std::atoi(v));
    else if (key == "--max-range")
      max_ranges_m.push_back(std::atof(v));
    else if (key == "--interferer-snr")
      interferer_snr_db = std::atof(v);
    else if (key == "--multipath-db")
      multipath_db = std::atof(v);
    else {
      std::cerr << "detection_false_alarm: unknown option " << key << "\n";
      return 2;
    }
  }
  if (max_ranges_m.empty()) max_ranges_m = {140.0};
  if (runs < 1 || !(seconds > 1.0)) {
    std::cerr << "detection_false_alarm: --runs must be >= 1 and --seconds > 1\n";
    return 2;
  }
  const double rate_hz = 48000.0, sigma = 0.01;
  const bool interferer = std::isfinite(interferer_snr_db);
  const std::vector<double> thresholds_db = {3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 16, 18, 20};
  std::printf("detector false alarms: cross 0.3 m, 4 kHz chirps at 48 kHz, %d runs x %.0f s, seed %u, %s\n\n", runs,
              seconds, seed,
              interferer ? ("T1 silent, T2 replying at " + std::to_string(interferer_snr_db) + " dB" +
                            (std::isfinite(multipath_db) ? " + multipath " + std::to_string(multipath_db) + " dB" : ""))
                               .c_str()
                         : "noise only (no replies)");
  for (const double max_range_m : max_ranges_m) {
    const auto config = io::parse_system_config(config_text(max_range_m), "detection_false_alarm");
    const double window_s = 2.0 * max_range_m / config.sound_speed_mps;
    // The grid step D as the PingProcessor's filter bank picks it.
    std::vector<dsp::ReplySpec> replies;
    std::size_t longest = 0;
    for (const auto& t : config.transponders) {
      replies.push_back(t.reply);
      longest = std::max(longest, dsp::replica_length_samples(t.reply, rate_hz));
    }
    const dsp::MatchedFilterBank bank(replies, rate_hz, dsp::MatchedFilterBank::suggested_fft_size(2 * longest, 8192),
                                      dsp::BasebandSettings{});
    const auto model = frontend::detector_false_alarm_model(config, 0, rate_hz, window_s, bank.decimation(0));
    auto plain = model;
    plain.element_peak_lags = 1.0;
    std::vector<double> estimates_db;
    std::vector<double> kept_db;  // estimates of the windows the crosstalk rule leaves detected
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, sigma);
    const auto frames = static_cast<std::int64_t>(seconds * rate_hz);
    for (int run = 0; run < runs; ++run) {
      std::vector<double> acc(static_cast<std::size_t>(frames) * 4, 0.0);
      if (interferer) {
        const auto& t2 = config.transponders[1];
        const double a = std::sqrt(std::pow(10.0, interferer_snr_db / 10.0) * 4.0 * sigma * sigma /
                                   replica_energy(t2.reply, rate_hz));
        std::uniform_real_distribution<double> range_m(5.0, max_range_m - 10.0);
        for (std::size_t p = 0;; ++p) {
          const auto t_tx = config.pings.time_of_ping_s(p);
          if (!t_tx || *t_tx >= seconds) break;
          const double t_rx = *t_tx + t2.turnaround_s + 2.0 * range_m(rng) / config.sound_speed_mps;
          add_reply(acc, t2.reply, rate_hz, frames, t_rx, a);
          if (std::isfinite(multipath_db)) {
            add_reply(acc, t2.reply, rate_hz, frames, t_rx + 0.004, a * std::pow(10.0, multipath_db / 20.0));
          }
        }
      }
      std::vector<float> samples(acc.size());
      for (std::size_t j = 0; j < acc.size(); ++j) samples[j] = static_cast<float>(acc[j] + normal(rng));
      frontend::PingProcessor processor(config, rate_hz, 4, frames);
      processor.push(samples);
      for (const auto& f : processor.finish()) {
        if (interferer && f.transponder != "T1") continue;
        if (f.status == positioning::FixStatus::outside_recording) continue;
        // A window whose peak sits at the recording's edge has no estimate: it cannot alarm.
        estimates_db.push_back(f.snr_db ? *f.snr_db : -1e9);
        if (f.status != positioning::FixStatus::no_detection) kept_db.push_back(*f.snr_db);
      }
    }
    const auto n = static_cast<double>(estimates_db.size());
    std::sort(estimates_db.begin(), estimates_db.end());
    std::sort(kept_db.begin(), kept_db.end());
    std::printf(
        "max_range_m %.0f: window %.4f s (n_ind = %.0f independent lags, M = %.2f), %zu windows; SNR "
        "estimate median %.2f dB, largest %.2f dB\n\n",
        max_range_m, window_s, model.independent_lags, model.element_peak_lags, estimates_db.size(),
        estimates_db[estimates_db.size() / 2], estimates_db.back());
    std::printf(
        "| threshold dB | windows >= threshold | measured P_fa | after the crosstalk rule | analytic P_fa | "
        "plain model (M = 1) |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (const double t : thresholds_db) {
      const auto above =
          static_cast<double>(estimates_db.end() - std::lower_bound(estimates_db.begin(), estimates_db.end(), t));
      const auto kept = static_cast<double>(kept_db.end() - std::lower_bound(kept_db.begin(), kept_db.end(), t));
      std::printf("| %.0f | %.0f | %.3g | %.3g | %.3g | %.3g |\n", t, above, above / n, kept / n,
                  frontend::detector_false_alarm_probability(t, model),
                  frontend::detector_false_alarm_probability(t, plain));
    }
    std::printf("\n");
  }
  return 0;
}
