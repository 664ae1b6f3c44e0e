#include <usbl/core/errors.hpp>
#include <usbl/design/design_spec.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/positioning/navigation.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace {

using usbl::core::InputError;
using usbl::design::parse_design;

const std::string kGood = R"(sound_speed_mps: 1490
cross_spacings_m: [0.1, 0.3]
arrays:
  - name: triangle
    elements_m: [[0.1, 0.0, 0.0], [-0.05, 0.0866, 0.0], [-0.05, -0.0866, 0.0]]
replies:
  - {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
  - {name: tone, type: cw, f_hz: 30000, duration_s: 0.002, taper_fraction: 0.5}
snr_db: {min: 10, max: 30, step: 5}
errors: {phase_sigma_rad: 0.01, sound_speed_sigma_mps: 0.5, time_sigma_s: 1e-5, element_position_sigma_m: 0.0005}
targets:
  - {horizontal_m: 100, depth_m: 100}
  - {horizontal_m: 0, depth_m: 50, azimuth_deg: 45}
monte_carlo: {trials: 50, snr_db: [20, 25], range_m: 30, sample_rate_hz: 96000, seed: 7}
recommendation: {design_snr_db: 22, max_wrong_cycle_probability: 0.01}
)";

// Replaces the first occurrence of `from` in the good file.
std::string with(const std::string& from, const std::string& to) {
  std::string text = kGood;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// The error names the file, the line and the key, and shows the bad value.
void expect_error(const std::string& text, const std::string& must_contain) {
  try {
    (void)parse_design(text, "d.yaml");
    FAIL() << "no error; expected one mentioning " << must_contain;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(must_contain), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("d.yaml", 0), 0u) << e.what();
  }
}

TEST(DesignSpec, ParsesEveryPart) {
  const auto s = parse_design(kGood, "d.yaml");
  EXPECT_DOUBLE_EQ(s.sound_speed_mps, 1490.0);
  ASSERT_EQ(s.arrays.size(), 3u);
  EXPECT_EQ(s.arrays[0].name, "triangle");  // explicit arrays first, then the crosses
  EXPECT_EQ(s.arrays[1].name, "cross_0.1m");
  EXPECT_DOUBLE_EQ(s.arrays[2].elements_array_m(0, 0), 0.15) << "cross element 1 at +d/2 on x";
  ASSERT_EQ(s.replies.size(), 2u);
  EXPECT_EQ(s.replies[0].name, "lfm_20-24kHz");
  EXPECT_EQ(s.replies[1].name, "tone");
  EXPECT_DOUBLE_EQ(s.replies[1].reply.taper_fraction, 0.5);
  EXPECT_EQ(s.snr_db, (std::vector<double>{10, 15, 20, 25, 30}));
  EXPECT_DOUBLE_EQ(s.errors.element_position_sigma_m, 0.0005);
  ASSERT_EQ(s.targets.size(), 2u);
  EXPECT_NEAR(s.targets[1].direction_array().norm(), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.targets[1].direction_array().z(), -1.0) << "straight below";
  EXPECT_NEAR(s.targets[0].direction_array().y(), std::sqrt(0.5), 1e-12) << "azimuth 0 is +y (bow)";
  EXPECT_EQ(s.monte_carlo.trials, 50);
  EXPECT_EQ(s.monte_carlo.seed, 7u);
  EXPECT_FALSE(s.monte_carlo.with_error_sources);
  const auto drawn =
      parse_design(with("trials: 50", "trials: 50, with_error_sources: true, realisations: 25"), "d.yaml");
  EXPECT_TRUE(drawn.monte_carlo.with_error_sources);
  EXPECT_EQ(drawn.monte_carlo.realisations, 25);
  EXPECT_DOUBLE_EQ(s.recommendation.design_snr_db, 22.0);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(DesignSpec, UnknownKeyIsAWarningNotAnError) {
  const auto s = parse_design(with("sound_speed_mps: 1490", "sound_speed_mps: 1490\ncolour: blue"), "d.yaml");
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("colour"), std::string::npos);
}

