// The detector's false-alarm probability on windows without a reply: the model
// (frontend/detection_model.hpp) against the PingProcessor itself on noise-only recordings.
#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/frontend/detection_model.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>

#include <gtest/gtest.h>

#include "../common/synth_recording.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using usbl::frontend::detector_false_alarm_model;
using usbl::frontend::detector_false_alarm_probability;

// The paper's cross and the two 4 kHz chirps of scenarios/cycle_snr_sweep.yaml; neither replies.
const char* kConfig = R"(sound_speed_mps: 1500.0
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
processing: {cycle_aid: off, max_range_m: 140}
)";

TEST(DetectorFalseAlarm, GammaTailIsTheErlangSum) {
  // Q(1, x) = e^-x; Q(4, x) = e^-x (1 + x + x^2/2 + x^3/6).
  EXPECT_NEAR(usbl::frontend::gamma_upper_tail(1, 3.0), std::exp(-3.0), 1e-15);
  EXPECT_NEAR(usbl::frontend::gamma_upper_tail(4, 2.0), std::exp(-2.0) * (1.0 + 2.0 + 2.0 + 8.0 / 6.0), 1e-15);
  EXPECT_THROW((void)usbl::frontend::gamma_upper_tail(0, 1.0), std::invalid_argument);
}

TEST(DetectorFalseAlarm, ModelRefusesAnEmptyWindowOrAnUnknownTransponder) {
  const auto config = usbl::io::parse_system_config(kConfig, "test");
  EXPECT_THROW((void)detector_false_alarm_model(config, 0, 48000.0, 0.0, 4), std::invalid_argument);
  EXPECT_THROW((void)detector_false_alarm_model(config, 2, 48000.0, 0.1, 4), std::invalid_argument);
}

TEST(DetectorFalseAlarm, NoiseOnlyWindowsAlarmAsTheModelSays) {
  const auto config = usbl::io::parse_system_config(kConfig, "test");
  const double rate_hz = 48000.0, seconds = 20.0, sigma = 0.01;
  const auto frames = static_cast<std::int64_t>(seconds * rate_hz);
  std::mt19937_64 rng(29);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(sigma));
  std::vector<float> samples(static_cast<std::size_t>(frames) * 4);
  for (auto& v : samples) v = noise(rng);
  usbl::frontend::PingProcessor processor(config, rate_hz, 4, frames);
  processor.push(samples);
  int windows = 0, above_6db = 0, above_default = 0;
  for (const auto& f : processor.finish()) {
    if (f.status == usbl::positioning::FixStatus::outside_recording) continue;
    ++windows;
    EXPECT_EQ(f.status, usbl::positioning::FixStatus::no_detection) << "ping " << f.ping << " " << f.transponder;
    const double snr_db = f.snr_db.value_or(-1e9);
    above_6db += snr_db >= 6.0 ? 1 : 0;
    above_default += snr_db >= config.processing.detection_threshold_db ? 1 : 0;
  }
  ASSERT_GT(windows, 180);
  // The grid step as the processor's filter bank picks it (the same for both 4 kHz chirps).
  std::vector<usbl::dsp::ReplySpec> replies;
  for (const auto& t : config.transponders) replies.push_back(t.reply);
  const usbl::dsp::MatchedFilterBank bank(replies, rate_hz, processor.fft_size(), usbl::dsp::BasebandSettings{});
  const auto model = detector_false_alarm_model(config, 0, rate_hz, 2.0 * 140.0 / 1500.0, bank.decimation(0));
  // 6 dB is where a noise window alarms about one time in ten: the model says 0.076, the
  // processor measured 0.131 in 6000 windows (tools/detection_false_alarm). The model is an
  // asymptotic tail (the per-element peaks are neither independent nor far in the tail at
  // 6 dB) and reads low by a factor 1.7 there. Binomial sd at n ~ 200 and p ~ 0.13 is 0.024,
  // so [p/2, 3p] leaves more than 3 sd each side; an SNR estimate off by 1 dB moves the
  // measured fraction to 0.009 or 0.56, outside it.
  const double p6 = detector_false_alarm_probability(6.0, model);
  const double measured6 = static_cast<double>(above_6db) / windows;
  EXPECT_GT(measured6, 0.5 * p6) << "model " << p6 << ", measured " << above_6db << " of " << windows;
  EXPECT_LT(measured6, 3.0 * p6) << "model " << p6 << ", measured " << above_6db << " of " << windows;
  // At the default threshold the model gives below 1e-9 per window: none here.
  EXPECT_LT(detector_false_alarm_probability(config.processing.detection_threshold_db, model), 1e-9);
  EXPECT_EQ(above_default, 0);
}

TEST(DetectorFalseAlarm, ASilentTransponderIsNotDetectedInTheOthersCrosstalk) {
  // Only T2 replies, at 52 dB: through T1's filter its replies show about 38 dB down, above
  // T1's 10 dB threshold. Each such detection is explained by T2's reply and dropped.
  const auto config = usbl::io::parse_system_config(kConfig, "test");
  const double rate_hz = 48000.0, sigma = 0.001;
  const int pings = 10;
  const double unit_snr = usbl::test::expected_snr(config.transponders[1].reply, rate_hz, 1.0, sigma);
  const double amplitude = std::sqrt(std::pow(10.0, 5.2) / unit_snr);
  std::vector<usbl::test::SynthReply> replies;
  for (int p = 0; p < pings; ++p) {
    const double t_tx_s = *config.pings.time_of_ping_s(static_cast<std::size_t>(p));
    replies.push_back({1, t_tx_s, (30.0 + 7.0 * p) * usbl::test::direction(37.0 * p, 40.0 + 3.0 * p), amplitude});
  }
  const auto rec = usbl::test::synthesise(config, rate_hz, 0.05 + 0.2 * pings, replies, sigma, 41);
  usbl::frontend::PingProcessor processor(config, rate_hz, 4, rec.frames);
  processor.push(rec.interleaved);
  int t1_above_threshold = 0;
  for (const auto& f : processor.finish()) {
    if (f.status == usbl::positioning::FixStatus::outside_recording) continue;
    if (f.transponder == "T2") {
      EXPECT_EQ(f.status, usbl::positioning::FixStatus::ok) << "ping " << f.ping;
      continue;
    }
    EXPECT_EQ(f.status, usbl::positioning::FixStatus::no_detection)
        << "ping " << f.ping << ": T1 never replied, SNR estimate " << f.snr_db.value_or(-99) << " dB";
    t1_above_threshold += f.snr_db.value_or(-99.0) >= config.processing.detection_threshold_db ? 1 : 0;
  }
  // The crosstalk is really there: most of T1's windows estimate more than the threshold.
  EXPECT_GE(t1_above_threshold, pings / 2);
}

}  // namespace
