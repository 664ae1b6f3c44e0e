#include <usbl/array/cycle_resolution.hpp>
#include <usbl/design/analysis.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace {

using usbl::array::ArrayGeometry;
using usbl::design::CandidateAnalyzer;
using usbl::design::ErrorSources;
using usbl::design::FrontEndModel;
using usbl::design::TargetSpec;

constexpr double kC = 1500.0;

usbl::dsp::ReplySpec lfm(double f_start_hz, double f_end_hz) {
  usbl::dsp::ReplySpec r;
  r.type = usbl::dsp::ReplyType::lfm;
  r.f_start_hz = f_start_hz;
  r.f_end_hz = f_end_hz;
  r.duration_s = 0.004;
  return r;
}

double q_function(double x) {
  return 0.5 * std::erfc(x / std::sqrt(2.0));
}

TEST(Analysis, CrossPhaseTermIsEq31) {
  // Pair 13's phase difference has std sqrt(2) / sqrt(2 SNR) = 1/sqrt(SNR); Eq. 31's phase
  // term lambda dphi / (2 pi d) is then the std of cos_x.
  const double d = 0.3;
  const CandidateAnalyzer a(ArrayGeometry::cross(d), lfm(20000, 24000), kC, {}, {});
  const double snr_db = 20.0, snr = 100.0;
  const auto p = a.analyse(snr_db, TargetSpec{50.0, 100.0, 30.0});
  const double lambda = kC / 22000.0;
  EXPECT_NEAR(p.sigma_cos_x_noise, lambda / (2.0 * std::numbers::pi * d * std::sqrt(snr)), 1e-12);
  EXPECT_NEAR(p.sigma_cos_y_noise, p.sigma_cos_x_noise, 1e-15) << "the cross is symmetric";
}

TEST(Analysis, HorizontalBudgetEqualsEq31WithoutElementPositionError) {
  // Without element-position error, the generalised budget's horizontal variance is
  // R^2 (dx^2 + dy^2) of Eq. 31 exactly (sound speed enters x and y as 2 dC/C in both).
  ErrorSources e;
  e.phase_sigma_rad = 0.02;
  e.sound_speed_sigma_mps = 1.5;
  e.time_sigma_s = 2e-5;
  const CandidateAnalyzer a(ArrayGeometry::cross(0.25), lfm(25000, 30000), kC, e, {});
  for (const TargetSpec t : {TargetSpec{100, 100, 0}, TargetSpec{1000, 100, 37}, TargetSpec{0, 300, 0}}) {
    for (const double snr_db : {10.0, 25.0, 40.0}) {
      const auto p = a.analyse(snr_db, t);
      EXPECT_NEAR(p.horizontal_std_m, p.eq31_horizontal_m, 1e-9 * p.eq31_horizontal_m)
          << "target " << t.horizontal_m << " m at " << snr_db << " dB";
    }
  }
}

TEST(Analysis, ElementPositionErrorAddsMoreThanEq31AtNadir) {
  // Eq. 31 keeps only the along-baseline part (cos * dd/d, zero at nadir); a vertical offset of
  // an element shifts its phase by k dz there, which the generalised budget keeps.
  ErrorSources e;
  e.element_position_sigma_m = 0.001;
  const CandidateAnalyzer a(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, e, {});
  const auto p = a.analyse(40.0, TargetSpec{0, 100, 0});
  const auto quiet =
      CandidateAnalyzer(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, {}).analyse(40.0, TargetSpec{0, 100, 0});
  EXPECT_NEAR(p.eq31_horizontal_m, quiet.eq31_horizontal_m, 1e-12) << "Eq. 31's dd term vanishes at nadir";
  EXPECT_GT(p.horizontal_std_m, 1.5 * quiet.horizontal_std_m);
}