TEST(DesignSpec, BadConfigurationsNameFileLineKeyAndValue) {
  expect_error(with("[0.1, 0.3]", "[0.1, -0.3]"), "d.yaml:2: cross_spacings_m[1]: must be positive, got -0.3");
  expect_error(with("[-0.05, 0.0866, 0.0], [-0.05, -0.0866, 0.0]", "[0.0, 0.0, 0.0], [-0.1, 0.0, 0.0]"),
               "arrays[0]: not a usable array");
  expect_error(with("type: lfm", "type: fm"), "'fm' is not a reply type");
  expect_error(with("f_end_hz: 24000", "f_end_hz: 20000"), "replies[0]");
  expect_error(with("max: 30", "max: 5"), "snr_db.max: must be at least min (10), got 5");
  expect_error(with("step: 5", "step: 0"), "snr_db.step: must be positive, got 0");
  expect_error(with("depth_m: 100", "depth_m: 0"), "targets[0].depth_m: must be positive");
  expect_error(with("trials: 50", "trials: 0"), "monte_carlo.trials: must be at least 1, got 0");
  expect_error(with("trials: 50", "trials: 2.5"), "monte_carlo.trials: must be a whole number");
  expect_error(with("trials: 50", "trials: 50, realisations: 0"),
               "monte_carlo.realisations: must be at least 1, got 0");
  expect_error(with("trials: 50", "trials: 50, with_error_sources: maybe"), "'maybe' is not true or false");
  expect_error(with("max_wrong_cycle_probability: 0.01", "max_wrong_cycle_probability: 1.5"),
               "max_wrong_cycle_probability: must be below 1, got 1.5");
  expect_error(with("phase_sigma_rad: 0.01", "phase_sigma_rad: -0.01"), "errors.phase_sigma_rad: must be at least 0");
  expect_error(with("f_hz: 30000", "f_hz: 50000"), "at or above Nyquist");
  expect_error(with("sound_speed_mps: 1490", "sound_speed_mps: fast"), "'fast' is not a number");
  expect_error(with("    elements_m:", "    cross_spacing_m: 0.2\n    elements_m:"), "exactly one of");
  expect_error("replies: [", "d.yaml:");
  expect_error("42", "expected a YAML mapping");
}

// The design's replies are read by the configuration's reply parser: every reply type.
TEST(DesignSpec, EveryReplyTypeOfTheConfigurationIsACandidate) {
  const auto dir = std::filesystem::temp_directory_path() / ("usbl_design_reply_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    usbl::dsp::WavWriter out(dir / "reply.wav", 96000.0, 1, usbl::dsp::SampleFormat::float32);
    std::vector<double> samples(480);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const double t = static_cast<double>(k) / 96000.0;
      samples[k] = 0.5 * std::sin(2.0 * std::numbers::pi * (21000.0 + 4e5 * t) * t);
    }
    out.write(std::span<const double>(samples));
  }
  const std::string replies =
      "replies:\n"
      "  - {type: hfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}\n"
      "  - {type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 5}\n"
      "  - {name: barker, type: bpsk, f_hz: 24000, chip_rate_hz: 4000, chips: [1, 1, 1, -1, -1, 1, -1]}\n"
      "  - {type: file, path: reply.wav, taper_fraction: 0.05}\n";
  std::string text = kGood;
  const auto from = text.find("replies:"), to = text.find("snr_db:");
  text.replace(from, to - from, replies);
  { std::ofstream(dir / "design.yaml") << text; }
  const auto s = usbl::design::load_design(dir / "design.yaml");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(s.replies.size(), 4u);
  EXPECT_EQ(s.replies[0].reply.type, usbl::dsp::ReplyType::hfm);
  EXPECT_EQ(s.replies[0].name, "hfm_20-24kHz");
  EXPECT_EQ(s.replies[1].reply.chips.size(), 31u) << "m-sequence of degree 5";
  EXPECT_EQ(s.replies[1].name, "bpsk_24kHz_31chips");
  EXPECT_EQ(s.replies[2].name, "barker");
  EXPECT_EQ(s.replies[2].reply.chips[3], -1);
  EXPECT_EQ(s.replies[3].reply.type, usbl::dsp::ReplyType::file) << "template relative to the design file";
  EXPECT_EQ(s.replies[3].name, "file_reply");
  EXPECT_NEAR(s.replies[3].reply.duration_s, 480.0 / 96000.0, 1e-15);
}

TEST(DesignSpec, BadNewRepliesNameFileLineKeyAndValue) {
  const std::string lfm = "{type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}";
  expect_error(with(lfm, "{type: hfm, f_start_hz: 20000, f_end_hz: 20000, duration_s: 0.004}"), "replies[0]");
  expect_error(with(lfm, "{type: bpsk, f_hz: 24000, chip_rate_hz: 4000}"), "bpsk needs its code");
  expect_error(with(lfm, "{type: bpsk, f_hz: 24000, chip_rate_hz: -4000, mseq_degree: 5}"),
               "replies[0].chip_rate_hz: -4000 is not a positive rate");
  expect_error(with(lfm, "{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, mseq_degree: 4, mseq_taps: [4, 2]}"),
               "not primitive");
  expect_error(with(lfm, "{type: bpsk, f_hz: 24000, chip_rate_hz: 4000, chips: [1, 0, -1]}"), "replies[0]");
  expect_error(with(lfm, "{type: file, path: /nonexistent/reply.wav}"), "replies[0].path");
  expect_error(with(lfm, "{type: hfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004, taper_fraction: 0.01}"),
               "replies[0].taper_fraction: 0.01 is below");
  expect_error(with("type: lfm", "type: fm"), "(lfm, hfm, cw, bpsk or file)");
}

TEST(DesignSpec, MissingFileNamesThePath) {
  try {
    (void)usbl::design::load_design("/nonexistent/design.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/design.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
