// Moving references: the reply-time prediction against a closed form, and at fix level that
// ignoring the reference's motion biases the angles while the prediction removes the bias.
#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/reference_track.hpp>
#include <usbl/core/units.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace usbl::calibration {
namespace {

using core::deg_to_rad;
using core::rad_to_deg;

constexpr double kC_mps = 1500.0;

// A track of a carrier sailing a straight line at constant velocity with a fixed heading:
// linear interpolation between its records is then exact.
io::ReferenceTrack straight_track(const Eigen::Vector3d& start_m, const Eigen::Vector3d& velocity_mps, double end_s,
                                  double step_s, double heading_deg, std::vector<Eigen::Vector2d> sigma = {}) {
  std::vector<positioning::NavRecord> records;
  for (double t = 0.0; t <= end_s + 1e-9; t += step_s) {
    positioning::NavRecord r;
    r.time_s = t;
    r.origin_local_m = start_m + velocity_mps * t;
    r.heading_deg = heading_deg;
    records.push_back(r);
  }
  return io::ReferenceTrack{positioning::Navigation(std::move(records)), true, std::move(sigma), "test track"};
}

TEST(ReferenceTrack, ReplyTimeMatchesTheClosedFormOfAStraightTrack) {
  // Bow east: the offset's x (starboard) points south, its y (bow) east.
  const Eigen::Vector3d offset_carrier(1.0, 0.5, -5.0);
  const Eigen::Vector3d offset_local(0.5, -1.0, -5.0);
  const Eigen::Vector3d start(30.0, -40.0, 1.0), v(2.5, 1.0, 0.0);
  const auto track = straight_track(start, v, 100.0, 0.1, 90.0);
  const Eigen::Vector3d centre(-3.0, 2.0, -1.5);
  const double t_tx = 20.0, turnaround = 0.01;
  // |d + v tau| = c tau with d the transducer at t_tx minus the centre: the positive root of
  // (c^2 - v^2) tau^2 - 2 (d.v) tau - d.d = 0.
  const Eigen::Vector3d d = start + v * t_tx + offset_local - centre;
  const double a = kC_mps * kC_mps - v.squaredNorm(), b = d.dot(v);
  const double tau = (b + std::sqrt(b * b + a * d.squaredNorm())) / a;
  const auto p = predict_reply(track, offset_carrier, turnaround, t_tx, centre, kC_mps);
  ASSERT_TRUE(p);
  // The fixed point contracts by |v|/c = 2e-3 per step to 1e-13 s; 1e-11 s allows rounding.
  EXPECT_NEAR(p->t_interrogated_s, t_tx + tau, 1e-11);
  EXPECT_NEAR(p->t_reply_s, t_tx + tau + turnaround, 1e-11);
  const Eigen::Vector3d expected = start + v * (t_tx + tau + turnaround) + offset_local;
  EXPECT_LT((p->p_local_m - expected).norm(), 1e-8) << "at 2.7 m/s, 1e-11 s is 3e-11 m; the rest is rounding";
  EXPECT_FALSE(p->covariance_local) << "the track has no sigma column";
}

TEST(ReferenceTrack, SigmaIsInterpolatedAsIndependentRecordErrors) {
  const auto track = straight_track({0, 0, 0}, {1, 0, 0}, 1.0, 1.0, 0.0, {{0.02, 0.04}, {0.02, 0.04}});
  const auto p = predict_reply(track, Eigen::Vector3d::Zero(), 0.0, 0.0, Eigen::Vector3d(0.0, 0.0, 0.0), kC_mps);
  ASSERT_TRUE(p && p->covariance_local);
  // At the record time t_reply ~ 0 (the reference is at the centre): weight 1 on the first record.
  EXPECT_NEAR((*p->covariance_local)(0, 0), 0.02 * 0.02, 1e-12);
  const auto q = predict_reply(track, Eigen::Vector3d::Zero(), 0.5, 0.0, Eigen::Vector3d(0.0, 0.0, 0.0), kC_mps);
  ASSERT_TRUE(q && q->covariance_local);
  // Halfway between two independent records: (0.5^2 + 0.5^2) of the variance.
  EXPECT_NEAR(q->variance_factor, 0.5, 1e-6);
  EXPECT_NEAR((*q->covariance_local)(2, 2), 0.5 * 0.04 * 0.04, 1e-8);
}

TEST(ReferenceTrack, OutsideTheTrackOrBadInputsAreRefused) {
  const auto track = straight_track({0, 0, 0}, {1, 0, 0}, 10.0, 1.0, 0.0);
  EXPECT_FALSE(predict_reply(track, Eigen::Vector3d::Zero(), 0.01, 12.0, Eigen::Vector3d(0, 0, -20), kC_mps));
  EXPECT_THROW((void)predict_reply(track, Eigen::Vector3d::Zero(), -0.01, 1.0, Eigen::Vector3d::Zero(), kC_mps),
               std::invalid_argument);
  EXPECT_THROW((void)predict_reply(track, Eigen::Vector3d::Zero(), 0.01, 1.0, Eigen::Vector3d::Zero(), 0.0),
               std::invalid_argument);
}

// Noise-free fixes of a reference on a boat sailing east at 2 m/s, heard from a vessel
// circling over it; the truth is solved here independently (its own fixed points).
struct MovingScene {
  io::SystemConfig config;
  std::vector<positioning::NavRecord> navigation;
  std::vector<positioning::Fix> fixes;
  positioning::InstallationAngles truth{deg_to_rad(2.0), deg_to_rad(-1.5), deg_to_rad(1.0)};

