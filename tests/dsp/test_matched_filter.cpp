#include <usbl/core/units.hpp>
#include <usbl/dsp/detection.hpp>
#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/replica.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using usbl::dsp::MatchedFilterBank;
using usbl::dsp::ReplySpec;
using usbl::dsp::ReplyType;
using cf = std::complex<float>;

std::string golden_dir() {
  return std::string(USBL_SOURCE_DIR) + "/tests/dsp/golden/";
}

std::vector<std::vector<double>> read_columns(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open golden file " << path;
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<double> row;
    double v = 0.0;
    while (fields >> v) row.push_back(v);
    if (!row.empty()) rows.push_back(row);
  }
  return rows;
}

ReplySpec lfm(double f0, double f1, double duration_s, double taper) {
  ReplySpec s;
  s.type = ReplyType::lfm;
  s.f_start_hz = f0;
  s.f_end_hz = f1;
  s.duration_s = duration_s;
  s.taper_fraction = taper;
  return s;
}

ReplySpec cw(double f, double duration_s, double taper) {
  ReplySpec s;
  s.type = ReplyType::cw;
  s.f_hz = f;
  s.duration_s = duration_s;
  s.taper_fraction = taper;
  return s;
}

// Runs the bank over a whole signal the way a stream would: consecutive fft_size frames
// advancing by hop, zero padded at the end. Returns lags 0 .. size - L_max for each replica.
std::vector<std::vector<cf>> correlate_all(MatchedFilterBank& bank, const std::vector<float>& x) {
  const std::size_t n = bank.fft_size(), hop = bank.hop_samples();
  const std::size_t lags = x.size() - bank.max_replica_length_samples() + 1;
  std::vector<std::vector<cf>> out(bank.replica_count(), std::vector<cf>(lags + hop));
  std::vector<float> frame(n);
  for (std::size_t start = 0; start < lags; start += hop) {
    for (std::size_t k = 0; k < n; ++k) frame[k] = start + k < x.size() ? x[start + k] : 0.0f;
    std::vector<std::span<cf>> spans;
    for (auto& o : out) spans.emplace_back(o.data() + start, hop);
    bank.process(frame, spans);
  }
  for (auto& o : out) o.resize(lags);
  return out;
}

TEST(MatchedFilter, ReplicaMatchesNumpyGolden) {
  const auto golden = read_columns(golden_dir() + "mf_replica.txt");
  const auto replica = usbl::dsp::make_replica(lfm(8000.0, 12000.0, 0.004, 0.2), 48000.0);
  ASSERT_EQ(replica.size(), golden.size());
  for (std::size_t k = 0; k < replica.size(); ++k) {
    // Both are the same float32 rounding of the same double waveform: within 1 ulp of 1.0.
    EXPECT_NEAR(replica[k].real(), golden[k][0], 1.2e-7) << "sample " << k;
    EXPECT_NEAR(replica[k].imag(), golden[k][1], 1.2e-7) << "sample " << k;
  }
}

TEST(MatchedFilter, OverlapSaveMatchesNumpyDirectCorrelation) {
  const auto replica_rows = read_columns(golden_dir() + "mf_replica.txt");
  const auto input_rows = read_columns(golden_dir() + "mf_input.txt");
  const auto output_rows = read_columns(golden_dir() + "mf_output.txt");
  std::vector<cf> replica;
  for (const auto& r : replica_rows) replica.emplace_back(static_cast<float>(r[0]), static_cast<float>(r[1]));
  std::vector<float> x;
  for (const auto& r : input_rows) x.push_back(static_cast<float>(r[0]));
  // fft 512, replica 192 -> hop 321: the 1309 lags span 5 overlap-save steps.
  MatchedFilterBank bank({replica}, 512);
  ASSERT_EQ(bank.hop_samples(), 321u);
  const auto y = correlate_all(bank, x);
  ASSERT_EQ(y[0].size(), output_rows.size());
  double peak = 0.0;
  for (const auto& r : output_rows) peak = std::max(peak, std::hypot(r[0], r[1]));
  double worst = 0.0;
  for (std::size_t m = 0; m < y[0].size(); ++m) {
    worst = std::max(
        worst, std::abs(std::complex<double>(y[0][m]) - std::complex<double>(output_rows[m][0], output_rows[m][1])));
  }
  // float32 FFT of size 512: rounding ~ eps * log2(N) * (signal norm products) ~ 1e-6 of the
  // peak; 1e-5 leaves room without hiding an indexing error (which costs O(peak)).
  EXPECT_LT(worst, 1e-5 * peak) << "worst deviation " << worst << " vs peak " << peak;
}