TEST(Analysis, EstimatorNoiseOverCrbIsRmsOverCentreFrequency) {
  // The front end fits phases at f0 only; the CRB uses f_rms = sqrt(f0^2 + B_rms^2) (envelope
  // timing information too), so noise / CRB = f_rms / f0 for any direction.
  for (const auto& reply : {lfm(20000, 24000), lfm(10000, 40000)}) {
    const CandidateAnalyzer a(ArrayGeometry::cross(0.3), reply, kC, {}, {});
    const auto p = a.analyse(25.0, TargetSpec{80, 100, 10});
    EXPECT_NEAR(p.bearing_std_noise_deg / p.bearing_std_crb_deg, a.rms_frequency_hz() / a.centre_frequency_hz(), 1e-9);
  }
}

TEST(Analysis, WrongCycleMatchesTheCrossClosedForm) {
  // For the cross the phase-consistent slips nearest the truth are the 4 diagonal ones
  // (+-lambda/d, +-lambda/d) and the 4 double ones (+-2 lambda/d, 0), (0, +-2 lambda/d). With
  // margin 0 a slip v wins when the coarse error projected on v exceeds |v|/2:
  //   P = 4 Q(lambda / (sqrt(2) d s)) + 4 Q(lambda / (d s)),   s = sqrt(2) c sigma_t / d
  // (per-axis coarse cosine std from the 4 envelope arrivals). The fine phase noise adds
  // < 1% to the variance at these SNRs, hence the 3% tolerance.
  const double d = 0.3;
  FrontEndModel fe;
  fe.decision_margin = 0.0;
  const CandidateAnalyzer a(ArrayGeometry::cross(d), lfm(20000, 24000), kC, {}, fe);
  for (const double snr_db : {20.0, 24.0}) {
    const auto p = a.analyse(snr_db, TargetSpec{0.0, 100.0, 0.0});
    const double sigma_t = usbl::design::envelope_timing_crb_s(a.rms_bandwidth_hz(), std::pow(10.0, snr_db / 10.0));
    const double s = std::sqrt(2.0) * kC * sigma_t / d;
    const double lambda = a.wavelength_m();
    const double expected = 4.0 * q_function(lambda / (std::sqrt(2.0) * d * s)) + 4.0 * q_function(lambda / (d * s));
    EXPECT_NEAR(p.cycle.wrong_best, expected, 0.03 * expected) << snr_db << " dB";
  }
}

TEST(Analysis, WrongCycleFallsWithSnr) {
  const CandidateAnalyzer a(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, {});
  double previous = 2.0, previous_lost = 2.0;
  for (double snr_db = 14.0; snr_db <= 34.0; snr_db += 2.0) {
    const auto p = a.analyse(snr_db, TargetSpec{50, 100, 20});
    EXPECT_LT(p.cycle.wrong_best, previous) << snr_db << " dB";
    EXPECT_LE(p.cycle.unresolved, previous_lost) << snr_db << " dB";
    EXPECT_GE(p.cycle.unresolved, p.cycle.wrong) << "wrong fixes are part of the unresolved ones";
    previous = p.cycle.wrong_best;
    previous_lost = p.cycle.unresolved;
  }
  EXPECT_LT(previous, 1e-6) << "at 34 dB the 4 kHz band resolves the 0.3 m cross";
}

TEST(Analysis, WrongCycleRisesWithSpacingOverWavelength) {
  // The coarse direction comes from the same elements' envelope arrivals, so in TDOA terms the
  // test is "coarse TDOA error vs half a carrier period": at a fixed band the wrong-cycle
  // probability grows with the carrier, i.e. with d/lambda at a fixed spacing.
  const TargetSpec target{50, 100, 20};
  double previous = -1.0;
  for (const double f_start_hz : {10000.0, 14000.0, 18000.0, 22000.0, 26000.0, 30000.0, 36000.0}) {
    const CandidateAnalyzer a(ArrayGeometry::cross(0.3), lfm(f_start_hz, f_start_hz + 4000.0), kC, {}, {});
    const auto p = a.analyse(22.0, target);
    EXPECT_GT(p.cycle.wrong_best, previous) << "d/lambda = " << 0.3 / a.wavelength_m();
    previous = p.cycle.wrong_best;
  }
}

