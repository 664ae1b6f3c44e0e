#include <usbl/core/errors.hpp>
#include <usbl/core/input_file.hpp>
#include <usbl/design/design_spec.hpp>

#include <usbl/array/geometry.hpp>
#include <usbl/io/reply_yaml.hpp>
#include <usbl/positioning/navigation.hpp>

#include <yaml-cpp/yaml.h>
#include <usbl/core/yaml_reader.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

namespace usbl::design {
namespace {

constexpr std::size_t kMaxSnrPoints = 2000;

std::string number_text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// The shared checked reader, plus the design file's own list and limit helpers.
class Reader : public core::YamlReader {
 public:
  using YamlReader::YamlReader;

  // A number with a lower limit (strict or not), or the fallback when absent.
  double bounded_or(const YAML::Node& map, const std::string& parent, const std::string& name, double fallback,
                    double lower, bool strict) const {
    if (!present(map, name)) return fallback;
    const std::string key = join(parent, name);
    const double value = number(map[name], key);
    if (strict ? !(value > lower) : !(value >= lower)) {
      fail(map[name], key,
           std::string(strict ? "must be greater than " : "must be at least ") + number_text(lower) + ", got " +
               map[name].Scalar());
    }
    return value;
  }

  bool boolean(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(node, key, "'" + node.Scalar() + "' is not true or false");
    }
  }

  std::vector<double> numbers(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() == 0) fail(node, key, "expected a non-empty list of numbers");
    std::vector<double> values;
    for (std::size_t i = 0; i < node.size(); ++i)
      values.push_back(number(node[i], key + "[" + std::to_string(i) + "]"));
    return values;
  }
};

std::string spacing_name(double spacing_m) {
  std::ostringstream out;
  out << "cross_" << spacing_m << "m";
  return out.str();
}

ArrayCandidate parse_array(const Reader& r, const YAML::Node& node, const std::string& key) {
  r.check_keys(node, key, {"name", "cross_spacing_m", "elements_m"});
  ArrayCandidate a;
  const bool has_cross = Reader::present(node, "cross_spacing_m");
  const bool has_elements = Reader::present(node, "elements_m");
  if (has_cross == has_elements) r.fail(node, key, "give exactly one of cross_spacing_m and elements_m");
  if (has_cross) {
    const double d = r.number(node["cross_spacing_m"], key + ".cross_spacing_m");
    if (!(d > 0.0))
      r.fail(node["cross_spacing_m"], key + ".cross_spacing_m", "must be positive, got " + number_text(d));
    a.elements_array_m = array::ArrayGeometry::cross(d).elements_array_m();
    a.name = spacing_name(d);
  } else {
    const YAML::Node list = node["elements_m"];
    if (!list.IsSequence() || list.size() < 3) {
      r.fail(list, key + ".elements_m", "expected a list of at least 3 element positions [x, y, z]");
    }
    a.elements_array_m.resize(3, static_cast<Eigen::Index>(list.size()));
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string ek = key + ".elements_m[" + std::to_string(i) + "]";
      if (!list[i].IsSequence() || list[i].size() != 3) r.fail(list[i], ek, "expected a list of 3 numbers");
      for (std::size_t c = 0; c < 3; ++c) {
        a.elements_array_m(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(i)) = r.number(list[i][c], ek);
      }
    }
    a.name = key;
  }
  if (Reader::present(node, "name")) a.name = r.text(node["name"], key + ".name");
  try {
    (void)array::ArrayGeometry(a.elements_array_m);
  } catch (const std::invalid_argument& e) {
    r.fail(node, key, std::string("not a usable array: ") + e.what());
  }
  return a;
}

