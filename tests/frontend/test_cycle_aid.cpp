#include "../common/synth_recording.hpp"

#include <usbl/core/errors.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/frontend/track_filter.hpp>
#include <usbl/positioning/frames.hpp>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

using namespace usbl::positioning;
using namespace usbl::io;
using namespace usbl::frontend;
using usbl::test::SynthReply;

namespace {

constexpr double kRate = 96000.0;
constexpr double kNoise = 0.01;

// One transponder (LFM 20-24 kHz, 4 ms) on the paper's cross, surveyed at `position`.
std::string yaml(const std::string& position, const std::string& processing) {
  return "sound_speed_mps: 1500.0\n"
         "array: {elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]}\n"
         "installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}\n"
         "transponders:\n"
         "  - id: T1\n"
         "    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}\n"
         "    turnaround_s: 0.010\n" +
         position + "pings: {first_s: 0.05, interval_s: 0.25}\n" + processing;
}

std::string surveyed(const Eigen::Vector3d& p) {
  return "    position_enu_m: [" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) +
         "]\n";
}

// A vessel at rest at the origin, heading north, 1 Hz records (within max_nav_gap_s).
Navigation still_vessel() {
  std::vector<NavRecord> records;
  for (int i = 0; i <= 10; ++i) records.push_back(NavRecord{1.0 * i, Eigen::Vector3d::Zero(), 0.0, 0.0, 0.0});
  return Navigation(records);
}

// Amplitude that gives `snr_db` per element after the matched filter.
double amplitude_for(const SystemConfig& config, double snr_db) {
  const double unit = usbl::test::expected_snr(config.transponders[0].reply, kRate, 1.0, kNoise);
  return std::sqrt(std::pow(10.0, snr_db / 10.0) / unit);
}

std::vector<Fix> process(const SystemConfig& config, const Eigen::Vector3d& transponder_local_m, int pings,
                         double snr_db, unsigned seed) {
  const Navigation nav = still_vessel();
  std::vector<SynthReply> replies;
  for (int p = 0; p < pings; ++p) {
    SynthReply r;
    r.t_tx_s = *config.pings.time_of_ping_s(static_cast<std::size_t>(p));
    r.p_array_m = p_array_from_local(*nav.pose_at(r.t_tx_s), config.installation, transponder_local_m);
    r.amplitude = amplitude_for(config, snr_db);
    replies.push_back(r);
  }
  const auto rec = usbl::test::synthesise(config, kRate, 0.05 + 0.25 * pings, replies, kNoise, seed);
  PingProcessor processor(config, kRate, 4, rec.frames, front_end_options(config.processing));
  processor.push(rec.interleaved);
  return processor.finish(&nav);
}