struct DelayCase {
  ReplySpec spec;
  double sample_rate_hz;
};

class FractionalDelay : public ::testing::TestWithParam<DelayCase> {};

TEST_P(FractionalDelay, PeakPositionAndCarrierPhaseAreExact) {
  const auto [spec, rate_hz] = GetParam();
  MatchedFilterBank bank({spec}, rate_hz,
                         MatchedFilterBank::suggested_fft_size(usbl::dsp::replica_length_samples(spec, rate_hz)));
  const double f0_hz = spec.centre_frequency_hz();
  double worst_offset = 0.0, worst_phase = 0.0;
  for (const double fraction : {0.0, 0.13, 0.25, 0.5, 0.77, 0.99}) {
    const double delay_s = usbl::core::samples_to_seconds(2000.0 + fraction, rate_hz);
    std::vector<float> x(6000);
    for (std::size_t n = 0; n < x.size(); ++n) {
      // The reply evaluated at the delayed continuous time: an exact fractional delay.
      const double t_s = usbl::core::samples_to_seconds(static_cast<double>(n), rate_hz);
      x[n] = static_cast<float>(0.5 * usbl::dsp::reply_real(spec, t_s - delay_s));
    }
    const auto y = correlate_all(bank, x)[0];
    const auto peak = usbl::dsp::find_peak(y, 0, y.size());
    ASSERT_TRUE(peak.has_value());
    const auto m = *peak;
    const auto offset = usbl::dsp::parabolic_peak_offset(std::abs(y[m - 1]), std::abs(y[m]), std::abs(y[m + 1]));
    ASSERT_TRUE(offset.has_value());
    const double estimate_samples = static_cast<double>(m) + *offset;
    worst_offset = std::max(worst_offset, std::abs(estimate_samples - (2000.0 + fraction)));
    const double phase =
        usbl::dsp::carrier_phase_rad(std::complex<double>(y[m]), static_cast<std::int64_t>(m), f0_hz, rate_hz);
    const double expected = -2.0 * std::numbers::pi * f0_hz * delay_s;
    worst_phase = std::max(worst_phase, std::abs(std::remainder(phase - expected, 2.0 * std::numbers::pi)));
  }
  // Envelope main lobe spans >= 16 samples here, so the parabola's bias is < 0.01 sample.
  EXPECT_LT(worst_offset, 0.01) << "sub-sample arrival error in samples";
  // Noise-free: phase limited by float32 output rounding (~1e-6 rad) and the real-input
  // image term (reply x its mirror, > 2 f_low apart): 2e-3 rad is 0.01 % of a cycle.
  EXPECT_LT(worst_phase, 2e-3) << "carrier phase -2 pi f0 t at the peak lag, rad";
}

INSTANTIATE_TEST_SUITE_P(BothReplyTypesSeveralRates, FractionalDelay,
                         ::testing::Values(DelayCase{lfm(20000.0, 24000.0, 0.004, 0.2), 64000.0},
                                           DelayCase{lfm(20000.0, 24000.0, 0.004, 0.2), 96000.0},
                                           DelayCase{lfm(24000.0, 20000.0, 0.006, 0.3), 192000.0},
                                           DelayCase{cw(28000.0, 0.004, 0.2), 96000.0},
                                           DelayCase{cw(28000.0, 0.002, 0.5), 64000.0}));

TEST(MatchedFilter, OtherTransponderBandIsRejected) {
  const double rate_hz = 96000.0;
  const auto t1 = lfm(20000.0, 24000.0, 0.004, 0.2);
  const auto t2 = cw(28000.0, 0.004, 0.2);
  MatchedFilterBank bank({t1, t2}, rate_hz, 4096);
  std::vector<float> x(5000);
  for (std::size_t n = 0; n < x.size(); ++n) {
    x[n] = static_cast<float>(0.5 * usbl::dsp::reply_real(t2, (static_cast<double>(n) - 1000.3) / rate_hz));
  }
  const auto y = correlate_all(bank, x);
  double own = 0.0, other = 0.0;
  for (std::size_t m = 0; m < y[0].size(); ++m) {
    other = std::max(other, static_cast<double>(std::norm(y[0][m])));
    own = std::max(own, static_cast<double>(std::norm(y[1][m])));
  }
  // 4 kHz from the tone, the Tukey tone's spectrum is > 40 dB down; leakage must stay far
  // below any detection threshold (>= 10 dB above noise) at realistic SNRs (<= 50 dB).
  EXPECT_LT(10.0 * std::log10(other / own), -40.0) << "T2's reply seen through T1's filter, dB re own";
}