// The reply block is the configuration's (io::read_reply: every reply type, a file
// template relative to the design file), plus the candidate's optional name.
ReplyCandidate parse_reply(const Reader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) r.fail(node, key, "expected a mapping");
  ReplyCandidate c;
  c.reply = io::read_reply(r, node, key, {"name"});
  std::ostringstream name;
  name << dsp::to_string(c.reply.type) << "_";
  switch (c.reply.type) {
    case dsp::ReplyType::lfm:
    case dsp::ReplyType::hfm:
      name << c.reply.f_start_hz / 1000.0 << "-" << c.reply.f_end_hz / 1000.0 << "kHz";
      break;
    case dsp::ReplyType::cw:
      name << c.reply.f_hz / 1000.0 << "kHz";
      break;
    case dsp::ReplyType::bpsk:
      name << c.reply.f_hz / 1000.0 << "kHz_" << c.reply.chips.size() << "chips";
      break;
    case dsp::ReplyType::file:
      name << std::filesystem::path(c.reply.waveform->source).stem().string();
      break;
  }
  c.name = Reader::present(node, "name") ? r.text(node["name"], key + ".name") : name.str();
  return c;
}

std::vector<double> parse_snr_grid(const Reader& r, const YAML::Node& node, const std::string& key) {
  std::vector<double> grid;
  if (node.IsSequence()) {
    grid = r.numbers(node, key);
  } else {
    r.check_keys(node, key, {"min", "max", "step"});
    const double lo = r.number(r.required(node, key, "min"), key + ".min");
    const double hi = r.number(r.required(node, key, "max"), key + ".max");
    const double step = r.number(r.required(node, key, "step"), key + ".step");
    if (!(step > 0.0)) r.fail(node["step"], key + ".step", "must be positive, got " + node["step"].Scalar());
    if (!(hi >= lo))
      r.fail(node["max"], key + ".max", "must be at least min (" + number_text(lo) + "), got " + number_text(hi));
    if ((hi - lo) / step + 1.0 > static_cast<double>(kMaxSnrPoints)) {
      r.fail(node, key, "more than " + std::to_string(kMaxSnrPoints) + " points");
    }
    for (int i = 0;; ++i) {
      const double v = lo + step * static_cast<double>(i);
      if (v > hi + 1e-9 * step) break;
      grid.push_back(v);
    }
  }
  for (std::size_t i = 1; i < grid.size(); ++i) {
    if (!(grid[i] > grid[i - 1]))
      r.fail(node, key, "SNR values must increase, got " + number_text(grid[i - 1]) + " then " + number_text(grid[i]));
  }
  return grid;
}

}  // namespace

double TargetSpec::slant_range_m() const {
  return std::hypot(horizontal_m, depth_m);
}

Eigen::Vector3d TargetSpec::direction_array() const {
  const double az_rad = azimuth_deg * std::numbers::pi / 180.0;
  const double r = slant_range_m();
  return Eigen::Vector3d(horizontal_m * std::sin(az_rad), horizontal_m * std::cos(az_rad), -depth_m) / r;
}