  MovingScene() {
    config.elements_array_m.resize(3, 4);
    config.elements_array_m << 0.15, 0.0, -0.15, 0.0, 0.0, 0.15, 0.0, -0.15, 0.0, 0.0, 0.0, 0.0;
    config.installation.lever_arm_vessel_m = Eigen::Vector3d(0.3, 1.0, -1.5);
    io::TransponderConfig t;
    t.id = "T1";
    t.reply.f_start_hz = 12000.0;
    t.reply.f_end_hz = 16000.0;
    t.reply.duration_s = 0.005;
    t.turnaround_s = 0.01;
    t.track = straight_track({-100.0, 5.0, 1.0}, {2.0, 0.0, 0.0}, 130.0, 0.1, 90.0);
    t.track_offset_m = Eigen::Vector3d(0.2, -0.4, -20.0);
    t.track_csv = "boat.csv";
    config.transponders.push_back(t);
    // The vessel circles 50 m about the origin at 2 m/s, bow along the track, at 20 Hz.
    const double radius = 50.0, omega = 2.0 / radius;
    for (double s = 0.0; s <= 130.0 + 1e-9; s += 0.05) {
      positioning::NavRecord r;
      r.time_s = s;
      r.origin_local_m = Eigen::Vector3d(radius * std::sin(omega * s), radius * std::cos(omega * s), 0.0);
      r.heading_deg = std::fmod(90.0 + rad_to_deg(omega * s), 360.0);
      navigation.push_back(r);
    }
    const positioning::Navigation nav(navigation);
    const positioning::Installation truth_installation{truth, config.installation.lever_arm_vessel_m};
    const auto centre = [&](double s) {
      return positioning::p_local_from_array(*nav.pose_at(s), truth_installation, Eigen::Vector3d::Zero());
    };
    for (int k = 0; k < 250; ++k) {
      const double t_tx = 0.05 + 0.5 * k;
      const Eigen::Vector3d a_tx = centre(t_tx);
      const auto transducer = [&](double s) { return reference_position_local_m(*t.track, t.track_offset_m, s); };
      double t_i = t_tx;
      for (int n = 0; n < 40; ++n) t_i = t_tx + (*transducer(t_i) - a_tx).norm() / kC_mps;
      const Eigen::Vector3d P = *transducer(t_i + t.turnaround_s);
      double t_rx = t_i + t.turnaround_s;
      for (int n = 0; n < 40; ++n) t_rx = t_i + t.turnaround_s + (centre(t_rx) - P).norm() / kC_mps;
      positioning::Fix f;
      f.ping = k;
      f.transponder = "T1";
      f.status = positioning::FixStatus::ok;
      f.t_tx_s = t_tx;
      f.t_rx_s = t_rx;
      const Eigen::Vector3d p_array = positioning::p_array_from_local(*nav.pose_at(t_rx), truth_installation, P);
      f.p_array_m = p_array;
      f.cos_x = p_array.x() / p_array.norm();
      f.cos_y = p_array.y() / p_array.norm();
      f.slant_range_m = p_array.norm();
      fixes.push_back(f);
    }
  }
};

double worst_error_deg(const LeastSquaresResult& r, const positioning::InstallationAngles& truth) {
  return rad_to_deg(
      std::max({std::abs(r.angles.heading_rad - truth.heading_rad), std::abs(r.angles.pitch_rad - truth.pitch_rad),
                std::abs(r.angles.roll_rad - truth.roll_rad)}));
}

TEST(MovingReferenceCalibration, PredictionAtReplyTimeRemovesTheBiasOfIgnoringTheMotion) {
  const MovingScene scene;
  const positioning::Navigation nav(scene.navigation);
  ObservationOptions options;
  const auto built = build_observations(scene.config, nav, scene.fixes, options);
  ASSERT_EQ(built.status, ObservationStatus::ok) << built.message;
  ASSERT_EQ(built.set.observations.size(), scene.fixes.size()) << built.message;
  // Fixed weights: the test measures the bias of the geometry alone; estimated noise groups
  // would re-weight themselves on the wrong geometry's residuals and hide part of it.
  LeastSquaresConfig lsq_config;
  lsq_config.variance_components.enabled = false;
  const LeastSquaresEstimator estimator{lsq_config};
  const auto predicted = estimator.estimate(built.set);
  ASSERT_EQ(predicted.status, CalibrationStatus::ok) << predicted.message;
  // Noise-free fixes: what is left is the 20 Hz interpolation of the circling vessel (chords
  // of 0.1 m on a 50 m circle: 2.5e-5 m) and rounding, far below 1e-4 deg.
  EXPECT_LT(worst_error_deg(predicted, scene.truth), 1e-4);

  // Ignoring the motion: the reference where the track puts it at t_rx. At 2 m/s over the
  // 0.03-0.1 s of the return leg it is 6-20 cm ahead along the boat's course, 1.3e-3 rad of
  // line of sight at every range, always the same way: the angles take it up.
  ObservationSet ignoring = built.set;
  const auto& tc = scene.config.transponders[0];
  for (auto& o : ignoring.observations) {
    o.reference_local_m = reference_position_local_m(*tc.track, tc.track_offset_m, o.t_rx_s);
    o.p_vessel_m = predicted_p_vessel_m(o.C_local_from_vessel, o.origin_local_m, *o.reference_local_m,
                                        scene.config.installation.lever_arm_vessel_m);
  }
  const auto biased = estimator.estimate(ignoring);
  ASSERT_EQ(biased.status, CalibrationStatus::ok) << biased.message;
  EXPECT_GT(worst_error_deg(biased, scene.truth), 0.01) << "the motion ignored must bias some angle";
  EXPECT_GT(worst_error_deg(biased, scene.truth), 100.0 * worst_error_deg(predicted, scene.truth));
}

TEST(MovingReferenceCalibration, RepliesOutsideTheTrackAreSkippedAndCounted) {
  MovingScene scene;
  // Shorten the track to 60 s: the later half of the fixes reply after its end.
  auto records = scene.config.transponders[0].track->path.records();
  records.resize(601);
  scene.config.transponders[0].track->path = positioning::Navigation(records);
  const auto built = build_observations(scene.config, positioning::Navigation(scene.navigation), scene.fixes);
  ASSERT_EQ(built.status, ObservationStatus::ok) << built.message;
  EXPECT_GT(built.set.fixes_outside_track, 100U);
  EXPECT_EQ(built.set.observations.size() + built.set.fixes_outside_track, scene.fixes.size());
  EXPECT_NE(built.message.find("outside the track_csv"), std::string::npos) << built.message;
}

}  // namespace
}  // namespace usbl::calibration