TEST(MatchedFilter, BadConfigurationIsRejected) {
  const auto spec = lfm(20000.0, 24000.0, 0.004, 0.2);
  EXPECT_THROW(MatchedFilterBank({spec}, 96000.0, 1000), std::invalid_argument) << "not a power of two";
  EXPECT_THROW(MatchedFilterBank({spec}, 96000.0, 512), std::invalid_argument) << "shorter than 2 x 384";
  EXPECT_THROW(MatchedFilterBank(std::vector<ReplySpec>{}, 96000.0, 4096), std::invalid_argument);
  try {
    MatchedFilterBank bank({spec}, 48000.0, 4096);
    FAIL() << "24 kHz band edge at 48 kHz sampling must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Nyquist"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("24000"), std::string::npos) << e.what();
  }
  MatchedFilterBank bank({spec}, 96000.0, 1024);
  std::vector<float> wrong(100);
  std::vector<cf> out(bank.hop_samples());
  std::vector<std::span<cf>> spans{out};
  EXPECT_THROW(bank.process(wrong, spans), std::invalid_argument);
}

// Baseband mode over a whole signal (same framing as correlate_all): per replica the
// decimated samples z(j) of lags j D, 0 <= j D <= size - L_max.
std::vector<std::vector<cf>> baseband_all(MatchedFilterBank& bank, const std::vector<float>& x) {
  const std::size_t n = bank.fft_size(), hop = bank.hop_samples();
  const std::size_t lags = x.size() - bank.max_replica_length_samples() + 1;
  std::vector<std::vector<cf>> out(bank.replica_count());
  for (std::size_t r = 0; r < out.size(); ++r) out[r].resize(lags / bank.decimation(r) + hop);
  std::vector<float> frame(n);
  for (std::size_t start = 0; start < lags; start += hop) {
    for (std::size_t k = 0; k < n; ++k) frame[k] = start + k < x.size() ? x[start + k] : 0.0f;
    std::vector<std::span<cf>> spans;
    for (std::size_t r = 0; r < out.size(); ++r) {
      spans.emplace_back(out[r].data() + start / bank.decimation(r), bank.output_samples(r));
    }
    bank.process(frame, spans, static_cast<std::int64_t>(start));
  }
  for (std::size_t r = 0; r < out.size(); ++r) out[r].resize((lags - 1) / bank.decimation(r) + 1);
  return out;
}

struct BasebandCase {
  ReplySpec spec;
  double rate_hz;
  std::size_t fft_size;
};

// Largest |difference| and rms of the differences between the baseband path (grid samples
// restored to the carrier, and interpolated full-rate lags in [from, to]) and the full-rate
// path, plus the full-rate output's peak and rms.
struct Comparison {
  double grid_max = 0.0, grid_rms = 0.0, interp_max = 0.0, peak = 0.0, rms = 0.0;
};

Comparison compare_paths(MatchedFilterBank& full, MatchedFilterBank& base, const std::vector<float>& x,
                         std::int64_t from, std::int64_t to) {
  const auto y = correlate_all(full, x)[0];
  const auto z = baseband_all(base, x)[0];
  const auto d = static_cast<std::int64_t>(base.decimation(0));
  const auto n = static_cast<std::int64_t>(base.fft_size());
  Comparison c;
  for (const auto& v : y) {
    c.peak = std::max(c.peak, static_cast<double>(std::abs(v)));
    c.rms += std::norm(std::complex<double>(v)) / static_cast<double>(y.size());
  }
  c.rms = std::sqrt(c.rms);
  for (std::size_t j = 0; j < z.size(); ++j) {
    const auto m = static_cast<std::int64_t>(j) * d;
    const double angle =
        2.0 * std::numbers::pi * static_cast<double>((base.centre_bin(0) * (m % n)) % n) / static_cast<double>(n);
    const double e = std::abs(std::complex<double>(z[j]) * std::polar(1.0, angle) -
                              std::complex<double>(y[static_cast<std::size_t>(m)]));
    c.grid_max = std::max(c.grid_max, e);
    c.grid_rms += e * e / static_cast<double>(z.size());
  }
  c.grid_rms = std::sqrt(c.grid_rms);
  for (std::int64_t m = from; m <= to; ++m) {
    const std::complex<double> v(base.interpolate(0, z, 0, m));
    c.interp_max = std::max(c.interp_max, std::abs(v - std::complex<double>(y[static_cast<std::size_t>(m)])));
  }
  return c;
}