void validate(const DesignSpec& s) {
  auto fail = [](const std::string& what, double value) {
    throw std::invalid_argument(what + ", got " + number_text(value));
  };
  if (!(s.sound_speed_mps > 0.0) || !std::isfinite(s.sound_speed_mps))
    fail("sound_speed_mps must be positive", s.sound_speed_mps);
  if (s.arrays.empty()) throw std::invalid_argument("the design has no candidate arrays");
  if (s.replies.empty()) throw std::invalid_argument("the design has no candidate replies");
  if (s.targets.empty()) throw std::invalid_argument("the design has no targets");
  if (s.snr_db.empty()) throw std::invalid_argument("the design has no SNR values");
  std::set<std::string> names;
  for (const auto& a : s.arrays) {
    (void)array::ArrayGeometry(a.elements_array_m);
    if (!names.insert("array:" + a.name).second) throw std::invalid_argument("array name '" + a.name + "' used twice");
  }
  for (const auto& c : s.replies) {
    c.reply.validate();
    if (!names.insert("reply:" + c.name).second) throw std::invalid_argument("reply name '" + c.name + "' used twice");
    if (s.monte_carlo.enabled && !(c.reply.band_high_hz() < 0.5 * s.monte_carlo.sample_rate_hz)) {
      throw std::invalid_argument("reply '" + c.name + "' reaches " + number_text(c.reply.band_high_hz()) +
                                  " Hz, at or above Nyquist of monte_carlo.sample_rate_hz " +
                                  number_text(s.monte_carlo.sample_rate_hz));
    }
  }
  for (const auto& t : s.targets) {
    if (!(t.depth_m > 0.0) || !std::isfinite(t.depth_m)) fail("target depth_m must be positive", t.depth_m);
    if (!(t.horizontal_m >= 0.0) || !std::isfinite(t.horizontal_m))
      fail("target horizontal_m must be >= 0", t.horizontal_m);
    if (!std::isfinite(t.azimuth_deg)) fail("target azimuth_deg must be finite", t.azimuth_deg);
  }
  const auto& e = s.errors;
  if (!(e.phase_sigma_rad >= 0.0)) fail("errors.phase_sigma_rad must be >= 0", e.phase_sigma_rad);
  if (!(e.sound_speed_sigma_mps >= 0.0)) fail("errors.sound_speed_sigma_mps must be >= 0", e.sound_speed_sigma_mps);
  if (!(e.time_sigma_s >= 0.0)) fail("errors.time_sigma_s must be >= 0", e.time_sigma_s);
  if (!(e.element_position_sigma_m >= 0.0))
    fail("errors.element_position_sigma_m must be >= 0", e.element_position_sigma_m);
  if (!(s.front_end.coarse_sigma_factor >= 1.0))
    fail("front_end.coarse_sigma_factor must be >= 1", s.front_end.coarse_sigma_factor);
  if (!(s.front_end.decision_margin >= 0.0))
    fail("front_end.decision_margin must be >= 0", s.front_end.decision_margin);
  if (!(s.front_end.envelope_timing_factor > 0.0)) {
    fail("front_end.envelope_timing_factor must be positive", s.front_end.envelope_timing_factor);
  }
  const auto& m = s.monte_carlo;
  if (m.enabled) {
    if (m.trials < 1) fail("monte_carlo.trials must be at least 1", m.trials);
    if (m.snr_db.empty()) throw std::invalid_argument("monte_carlo.snr_db is empty");
    if (!(m.range_m >= 1.0)) fail("monte_carlo.range_m must be at least 1 m", m.range_m);
    if (!(m.sample_rate_hz > 0.0)) fail("monte_carlo.sample_rate_hz must be positive", m.sample_rate_hz);
    if (m.realisations < 1) fail("monte_carlo.realisations must be at least 1", m.realisations);
  }
  const auto& r = s.recommendation;
  if (!std::isfinite(r.design_snr_db)) fail("recommendation.design_snr_db must be finite", r.design_snr_db);
  if (!(r.max_wrong_cycle_probability > 0.0 && r.max_wrong_cycle_probability < 1.0)) {
    fail("recommendation.max_wrong_cycle_probability must be in (0, 1)", r.max_wrong_cycle_probability);
  }
}

