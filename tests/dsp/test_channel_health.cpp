// ChannelHealthMonitor: each fault is found where it was put, on its channel only, and
// clean noise gives none (so a test of a fault cannot pass by flagging everything).
#include <usbl/dsp/channel_health.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

using usbl::dsp::ChannelFault;
using usbl::dsp::ChannelHealthMonitor;
using usbl::dsp::ChannelHealthSettings;

namespace {

constexpr int kChannels = 4;

// Interleaved Gaussian noise, sigma 0.01 full scale, quantised to 16 bits as a PCM file is.
std::vector<float> noise(std::int64_t frames, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 0.01);
  std::vector<float> x(static_cast<std::size_t>(frames) * kChannels);
  for (auto& v : x) v = static_cast<float>(std::round(normal(rng) * 32768.0) / 32768.0);
  return x;
}

float& at(std::vector<float>& x, std::int64_t frame, int channel) {
  return x[static_cast<std::size_t>(frame) * kChannels + static_cast<std::size_t>(channel)];
}

// Feeds in uneven blocks so faults straddle push() boundaries.
ChannelHealthMonitor run(const std::vector<float>& x, ChannelHealthSettings settings = {}) {
  ChannelHealthMonitor monitor(kChannels, settings);
  std::size_t offset = 0, block = 999;
  while (offset < x.size()) {
    const std::size_t take = std::min(block * kChannels, x.size() - offset);
    monitor.push(std::span<const float>(x.data() + offset, take));
    offset += take;
    block = block == 999 ? 4097 : 999;
  }
  monitor.finish();
  return monitor;
}

TEST(ChannelHealth, CleanNoiseHasNoFault) {
  const auto monitor = run(noise(96000, 1));
  EXPECT_TRUE(monitor.faults().empty()) << "sigma 0.01 PCM16 noise: runs of 16 equal values have probability ~1e-30, "
                                           "its window mean ~2e-4 << 0.01, and every channel has the same rms";
  EXPECT_EQ(monitor.frames_seen(), 96000);
}

TEST(ChannelHealth, ZeroRunIsADropoutOnItsChannelOnly) {
  auto x = noise(20000, 2);
  for (std::int64_t n = 5000; n < 5100; ++n) at(x, n, 2) = 0.0f;
  const auto monitor = run(x);
  ASSERT_EQ(monitor.faults().size(), 1u);
  const auto& f = monitor.faults().front();
  EXPECT_EQ(f.fault, ChannelFault::dropout);
  EXPECT_EQ(f.channel, 2);
  // A noise sample is exactly zero with probability ~1/(0.01*32768*sqrt(2 pi)) = 1/820, so
  // the run may grow by a sample at either end, rarely more.
  EXPECT_NEAR(static_cast<double>(f.first), 5000.0, 2.0);
  EXPECT_NEAR(static_cast<double>(f.last), 5099.0, 2.0);
  EXPECT_EQ(monitor.faults_in(5050, 5050, 2).size(), 1u);
  EXPECT_TRUE(monitor.faults_in(5050, 5050, 1).empty()) << "other channels are healthy";
  EXPECT_TRUE(monitor.faults_in(0, 4990).empty()) << "nothing before the dropout";
  EXPECT_TRUE(monitor.faults_in(5110, 19999).empty()) << "nothing after it";
}

TEST(ChannelHealth, ShortZeroRunIsNotADropout) {
  auto x = noise(20000, 3);
  for (std::int64_t n = 7000; n < 7010; ++n) at(x, n, 0) = 0.0f;  // 10 < 16 samples
  EXPECT_TRUE(run(x).faults().empty());
}

TEST(ChannelHealth, RepeatedValueIsStuck) {
  auto x = noise(20000, 4);
  for (std::int64_t n = 3000; n < 3500; ++n) at(x, n, 1) = 0.004f;  // small: no DC or dead window
  const auto monitor = run(x);
  const auto found = monitor.faults_in(3000, 3499, 1);
  ASSERT_FALSE(found.empty());
  EXPECT_EQ(found.front().fault, ChannelFault::stuck);
  for (const auto& f : monitor.faults()) EXPECT_EQ(f.channel, 1) << "fault on a healthy channel";
}

