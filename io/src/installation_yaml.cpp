#include <usbl/core/units.hpp>
#include <usbl/io/installation_yaml.hpp>

namespace usbl::io {

namespace {

std::string preset_list() {
  std::string out;
  for (const auto& name : positioning::mounting_preset_names()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace

std::string_view to_string(positioning::TargetHalfSpace half_space) {
  return half_space == positioning::TargetHalfSpace::positive_z ? "positive_z" : "negative_z";
}

std::optional<positioning::TargetHalfSpace> target_half_space_from_string(std::string_view name) {
  if (name == "negative_z") return positioning::TargetHalfSpace::negative_z;
  if (name == "positive_z") return positioning::TargetHalfSpace::positive_z;
  return std::nullopt;
}

positioning::Mounting read_mounting(const core::YamlReader& r, const YAML::Node& installation) {
  positioning::Mounting mounting;
  if (core::YamlReader::present(installation, kMountingKey)) {
    const YAML::Node node = installation[kMountingKey];
    const std::string key = "installation.mounting";
    if (node.IsScalar()) {
      const std::string name = r.text(node, key);
      const auto nominal = positioning::mounting_preset(name);
      if (!nominal)
        r.fail(node, key,
               "'" + name + "' is not one of " + preset_list() + " (or give {heading_deg, pitch_deg, roll_deg})");
      mounting.preset = name;
      mounting.nominal = *nominal;
    } else if (node.IsMap()) {
      r.check_keys(node, key, {"heading_deg", "pitch_deg", "roll_deg"});
      mounting.preset.clear();
      mounting.nominal.heading_rad = core::deg_to_rad(r.number_or(node, key, "heading_deg", 0.0));
      mounting.nominal.pitch_rad = core::deg_to_rad(r.number_or(node, key, "pitch_deg", 0.0));
      mounting.nominal.roll_rad = core::deg_to_rad(r.number_or(node, key, "roll_deg", 0.0));
    } else {
      r.fail(node, key, "expected a preset name (" + preset_list() + ") or {heading_deg, pitch_deg, roll_deg}");
    }
  }
  if (core::YamlReader::present(installation, kTargetHalfSpaceKey)) {
    const YAML::Node node = installation[kTargetHalfSpaceKey];
    const std::string key = "installation.target_half_space";
    const std::string name = r.text(node, key);
    const auto half_space = target_half_space_from_string(name);
    if (!half_space) r.fail(node, key, "'" + name + "' is not one of negative_z, positive_z");
    mounting.half_space = half_space;
  }
  return mounting;
}

}  // namespace usbl::io