namespace {

// The candidate arrays: listed element by element, or crosses of the given spacings.
void parse_arrays(Reader& r, const YAML::Node& root, DesignSpec& s) {
  if (Reader::present(root, "arrays")) {
    const YAML::Node list = root["arrays"];
    if (!list.IsSequence()) r.fail(list, "arrays", "expected a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      s.arrays.push_back(parse_array(r, list[i], "arrays[" + std::to_string(i) + "]"));
    }
  }
  if (Reader::present(root, "cross_spacings_m")) {
    const auto spacings = r.numbers(root["cross_spacings_m"], "cross_spacings_m");
    for (std::size_t i = 0; i < spacings.size(); ++i) {
      if (!(spacings[i] > 0.0)) {
        r.fail(root["cross_spacings_m"][i], "cross_spacings_m[" + std::to_string(i) + "]",
               "must be positive, got " + number_text(spacings[i]));
      }
      s.arrays.push_back({spacing_name(spacings[i]), array::ArrayGeometry::cross(spacings[i]).elements_array_m()});
    }
  }
  if (s.arrays.empty()) r.fail(root, "arrays", "give at least one array (arrays or cross_spacings_m)");
}

void parse_targets(Reader& r, const YAML::Node& root, DesignSpec& s) {
  const YAML::Node list = r.required(root, "", "targets");
  if (!list.IsSequence() || list.size() == 0) r.fail(list, "targets", "expected a non-empty list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = "targets[" + std::to_string(i) + "]";
    r.check_keys(list[i], key, {"horizontal_m", "depth_m", "azimuth_deg"});
    TargetSpec t;
    t.horizontal_m = r.number(r.required(list[i], key, "horizontal_m"), key + ".horizontal_m");
    if (!(t.horizontal_m >= 0.0))
      r.fail(list[i]["horizontal_m"], key + ".horizontal_m", "must be >= 0, got " + number_text(t.horizontal_m));
    t.depth_m = r.number(r.required(list[i], key, "depth_m"), key + ".depth_m");
    if (!(t.depth_m > 0.0))
      r.fail(list[i]["depth_m"], key + ".depth_m", "must be positive (below the array), got " + number_text(t.depth_m));
    if (Reader::present(list[i], "azimuth_deg")) t.azimuth_deg = r.number(list[i]["azimuth_deg"], key + ".azimuth_deg");
    s.targets.push_back(t);
  }
}

// The Monte Carlo through the real chain; its SNR grid defaults to 10-30 dB.
void parse_monte_carlo(Reader& r, const YAML::Node& root, DesignSpec& s) {
  s.monte_carlo.snr_db = {10.0, 15.0, 20.0, 25.0, 30.0};
  if (Reader::present(root, "monte_carlo")) {
    const YAML::Node m = root["monte_carlo"];
    r.check_keys(
        m, "monte_carlo",
        {"enabled", "trials", "snr_db", "range_m", "sample_rate_hz", "seed", "with_error_sources", "realisations"});
    if (Reader::present(m, "with_error_sources")) {
      s.monte_carlo.with_error_sources = r.boolean(m["with_error_sources"], "monte_carlo.with_error_sources");
    }
    const double draws = r.bounded_or(m, "monte_carlo", "realisations", s.monte_carlo.realisations, 1.0, false);
    if (draws != std::floor(draws) || draws > 1e6) {
      r.fail(m["realisations"], "monte_carlo.realisations",
             "must be a whole number up to 1000000, got " + number_text(draws));
    }
    s.monte_carlo.realisations = static_cast<int>(draws);
    if (Reader::present(m, "enabled")) s.monte_carlo.enabled = r.boolean(m["enabled"], "monte_carlo.enabled");
    const double trials = r.bounded_or(m, "monte_carlo", "trials", s.monte_carlo.trials, 1.0, false);
    if (trials != std::floor(trials) || trials > 1e6) {
      r.fail(m["trials"], "monte_carlo.trials", "must be a whole number up to 1000000, got " + number_text(trials));
    }
    s.monte_carlo.trials = static_cast<int>(trials);
    if (Reader::present(m, "snr_db")) s.monte_carlo.snr_db = r.numbers(m["snr_db"], "monte_carlo.snr_db");
    s.monte_carlo.range_m = r.bounded_or(m, "monte_carlo", "range_m", s.monte_carlo.range_m, 1.0, false);
    s.monte_carlo.sample_rate_hz =
        r.bounded_or(m, "monte_carlo", "sample_rate_hz", s.monte_carlo.sample_rate_hz, 0.0, true);
    const double seed = r.bounded_or(m, "monte_carlo", "seed", 1.0, 0.0, false);
    if (seed != std::floor(seed))
      r.fail(m["seed"], "monte_carlo.seed", "must be a whole number, got " + number_text(seed));
    s.monte_carlo.seed = static_cast<std::uint64_t>(seed);
  }
}

void parse_recommendation(Reader& r, const YAML::Node& root, DesignSpec& s) {
  if (Reader::present(root, "recommendation")) {
    const YAML::Node rec = root["recommendation"];
    r.check_keys(rec, "recommendation", {"design_snr_db", "max_wrong_cycle_probability"});
    if (Reader::present(rec, "design_snr_db")) {
      s.recommendation.design_snr_db = r.number(rec["design_snr_db"], "recommendation.design_snr_db");
    }
    const double p = r.bounded_or(rec, "recommendation", "max_wrong_cycle_probability",
                                  s.recommendation.max_wrong_cycle_probability, 0.0, true);
    if (!(p < 1.0))
      r.fail(rec["max_wrong_cycle_probability"], "recommendation.max_wrong_cycle_probability",
             "must be below 1, got " + number_text(p));
    s.recommendation.max_wrong_cycle_probability = p;
  }
}
}  // namespace