TEST(ChannelHealth, DcLevelIsReportedPerWindowAndMerged) {
  auto x = noise(20480, 5);
  // Channel 3 offset by +0.05 over windows 4..6 (2048 samples each).
  for (std::int64_t n = 4 * 2048; n < 7 * 2048; ++n) at(x, n, 3) += 0.05f;
  const auto monitor = run(x);
  ASSERT_EQ(monitor.faults().size(), 1u) << "three adjacent windows merge into one span";
  const auto& f = monitor.faults().front();
  EXPECT_EQ(f.fault, ChannelFault::dc_offset);
  EXPECT_EQ(f.channel, 3);
  EXPECT_EQ(f.first, 4 * 2048);
  EXPECT_EQ(f.last, 7 * 2048 - 1);
}

TEST(ChannelHealth, QuietChannelIsDead) {
  auto x = noise(20480, 6);
  // Channel 0 at 1/100 of the others' noise (-40 dB), not zero and not constant.
  for (std::int64_t n = 0; n < 20480; ++n) at(x, n, 0) *= 0.01f;
  const auto monitor = run(x);
  bool dead = false;
  for (const auto& f : monitor.faults()) {
    EXPECT_EQ(f.channel, 0);
    if (f.fault == ChannelFault::dead) {
      dead = true;
      EXPECT_EQ(f.first, 0);
      EXPECT_EQ(f.last, 20479) << "every window, merged";
    }
  }
  EXPECT_TRUE(dead);
}

TEST(ChannelHealth, ChannelSixDbDownIsNotDead) {
  auto x = noise(20480, 7);
  for (std::int64_t n = 0; n < 20480; ++n) at(x, n, 0) *= 0.5f;  // a weak element, -6 dB, not dead
  EXPECT_TRUE(run(x).faults().empty());
}

TEST(ChannelHealth, DigitalSilenceEverywhereIsADropoutNotDead) {
  // Noise-free simulations: all channels silent. Nothing to compare with, so not dead.
  const std::vector<float> x(4096 * kChannels, 0.0f);
  const auto monitor = run(x);
  ASSERT_EQ(monitor.faults().size(), 4u);
  for (const auto& f : monitor.faults()) EXPECT_EQ(f.fault, ChannelFault::dropout);
}

// Runs just under, at and over the threshold, at window and push boundaries, on 4 and 8
// channels (the frame-major paths) and 3 (the general one): fed in large blocks (the
// pre-tested path) and one frame at a time (sample by sample throughout), the monitor must
// find the same faults at the same samples.
// Shortest runs of 16 (the default), 7 (odd: the test stride S / 2 rounds down) and 2
// (stride 1), so runs start at every alignment to the stride.
TEST(ChannelHealth, BlockPathFindsWhatTheSampleLoopFinds) {
  for (const auto& [channels, shortest_run] :
       {std::pair{3, 16}, std::pair{4, 16}, std::pair{8, 16}, std::pair{4, 7}, std::pair{8, 7}, std::pair{4, 2}}) {
    ChannelHealthSettings settings;
    settings.min_stuck_run_samples = shortest_run;
    settings.min_zero_run_samples = std::max(shortest_run, 5);
    std::mt19937_64 rng(static_cast<unsigned>(channels));
    std::normal_distribution<double> normal(0.0, 0.002);  // ~65 LSB: adjacent equal samples are common
    const std::int64_t frames = 5 * 2048 + 300;
    std::vector<float> x(static_cast<std::size_t>(frames * channels));
    for (auto& v : x) v = static_cast<float>(std::round(normal(rng) * 32768.0) / 32768.0);
    auto sample = [&](std::int64_t frame, int ch) -> float& {
      return x[static_cast<std::size_t>(frame * channels + ch)];
    };
    const std::int64_t lengths[] = {14, 15, 16, 17, 40};
    const std::int64_t starts[] = {100, 2040, 2047, 4090, 6000, 8180, 9000};
    int put = 0;
    for (const std::int64_t first : starts) {
      for (const std::int64_t length : lengths) {
        const int ch = put % channels;
        const float value = (put % 2 == 0) ? 0.0f : 0.0042f;
        for (std::int64_t n = first + 60 * (put % 3); n < first + 60 * (put % 3) + length; ++n) sample(n, ch) = value;
        ++put;
      }
    }
    ChannelHealthMonitor blocks(channels, settings), single(channels, settings);
    std::size_t offset = 0, block = 5000;
    while (offset < x.size()) {
      const std::size_t take = std::min(block * static_cast<std::size_t>(channels), x.size() - offset);
      blocks.push(std::span<const float>(x.data() + offset, take));
      offset += take;
      block = block == 5000 ? 1234 : 5000;
    }
    for (std::size_t f = 0; f < x.size(); f += static_cast<std::size_t>(channels)) {
      single.push(std::span<const float>(x.data() + f, static_cast<std::size_t>(channels)));
    }
    blocks.finish();
    single.finish();
    // The order faults are closed in follows the feeding (channel by channel within a block),
    // so the two lists are compared sorted.
    auto sorted = [](std::vector<usbl::dsp::FaultSpan> v) {
      std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
        return std::tie(a.channel, a.first, a.last, a.fault) < std::tie(b.channel, b.first, b.last, b.fault);
      });
      return v;
    };
    const auto from_blocks = sorted(blocks.faults()), from_single = sorted(single.faults());
    ASSERT_EQ(from_blocks.size(), from_single.size()) << channels << " channels, shortest run " << shortest_run;
    EXPECT_GE(from_single.size(), 10u) << "most of the 21 runs of >= 16 samples must be found (a few overlap)";
    for (std::size_t i = 0; i < from_single.size(); ++i) {
      const auto& a = from_blocks[i];
      const auto& b = from_single[i];
      EXPECT_EQ(a.fault, b.fault) << channels << " channels, shortest run " << shortest_run << ", fault " << i;
      EXPECT_EQ(a.channel, b.channel) << channels << " channels, shortest run " << shortest_run << ", fault " << i;
      EXPECT_EQ(a.first, b.first) << channels << " channels, shortest run " << shortest_run << ", fault " << i;
      EXPECT_EQ(a.last, b.last) << channels << " channels, shortest run " << shortest_run << ", fault " << i;
    }
  }
}