class Baseband : public ::testing::TestWithParam<BasebandCase> {};

// The decimated baseband output, and the full-rate values interpolated from it, against the
// full-rate path, over several blocks: a reply alone (accuracy at the peak) and noise alone
// (what the kept band drops).
TEST_P(Baseband, MatchesFullRateCorrelation) {
  const auto& [spec, rate_hz, fft_size] = GetParam();
  MatchedFilterBank full({spec}, rate_hz, fft_size);
  MatchedFilterBank base({spec}, rate_hz, fft_size, usbl::dsp::BasebandSettings{});
  const auto d = static_cast<std::int64_t>(base.decimation(0));
  EXPECT_EQ(base.hop_samples() % base.decimation(0), 0u) << "hop must keep the decimated grid aligned across blocks";
  std::vector<float> reply(6 * fft_size), noise(6 * fft_size);
  const double delay = 2.5 * static_cast<double>(fft_size) + 0.37;  // straddles block boundaries
  for (std::size_t k = 0; k < reply.size(); ++k) {
    reply[k] = static_cast<float>(usbl::dsp::reply_real(spec, (static_cast<double>(k) - delay) / rate_hz));
  }
  std::mt19937 rng(5);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (auto& v : noise) v = normal(rng);
  const auto centre = static_cast<std::int64_t>(delay);
  const auto signal = compare_paths(full, base, reply, centre - 3 * d - 40, centre + 40);
  // The reply's correlation loses the replica energy outside the W/2 kept bins (<= 1e-5 of E,
  // so <= 1e-5 of the peak) plus float rounding of the two transform chains (~1e-6); the
  // 16-tap Kaiser sinc (beta 10) adds a ripple and image leak near 1e-5. 1e-4 of the peak is
  // 0.1 mrad of carrier phase, 1/70 of the phase noise at 40 dB.
  EXPECT_LT(signal.grid_max / signal.peak, 1e-4)
      << "baseband grid samples against the full-rate lags, relative to the peak; D = " << d;
  EXPECT_LT(signal.interp_max / signal.peak, 1e-4) << "interpolated full-rate lags, relative to the peak; D = " << d;
  const auto only_noise = compare_paths(full, base, noise, centre - 3 * d - 40, centre + 40);
  // White noise through the filter: the kept band drops the same <= 1e-5 of the output noise
  // power, an rms difference <= 3e-3 of the output rms; 1e-2 leaves room for the rounding.
  EXPECT_LT(only_noise.grid_rms / only_noise.rms, 1e-2) << "noise the baseband path drops, rms re output rms";
  EXPECT_LT(only_noise.interp_max / only_noise.rms, 5e-2) << "interpolated noise lags, max re output rms";
}

INSTANTIATE_TEST_SUITE_P(ReplyTypesAndRates, Baseband,
                         ::testing::Values(BasebandCase{lfm(20000.0, 24000.0, 0.004, 0.2), 192000.0, 8192},
                                           BasebandCase{lfm(27000.0, 31000.0, 0.004, 0.2), 192000.0, 8192},
                                           BasebandCase{lfm(20000.0, 24000.0, 0.004, 0.2), 96000.0, 8192},
                                           BasebandCase{lfm(24000.0, 20000.0, 0.006, 0.3), 192000.0, 16384},
                                           BasebandCase{cw(28000.0, 0.004, 0.2), 96000.0, 8192}));