DesignSpec parse_design(const std::string& yaml_text, const std::string& source_name) {
  DesignSpec s;
  s.source = source_name;
  Reader r(source_name, s.warnings);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw core::InputError(source_name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw core::InputError(source_name + ": expected a YAML mapping at the top level");
  r.check_keys(root, "",
               {"sound_speed_mps", "arrays", "cross_spacings_m", "replies", "snr_db", "errors", "targets", "front_end",
                "monte_carlo", "recommendation"});
  s.sound_speed_mps = r.bounded_or(root, "", "sound_speed_mps", 1500.0, 0.0, true);

  parse_arrays(r, root, s);

  {
    const YAML::Node list = r.required(root, "", "replies");
    if (!list.IsSequence() || list.size() == 0) r.fail(list, "replies", "expected a non-empty list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      s.replies.push_back(parse_reply(r, list[i], "replies[" + std::to_string(i) + "]"));
    }
  }
  s.snr_db = parse_snr_grid(r, r.required(root, "", "snr_db"), "snr_db");

  if (Reader::present(root, "errors")) {
    const YAML::Node e = root["errors"];
    r.check_keys(e, "errors", {"phase_sigma_rad", "sound_speed_sigma_mps", "time_sigma_s", "element_position_sigma_m"});
    s.errors.phase_sigma_rad = r.bounded_or(e, "errors", "phase_sigma_rad", 0.0, 0.0, false);
    s.errors.sound_speed_sigma_mps = r.bounded_or(e, "errors", "sound_speed_sigma_mps", 0.0, 0.0, false);
    s.errors.time_sigma_s = r.bounded_or(e, "errors", "time_sigma_s", 0.0, 0.0, false);
    s.errors.element_position_sigma_m = r.bounded_or(e, "errors", "element_position_sigma_m", 0.0, 0.0, false);
  }

  parse_targets(r, root, s);

  if (Reader::present(root, "front_end")) {
    const YAML::Node f = root["front_end"];
    r.check_keys(f, "front_end", {"coarse_sigma_factor", "decision_margin", "envelope_timing_factor"});
    s.front_end.coarse_sigma_factor =
        r.bounded_or(f, "front_end", "coarse_sigma_factor", s.front_end.coarse_sigma_factor, 1.0, false);
    s.front_end.decision_margin =
        r.bounded_or(f, "front_end", "decision_margin", s.front_end.decision_margin, 0.0, false);
    s.front_end.envelope_timing_factor =
        r.bounded_or(f, "front_end", "envelope_timing_factor", s.front_end.envelope_timing_factor, 0.0, true);
  }

  parse_monte_carlo(r, root, s);

  parse_recommendation(r, root, s);
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    throw core::InputError(source_name + ": " + e.what());
  }
  return s;
}

DesignSpec load_design(const std::filesystem::path& path) {
  return parse_design(core::read_text_input(path), path.string());
}

}  // namespace usbl::design
