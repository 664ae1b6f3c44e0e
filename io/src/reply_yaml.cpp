#include <usbl/core/yaml_reader.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/io/reply_yaml.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace usbl::io {
namespace {

std::string number_text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// A whole number within [lo, hi] at `key`, the message printing the value.
int integer_in(const core::YamlReader& r, const YAML::Node& node, const std::string& key, int lo, int hi) {
  const double v = r.number(node, key);
  if (!(v >= lo && v <= hi) || v != std::floor(v)) {
    r.fail(node, key, number_text(v) + " is not a whole number in " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  return static_cast<int>(v);
}

// The code of a bpsk reply: `chips: [1, -1, ...]`, or `mseq_degree: n` with optional
// `mseq_taps: [n, ...]` (a primitive polynomial of that degree by default).
void read_code(const core::YamlReader& r, const YAML::Node& node, const std::string& key, dsp::ReplySpec& spec) {
  const bool listed = core::YamlReader::present(node, "chips");
  const bool generated = core::YamlReader::present(node, "mseq_degree");
  if (listed == generated) {
    r.fail(node, key,
           listed ? "give either chips or mseq_degree, not both"
                  : "bpsk needs its code: chips: [1, -1, ...] or mseq_degree: 2..20");
  }
  if (listed) {
    const YAML::Node list = node["chips"];
    if (!list.IsSequence()) r.fail(list, key + ".chips", "must be a list of +1 and -1");
    if (list.size() < 2 || list.size() > dsp::kMaxTemplateSamples) {
      r.fail(list, key + ".chips",
             "holds " + std::to_string(list.size()) + " chips; 2 to " + std::to_string(dsp::kMaxTemplateSamples) +
                 " allowed");
    }
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string chip_key = key + ".chips[" + std::to_string(k) + "]";
      const double v = r.number(list[k], chip_key);
      if (v != 1.0 && v != -1.0) r.fail(list[k], chip_key, number_text(v) + " is not a chip (+1 or -1)");
      spec.chips.push_back(v > 0.0 ? std::int8_t{1} : std::int8_t{-1});
    }
    if (core::YamlReader::present(node, "mseq_taps"))
      r.fail(node["mseq_taps"], key + ".mseq_taps", "needs mseq_degree");
    return;
  }
  spec.mseq_degree = integer_in(r, node["mseq_degree"], key + ".mseq_degree", 2, 20);
  if (core::YamlReader::present(node, "mseq_taps")) {
    const YAML::Node taps = node["mseq_taps"];
    if (!taps.IsSequence() || taps.size() == 0) r.fail(taps, key + ".mseq_taps", "must be a list of tap exponents");
    for (std::size_t k = 0; k < taps.size(); ++k) {
      spec.mseq_taps.push_back(
          integer_in(r, taps[k], key + ".mseq_taps[" + std::to_string(k) + "]", 1, spec.mseq_degree));
    }
  } else {
    spec.mseq_taps = dsp::default_m_sequence_taps(spec.mseq_degree);
  }
  try {
    spec.chips = dsp::m_sequence(spec.mseq_degree, spec.mseq_taps);
  } catch (const std::invalid_argument& e) {
    r.fail(core::YamlReader::present(node, "mseq_taps") ? node["mseq_taps"] : node["mseq_degree"],
           key + (core::YamlReader::present(node, "mseq_taps") ? ".mseq_taps" : ".mseq_degree"), e.what());
  }
}

// The template of a `file` reply: one channel of a sound file, relative paths from the
// folder of the file being read.
void read_template(const core::YamlReader& r, const YAML::Node& node, const std::string& key, dsp::ReplySpec& spec) {
  const YAML::Node path_node = r.required(node, key, "path");
  const std::string given = r.text(path_node, key + ".path");
  std::filesystem::path path(given);
  if (path.is_relative()) path = std::filesystem::path(r.source()).parent_path() / path;
  path = std::filesystem::absolute(path).lexically_normal();
  int channel = 1;
  if (core::YamlReader::present(node, "channel")) channel = integer_in(r, node["channel"], key + ".channel", 1, 1024);
  std::vector<double> samples;
  double rate_hz = 0.0;
  try {
    dsp::WavReader reader(path);
    if (channel > reader.channel_count()) {
      r.fail(node["channel"], key + ".channel",
             std::to_string(channel) + " but '" + given + "' has " + std::to_string(reader.channel_count()) +
                 " channel(s)");
    }
    if (reader.frame_count() > static_cast<std::int64_t>(dsp::kMaxTemplateSamples)) {
      r.fail(path_node, key + ".path",
             "'" + given + "' holds " + std::to_string(reader.frame_count()) + " frames; a template may hold " +
                 std::to_string(dsp::kMaxTemplateSamples));
    }
    rate_hz = reader.sample_rate_hz();
    const auto channels = static_cast<std::size_t>(reader.channel_count());
    std::vector<float> block(4096 * channels);
    for (std::int64_t got; (got = reader.read(block)) > 0;) {
      for (std::int64_t f = 0; f < got; ++f) {
        samples.push_back(block[static_cast<std::size_t>(f) * channels + static_cast<std::size_t>(channel - 1)]);
      }
    }
  } catch (const dsp::WavError& e) {
    r.fail(path_node, key + ".path", "'" + given + "': " + e.what());
  }
  try {
    auto waveform = dsp::make_waveform_template(samples, rate_hz, spec.taper_fraction, path.string());
    std::const_pointer_cast<dsp::WaveformTemplate>(waveform)->channel = channel;
    spec.waveform = std::move(waveform);
  } catch (const std::invalid_argument& e) {
    r.fail(path_node, key + ".path", "'" + given + "': " + e.what());
  }
  spec.duration_s = static_cast<double>(samples.size()) / rate_hz;
}

void check_taper(const core::YamlReader& r, const YAML::Node& node, const std::string& key,
                 const dsp::ReplySpec& spec) {
  // A window this abrupt (rectangular at 0) spreads the reply's spectrum over more than half
  // the recording's band, which the matched filter's decimated baseband output cannot hold.
  constexpr double kMinTaperFraction = 0.05;
  if (spec.taper_fraction >= 0.0 && spec.taper_fraction < kMinTaperFraction) {
    r.fail(node["taper_fraction"], key + ".taper_fraction",
           number_text(spec.taper_fraction) + " is below " + std::to_string(kMinTaperFraction).substr(0, 4) +
               ": a window this abrupt (rectangular at 0) spreads the reply over more than half the band the "
               "matched filter can hold; use 0.05 or more (0.2 is usual)");
  }
}

}  // namespace

dsp::ReplySpec read_reply(const core::YamlReader& r, const YAML::Node& node, const std::string& key,
                          const std::set<std::string>& extra_keys) {
  dsp::ReplySpec spec;
  auto check_keys = [&](std::set<std::string> known) {
    known.insert(extra_keys.begin(), extra_keys.end());
    r.check_keys(node, key, known);
  };
  const std::string type = r.text(r.required(node, key, "type"), key + ".type");
  if (type == "lfm" || type == "hfm") {
    spec.type = type == "lfm" ? dsp::ReplyType::lfm : dsp::ReplyType::hfm;
    check_keys({"type", "f_start_hz", "f_end_hz", "duration_s", "taper_fraction"});
    spec.f_start_hz = r.number(r.required(node, key, "f_start_hz"), key + ".f_start_hz");
    spec.f_end_hz = r.number(r.required(node, key, "f_end_hz"), key + ".f_end_hz");
  } else if (type == "cw") {
    spec.type = dsp::ReplyType::cw;
    check_keys({"type", "f_hz", "duration_s", "taper_fraction"});
    spec.f_hz = r.number(r.required(node, key, "f_hz"), key + ".f_hz");
  } else if (type == "bpsk") {
    spec.type = dsp::ReplyType::bpsk;
    check_keys({"type", "f_hz", "chip_rate_hz", "chips", "mseq_degree", "mseq_taps", "taper_fraction"});
    spec.f_hz = r.number(r.required(node, key, "f_hz"), key + ".f_hz");
    spec.chip_rate_hz = r.number(r.required(node, key, "chip_rate_hz"), key + ".chip_rate_hz");
    if (!(spec.chip_rate_hz > 0.0) || !std::isfinite(spec.chip_rate_hz)) {
      r.fail(node["chip_rate_hz"], key + ".chip_rate_hz", number_text(spec.chip_rate_hz) + " is not a positive rate");
    }
    read_code(r, node, key, spec);
    spec.duration_s = static_cast<double>(spec.chips.size()) / spec.chip_rate_hz;
  } else if (type == "file") {
    spec.type = dsp::ReplyType::file;
    check_keys({"type", "path", "channel", "taper_fraction"});
  } else {
    r.fail(node["type"], key + ".type", "'" + type + "' is not a reply type (lfm, hfm, cw, bpsk or file)");
  }
  if (spec.type != dsp::ReplyType::bpsk && spec.type != dsp::ReplyType::file) {
    spec.duration_s = r.number(r.required(node, key, "duration_s"), key + ".duration_s");
  }
  spec.taper_fraction = r.number_or(node, key, "taper_fraction", spec.taper_fraction);
  check_taper(r, node, key, spec);
  if (spec.type == dsp::ReplyType::file) {
    if (!(spec.taper_fraction <= 1.0))
      r.fail(node["taper_fraction"], key + ".taper_fraction", number_text(spec.taper_fraction) + " is above 1");
    read_template(r, node, key, spec);
  }
  try {
    spec.validate();
  } catch (const std::invalid_argument& e) {
    r.fail(node, key, e.what());
  }
  return spec;
}

void write_reply_fields(YAML::Emitter& out, const dsp::ReplySpec& reply) {
  switch (reply.type) {
    case dsp::ReplyType::lfm:
    case dsp::ReplyType::hfm:
      out << YAML::Key << "f_start_hz" << YAML::Value << reply.f_start_hz;
      out << YAML::Key << "f_end_hz" << YAML::Value << reply.f_end_hz;
      out << YAML::Key << "duration_s" << YAML::Value << reply.duration_s;
      break;
    case dsp::ReplyType::cw:
      out << YAML::Key << "f_hz" << YAML::Value << reply.f_hz;
      out << YAML::Key << "duration_s" << YAML::Value << reply.duration_s;
      break;
    case dsp::ReplyType::bpsk:
      out << YAML::Key << "f_hz" << YAML::Value << reply.f_hz;
      out << YAML::Key << "chip_rate_hz" << YAML::Value << reply.chip_rate_hz;
      if (reply.mseq_degree > 0) {
        out << YAML::Key << "mseq_degree" << YAML::Value << reply.mseq_degree;
        out << YAML::Key << "mseq_taps" << YAML::Value << YAML::Flow << reply.mseq_taps;
      } else {
        std::vector<int> chips(reply.chips.begin(), reply.chips.end());
        out << YAML::Key << "chips" << YAML::Value << YAML::Flow << chips;
      }
      break;
    case dsp::ReplyType::file:
      out << YAML::Key << "path" << YAML::Value << (reply.waveform ? reply.waveform->source : std::string());
      if (reply.waveform && reply.waveform->channel != 1)
        out << YAML::Key << "channel" << YAML::Value << reply.waveform->channel;
      break;
  }
}

}  // namespace usbl::io