// With samples_are_16_bit_codes the window sums are split into partial sums; for 16-bit
// codes every sum is exact, so the mean is the exact one to the last bit on both paths.
// A DC threshold set at exactly one window's mean (computed from the integer codes) is not
// exceeded, one ulp below it is: an off-by-one frame or a lost tail (segments of 999 and
// 4097 frames are not multiples of the four partial sums) would move the mean by far more.
TEST(ChannelHealth, SixteenBitCodePathGivesTheExactWindowMean) {
  auto x = noise(8 * 2048, 11);
  for (std::int64_t n = 3 * 2048; n < 4 * 2048; ++n) at(x, n, 2) += 1638.0f / 32768.0f;  // +0.05 FS
  std::int64_t codes = 0;
  for (std::int64_t n = 3 * 2048; n < 4 * 2048; ++n) codes += std::lround(at(x, n, 2) * 32768.0f);
  const double mean = static_cast<double>(codes) / 32768.0 / 2048.0;  // exact: powers of two
  ASSERT_GT(mean, 0.04) << "the offset window's mean must stand far above the others' (~1e-4)";
  for (const bool codes_flag : {false, true}) {
    ChannelHealthSettings at_mean;
    at_mean.samples_are_16_bit_codes = codes_flag;
    at_mean.dc_limit = mean;
    EXPECT_TRUE(run(x, at_mean).faults().empty()) << "limit = the mean is not exceeded, flag " << codes_flag;
    ChannelHealthSettings below = at_mean;
    below.dc_limit = std::nextafter(mean, 0.0);
    const auto monitor = run(x, below);
    ASSERT_EQ(monitor.faults().size(), 1u) << "one ulp below the mean is exceeded, flag " << codes_flag;
    EXPECT_EQ(monitor.faults().front().channel, 2);
    EXPECT_EQ(monitor.faults().front().first, 3 * 2048);
    EXPECT_EQ(monitor.faults().front().last, 4 * 2048 - 1);
  }
}

TEST(ChannelHealth, BadSettingsThrowWithTheValue) {
  ChannelHealthSettings s;
  s.window_samples = 4;
  try {
    ChannelHealthMonitor m(4, s);
    FAIL() << "window of 4 samples accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("got 4"), std::string::npos) << e.what();
  }
  s = {};
  s.dead_ratio = 1.5;
  EXPECT_THROW(ChannelHealthMonitor(4, s), std::invalid_argument);
  s = {};
  s.dc_limit = -1.0;
  EXPECT_THROW(ChannelHealthMonitor(4, s), std::invalid_argument);
  EXPECT_THROW(ChannelHealthMonitor(0), std::invalid_argument);
  ChannelHealthMonitor m(4);
  const std::vector<float> three(3, 0.0f);
  EXPECT_THROW(m.push(three), std::invalid_argument) << "not a whole frame";
}

}  // namespace
