#include <usbl/core/errors.hpp>
#include <usbl/core/input_file.hpp>
#include <usbl/core/yaml_reader.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/io/plan_file.hpp>

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace usbl::io {
namespace {

constexpr std::array<std::pair<PlanPatternType, std::string_view>, 5> kTypeNames{{
    {PlanPatternType::line, "line"},
    {PlanPatternType::crossing_lines, "crossing_lines"},
    {PlanPatternType::circle, "circle"},
    {PlanPatternType::star, "star"},
    {PlanPatternType::track, "track"},
}};

// Keys each pattern type reads besides the common ones: a key of another shape is a mistake
// the user should hear about, not a setting silently ignored.
std::set<std::string> pattern_keys(PlanPatternType type) {
  std::set<std::string> keys{"name", "type", "ping_interval_s", "transponders"};
  switch (type) {
    case PlanPatternType::line:
      keys.insert({"speed_mps", "centre_enu_m", "length_m", "heading_deg", "passes"});
      break;
    case PlanPatternType::crossing_lines:
      keys.insert({"speed_mps", "centre_enu_m", "length_m", "heading_deg", "crossing_angle_deg", "passes"});
      break;
    case PlanPatternType::star:
      keys.insert({"speed_mps", "centre_enu_m", "length_m", "heading_deg", "legs", "passes"});
      break;
    case PlanPatternType::circle:
      keys.insert({"speed_mps", "centre_enu_m", "radius_m", "turns"});
      break;
    case PlanPatternType::track:
      keys.insert("navigation_csv");
      break;
  }
  return keys;
}

// A whole number within [lower, upper].
int count_or(const core::YamlReader& r, const YAML::Node& map, const std::string& parent, const std::string& name,
             int fallback, int lower, int upper) {
  const double value = r.number_or(map, parent, name, fallback);
  if (value != std::floor(value) || value < lower || value > upper) {
    std::ostringstream msg;
    msg << "must be a whole number from " << lower << " to " << upper << ", got " << value;
    r.fail(map[name], core::YamlReader::join(parent, name), msg.str());
  }
  return static_cast<int>(value);
}

void read_track(const core::YamlReader& r, const YAML::Node& node, const std::string& key,
                const std::filesystem::path& base_dir, PlanPattern& p) {
  const YAML::Node csv = r.required(node, key, "navigation_csv");
  p.navigation_csv = r.text(csv, core::YamlReader::join(key, "navigation_csv"));
  const std::filesystem::path written(p.navigation_csv);
  const std::filesystem::path path = written.is_absolute() ? written : base_dir / written;
  try {
    p.track = read_navigation_csv(path).records();
  } catch (const std::exception& e) {
    r.fail(csv, core::YamlReader::join(key, "navigation_csv"), e.what());
  }
}

PlanPattern read_pattern(const core::YamlReader& r, const YAML::Node& node, const std::string& key,
                         const std::filesystem::path& base_dir) {
  PlanPattern p;
  p.line = node.Mark().line + 1;
  const YAML::Node type_node = r.required(node, key, "type");
  const std::string type_name = r.text(type_node, core::YamlReader::join(key, "type"));
  const auto type = plan_pattern_type_from_string(type_name);
  if (!type) {
    r.fail(type_node, core::YamlReader::join(key, "type"),
           "unknown pattern type '" + type_name + "' (line, crossing_lines, circle, star or track)");
  }
  p.type = *type;
  r.check_keys(node, key, pattern_keys(p.type));
  p.name =
      core::YamlReader::present(node, "name") ? r.text(node["name"], core::YamlReader::join(key, "name")) : type_name;
  p.ping_interval_s = r.bounded_or(node, key, "ping_interval_s", p.ping_interval_s, 0.0, true);
  if (core::YamlReader::present(node, "transponders")) {
    const YAML::Node list = node["transponders"];
    const std::string list_key = core::YamlReader::join(key, "transponders");
    if (!list.IsSequence() || list.size() == 0) r.fail(list, list_key, "expected a list of transponder ids");
    for (std::size_t i = 0; i < list.size(); ++i) p.transponders.push_back(r.text(list[i], list_key));
  }
  if (p.type == PlanPatternType::track) {
    read_track(r, node, key, base_dir, p);
    return p;
  }
  p.speed_mps = r.bounded_or(node, key, "speed_mps", p.speed_mps, 0.0, true);
  if (core::YamlReader::present(node, "centre_enu_m")) {
    p.centre_local_m = r.vector2(node["centre_enu_m"], core::YamlReader::join(key, "centre_enu_m"));
  }
  p.length_m = r.bounded_or(node, key, "length_m", p.length_m, 0.0, true);
  p.heading_deg = r.number_or(node, key, "heading_deg", p.heading_deg);
  p.crossing_angle_deg = r.number_or(node, key, "crossing_angle_deg", p.crossing_angle_deg);
  if (p.type == PlanPatternType::crossing_lines && std::abs(std::remainder(p.crossing_angle_deg, 180.0)) < 1.0) {
    r.fail(node["crossing_angle_deg"], core::YamlReader::join(key, "crossing_angle_deg"),
           "the two lines must cross (at least 1 deg apart), got " + std::to_string(p.crossing_angle_deg));
  }
  p.legs = count_or(r, node, key, "legs", p.legs, 2, 36);
  p.passes = count_or(r, node, key, "passes", p.passes, 1, 100);
  p.radius_m = r.bounded_or(node, key, "radius_m", p.radius_m, 0.0, true);
  p.turns = r.bounded_or(node, key, "turns", p.turns, 0.0, true);
  return p;
}

void read_plan_root(const core::YamlReader& r, const YAML::Node& root, const std::filesystem::path& base_dir,
                    PlanFile& plan) {
  r.check_keys(root, "", {"noise", "estimate", "vessel", "patterns"});
  if (core::YamlReader::present(root, "noise")) {
    const YAML::Node n = root["noise"];
    r.check_keys(n, "noise",
                 {"direction_cosine_sigma", "slant_range_sigma_m", "rtk_horizontal_sigma_m", "rtk_vertical_sigma_m"});
    plan.direction_cosine_sigma =
        r.bounded_or(n, "noise", "direction_cosine_sigma", plan.direction_cosine_sigma, 0.0, true);
    plan.slant_range_sigma_m = r.bounded_or(n, "noise", "slant_range_sigma_m", plan.slant_range_sigma_m, 0.0, true);
    plan.rtk_horizontal_sigma_m =
        r.bounded_or(n, "noise", "rtk_horizontal_sigma_m", plan.rtk_horizontal_sigma_m, 0.0, false);
    plan.rtk_vertical_sigma_m = r.bounded_or(n, "noise", "rtk_vertical_sigma_m", plan.rtk_vertical_sigma_m, 0.0, false);
  }
  if (core::YamlReader::present(root, "estimate")) {
    const YAML::Node e = root["estimate"];
    r.check_keys(e, "estimate", {"transponder_positions", "range_scale", "horizontal_lever_arm"});
    plan.estimate_transponder_positions = r.boolean_or(e, "estimate", "transponder_positions", false);
    plan.estimate_range_scale = r.boolean_or(e, "estimate", "range_scale", false);
    plan.estimate_horizontal_lever_arm = r.boolean_or(e, "estimate", "horizontal_lever_arm", false);
  }
  if (core::YamlReader::present(root, "vessel")) {
    const YAML::Node v = root["vessel"];
    r.check_keys(v, "vessel", {"roll_motion_deg", "pitch_motion_deg"});
    plan.roll_motion_deg = r.bounded_or(v, "vessel", "roll_motion_deg", 0.0, 0.0, false);
    plan.pitch_motion_deg = r.bounded_or(v, "vessel", "pitch_motion_deg", 0.0, 0.0, false);
  }
  const YAML::Node patterns = r.required(root, "", "patterns");
  if (!patterns.IsSequence() || patterns.size() == 0) r.fail(patterns, "patterns", "expected a list of patterns");
  std::set<std::string> names;
  for (std::size_t i = 0; i < patterns.size(); ++i) {
    const std::string key = "patterns[" + std::to_string(i) + "]";
    plan.patterns.push_back(read_pattern(r, patterns[i], key, base_dir));
    if (!names.insert(plan.patterns.back().name).second) {
      r.fail(patterns[i], key + ".name", "pattern name '" + plan.patterns.back().name + "' used twice");
    }
  }
}

}  // namespace

std::string_view to_string(PlanPatternType type) {
  for (const auto& [value, name] : kTypeNames) {
    if (value == type) return name;
  }
  return "?";
}

std::optional<PlanPatternType> plan_pattern_type_from_string(std::string_view name) {
  for (const auto& [value, text] : kTypeNames) {
    if (text == name) return value;
  }
  return std::nullopt;
}

PlanFile parse_plan_file(const std::string& yaml_text, const std::string& source_name,
                         const std::filesystem::path& base_dir, core::UnknownKeyPolicy unknown_keys) {
  PlanFile plan;
  plan.source = source_name;
  core::parse_yaml_checked(yaml_text, source_name, [&](const YAML::Node& root) {
    const core::YamlReader reader(source_name, plan.warnings, unknown_keys);
    read_plan_root(reader, root, base_dir, plan);
  });
  return plan;
}

PlanFile read_plan_file(const std::filesystem::path& path, core::UnknownKeyPolicy unknown_keys) {
  return parse_plan_file(core::read_text_input(path), path.string(), path.parent_path(), unknown_keys);
}

}  // namespace usbl::io
