#include <usbl/dsp/detection.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace {

TEST(Detection, MedianNoiseFloorOfComplexGaussianNoise) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double power = 3.0;  // E|y|^2
  std::vector<float> powers(100000);
  for (auto& p : powers) {
    const std::complex<double> y(normal(rng), normal(rng));
    p = static_cast<float>(power * std::norm(y) / 2.0);
  }
  // A strong reply on 2 % of the samples must not move the estimate much.
  for (std::size_t k = 0; k < 2000; ++k) powers[k] = 1e4f;
  const double estimate = usbl::dsp::noise_power_from_median(powers);
  // Sample median of an exponential: relative std 1/(ln2 sqrt(N)) = 0.46 %; the 2 % outliers
  // shift the median quantile by 1 % -> +2 % in power. 4 % covers both with margin.
  EXPECT_NEAR(estimate / power, 1.0, 0.04);
}

TEST(Detection, MedianNoiseFloorIsTheMiddleElementOfTheSortedPowers) {
  // The median is the element std::nth_element puts at size/2, whatever the selection
  // method: sizes on both sides of the histogram path, ties, zeros and negative values.
  std::mt19937_64 rng(7);
  std::exponential_distribution<float> exponential(1.0f);
  for (const std::size_t n : {1U, 2U, 3U, 1000U, 1023U, 1024U, 1025U, 1122U, 4800U, 16384U, 100001U}) {
    for (int variant = 0; variant < 3; ++variant) {
      std::vector<float> powers(n);
      for (auto& p : powers) p = exponential(rng);
      if (variant == 1) {
        for (std::size_t k = 0; k < n; k += 3) powers[k] = 0.5f;  // many ties at one value
      } else if (variant == 2) {
        for (std::size_t k = 0; k < n; k += 2) powers[k] = -powers[k];  // negative half
        if (n > 4) powers[1] = 0.0f;
      }
      std::vector<float> sorted = powers;
      std::sort(sorted.begin(), sorted.end());
      const double expected = static_cast<double>(sorted[n / 2]) / std::numbers::ln2;
      EXPECT_EQ(usbl::dsp::noise_power_from_median(powers), expected) << "n " << n << ", variant " << variant;
    }
  }
}

TEST(Detection, ParabolicOffsetIsExactForAParabola) {
  for (const double true_offset : {-0.4, -0.1, 0.0, 0.2, 0.45}) {
    auto f = [&](double x) { return 10.0 - 2.0 * (x - true_offset) * (x - true_offset); };
    const auto offset = usbl::dsp::parabolic_peak_offset(f(-1.0), f(0.0), f(1.0));
    ASSERT_TRUE(offset.has_value());
    EXPECT_NEAR(*offset, true_offset, 1e-12);
  }
  EXPECT_FALSE(usbl::dsp::parabolic_peak_offset(1.0, 0.5, 2.0).has_value()) << "not a local maximum";
}

TEST(Detection, PeakPhaseAndSnr) {
  std::vector<std::complex<float>> y(50, {0.1f, 0.0f});
  y[31] = {0.0f, 5.0f};
  EXPECT_EQ(usbl::dsp::find_peak(y, 0, y.size()).value(), 31u);
  EXPECT_EQ(usbl::dsp::find_peak(y, 0, 20).value(), 0u) << "search is limited to the window";
  EXPECT_FALSE(usbl::dsp::find_peak(y, 60, 70).has_value());
  // arg = pi/2 at lag 0: phi = pi/2.
  EXPECT_NEAR(usbl::dsp::carrier_phase_rad({0.0, 5.0}, 0, 1000.0, 8000.0), std::numbers::pi / 2, 1e-12);
  // lag 1 at f0/rate = 1/8 cycle: phi = pi/2 - pi/4.
  EXPECT_NEAR(usbl::dsp::carrier_phase_rad({0.0, 5.0}, 1, 1000.0, 8000.0), std::numbers::pi / 4, 1e-12);
  // Hours of samples: the cycle count is reduced before forming the phase.
  const std::int64_t lag = 96000LL * 3600 * 5 + 1;
  EXPECT_NEAR(usbl::dsp::carrier_phase_rad({1.0, 0.0}, lag, 1000.0, 8000.0), -std::numbers::pi / 4, 1e-6);
  EXPECT_NEAR(usbl::dsp::snr_db(101.0, 1.0), 20.0, 1e-12) << "(peak - noise)/noise";
  EXPECT_DOUBLE_EQ(usbl::dsp::snr_db(0.5, 1.0), -30.0) << "floor when nothing is above the noise";
  EXPECT_NEAR(usbl::dsp::threshold_power(2.0, 10.0), 20.0, 1e-12);
}