TEST(Analysis, WrongCycleAgainstSpacingAtAFixedBand) {
  // At a fixed band, below half a wavelength no slip keeps the direction inside the unit
  // circle (no ambiguity at all); the probability then rises with d/lambda while more of the
  // nearest slips become visible, and saturates once they all are: the coarse cosine error
  // and the slip spacing lambda/d both scale as 1/d.
  const auto reply = lfm(20000, 24000);  // lambda = 6.8 cm
  const TargetSpec target{50, 100, 20};
  const CandidateAnalyzer small(ArrayGeometry::cross(0.03), reply, kC, {}, {});
  // (At very low SNR the resolver widens its unit-circle tolerance by 3 fine sigmas, so use 15 dB.)
  const auto p_small = small.analyse(15.0, TargetSpec{0.0, 100.0, 0.0});
  EXPECT_EQ(p_small.cycle.wrong_best, 0.0);
  EXPECT_EQ(p_small.cycle.wrong, 0.0);
  double previous = -1.0;
  std::vector<double> p;
  for (const double d : {0.03, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3, 0.6}) {
    const CandidateAnalyzer a(ArrayGeometry::cross(d), reply, kC, {}, {});
    p.push_back(a.analyse(20.0, target).cycle.wrong_best);
    EXPECT_GE(p.back(), previous) << "d = " << d << " m";
    previous = p.back();
  }
  EXPECT_GT(p[3], 100.0 * p[1]) << "0.1 m (d/lambda 1.5) against 0.06 m (0.9)";
  EXPECT_NEAR(p[7], p[6], 0.01 * p[6]) << "saturated: 0.6 m against 0.3 m";
}

TEST(Analysis, ErrorSourcesOnlyAddError) {
  const auto quiet = CandidateAnalyzer(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, {});
  ErrorSources e;
  e.sound_speed_sigma_mps = 2.0;
  const auto noisy = CandidateAnalyzer(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, e, {});
  const TargetSpec t{500, 100, 0};
  const auto p0 = quiet.analyse(30.0, t), p1 = noisy.analyse(30.0, t);
  EXPECT_GT(p1.bearing_std_budget_deg, p0.bearing_std_budget_deg);
  EXPECT_GT(p1.horizontal_std_m, p0.horizontal_std_m);
  EXPECT_DOUBLE_EQ(p1.bearing_std_noise_deg, p0.bearing_std_noise_deg);
  // dC/C = 1.33e-3 moves the horizontal position by 2 L dC/C = 1.33 m at L = 500 m (Eq. 29).
  EXPECT_NEAR(p1.horizontal_std_m, std::hypot(p0.horizontal_std_m, 2.0 * 500.0 * 2.0 / kC), 0.01);
}

ArrayGeometry pyramid() {
  Eigen::Matrix3Xd p(3, 5);
  p << 0.0223, -0.0223, -0.0223, 0.0223, 0.0,  //
      0.0223, 0.0223, -0.0223, -0.0223, 0.0,   //
      -0.0147, -0.0147, -0.0147, -0.0147, 0.0588;
  return ArrayGeometry(p);
}

TEST(Analysis, ThreeDimensionalArrayBearingIsItsDirectionBound) {
  // The 5-element pyramid: the bearing is the rms angle of the fit on the unit sphere, so its
  // CRB figure is sqrt(trace(direction_crb)), and the front end's phase-only fit sits f_rms/f0
  // above it as for any array.
  const auto g = pyramid();
  const CandidateAnalyzer a(g, lfm(20000, 24000), kC, {}, {});
  const TargetSpec t{100, 100, 30};
  const auto p = a.analyse(25.0, t);
  const Eigen::Matrix3d bound =
      usbl::array::direction_crb(g, t.direction_array(), std::pow(10.0, 2.5), a.rms_frequency_hz(), kC);
  EXPECT_NEAR(p.bearing_std_crb_deg, std::sqrt(bound.trace()) * 180.0 / std::numbers::pi, 1e-12);
  EXPECT_NEAR(p.bearing_std_noise_deg / p.bearing_std_crb_deg, a.rms_frequency_hz() / a.centre_frequency_hz(), 1e-9);
  EXPECT_GT(a.cycle_model().slip_count(), 0u);
  EXPECT_GT(a.cycle_model().min_slip_cosine(), 0.0);
}

