#include <usbl/frontend/motion_correction.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/reference_track.hpp>
#include <usbl/positioning/fix_geometry.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

using namespace usbl;
using frontend::MotionCorrectionSettings;
using frontend::MotionCorrector;
using frontend::RadialSpeedSource;
using positioning::Fix;
using positioning::FixStatus;

namespace {

constexpr double kC_mps = 1500.0;
constexpr double kTurnaround_s = 0.01;

// Installation angles zero and no lever arm: the array frame is the vessel frame (x
// starboard, y bow, z up), and the acoustic centre is the vessel origin.
io::SystemConfig config_with(const std::string& reply) {
  return io::parse_system_config(
      "sound_speed_mps: 1500\n"
      "array: {elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]}\n"
      "installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}\n"
      "transponders:\n"
      "  - {id: T1, reply: " +
          reply +
          ", turnaround_s: 0.01}\n"
          "pings: {first_s: 0.0, interval_s: 0.2}\n",
      "test.yaml");
}

io::SystemConfig lfm_config() {
  return config_with("{type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}");
}

// Bow north (heading 0), level, sailing north at `speed_mps` from the origin.
positioning::Navigation northward_navigation(double speed_mps) {
  std::vector<positioning::NavRecord> records;
  for (int j = 0; j <= 40; ++j) {
    positioning::NavRecord r;
    r.time_s = 0.25 * j;
    r.origin_local_m = Eigen::Vector3d(0.0, speed_mps * r.time_s, 0.0);
    records.push_back(r);
  }
  return positioning::Navigation(records);
}

// An ok fix of T1 at ping time t_tx_s with the given slant range and cosines, its t_rx
// consistent with the range (Eq. 10) and its position on the straight line.
Fix fix_at(double t_tx_s, double slant_m, double cos_x, double cos_y) {
  Fix f;
  f.transponder = "T1";
  f.status = FixStatus::ok;
  f.t_tx_s = t_tx_s;
  f.t_rx_s = t_tx_s + kTurnaround_s + 2.0 * slant_m / kC_mps;
  f.slant_range_m = slant_m;
  f.cos_x = cos_x;
  f.cos_y = cos_y;
  f.p_array_m = *positioning::position_array_m(slant_m, cos_x, cos_y);
  return f;
}

}  // namespace

TEST(MotionCorrector, StationaryVesselAtConstantRangeLeavesTheFixesAsTheyAre) {
  const auto config = lfm_config();
  std::vector<Fix> fixes;
  for (int p = 0; p < 11; ++p) fixes.push_back(fix_at(1.0 + 0.2 * p, 30.0, 0.3, -0.2));
  const auto before = fixes;
  const auto records = MotionCorrector(config).apply(fixes, northward_navigation(0.0));
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    ASSERT_TRUE(records[i].has_value()) << i;
    EXPECT_EQ(records[i]->source, RadialSpeedSource::range_rate);
    // A flat range fit leaves eta at 1 to rounding of the least-squares solve (~1e-15 m/s).
    EXPECT_NEAR(records[i]->eta, 1.0, 1e-12) << "no closing speed";
    EXPECT_NEAR(*fixes[i].t_rx_s, *before[i].t_rx_s, 1e-12) << "no Doppler shift of the peak";
    EXPECT_NEAR((*fixes[i].p_array_m - *before[i].p_array_m).norm(), 0.0, 1e-9) << "nothing moves";
  }
}

TEST(MotionCorrector, ClosingRangesScaleTheCosinesByEta) {
  const auto config = lfm_config();
  // The ranges shrink at 2 m/s; the navigation says the vessel is still, so the whole
  // range rate comes from the fixes' own ranges.
  constexpr double kClosing_mps = 2.0;
  std::vector<Fix> fixes;
  for (int p = 0; p < 11; ++p) {
    const double t_tx_s = 1.0 + 0.2 * p;
    fixes.push_back(fix_at(t_tx_s, 40.0 - kClosing_mps * t_tx_s, 0.3, -0.2));
  }
  const auto before = fixes;
  const MotionCorrector corrector(config);
  const auto records = corrector.apply(fixes, northward_navigation(0.0));
  // The fit is over t_rx, and t_rx advances 1 - 2 v / c as fast as t_tx (each reply's
  // round trip is shorter), so the ranges fall at v / (1 - 2 v / c) per second of t_rx.
  const double closing_per_rx_s = kClosing_mps / (1.0 - 2.0 * kClosing_mps / kC_mps);
  const double eta = 1.0 + closing_per_rx_s / kC_mps;
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    ASSERT_TRUE(records[i].has_value()) << i;
    EXPECT_EQ(records[i]->source, RadialSpeedSource::range_rate);
    // Linear ranges: the fit is exact to rounding.
    EXPECT_NEAR(records[i]->eta, eta, 1e-12) << "eta = 1 + closing speed / c";
    EXPECT_NEAR(*fixes[i].cos_x, records[i]->eta * *before[i].cos_x, 1e-12) << "the aperture compression undone";
    EXPECT_NEAR(*fixes[i].cos_y, records[i]->eta * *before[i].cos_y, 1e-12);
    EXPECT_NEAR(*fixes[i].t_rx_s, *before[i].t_rx_s - corrector.coupling_s(0) * (records[i]->eta - 1.0), 1e-12)
        << "the LFM peak moved back by coupling x (eta - 1)";
  }
}

