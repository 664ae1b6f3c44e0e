#include <usbl/core/units.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/navigation.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

using namespace usbl::positioning;
using namespace usbl::frontend;

namespace {

constexpr double kC_mps = 1500.0;

std::filesystem::path template_path() {
  const auto dir = std::filesystem::temp_directory_path() / ("usbl_test_wf_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "t1.wav";
  if (std::filesystem::exists(path)) return path;
  // A distorted 20-24 kHz chirp "recorded" at 64 kHz (not the processing rate). The template's
  // series has about one term per sample (256 here, 1000 at 192 kHz), and evaluating it in the
  // processor's moment and epoch integrals is most of this test's time; the fixes' residuals
  // are those of a 192 kHz recording of the same chirp to 1e-7 (range in m, cosines).
  const double rate_hz = 64000.0, duration_s = 0.004;
  std::vector<double> samples(static_cast<std::size_t>(duration_s * rate_hz));
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    const double phase = 2.0 * std::numbers::pi * (20000.0 * t + 0.5 * 4000.0 / duration_s * t * t) +
                         0.3 * std::sin(2.0 * std::numbers::pi * 450.0 * t);
    samples[k] = 0.5 * (1.0 + 0.2 * std::sin(2.0 * std::numbers::pi * 300.0 * t)) * std::cos(phase);
  }
  usbl::dsp::WavWriter out(path, rate_hz, 1, usbl::dsp::SampleFormat::float32);
  out.write(std::span<const double>(samples));
  return path;
}

std::string config_yaml(const std::string& t1_reply) {
  return "sound_speed_mps: 1500.0\n"
         "array:\n  elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]\n"
         "installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}\n"
         "transponders:\n"
         "  - id: T1\n    reply: " +
         t1_reply +
         "\n    turnaround_s: 0.010\n"
         "  - id: T2\n    reply: {type: lfm, f_start_hz: 27000, f_end_hz: 31000, duration_s: 0.004}\n"
         "    turnaround_s: 0.015\n"
         "pings: {first_s: 0.05, interval_s: 0.25}\n";
}

double solve_arrival_s(const Eigen::Vector3d& s, const Eigen::Vector3d& x0, const Eigen::Vector3d& v, double t_emit) {
  double t = t_emit + (s - x0 - v * t_emit).norm() / kC_mps;
  for (int k = 0; k < 50; ++k) t = t_emit + (s - x0 - v * t).norm() / kC_mps;
  return t;
}

struct Case {
  std::string name, reply;
};

class MovingArray : public ::testing::TestWithParam<Case> {};

// The moving-array check of the chirp (test_ping_processor.cpp) for each new waveform, at
// 3 m/s: each element samples the reply at tau = t - t_emit - |S - X_i(t)| / c exactly.
TEST_P(MovingArray, MotionCorrectionRemovesMotionBiasesAtThreeMetresPerSecond) {
  std::string reply = GetParam().reply;
  if (GetParam().name == "file") reply = "{type: file, path: " + template_path().string() + "}";
  auto config = usbl::io::parse_system_config(config_yaml(reply), "test.yaml");
  const Eigen::Vector3d velocity_mps(0.0, 3.0, 0.0);
  const std::vector<Eigen::Vector3d> transponders = {Eigen::Vector3d(20.0, 45.0, -50.0),
                                                     Eigen::Vector3d(-30.0, -25.0, -40.0)};
  const double rate_hz = 96000.0, duration_s = 1.1;
  const int pings = 4;
  const auto frames = static_cast<std::int64_t>(duration_s * rate_hz);
  std::vector<double> acc(static_cast<std::size_t>(frames) * 4, 0.0);
  struct Truth {
    double range_m;
    Eigen::Vector3d u;
  };
  std::vector<Truth> truth;
  for (int p = 0; p < pings; ++p) {
    const double t_tx = *config.pings.time_of_ping_s(static_cast<std::size_t>(p));
    for (std::size_t k = 0; k < 2; ++k) {
      const auto& tr = config.transponders[k];
      const Eigen::Vector3d s = transponders[k];
      const double t_emit = t_tx + (s - velocity_mps * t_tx).norm() / kC_mps + tr.turnaround_s;
      const double t_rx = solve_arrival_s(s, Eigen::Vector3d::Zero(), velocity_mps, t_emit);
      const Eigen::Vector3d p_array = s - velocity_mps * t_rx;
      truth.push_back({750.0 * (t_rx - t_tx - tr.turnaround_s), p_array.normalized()});
      for (int ch = 0; ch < 4; ++ch) {
        const Eigen::Vector3d x0 = config.elements_array_m.col(ch);
        const double t_first = solve_arrival_s(s, x0, velocity_mps, t_emit);
        const auto first = usbl::core::first_sample_at_or_after(t_first, rate_hz);
        const auto last = std::min(frames, first + static_cast<std::int64_t>((tr.reply.duration_s + 0.0005) * rate_hz));
        for (std::int64_t n = first; n < last; ++n) {
          const double t = usbl::core::samples_to_seconds(static_cast<double>(n), rate_hz);
          const double tau = t - t_emit - (s - x0 - velocity_mps * t).norm() / kC_mps;
          acc[static_cast<std::size_t>(n) * 4 + static_cast<std::size_t>(ch)] +=
              0.2 * usbl::dsp::reply_real(tr.reply, tau);
        }
      }
    }
  }
  std::vector<float> samples(acc.begin(), acc.end());
  const Navigation nav({NavRecord{0.0, Eigen::Vector3d::Zero(), 0.0, 0.0, 0.0},
                        NavRecord{duration_s, velocity_mps * duration_s, 0.0, 0.0, 0.0}});
  auto run = [&](bool correct) {
    config.processing.motion_correction = correct;
    PingProcessor processor(config, rate_hz, 4, frames);
    processor.push(samples);
    return processor.finish(&nav);
  };
  const auto raw = run(false), corrected = run(true);
  ASSERT_GE(corrected.size(), truth.size());
  double worst_raw_range = 0.0;
  for (std::size_t j = 0; j < truth.size(); ++j) {
    ASSERT_EQ(corrected[j].status, FixStatus::ok) << GetParam().name << " fix " << j;
    const auto& t = truth[j];
    worst_raw_range = std::max(worst_raw_range, std::abs(*raw[j].slant_range_m - t.range_m));
    // As for the chirp: range left with float rounding, the interpolation bias and the
    // range-rate fit (0.2 mm), cosines with 0.14 % of v/c and the sub-sample terms (5e-6
    // at 2.5 m/s; 3 m/s and a code's or a template's flatter peak: 1e-5).
    EXPECT_NEAR(*corrected[j].slant_range_m, t.range_m, 2e-4) << GetParam().name << " fix " << j;
    EXPECT_NEAR(*corrected[j].cos_x, t.u.x(), 1e-5) << GetParam().name << " fix " << j;
    EXPECT_NEAR(*corrected[j].cos_y, t.u.y(), 1e-5) << GetParam().name << " fix " << j;
  }
  // Without the correction the coupling leaves centimetres: the case can fail.
  EXPECT_GT(worst_raw_range, 5e-3) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(
    NewReplyTypes, MovingArray,
    ::testing::Values(Case{"hfm", "{type: hfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}"},
                      Case{"bpsk", "{type: bpsk, f_hz: 22000, chip_rate_hz: 2000, mseq_degree: 4}"},
                      Case{"bpsk_chips",
                           "{type: bpsk, f_hz: 22000, chip_rate_hz: 2000, chips: [1, 1, 1, 1, 1, -1, -1, 1, 1, -1, 1, "
                           "-1, 1]}"},
                      Case{"file", ""}),
    [](const ::testing::TestParamInfo<Case>& param_info) { return param_info.param.name; });

}  // namespace