TEST(CycleAid, BadConfigurationIsRejected) {
  const std::string position = surveyed(Eigen::Vector3d(10.0, 20.0, -30.0));
  auto rejects = [&](const std::string& processing, const std::string& key) {
    try {
      (void)parse_system_config(yaml(position, processing), "aid.yaml");
      ADD_FAILURE() << processing << " was accepted";
    } catch (const usbl::core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  rejects("processing: {cycle_aid: sometimes}\n", "processing.cycle_aid");
  rejects("processing: {max_wrong_cycle_probability: 1.5}\n", "processing.max_wrong_cycle_probability");
  rejects("processing: {max_wrong_cycle_probability: 0}\n", "processing.max_wrong_cycle_probability");
  rejects("processing: {tracker: {accel_sigma_mps2: -1}}\n", "processing.tracker.accel_sigma_mps2");
  rejects("processing: {tracker: {max_gap_s: 0}}\n", "processing.tracker.max_gap_s");
  rejects("processing: {tracker: {gate_probability: 2}}\n", "processing.tracker.gate_probability");
  rejects("processing: {tracker: {accel_sigma: 1}}\n", "accel_sigma");
  rejects("processing: {cycle_prior: {installation_sigma_deg: 0}}\n", "processing.cycle_prior.installation_sigma_deg");
  const auto config = parse_system_config(
      yaml(position, "processing: {cycle_aid: tracker, tracker: {accel_sigma_mps2: 0.5, max_gap_s: 4}}\n"), "ok.yaml");
  EXPECT_EQ(config.processing.cycle_aid, CycleAid::tracker);
  EXPECT_EQ(config.processing.tracker.accel_sigma_mps2, 0.5);
  EXPECT_EQ(config.processing.tracker.max_gap_s, 4.0);
  // Written and read back to the same values.
  const auto again = parse_system_config(system_config_to_yaml(config), "again.yaml");
  EXPECT_EQ(again.processing.cycle_aid, CycleAid::tracker);
  EXPECT_EQ(again.processing.tracker.accel_sigma_mps2, 0.5);
  EXPECT_EQ(again.processing.tracker.max_gap_s, 4.0);
  EXPECT_THROW(TrackFilter(TrackFilterSettings{0.0, 10.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(TrackFilter(TrackFilterSettings{0.2, -1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW((void)direction_prior(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), 0.01),
               std::invalid_argument);
}

TEST(CycleAid, SurveyedTransponderResolvesPingsThatAreAmbiguousAlone) {
  // 40 m at 50 deg depression, 18 dB: the envelope cannot tell the cross's aliases apart
  // (single-ping ok fraction 7 % at 20 dB, docs/front-end.md), the survey and the
  // navigation can (prior sigma 0.04 against an alias 0.32 away).
  const Eigen::Vector3d p_local(20.0, 18.0, -30.6);
  const auto off = parse_system_config(yaml(surveyed(p_local), "processing: {cycle_aid: off}\n"), "off.yaml");
  const auto aided = parse_system_config(yaml(surveyed(p_local), ""), "auto.yaml");
  const int pings = 8;
  const auto alone = process(off, p_local, pings, 18.0, 11);
  const auto fixes = process(aided, p_local, pings, 18.0, 11);
  ASSERT_EQ(alone.size(), fixes.size());
  int ambiguous_alone = 0, tracked = 0;
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const auto& f = fixes[i];
    EXPECT_FALSE(alone[i].filtered_m) << "cycle_aid off gives no filtered output";
    if (alone[i].status == FixStatus::ambiguous) ++ambiguous_alone;
    ASSERT_EQ(f.status, FixStatus::ok) << "ping " << f.ping << " (alone: " << to_string(alone[i].status) << ")";
    // A wrong cycle moves a cosine by 0.23 (lambda/d on each axis); the 18 dB CRB is 5e-3.
    const Eigen::Vector3d u =
        p_array_from_local(*still_vessel().pose_at(f.t_tx_s), aided.installation, p_local).normalized();
    EXPECT_NEAR(*f.cos_x, u.x(), 0.03) << "ping " << f.ping << ": wrong cycle";
    EXPECT_NEAR(*f.cos_y, u.y(), 0.03) << "ping " << f.ping << ": wrong cycle";
    EXPECT_EQ(f.tracked, alone[i].status == FixStatus::ambiguous) << "tracked = the ping alone was ambiguous";
    if (f.tracked) ++tracked;
    ASSERT_TRUE(f.filtered_m && f.filtered_sigma_m) << "ping " << f.ping;
    // Filtered in G with its 1-sigma: the truth within 4 sigma per axis (a 1e-4 event).
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(std::abs((*f.filtered_m)(a)-p_local(a)), 4.0 * (*f.filtered_sigma_m)(a) + 1e-3)
          << "ping " << f.ping << " axis " << a;
    }
  }
  EXPECT_GE(ambiguous_alone, pings / 2) << "the case must be one the ping alone cannot decide";
  EXPECT_EQ(tracked, ambiguous_alone);
}

TEST(CycleAid, WrongSurveyFailsTheInnovationTestAndIsNotFed) {
  // 30 dB: every ping resolves alone. The survey is wrong by 15 deg of azimuth about the
  // vessel (0.18 in cosine); with a 0.5 deg installation sigma the prior's sigma is 0.016,
  // so whichever candidate wins sits > 8 sigma from it (chi-square > 70, gate 18.4).
  const Eigen::Vector3d p_true(20.0, 18.0, -30.6);
  const double turn = 15.0 * M_PI / 180.0;
  const Eigen::Vector3d p_wrong(std::cos(turn) * p_true.x() - std::sin(turn) * p_true.y(),
                                std::sin(turn) * p_true.x() + std::cos(turn) * p_true.y(), p_true.z());
  const std::string processing = "processing: {cycle_aid: prior, cycle_prior: {installation_sigma_deg: 0.5}}\n";
  const auto right = parse_system_config(yaml(surveyed(p_true), processing), "right.yaml");
  const auto wrong = parse_system_config(yaml(surveyed(p_wrong), processing), "wrong.yaml");
  const auto good = process(right, p_true, 4, 30.0, 12);
  const auto bad = process(wrong, p_true, 4, 30.0, 12);
  for (std::size_t i = 0; i < good.size(); ++i) {
    EXPECT_EQ(good[i].status, FixStatus::ok) << "ping " << good[i].ping << " with the right survey";
    EXPECT_TRUE(good[i].filtered_m) << "ok fixes feed the track";
    EXPECT_EQ(bad[i].status, FixStatus::ambiguous) << "ping " << bad[i].ping << ": the prior contradicts the phases";
    EXPECT_FALSE(bad[i].cos_x) << "an ambiguous fix has no direction";
    EXPECT_FALSE(bad[i].filtered_m) << "ping " << bad[i].ping << ": a rejected fix must not be fed to the track";
  }
}

TEST(TrackFilter, RestartsCleanlyAfterAGap) {
  TrackFilter track(TrackFilterSettings{0.2, 5.0, 2.0});
  const Eigen::Matrix3d r = 0.01 * Eigen::Matrix3d::Identity();  // 0.1 m
  for (int i = 0; i < 10; ++i) track.update(i * 1.0, Eigen::Vector3d(1.0 * i, 0.0, -50.0), r);
  const auto before = track.predict(10.0);
  ASSERT_TRUE(before);
  EXPECT_NEAR(before->position_m.x(), 10.0, 0.3) << "1 m/s along x, predicted one second on";
  EXPECT_FALSE(track.predict(9.0 + 5.5)) << "beyond max_gap_s there is no prediction";
  // After the gap the target is somewhere else: the new track starts from the new fix
  // alone, at rest, not pulled toward the old one.
  track.update(20.0, Eigen::Vector3d(-30.0, 40.0, -45.0), r);
  EXPECT_EQ(track.updates(), 1);
  const auto after = track.predict(20.0);
  ASSERT_TRUE(after);
  EXPECT_NEAR((after->position_m - Eigen::Vector3d(-30.0, 40.0, -45.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(after->covariance_m2(0, 0), 0.01, 1e-12) << "the new track's sigma is the fix's";
}

TEST(TrackFilter, FilteredSigmaIsHonestOnAManoeuvringTarget) {
  // A target whose acceleration is white noise of the configured density (manoeuvring in
  // every axis), seen at 1 Hz with 0.5 m noise in x, y and 0.05 m in z; 30 tracks of 150
  // fixes after a 10-fix settling. A Gaussian error lies within 2 sigma 95.45 % of the
  // time; the fixes of a track are correlated over ~5 fixes, so ~2400 independent samples
  // give a std of 0.4 %: +-3 % fails for a sigma 25 % off.
  const double accel = 0.3, dt = 1.0;
  const Eigen::Vector3d noise_m(0.5, 0.5, 0.05);
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> normal(0.0, 1.0);
  // Exact discrete process noise of the continuous white acceleration, for one axis.
  Eigen::Matrix2d q;
  q << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
  q *= accel * accel;
  const Eigen::Matrix2d lq = q.llt().matrixL();
  int inside = 0, total = 0;
  for (int track_index = 0; track_index < 30; ++track_index) {
    TrackFilter track(TrackFilterSettings{accel, 5.0, 2.0});
    Eigen::Matrix<double, 3, 2> truth;  // per axis (position, velocity)
    truth.setZero();
    truth.col(1) = Eigen::Vector3d(1.5 * normal(rng), 1.5 * normal(rng), 0.2 * normal(rng));
    for (int i = 0; i < 160; ++i) {
      if (i > 0) {
        for (int a = 0; a < 3; ++a) {
          const Eigen::Vector2d w = lq * Eigen::Vector2d(normal(rng), normal(rng));
          truth(a, 0) += dt * truth(a, 1) + w(0);
          truth(a, 1) += w(1);
        }
      }
      const Eigen::Vector3d z =
          truth.col(0) + noise_m.cwiseProduct(Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
      track.update(i * dt, z, noise_m.cwiseAbs2().asDiagonal().toDenseMatrix());
      if (i < 10) continue;
      const auto estimate = track.predict(i * dt);
      ASSERT_TRUE(estimate);
      for (int a = 0; a < 3; ++a) {
        const double sigma = std::sqrt(estimate->covariance_m2(a, a));
        if (std::abs(estimate->position_m(a) - truth(a, 0)) <= 2.0 * sigma) ++inside;
        ++total;
      }
    }
  }
  const double fraction = static_cast<double>(inside) / total;
  EXPECT_NEAR(fraction, 0.9545, 0.03) << inside << " of " << total << " filtered coordinates within 2 sigma";
}

}  // namespace