TEST(MotionCorrector, ADirectionOnThePlaneScaledByEtaStaysOnThePlane) {
  const auto config = lfm_config();
  // Closing at 2 m/s on a transponder on the array's plane (cosines on the unit circle, as the
  // cycle resolver reports a fix whose cosines noise put just past it): eta = 1.0013 scales
  // |u_xy| to 1.0013, past the circle by the correction alone, which must not make the fix
  // degenerate_geometry.
  constexpr double kClosing_mps = 2.0;
  const double cos_x = 0.6, cos_y = -0.8;
  std::vector<Fix> fixes;
  for (int p = 0; p < 11; ++p) {
    const double t_tx_s = 1.0 + 0.2 * p;
    fixes.push_back(fix_at(t_tx_s, 150.0 - kClosing_mps * t_tx_s, cos_x, cos_y));
  }
  const auto records = MotionCorrector(config).apply(fixes, northward_navigation(0.0));
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    ASSERT_TRUE(records[i].has_value()) << i;
    EXPECT_GT(records[i]->eta, 1.001) << "the correction scales the cosines past the unit circle";
    ASSERT_EQ(fixes[i].status, FixStatus::ok) << "a direction on the plane stays a direction: fix " << i;
    ASSERT_TRUE(fixes[i].p_array_m.has_value()) << i;
    // Still on the plane (the vessel does not turn), radially along the measured cosines.
    EXPECT_NEAR(fixes[i].p_array_m->z(), 0.0, 1e-9 * fixes[i].p_array_m->norm()) << "on the plane";
    EXPECT_NEAR(*fixes[i].cos_x, cos_x, 1e-9) << "the direction along the measured azimuth";
    EXPECT_NEAR(*fixes[i].cos_y, cos_y, 1e-9) << "the direction along the measured azimuth";
  }
}

TEST(MotionCorrector, TooFewFixesUseTheNavigationsRangeRate) {
  const auto config = lfm_config();
  // One fix: no range fit. Direction (0, 0.6, -0.8) in the array = vessel frame, bow north:
  // the vessel closes at 2 m/s x 0.6 along the line of sight.
  std::vector<Fix> fixes{fix_at(2.0, 25.0, 0.0, 0.6)};
  const auto records = MotionCorrector(config).apply(fixes, northward_navigation(2.0));
  ASSERT_TRUE(records[0].has_value());
  EXPECT_EQ(records[0]->source, RadialSpeedSource::navigation);
  // A straight-line fit to linear navigation is exact to rounding.
  EXPECT_NEAR(records[0]->eta, 1.0 + 1.2 / kC_mps, 1e-12) << "closing speed = velocity . line of sight";
}

TEST(MotionCorrector, ToneRepliesHaveTheirDirectionEpochAtMidReply) {
  // Constant frequency: the frequency weighting changes nothing and the symmetric taper puts
  // the energy centroid at T/2 (to the 1 us quadrature step).
  const MotionCorrector corrector(config_with("{type: cw, f_hz: 28000, duration_s: 0.004}"));
  EXPECT_NEAR(corrector.epoch_s(0), 0.002, 1e-6);
  // An up-chirp weighs its later, higher frequencies more.
  EXPECT_GT(MotionCorrector(lfm_config()).epoch_s(0), 0.002);
}

TEST(MotionCorrector, FixesThatAreNotOkOrOutsideTheNavigationAreLeftAlone) {
  const auto config = lfm_config();
  std::vector<Fix> fixes{fix_at(2.0, 25.0, 0.1, 0.2), fix_at(60.0, 25.0, 0.1, 0.2)};
  fixes[0].status = FixStatus::low_snr;
  const auto before = fixes;
  const auto records = MotionCorrector(config).apply(fixes, northward_navigation(2.0));
  EXPECT_FALSE(records[0].has_value()) << "low_snr fixes are not corrected";
  EXPECT_FALSE(records[1].has_value()) << "t_rx 60 s is after the navigation's last record (10 s)";
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    EXPECT_EQ(*fixes[i].t_rx_s, *before[i].t_rx_s);
    EXPECT_EQ(*fixes[i].p_array_m, *before[i].p_array_m);
  }
}

