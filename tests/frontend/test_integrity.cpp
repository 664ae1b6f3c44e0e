// The front end's integrity checks: wiring faults and a reversed sweep become statuses of
// the pings (and warnings naming the channels), a single absurd sample only of the ping it
// touches; a clean recording passes them all.
#include "../common/synth_recording.hpp"

#include <usbl/core/units.hpp>
#include <usbl/frontend/integrity.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace usbl::positioning;
using namespace usbl::frontend;
using usbl::test::SynthReply;

namespace {

constexpr double kRate_hz = 96000.0;
constexpr int kPings = 6;
constexpr int kChannels = 4;

usbl::io::SystemConfig config(double f_start_hz = 20000.0, double f_end_hz = 24000.0) {
  return usbl::io::parse_system_config(
      "sound_speed_mps: 1500.0\n"
      "array:\n  elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]\n"
      "transponders:\n"
      "  - id: T1\n    reply: {type: lfm, f_start_hz: " +
          std::to_string(f_start_hz) + ", f_end_hz: " + std::to_string(f_end_hz) +
          ", duration_s: 0.004}\n"
          "    turnaround_s: 0.010\n"
          "pings: {first_s: 0.05, interval_s: 0.25}\n",
      "integrity.yaml");
}

std::vector<SynthReply> replies(const usbl::io::SystemConfig& c) {
  std::vector<SynthReply> r;
  for (int p = 0; p < kPings; ++p) {
    r.push_back({0, *c.pings.time_of_ping_s(static_cast<std::size_t>(p)),
                 40.0 * usbl::test::direction(30.0 + 55.0 * p, 35.0 + 5.0 * p), 0.05});
  }
  return r;
}

/// Synthesises with `made_with`, lets `edit` damage the samples, watches them with the
/// monitor, processes with `processed_with`; warnings of the monitor and closure go to `warnings`.
std::vector<Fix> run(const usbl::io::SystemConfig& made_with, const usbl::io::SystemConfig& processed_with,
                     const std::function<void(std::vector<float>&)>& edit, std::vector<std::string>* warnings = nullptr,
                     double noise_fs = 0.01) {
  auto rec = usbl::test::synthesise(made_with, kRate_hz, 0.05 + 0.25 * kPings, replies(made_with), noise_fs, 77);
  if (edit) edit(rec.interleaved);
  SampleIntegrityMonitor monitor(kChannels, kRate_hz);
  PingProcessor processor(processed_with, kRate_hz, kChannels, rec.frames);
  constexpr std::size_t block = 65536 * kChannels;
  for (std::size_t offset = 0; offset < rec.interleaved.size(); offset += block) {
    const std::size_t take = std::min(block, rec.interleaved.size() - offset);
    monitor.observe(std::span<float>(rec.interleaved.data() + offset, take),
                    static_cast<std::int64_t>(offset / kChannels));
    processor.push(std::span<const float>(rec.interleaved.data() + offset, take));
  }
  auto fixes = processor.finish();
  auto found = monitor.apply(fixes, processed_with);
  for (auto& w : closure_warnings(fixes, processed_with)) found.push_back(w);
  if (warnings) *warnings = found;
  return fixes;
}

std::size_t count(const std::vector<Fix>& fixes, FixStatus status) {
  return static_cast<std::size_t>(
      std::count_if(fixes.begin(), fixes.end(), [&](const Fix& f) { return f.status == status; }));
}

}  // namespace

TEST(Integrity, ACleanRecordingPassesEveryCheck) {
  std::vector<std::string> warnings;
  const auto fixes = run(config(), config(), {}, &warnings);
  EXPECT_EQ(count(fixes, FixStatus::ok), static_cast<std::size_t>(kPings));
  EXPECT_TRUE(warnings.empty()) << warnings.front();
}

TEST(Integrity, AnInvertedElementGivesInconsistentPhasesAndAWarningNamingItsPair) {
  std::vector<std::string> warnings;
  const auto fixes = run(
      config(), config(),
      [](std::vector<float>& x) {
        for (std::size_t n = 0; n < x.size(); n += kChannels) x[n] = -x[n];  // element 1 wired the wrong way round
      },
      &warnings);
  EXPECT_EQ(count(fixes, FixStatus::ok), 0u) << "no ok fix may carry the wrong direction";
  EXPECT_GE(count(fixes, FixStatus::inconsistent_phases), static_cast<std::size_t>(kPings - 1));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("suspect channel 1 or 3"), std::string::npos) << warnings[0];
}

TEST(Integrity, AReversedSweepGivesReplicaMismatchAndAWarningNamingTheTransponder) {
  std::vector<std::string> warnings;
  // Low noise, so the uncompressed peaks (12 dB below a matched one) are still detected.
  const auto fixes = run(config(24000.0, 20000.0), config(), {}, &warnings, 0.001);
  EXPECT_EQ(count(fixes, FixStatus::ok), 0u);
  EXPECT_GE(count(fixes, FixStatus::replica_mismatch), 3u);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("transponder T1"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("replica_mismatch"), std::string::npos) << warnings[0];
}

