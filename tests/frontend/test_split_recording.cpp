// One recording on several threads (process_recording with threads > 1): the fixes file is
// the same byte for byte whatever the thread count, including the sample-health statuses
// (which need every sample) and first-arrival mode (regional maxima kept across blocks).
#include "../common/synth_recording.hpp"

#include <usbl/core/units.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/fixes_file.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

using namespace usbl::frontend;
using usbl::io::SystemConfig;
using usbl::positioning::Fix;
using usbl::positioning::FixStatus;
using usbl::test::SynthReply;

namespace {

constexpr double kRate_hz = 96000.0;
constexpr int kPings = 8;
constexpr double kInterval_s = 0.25;

SystemConfig config(const std::string& processing) {
  return usbl::io::parse_system_config(
      "sound_speed_mps: 1500.0\n"
      "array:\n  elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]\n"
      "transponders:\n"
      "  - id: T1\n    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}\n"
      "    turnaround_s: 0.010\n"
      "  - id: T2\n    reply: {type: lfm, f_start_hz: 26000, f_end_hz: 30000, duration_s: 0.004}\n"
      "    turnaround_s: 0.015\n"
      "pings: {first_s: 0.05, interval_s: 0.25}\n" +
          processing,
      "split.yaml");
}

std::filesystem::path temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("usbl_test_split_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Both transponders every ping (ranges 20-140 m, directions over the hemisphere), an echo
// 0.8 m behind T1's reply on odd pings, and a 40-sample dropout inside ping 4's T1 reply on
// channel 2; written as PCM16, or as float with an absurd sample (zeroed by the sample checks
// of every thread) inside ping 6's T1 reply on channel 1.
std::filesystem::path write_recording(const SystemConfig& c,
                                      usbl::dsp::SampleFormat format = usbl::dsp::SampleFormat::pcm16) {
  std::vector<SynthReply> replies;
  for (int p = 0; p < kPings; ++p) {
    const double t_tx = 0.05 + kInterval_s * p;
    for (std::size_t k = 0; k < 2; ++k) {
      const double range_m = 20.0 + std::fmod(47.0 * p + 13.0 * static_cast<double>(k), 120.0);
      const auto u = usbl::test::direction(40.0 * p + 90.0 * static_cast<double>(k), 15.0 + std::fmod(23.0 * p, 70.0));
      replies.push_back({k, t_tx, range_m * u, 0.05});
      if (k == 0 && p % 2 == 1) replies.push_back({k, t_tx, (range_m + 0.8) * u, 0.03});
    }
  }
  auto rec = usbl::test::synthesise(c, kRate_hz, 0.05 + kInterval_s * kPings, replies, 0.01, 19);
  const double t_rx = usbl::test::true_centre_arrival_s(c, replies[10]);  // ping 4, T1 (odd pings also hold an echo)
  const std::int64_t first = usbl::core::first_sample_at_or_after(t_rx, kRate_hz) + 150;
  for (std::int64_t n = first; n < first + 40; ++n) rec.interleaved[static_cast<std::size_t>(n) * 4 + 2] = 0.0f;
  if (format != usbl::dsp::SampleFormat::pcm16) {
    const double t6 = usbl::test::true_centre_arrival_s(c, replies[15]);  // ping 6, T1
    const std::int64_t n6 = usbl::core::first_sample_at_or_after(t6, kRate_hz) + 100;
    rec.interleaved[static_cast<std::size_t>(n6) * 4 + 1] = 5.0e4f;
  }
  const auto path = temp_path(format == usbl::dsp::SampleFormat::pcm16 ? "split.wav" : "split_float.wav");
  usbl::dsp::WavWriter writer(path, kRate_hz, 4, format);
  writer.write(std::span<const float>(rec.interleaved));
  writer.close();
  return path;
}

std::string fixes_text(const SystemConfig& c, const std::filesystem::path& wav, std::size_t threads,
                       std::vector<Fix>* fixes_out = nullptr) {
  usbl::dsp::WavReader reader(wav);
  const auto fixes = process_recording(c, reader, nullptr, {}, nullptr, threads);
  const auto out = temp_path("fixes_" + std::to_string(threads) + ".csv");
  usbl::io::write_fixes_csv(out, fixes);
  if (fixes_out != nullptr) *fixes_out = fixes;
  return read_text(out);
}

TEST(SplitRecording, FixesFileIsTheSameForAnyThreadCount) {
  const auto wav = write_recording(config(""));
  for (const std::string processing : {"", "processing: {first_arrival_db: 10}\n"}) {
    const auto c = config(processing);
    std::vector<Fix> fixes;
    const std::string one = fixes_text(c, wav, 1, &fixes);
    // The comparison means something only if the run holds both kinds of status.
    ASSERT_EQ(fixes.size(), static_cast<std::size_t>(2 * kPings));
    int ok = 0, dropout = 0;
    for (const auto& f : fixes) {
      ok += f.status == FixStatus::ok ? 1 : 0;
      dropout += f.status == FixStatus::dropout ? 1 : 0;
    }
    EXPECT_GE(ok, 2 * kPings - 4) << processing << ": most replies give ok fixes at ~33 dB";
    EXPECT_EQ(dropout, 1) << processing << ": the damaged reply, found from the health monitor";
    // 20 threads: more segments than pings, so some own no window at all.
    for (const std::size_t threads : {2U, 20U}) {
      EXPECT_EQ(fixes_text(c, wav, threads), one) << processing << ": " << threads << " threads";
    }
  }
  // A float file is checked for absurd samples on every thread (integer PCM cannot hold them).
  const auto c = config("");
  const auto float_wav = write_recording(c, usbl::dsp::SampleFormat::float32);
  const std::string one = fixes_text(c, float_wav, 1);
  for (const std::size_t threads : {2U, 20U}) {
    EXPECT_EQ(fixes_text(c, float_wav, threads), one) << "float file, " << threads << " threads";
  }
  std::filesystem::remove_all(temp_path("x").parent_path());
}

TEST(SplitRecording, ChunksCoverTheRecordingOnTheBlockGridAndShrinkTowardsItsEnd) {
  const auto c = config("");
  const auto wav = write_recording(c);
  const usbl::dsp::WavReader probe(wav);
  for (const std::size_t threads : {2U, 3U}) {
    PingProcessor whole(c, probe.sample_rate_hz(), probe.channel_count(), probe.frame_count());
    SplitRecording split(wav, whole, threads);
    // The identity test above means something only if the recording is cut into more chunks
    // than threads, so that chunks change hands.
    ASSERT_GT(split.chunk_count(), 2 * threads) << threads << " threads";
    const std::int64_t hop = whole.hop_samples();
    EXPECT_EQ(split.chunk_lag_range(0).first, std::numeric_limits<std::int64_t>::min());
    EXPECT_EQ(split.chunk_lag_range(split.chunk_count() - 1).second, std::numeric_limits<std::int64_t>::max());
    std::int64_t previous_length = std::numeric_limits<std::int64_t>::max();
    for (std::size_t k = 1; k < split.chunk_count(); ++k) {
      const auto [from, to] = split.chunk_lag_range(k);
      EXPECT_EQ(from, split.chunk_lag_range(k - 1).second) << "chunk " << k << " starts where the one before ends";
      EXPECT_EQ(from % hop, 0) << "chunk " << k << " starts on the block grid";
      if (k + 1 == split.chunk_count()) break;
      EXPECT_LE(to - from, previous_length) << "chunk " << k << ": guided sizes do not grow";
      previous_length = to - from;
    }
    // No frame pushed: join() searches what the workers did not take, so every window of the
    // recording still gets its fix.
    split.join();
    EXPECT_EQ(whole.finish().size(), static_cast<std::size_t>(2 * kPings)) << threads << " threads";
  }
  PingProcessor whole(c, probe.sample_rate_hz(), probe.channel_count(), probe.frame_count());
  EXPECT_THROW(SplitRecording(wav, whole, 0), std::invalid_argument) << "threads must be at least 1";
  std::filesystem::remove_all(temp_path("x").parent_path());
}

TEST(SplitRecording, SegmentRolesAreSetBeforeTheFirstPush) {
  const auto c = config("");
  PingProcessor processor(c, kRate_hz, 4, 96000);
  std::vector<float> frames(400, 0.0f);
  processor.push(frames);
  EXPECT_THROW(processor.restrict_to_segment(0, 1000), std::logic_error);
  EXPECT_THROW(processor.monitor_health_only(), std::logic_error);
  PingProcessor segment(c, kRate_hz, 4, 96000);
  segment.restrict_to_segment(0, 1000);
  EXPECT_THROW((void)segment.finish(), std::logic_error) << "a segment is completed by finish_segment";
}

TEST(SplitRecording, SegmentCopiedFromAPrototypeStartsWhereARestrictedOneDoes) {
  const auto c = config("");
  const PingProcessor prototype(c, kRate_hz, 4, 96000);
  // Lags around the second ping's windows (t_tx 0.30 s), and a range holding no window.
  for (const auto& [from, to] : {std::pair<std::int64_t, std::int64_t>{20000, 40000}, {0, 1000}, {90000, 96000}}) {
    PingProcessor restricted(c, kRate_hz, 4, 96000);
    restricted.restrict_to_segment(from, to);
    const PingProcessor copied(prototype, from, to);
    EXPECT_EQ(copied.first_frame(), restricted.first_frame()) << "lags [" << from << ", " << to << ")";
    EXPECT_EQ(copied.segment_done(), restricted.segment_done()) << "lags [" << from << ", " << to << ")";
  }
  EXPECT_FALSE(PingProcessor(prototype, 20000, 40000).segment_done()) << "the second ping's windows start here";
  // The whole-recording processor of a split run monitors health and is pushed while the
  // chunks are copied from it: its windows are the ones it was built with.
  PingProcessor health(c, kRate_hz, 4, 96000);
  health.monitor_health_only();
  health.push(std::vector<float>(4 * 48000, 0.0f));
  for (const auto& [from, to] : {std::pair<std::int64_t, std::int64_t>{20000, 40000}, {90000, 96000}}) {
    const PingProcessor from_health(health, from, to);
    const PingProcessor from_fresh(prototype, from, to);
    EXPECT_EQ(from_health.first_frame(), from_fresh.first_frame()) << "lags [" << from << ", " << to << ")";
    EXPECT_EQ(from_health.segment_done(), from_fresh.segment_done()) << "lags [" << from << ", " << to << ")";
  }
  PingProcessor searched(c, kRate_hz, 4, 96000);
  std::vector<float> silence(4 * 48000, 0.0f);
  searched.push(silence);
  EXPECT_THROW(PingProcessor(searched, 0, 96000), std::logic_error) << "its first windows are already searched";
}

}  // namespace