TEST(MatchedFilter, BasebandDecimatesANarrowBand) {
  // 4 kHz LFM at 192 kHz: the kept band is a few kHz, so D must be well above 1 (the point of
  // the mode) while W / 2 kept bins still cover the nominal band.
  const auto spec = lfm(20000.0, 24000.0, 0.004, 0.2);
  MatchedFilterBank bank({spec}, 192000.0, 8192, usbl::dsp::BasebandSettings{});
  const std::size_t d = bank.decimation(0);
  EXPECT_GE(d, 8u) << "decimation for a 4 kHz band at 192 kHz";
  const double bin_hz = 192000.0 / 8192.0;
  const double kept_hz = 0.5 * static_cast<double>(8192 / d) * bin_hz;
  EXPECT_GT(kept_hz, 4000.0) << "kept bandwidth must hold the 4 kHz sweep";
  const double centre_hz = static_cast<double>(bank.centre_bin(0)) * bin_hz;
  EXPECT_NEAR(centre_hz, 22000.0, 0.25 * kept_hz - 2000.0 + bin_hz) << "centre of the kept band, Hz";
  EXPECT_EQ(bank.output_samples(0) * d, bank.hop_samples());
}

TEST(MatchedFilter, CopyFiltersBitForBitLikeTheOriginal) {
  // Two transponders in baseband mode and one at full rate: the copy shares no buffer with the
  // original and gives the same floats, block after block (its plans are its own).
  const std::vector<ReplySpec> specs{lfm(20000.0, 24000.0, 0.004, 0.2), lfm(27000.0, 31000.0, 0.004, 0.2)};
  for (const bool baseband : {true, false}) {
    const std::optional<usbl::dsp::BasebandSettings> settings =
        baseband ? std::optional<usbl::dsp::BasebandSettings>{usbl::dsp::BasebandSettings{}} : std::nullopt;
    MatchedFilterBank original(specs, 192000.0, 8192, settings);
    MatchedFilterBank copy(original);
    ASSERT_EQ(copy.hop_samples(), original.hop_samples());
    std::vector<float> x(8192);
    std::vector<std::vector<cf>> out_a(2), out_b(2);
    for (std::size_t r = 0; r < 2; ++r) {
      ASSERT_EQ(copy.decimation(r), original.decimation(r));
      out_a[r].resize(original.output_samples(r));
      out_b[r].resize(copy.output_samples(r));
    }
    std::vector<std::span<cf>> spans_a{out_a[0], out_a[1]}, spans_b{out_b[0], out_b[1]};
    for (std::int64_t block = 0; block < 3; ++block) {
      for (std::size_t n = 0; n < x.size(); ++n) {
        x[n] = static_cast<float>(std::sin(0.7 * static_cast<double>(n) + static_cast<double>(block)) +
                                  0.3 * usbl::dsp::reply_real(specs[1], static_cast<double>(n) / 192000.0 - 0.01));
      }
      const auto first_lag = block * static_cast<std::int64_t>(original.hop_samples());
      original.process(x, spans_a, first_lag);
      copy.process(x, spans_b, first_lag);
      for (std::size_t r = 0; r < 2; ++r) {
        EXPECT_TRUE(out_a[r] == out_b[r])
            << (baseband ? "baseband" : "full rate") << ", replica " << r << ", block " << block;
      }
    }
  }
}

TEST(MatchedFilter, CarrierIsTheRotationOfTheReducedPhase) {
  // carrier() is exp(i 2 pi (k0 lag mod n) / n) rounded once to float, from the phase reduced
  // in integers: the same float for every lag of a residue, hours into a recording and before
  // its start, for both replicas of a two-transponder bank (and a copy of it).
  const std::vector<ReplySpec> specs{lfm(20000.0, 24000.0, 0.004, 0.2), lfm(27000.0, 31000.0, 0.004, 0.2)};
  const MatchedFilterBank bank(specs, 192000.0, 8192, usbl::dsp::BasebandSettings{});
  const MatchedFilterBank copy(bank);
  const auto n = static_cast<std::int64_t>(bank.fft_size());
  const auto mod = [](std::int64_t a, std::int64_t m) { return ((a % m) + m) % m; };
  for (std::size_t r = 0; r < 2; ++r) {
    const std::int64_t k0 = bank.centre_bin(r);
    ASSERT_GT(k0, 0) << "a baseband band away from zero frequency";
    for (const std::int64_t base : {std::int64_t{0}, std::int64_t{192000} * 3600 * 5, std::int64_t{-3} * n}) {
      for (std::int64_t j = 0; j < 2 * n + 3; j += 7) {
        const std::int64_t lag = base + j;
        const std::int64_t p = mod(mod(k0, n) * mod(lag, n), n);
        const auto want = std::complex<float>(
            std::polar(1.0, 2.0 * std::numbers::pi * static_cast<double>(p) / static_cast<double>(n)));
        ASSERT_EQ(bank.carrier(r, lag), want) << "replica " << r << ", lag " << lag;
        ASSERT_EQ(copy.carrier(r, lag), want) << "copy, replica " << r << ", lag " << lag;
      }
    }
  }
  const MatchedFilterBank full_rate(specs, 192000.0, 8192);
  EXPECT_EQ(full_rate.carrier(1, 12345), std::complex<float>(1.0f, 0.0f)) << "no carrier at full rate (k0 = 0)";
}