TEST(Detection, PhaseSlopeOfAShiftedCarrierAndThePhaseAtTheSubSamplePeak) {
  // A reply received at f_eff = f0 + 40 Hz (a Doppler factor of 1.0029 at 14 kHz) leaves the
  // baseband output turning by 2 pi 40 / rate per lag. carrier_phase_rad read at the peak
  // sample is then off by slope x (peak offset); slope x offset puts it back.
  const double f0_hz = 14000.0, rate_hz = 48000.0, shift_hz = 40.0, peak_offset = 0.37;
  const double slope_true = 2.0 * std::numbers::pi * shift_hz / rate_hz;
  // Output phase at lag m (peak at lag 100 + offset, carrier phase 0.8 rad there).
  auto output = [&](std::int64_t m) {
    const double t_rel = static_cast<double>(m) - (100.0 + peak_offset);
    return std::polar(1.0, 0.8 + 2.0 * std::numbers::pi * (f0_hz + shift_hz) * t_rel / rate_hz +
                               2.0 * std::numbers::pi * f0_hz * (100.0 + peak_offset) / rate_hz);
  };
  const double slope = usbl::dsp::carrier_phase_slope_rad(output(99), output(101), f0_hz, rate_hz);
  EXPECT_NEAR(slope, slope_true, 1e-12) << "2 pi (f_eff - f0) / rate per sample";
  const double at_sample = usbl::dsp::carrier_phase_rad(output(100), 100, f0_hz, rate_hz);
  const double at_peak = at_sample + slope * peak_offset;
  // phi = -2 pi f0 t at the true peak t = (100 + offset) / rate, plus the 0.8 rad start phase.
  const double expected = std::remainder(0.8, 2.0 * std::numbers::pi);
  EXPECT_GT(std::abs(std::remainder(at_sample - expected, 2.0 * std::numbers::pi)), 1e-3)
      << "read at the peak sample, the phase misses by slope x offset = 1.9e-3 rad";
  EXPECT_NEAR(std::remainder(at_peak - expected, 2.0 * std::numbers::pi), 0.0, 1e-12);
  EXPECT_NEAR(usbl::dsp::carrier_phase_slope_rad(output(99), output(101), f0_hz + shift_hz, rate_hz), 0.0, 1e-12)
      << "no slope when f0 is the received centre frequency";
}

}  // namespace

// The detection statistic must not depend on the CPU's vector width: each lag's channels are
// added in channel order in double, as the plain loop below does, for the cross's four
// channels and for other counts, over lengths that are not multiples of any vector width.
TEST(Detection, ChannelPowerSumsAreThePlainLoopsDoubles) {
  std::mt19937 rng(7);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (const std::size_t channels : {1u, 3u, 4u, 8u}) {
    for (const std::size_t count : {1u, 7u, 256u, 259u}) {
      std::vector<std::vector<std::complex<float>>> y(channels, std::vector<std::complex<float>>(count));
      for (auto& row : y) {
        for (auto& v : row) v = {normal(rng) * 1e3f, normal(rng) * 1e-3f};
      }
      std::vector<const std::complex<float>*> rows;
      for (const auto& row : y) rows.push_back(row.data());
      std::vector<double> got(count, -1.0);
      usbl::dsp::sum_channel_powers(rows, count, got.data());
      for (std::size_t i = 0; i < count; ++i) {
        double want = 0.0;
        for (std::size_t ch = 0; ch < channels; ++ch) want += std::norm(y[ch][i]);
        ASSERT_EQ(got[i], want) << channels << " channels, " << count << " lags, lag " << i;
      }
    }
  }
}