TEST(Analysis, ThreeDimensionalBearingIgnoresTheSoundSpeed) {
  // A wrong c scales what the phases measure, k p . u; a planar array reads the scaled cosines,
  // a 3-D array normalises u and keeps its direction (only the range moves).
  ErrorSources e;
  e.sound_speed_sigma_mps = 5.0;
  const TargetSpec t{300, 100, 0};
  const auto pyramid_quiet = CandidateAnalyzer(pyramid(), lfm(20000, 24000), kC, {}, {}).analyse(30.0, t);
  const auto pyramid_sound = CandidateAnalyzer(pyramid(), lfm(20000, 24000), kC, e, {}).analyse(30.0, t);
  EXPECT_NEAR(pyramid_sound.bearing_std_budget_deg, pyramid_quiet.bearing_std_budget_deg, 1e-12);
  EXPECT_GT(pyramid_sound.range_std_m, pyramid_quiet.range_std_m);
  const auto cross_quiet = CandidateAnalyzer(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, {}).analyse(30.0, t);
  const auto cross_sound = CandidateAnalyzer(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, e, {}).analyse(30.0, t);
  EXPECT_GT(cross_sound.bearing_std_budget_deg, 1.5 * cross_quiet.bearing_std_budget_deg)
      << "dC/C = 3.3e-3 on a direction 18 deg below the plane: about 0.5 deg on the cross";
}

TEST(Analysis, ThreeDimensionalWrongCycleFallsWithSnr) {
  FrontEndModel fe;
  fe.decision_margin = 0.0;
  const CandidateAnalyzer a(pyramid(), lfm(20000, 24000), kC, {}, fe);
  double previous = 2.0;
  for (double snr_db = 6.0; snr_db <= 30.0; snr_db += 4.0) {
    const auto p = a.analyse(snr_db, TargetSpec{100, 100, 30});
    EXPECT_LT(p.cycle.wrong_best, previous) << snr_db << " dB";
    previous = p.cycle.wrong_best;
  }
  EXPECT_LT(previous, 1e-6) << "at 30 dB the pyramid's sub-wavelength baselines resolve";
}

TEST(Analysis, BadConfiguration) {
  ErrorSources e;
  e.time_sigma_s = -1.0;
  EXPECT_THROW(CandidateAnalyzer(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, e, {}), std::invalid_argument);
  FrontEndModel fe;
  fe.envelope_timing_factor = 0.0;
  EXPECT_THROW(CandidateAnalyzer(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, fe), std::invalid_argument);
  EXPECT_THROW(CandidateAnalyzer(ArrayGeometry::cross(0.3), lfm(20000, 20000), kC, {}, {}), std::invalid_argument);
  EXPECT_THROW(usbl::design::CycleErrorModel(ArrayGeometry::cross(0.3), -1.0, kC), std::invalid_argument);
  const CandidateAnalyzer a(ArrayGeometry::cross(0.3), lfm(20000, 24000), kC, {}, {});
  EXPECT_THROW((void)a.analyse(20.0, TargetSpec{10, 0, 0}), std::invalid_argument);
  usbl::design::CycleNoise zero;
  EXPECT_THROW((void)a.cycle_model().probability(Eigen::Vector3d(0, 0, -1), zero), std::invalid_argument);
  EXPECT_THROW((void)usbl::design::envelope_timing_crb_s(0.0, 10.0), std::invalid_argument);
}

}  // namespace
