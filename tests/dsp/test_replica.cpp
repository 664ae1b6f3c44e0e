#include <usbl/dsp/replica.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {

using usbl::dsp::ReplySpec;
using usbl::dsp::ReplyType;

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

TEST(Tukey, ShapeMatchesTheDocumentedFormula) {
  const double T = 0.004, a = 0.2, r = 0.5 * a * T;
  EXPECT_DOUBLE_EQ(usbl::dsp::tukey_weight(0.0, T, a), 0.0);
  EXPECT_NEAR(usbl::dsp::tukey_weight(0.5 * r, T, a), 0.5, 1e-12) << "half way up the raised cosine";
  EXPECT_DOUBLE_EQ(usbl::dsp::tukey_weight(0.5 * T, T, a), 1.0);
  EXPECT_NEAR(usbl::dsp::tukey_weight(T - 0.5 * r, T, a), 0.5, 1e-12) << "symmetric fall";
  EXPECT_DOUBLE_EQ(usbl::dsp::tukey_weight(T, T, a), 0.0) << "outside [0, T)";
  EXPECT_DOUBLE_EQ(usbl::dsp::tukey_weight(-1e-6, T, a), 0.0);
  EXPECT_DOUBLE_EQ(usbl::dsp::tukey_weight(1e-9, T, 0.0), 1.0) << "taper 0 is rectangular";
}

TEST(Replica, LengthAndPhaseConvention) {
  const auto spec = lfm(20000.0, 24000.0, 0.004, 0.2);
  const auto replica = usbl::dsp::make_replica(spec, 96000.0);
  ASSERT_EQ(replica.size(), 384u) << "0.004 s at 96 kHz is exactly 384 samples (no rounding up)";
  // Instantaneous frequency from the phase increment at the middle: f = f0 + k*t.
  const std::size_t k = 192;
  const double dphi = std::arg(std::complex<double>(replica[k + 1]) * std::conj(std::complex<double>(replica[k])));
  const double f_expected_hz = 20000.0 + 4000.0 * (k + 0.5) / 384.0;
  EXPECT_NEAR(dphi * 96000.0 / (2.0 * std::numbers::pi), f_expected_hz, 0.5)
      << "phase increment per sample at the middle of the sweep";
}

TEST(Replica, MomentsOfRectangularLfmAreBandwidthOverSqrt12) {
  const auto m = usbl::dsp::waveform_moments(lfm(20000.0, 24000.0, 0.004, 0.0));
  EXPECT_NEAR(m.centroid_hz, 22000.0, 1e-6);
  EXPECT_NEAR(m.rms_bandwidth_hz, 4000.0 / std::sqrt(12.0), 1e-3) << "uniform sweep over B: rms spread B/sqrt(12)";
  EXPECT_NEAR(m.rms_frequency_hz, std::sqrt(22000.0 * 22000.0 + 4000.0 * 4000.0 / 12.0), 1e-3);
}

TEST(Replica, MomentsOfTukeyToneFollowFromTheWindowSlope) {
  const double T = 0.004, a = 0.2, r = 0.5 * a * T;
  const auto m = usbl::dsp::waveform_moments(cw(28000.0, T, a));
  // int w'^2 = pi^2/(4r), int w^2 = T - 5r/4  =>  B_rms^2 = 1/(16 r (T - 5r/4)).
  const double expected_hz = 1.0 / std::sqrt(16.0 * r * (T - 1.25 * r));
  EXPECT_NEAR(m.centroid_hz, 28000.0, 1e-6);
  EXPECT_NEAR(m.rms_bandwidth_hz, expected_hz, 1e-3 * expected_hz) << "closed form of the Tukey window";
}

TEST(Replica, BadConfigurationIsRejected) {
  EXPECT_THROW((void)usbl::dsp::make_replica(lfm(20000.0, 24000.0, 0.004, 1.5), 96000.0), std::invalid_argument);
  EXPECT_THROW((void)usbl::dsp::make_replica(lfm(20000.0, 24000.0, 0.0, 0.2), 96000.0), std::invalid_argument);
  EXPECT_THROW((void)usbl::dsp::make_replica(cw(28000.0, 0.004, 0.2), 0.0), std::invalid_argument);
  EXPECT_THROW((void)usbl::dsp::make_replica(cw(-1.0, 0.004, 0.2), 96000.0), std::invalid_argument);
}

}  // namespace

namespace {

TEST(Replica, DopplerCouplingOfChirpAndTone) {
  // Up-chirp: a reply compressed by eta > 1 looks early by about (eta - 1)(f_c T/B + T/4)
  // (first-order frequency shift f_d = (eta - 1) f_c moves an LFM peak by f_d T/B; the time
  // compression adds about T/4). NumPy check of the same numbers: 1e-3 -> -23.07 us.
  const double up = usbl::dsp::doppler_coupling_s(lfm(20000.0, 24000.0, 0.004, 0.2));
  EXPECT_NEAR(up, -(22000.0 * 0.004 / 4000.0 + 0.004 / 4.0), 0.05 * 0.023) << "seconds per unit (eta - 1)";
  const double down = usbl::dsp::doppler_coupling_s(lfm(24000.0, 20000.0, 0.004, 0.2));
  EXPECT_GT(down, 0.0) << "a down-chirp shifts the other way";
  // A tone has no frequency coupling, only the compression: the shortened pulse is matched
  // centre on centre, (T/2)(1/eta - 1) -> -T/2 per unit (eta - 1).
  EXPECT_NEAR(usbl::dsp::doppler_coupling_s(cw(28000.0, 0.004, 0.2)), -0.002, 1e-4);
}

}  // namespace