TEST(MatchedFilter, RowInterpolationIsTheSingleRowValue) {
  // The batched form the front end uses for all channels at one lag must give each row the
  // float interpolate_baseband() gives (the same taps added in the same order), for 1 to 9
  // rows (whole and partial groups) and every kernel phase.
  const auto spec = lfm(20000.0, 24000.0, 0.004, 0.2);
  MatchedFilterBank bank({spec}, 192000.0, 8192, usbl::dsp::BasebandSettings{});
  const auto d = static_cast<std::int64_t>(bank.decimation(0));
  constexpr std::size_t kRow = 40;
  std::mt19937 rng(11);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<cf> z(9 * kRow);
  for (auto& v : z) v = {normal(rng), normal(rng)};
  const std::int64_t z_first = 100;
  for (std::size_t rows = 1; rows <= 9; ++rows) {
    std::vector<cf> got(rows);
    for (std::int64_t lag = (z_first + 8) * d; lag < (z_first + 12) * d; ++lag) {
      bank.interpolate_baseband_rows(0, std::span<const cf>(z.data(), rows * kRow), kRow, z_first, lag, got);
      for (std::size_t r = 0; r < rows; ++r) {
        const cf want = bank.interpolate_baseband(0, std::span<const cf>(z.data() + r * kRow, kRow), z_first, lag);
        EXPECT_EQ(got[r], want) << "row " << r << " of " << rows << ", lag " << lag;
      }
    }
  }
  std::vector<cf> out(2);
  EXPECT_THROW(bank.interpolate_baseband_rows(0, std::span<const cf>(z.data(), kRow), kRow, z_first, 108 * d, out),
               std::invalid_argument)
      << "two rows asked of one row's samples";
  EXPECT_THROW(bank.interpolate_baseband_rows(0, z, kRow, z_first, z_first * d, out), std::invalid_argument)
      << "lag whose kernel starts before the rows";
}

TEST(MatchedFilter, BadBasebandConfigurationIsRejected) {
  const auto spec = lfm(20000.0, 24000.0, 0.004, 0.2);
  for (const double bad : {0.0, -1e-5, 0.5, std::nan("")}) {
    try {
      MatchedFilterBank bank({spec}, 96000.0, 4096, usbl::dsp::BasebandSettings{bad});
      FAIL() << "out_of_band_energy " << bad << " must be rejected";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("out_of_band_energy"), std::string::npos) << e.what();
    }
  }
  MatchedFilterBank bank({spec}, 96000.0, 4096, usbl::dsp::BasebandSettings{});
  ASSERT_GT(bank.decimation(0), 1u);
  std::vector<float> input(bank.fft_size());
  std::vector<cf> out(bank.output_samples(0));
  std::vector<std::span<cf>> spans{out};
  EXPECT_THROW(bank.process(input, spans, 1), std::invalid_argument) << "first_lag off the decimated grid";
  std::vector<cf> short_z(4);
  EXPECT_THROW((void)bank.interpolate(0, short_z, 0, 8), std::invalid_argument) << "kernel outside the samples";
  MatchedFilterBank full({spec}, 96000.0, 4096);
  std::vector<cf> z(64);
  EXPECT_THROW((void)full.interpolate(0, z, 0, 100), std::invalid_argument) << "interpolation needs baseband mode";
}

}  // namespace