TEST(Integrity, ASurfaceImageInsideTheMainLobeIsNotAReplicaMismatchAndNavigationResolvesIt) {
  // Each reply followed by its image off a pressure-release surface (R = -1) 0.24-0.30 ms
  // later, inside the 0.25 ms main lobe of the 4 kHz sweep: delays at which the sum's peak is
  // flat at +-1 / (2B) (0.85-0.88 of the peak without noise, over the 0.8 limit) although both
  // arrivals are the replica. The image comes from the same direction here, so the phases stay
  // those of one plane wave and only the peak's shape is at stake. A vessel at rest at the
  // origin heading north, the transponder surveyed.
  const Eigen::Vector3d p_local_m(20.0, 25.0, -25.0);
  const auto c = usbl::io::parse_system_config(
      "sound_speed_mps: 1500.0\n"
      "array:\n  elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]\n"
      "installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}\n"
      "transponders:\n"
      "  - id: T1\n    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}\n"
      "    turnaround_s: 0.010\n    position_enu_m: [20, 25, -25]\n"
      "pings: {first_s: 0.05, interval_s: 0.25}\n",
      "image.yaml");
  std::vector<NavRecord> records;
  for (int i = 0; i <= 3; ++i) records.push_back(NavRecord{1.0 * i, Eigen::Vector3d::Zero(), 0.0, 0.0, 0.0});
  const Navigation nav(records);
  const double delays_s[] = {0.24e-3, 0.26e-3, 0.30e-3};
  std::vector<SynthReply> r;
  for (int p = 0; p < kPings; ++p) {
    SynthReply direct;
    direct.t_tx_s = *c.pings.time_of_ping_s(static_cast<std::size_t>(p));
    direct.p_array_m = p_array_from_local(*nav.pose_at(direct.t_tx_s), c.installation, p_local_m);
    direct.amplitude = 0.05;
    SynthReply image = direct;
    const double range_m = direct.p_array_m.norm();
    image.p_array_m *= (range_m + 0.5 * c.sound_speed_mps * delays_s[p % 3]) / range_m;  // two-way delay
    image.amplitude = -direct.amplitude;
    r.push_back(direct);
    r.push_back(image);
  }
  const Eigen::Vector3d u = r[0].p_array_m.normalized();
  const auto rec = usbl::test::synthesise(c, kRate_hz, 0.05 + 0.25 * kPings, r, 0.01, 77);
  for (const bool with_nav : {false, true}) {
    PingProcessor processor(c, kRate_hz, kChannels, rec.frames);
    processor.push(rec.interleaved);
    const auto fixes = processor.finish(with_nav ? &nav : nullptr);
    const std::string label = with_nav ? "with navigation: " : "without navigation: ";
    EXPECT_EQ(count(fixes, FixStatus::replica_mismatch), 0u)
        << label << "the sum of a reply and its surface image is compressed: it falls to 0.09-0.19 of its peak "
        << "within the capture (without noise), under the 0.4 limit";
    // The right cycles: one cycle is lambda / d = 0.23 in cosine; 0.05 is the wrong-cycle
    // limit of tools/validation/cycle_score.py. Not the single-arrival accuracy (about 1e-3
    // at 30 dB): each element reads its phase at its own highest hump, so the image still
    // biases the direction, by up to 0.01 here.
    for (const auto& f : fixes) {
      if (f.status != FixStatus::ok) continue;
      EXPECT_NEAR(*f.cos_x, u.x(), 0.05) << label << "ping " << f.ping << ": wrong cycle";
      EXPECT_NEAR(*f.cos_y, u.y(), 0.05) << label << "ping " << f.ping << ": wrong cycle";
    }
    if (with_nav) {
      EXPECT_GE(count(fixes, FixStatus::ok), static_cast<std::size_t>(kPings - 1))
          << "the surveyed position decides the cycles the two-humped peak leaves open (the innovation "
          << "test may refuse a biased one)";
    } else {
      // Noise decides, element by element, which hump of a flat peak is the highest, so the
      // coarse arrivals alone do not choose the cycles: ambiguous, not a wrong ok.
      EXPECT_EQ(count(fixes, FixStatus::ok) + count(fixes, FixStatus::ambiguous), static_cast<std::size_t>(kPings));
      EXPECT_GE(count(fixes, FixStatus::ambiguous), 1u) << "no flat peak: the case is not exercised";
    }
  }
}

TEST(Integrity, CaptureFloorIsTheMeanOverChannelsOfTheLowestOverTheHighestPower) {
  // Two channels, three slots, the middle one not held: channel 0 falls to a quarter of its
  // peak power, channel 1 is flat.
  const std::vector<std::complex<float>> capture{{2.0f, 0.0f}, {1.0f, 0.0f}, {9.0f, 0.0f},
                                                 {9.0f, 9.0f}, {0.0f, 1.0f}, {0.0f, 1.0f}};
  const std::vector<unsigned char> have{1, 0, 1};
  EXPECT_DOUBLE_EQ(capture_floor(capture, have, 2), 0.5 * (0.25 + 1.0));
  EXPECT_TRUE(std::isnan(capture_floor(capture, std::vector<unsigned char>{0, 0, 0}, 2)));
}