TEST(MotionCorrector, RejectsBadSettingsNamingTheValue) {
  const auto config = lfm_config();
  const auto message_of = [&](MotionCorrectionSettings settings) -> std::string {
    try {
      MotionCorrector corrector(config, settings);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  MotionCorrectionSettings window;
  window.range_rate_window_s = -1.0;
  EXPECT_NE(message_of(window).find("range_rate_window_s must be positive, got -1"), std::string::npos);
  MotionCorrectionSettings fixes;
  fixes.min_range_rate_fixes = 1;
  EXPECT_NE(message_of(fixes).find("min_range_rate_fixes must be at least 2, got 1"), std::string::npos);
  MotionCorrectionSettings navigation;
  navigation.navigation_velocity_window_s = 0.0;
  EXPECT_NE(message_of(navigation).find("navigation_velocity_window_s must be positive"), std::string::npos);
  MotionCorrectionSettings outlier;
  outlier.range_rate_outlier_m = 0.0;
  EXPECT_NE(message_of(outlier).find("range_rate_outlier_m must be positive"), std::string::npos);
}

namespace {

// T1 as a moving reference: `heading_deg(t)` and the antenna at `antenna_m(t)`, logged at
// 10 Hz over 0-10 s, the transducer `offset_m` from the antenna in the carrier's frame.
template <typename Heading, typename Antenna>
io::SystemConfig tracked_config(Heading heading_deg, Antenna antenna_m, const Eigen::Vector3d& offset_m) {
  auto config = lfm_config();
  std::vector<positioning::NavRecord> records;
  for (int j = 0; j <= 100; ++j) {
    positioning::NavRecord r;
    r.time_s = 0.1 * j;
    r.origin_local_m = antenna_m(r.time_s);
    r.heading_deg = heading_deg(r.time_s);
    records.push_back(r);
  }
  io::ReferenceTrack track{positioning::Navigation(records), true, {}, "test track"};
  config.transponders[0].track = std::move(track);
  config.transponders[0].track_offset_m = offset_m;
  return config;
}

}  // namespace

TEST(MotionCorrector, AMovingReferencesVelocityIsItsTransducersNotItsAntennas) {
  // The antenna stays put while its carrier turns at 0.2 rad/s, so the transducer, 2 m to
  // starboard, sweeps a circle at 0.4 m/s. The corrections must come out as for a reference
  // that translates at the transducer's velocity (the +-1 s difference the front end takes:
  // -r sin(omega x 1 s) along the bow at the fix's time), and not as for a still one.
  constexpr double kOmega_rad_s = 0.2;
  constexpr double kRadius_m = 2.0;
  const double deg_per_s = kOmega_rad_s * 180.0 / std::numbers::pi;
  const Fix fix = fix_at(5.0, 30.0, 0.3, -0.2);
  const double t_s = *fix.t_rx_s;
  const double heading_rad = kOmega_rad_s * t_s;
  const Eigen::Vector3d bow(std::sin(heading_rad), std::cos(heading_rad), 0.0);
  const Eigen::Vector3d v_mps = -kRadius_m * std::sin(kOmega_rad_s) * bow;
  const auto turning =
      tracked_config([&](double t) { return deg_per_s * t; }, [](double) { return Eigen::Vector3d(0.0, 0.0, 1.0); },
                     Eigen::Vector3d(kRadius_m, 0.0, -10.0));
  const auto translating = tracked_config(
      [](double) { return 0.0; }, [&](double t) { return Eigen::Vector3d(v_mps * t); }, Eigen::Vector3d::Zero());
  const auto still = tracked_config([](double) { return 0.0; }, [](double) { return Eigen::Vector3d::Zero(); },
                                    Eigen::Vector3d::Zero());
  const auto navigation = northward_navigation(0.0);
  auto corrected = [&](const io::SystemConfig& config) {
    std::vector<Fix> fixes{fix};
    const auto records = MotionCorrector(config).apply(fixes, navigation);
    EXPECT_TRUE(records[0].has_value());
    return *fixes[0].p_array_m;
  };
  const Eigen::Vector3d p_turning = corrected(turning);
  const Eigen::Vector3d p_translating = corrected(translating);
  const Eigen::Vector3d p_still = corrected(still);
  // Same transducer velocity to rounding (linear interpolation of the heading and of the
  // positions is exact for both tracks): the same fix to far below a micrometre.
  EXPECT_NEAR((p_turning - p_translating).norm(), 0.0, 1e-9)
      << "the turning carrier's transducer velocity (0.4 m/s) must be used, not its antenna's (0)";
  // And that velocity matters: at least its travel over the direction epoch (0.8 mm) half-way.
  const double epoch_s = MotionCorrector(turning).epoch_s(0);
  EXPECT_GT((p_translating - p_still).norm(), 0.5 * v_mps.norm() * epoch_s)
      << "a 0.4 m/s reference moves the corrected fix";
}
