#include <usbl/core/errors.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/io/config.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

namespace {

using usbl::dsp::ReplyType;

// Line 3 holds the reply under test, so every message must name system.yaml:3.
std::string config_with(const std::string& reply) {
  return "sound_speed_mps: 1500.0\n"
         "transponders:\n"
         "  - {id: T1, turnaround_s: 0.01, reply: " +
         reply +
         "}\n"
         "array:\n"
         "  elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]\n"
         "installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}\n"
         "pings: {first_s: 0.05, interval_s: 1.0}\n";
}

std::string error_of(const std::string& reply, const std::string& source = "system.yaml") {
  try {
    (void)usbl::io::parse_system_config(config_with(reply), source);
  } catch (const usbl::core::InputError& e) {
    return e.what();
  }
  return "no error";
}

class TempDir {
 public:
  TempDir() : path_(std::filesystem::temp_directory_path() / ("usbl_reply_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

void write_template(const std::filesystem::path& path, int channels, std::size_t frames) {
  usbl::dsp::WavWriter out(path, 96000.0, channels, usbl::dsp::SampleFormat::float32);
  std::vector<double> interleaved(frames * static_cast<std::size_t>(channels));
  for (std::size_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) / 96000.0;
    interleaved[k * static_cast<std::size_t>(channels)] =
        0.5 * std::sin(2.0 * std::numbers::pi * (21000.0 + 5e5 * t) * t);
  }
  out.write(std::span<const double>(interleaved));
}

TEST(ReplyYaml, NewTypesAreRead) {
  const auto hfm = usbl::io::parse_system_config(
      config_with("{type: hfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}"), "system.yaml");
  EXPECT_EQ(hfm.transponders[0].reply.type, ReplyType::hfm);
  const auto code = usbl::io::parse_system_config(
      config_with("{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 5}"), "system.yaml");
  EXPECT_EQ(code.transponders[0].reply.chips.size(), 31u);
  EXPECT_NEAR(code.transponders[0].reply.duration_s, 31.0 / 4000.0, 1e-15) << "duration = chips / chip rate";
  const auto listed = usbl::io::parse_system_config(
      config_with("{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, chips: [1, 1, 1, -1, -1, 1, -1]}"), "system.yaml");
  EXPECT_EQ(listed.transponders[0].reply.chips[3], -1);
}

TEST(ReplyYaml, FileTemplateIsReadRelativeToTheConfigurationAndWrittenBack) {
  TempDir dir;
  write_template(dir.path() / "reply.wav", 2, 480);
  { std::ofstream(dir.path() / "system.yaml") << config_with("{type: file, path: reply.wav, channel: 1}"); }
  const auto c = usbl::io::load_system_config(dir.path() / "system.yaml");
  const auto& reply = c.transponders[0].reply;
  ASSERT_EQ(reply.type, ReplyType::file);
  EXPECT_NEAR(reply.duration_s, 480.0 / 96000.0, 1e-15);
  EXPECT_GT(reply.band_low_hz(), 19000.0);
  EXPECT_LT(reply.band_high_hz(), 28000.0);
  // Written elsewhere, read back: the template by its absolute path, the same waveform.
  std::filesystem::create_directories(dir.path() / "out");
  usbl::io::write_system_config(dir.path() / "out" / "system.yaml", c);
  const auto again = usbl::io::load_system_config(dir.path() / "out" / "system.yaml");
  const auto& r2 = again.transponders[0].reply;
  ASSERT_EQ(r2.type, ReplyType::file);
  EXPECT_EQ(std::abs(usbl::dsp::reply_analytic(r2, 0.002) - usbl::dsp::reply_analytic(reply, 0.002)), 0.0);
  // And a code keeps its degree and taps.
  const auto code = usbl::io::parse_system_config(
      config_with("{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 6, mseq_taps: [6, 5]}"), "system.yaml");
  usbl::io::write_system_config(dir.path() / "out" / "code.yaml", code);
  const auto code2 = usbl::io::load_system_config(dir.path() / "out" / "code.yaml");
  EXPECT_EQ(code2.transponders[0].reply.chips, code.transponders[0].reply.chips);
  EXPECT_EQ(code2.transponders[0].reply.mseq_taps, (std::vector<int>{6, 5}));
}

TEST(ReplyYaml, BadNewKeysNameTheFileLineKeyAndValue) {
  struct Case {
    std::string reply, key, value;
  };
  const std::vector<Case> cases = {
      {"{type: hfm, f_start_hz: 20000, f_end_hz: 20000, duration_s: 0.004}", "transponders[0].reply", "20000"},
      {"{type: hfm, f_start_hz: -3, f_end_hz: 24000, duration_s: 0.004}", "transponders[0].reply", "-3"},
      {"{type: sonar, f_hz: 1}", "transponders[0].reply.type", "'sonar'"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: -4000, mseq_degree: 5}", "transponders[0].reply.chip_rate_hz", "-4000"},
      {"{type: bpsk, f_hz: 3000, chip_rate_hz: 4000, mseq_degree: 5}", "transponders[0].reply", "4000"},
      {"{type: bpsk, f_hz: -24000, chip_rate_hz: 4000, mseq_degree: 5}", "transponders[0].reply", "-24000"},
      {"{type: hfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: -0.004}", "transponders[0].reply", "-0.004"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 25}", "transponders[0].reply.mseq_degree", "25"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 4.5}", "transponders[0].reply.mseq_degree", "4.5"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 4, mseq_taps: [4, 2]}",
       "transponders[0].reply.mseq_taps", "[4, 2]"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 4, mseq_taps: [4, 9]}",
       "transponders[0].reply.mseq_taps[1]", "9"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, chips: [1, 0, -1]}", "transponders[0].reply.chips[1]", "0"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000}", "transponders[0].reply", "chips"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, chips: [1, -1], mseq_degree: 3}", "transponders[0].reply",
       "not both"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 5, duration_s: 0.1}", "transponders[0].reply",
       "duration_s"},
      {"{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 5, taper_fraction: 0.01}",
       "transponders[0].reply.taper_fraction", "0.01"},
      {"{type: file, path: no_such_template.wav}", "transponders[0].reply.path", "no_such_template.wav"},
      {"{type: file}", "transponders[0].reply", "path"},
      {"{type: file, path: x.wav, channel: 0}", "transponders[0].reply.channel", "0"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(c.reply);
    EXPECT_NE(msg.find("system.yaml:3"), std::string::npos) << c.reply << "\n  -> " << msg;
    EXPECT_NE(msg.find(c.key), std::string::npos) << c.reply << "\n  -> " << msg;
    EXPECT_NE(msg.find(c.value), std::string::npos) << c.reply << "\n  -> " << msg;
  }
}

TEST(ReplyYaml, BadTemplatesNameTheFileAndTheReason) {
  TempDir dir;
  write_template(dir.path() / "mono.wav", 1, 480);
  write_template(dir.path() / "short.wav", 1, 4);
  { std::ofstream(dir.path() / "text.wav") << "not a sound file\n"; }
  const std::string base = (dir.path() / "system.yaml").string();
  EXPECT_NE(error_of("{type: file, path: mono.wav, channel: 2}", base).find("has 1 channel"), std::string::npos);
  EXPECT_NE(error_of("{type: file, path: short.wav}", base).find("got 4"), std::string::npos);
  const std::string msg = error_of("{type: file, path: text.wav}", base);
  EXPECT_NE(msg.find("transponders[0].reply.path"), std::string::npos) << msg;
  EXPECT_NE(msg.find("text.wav"), std::string::npos) << msg;
}

}  // namespace