TEST(Integrity, ACopiedChannelGivesDuplicateChannelAndAWarningNamingBoth) {
  std::vector<std::string> warnings;
  const auto fixes = run(
      config(), config(),
      [](std::vector<float>& x) {
        for (std::size_t n = 0; n < x.size(); n += kChannels) x[n + 2] = x[n];  // channel 1 copied onto 3
      },
      &warnings);
  EXPECT_EQ(count(fixes, FixStatus::duplicate_channel), static_cast<std::size_t>(kPings));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("channels 1 and 3"), std::string::npos) << warnings[0];
}

TEST(Integrity, AnAbsurdSampleIsAStatusOfThePingItTouchesOnly) {
  const auto c = config();
  const auto r = replies(c);
  // One huge finite value in the middle of ping 2's reply on channel 2.
  const double t_rx_s = usbl::test::true_centre_arrival_s(c, r[2]) + 0.002;
  const auto frame = usbl::core::first_sample_at_or_after(t_rx_s, kRate_hz);
  std::vector<std::string> warnings;
  const auto fixes = run(
      c, c, [&](std::vector<float>& x) { x[static_cast<std::size_t>(frame) * kChannels + 1] = 3.0e38f; }, &warnings);
  ASSERT_EQ(fixes.size(), static_cast<std::size_t>(kPings)) << "the recording is processed to its end";
  for (const auto& f : fixes) {
    EXPECT_EQ(f.status, f.ping == 2 ? FixStatus::bad_sample : FixStatus::ok) << "ping " << f.ping;
  }
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("channel 2"), std::string::npos) << warnings[0];
}

TEST(Integrity, CrossClosureIsZeroForAPlaneWaveAndPiForAnInvertedElement) {
  const auto c = config();
  const auto geometry = c.geometry();
  const Eigen::Vector3d u = usbl::test::direction(40.0, 30.0).normalized();
  const double k = 2.0 * std::numbers::pi * 22000.0 / 1500.0;
  std::vector<double> phase(kChannels);
  for (int e = 0; e < kChannels; ++e) phase[static_cast<std::size_t>(e)] = 0.7 + k * geometry.element_array_m(e).dot(u);
  EXPECT_NEAR(cross_phase_closure_rad(geometry, *geometry.cross_pairs(), phase, u, k), 0.0, 1e-9);
  phase[0] += std::numbers::pi;
  EXPECT_NEAR(std::abs(cross_phase_closure_rad(geometry, *geometry.cross_pairs(), phase, u, k)), std::numbers::pi,
              1e-9);
}

TEST(Integrity, BadMonitorSettingsAreRejected) {
  EXPECT_THROW(SampleIntegrityMonitor(1, kRate_hz), std::invalid_argument);
  EXPECT_THROW(SampleIntegrityMonitor(4, 0.0), std::invalid_argument);
  EXPECT_THROW(SampleIntegrityMonitor(4, kRate_hz, 0.0f), std::invalid_argument);
}

TEST(Integrity, SamplesWithinFullScaleSkipOnlyAScanThatCannotFindAnything) {
  // Within full scale and a limit of at least full scale, no sample can be absurd: the scan is
  // skipped, the identical-channel check is not. A limit below full scale keeps the scan (a
  // sample of 0.9 is then absurd), whatever the flag says.
  std::vector<float> block(4 * 64);
  for (std::size_t n = 0; n < block.size(); ++n) block[n] = 0.001f * static_cast<float>(n % 97);
  for (std::size_t n = 0; n < block.size(); n += 4) block[n + 3] = block[n];  // channel 1 copied onto 4
  block[4 * 10 + 1] = 0.9f;
  std::vector<float> kept = block;
  SampleIntegrityMonitor within(4, kRate_hz, SampleIntegrityMonitor::kDefaultAbsurdLimit, true);
  within.observe(kept, 0);
  EXPECT_EQ(within.absurd_sample_count(), 0u);
  EXPECT_EQ(kept, block) << "no sample within full scale is changed";
  std::vector<Fix> fixes(1);
  fixes[0].transponder = "T1";
  fixes[0].t_tx_s = 0.0;
  fixes[0].status = FixStatus::ok;
  (void)within.apply(fixes, config());
  EXPECT_EQ(fixes[0].status, FixStatus::duplicate_channel) << "the identical-channel check still runs";
  std::vector<float> strict_block = block;
  SampleIntegrityMonitor strict(4, kRate_hz, 0.5f, true);
  strict.observe(strict_block, 0);
  EXPECT_EQ(strict.absurd_sample_count(), 1u) << "a limit below full scale keeps the scan";
  EXPECT_EQ(strict_block[4 * 10 + 1], 0.0f);
}
