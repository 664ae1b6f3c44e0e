#include <usbl/core/errors.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/config_edit.hpp>
#include <usbl/positioning/rotations.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

namespace usbl::io {
namespace {

/// One replacement of the byte range [start, end) of the input.
struct TextEdit {
  std::size_t start = 0;
  std::size_t end = 0;
  std::string text;
};

// Fixed decimals at the precision the calibration can support: 1e-6 deg for angles, 0.1 mm
// for the lever arm; "-0.000000" is written as "0.000000".
std::string fixed(double value, int decimals) {
  std::array<char, 64> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.*f", decimals, value);
  std::string s = buffer.data();
  if (s.find_first_not_of("-0.") == std::string::npos && s.front() == '-') s.erase(0, 1);
  return s;
}

std::size_t quoted_end(const std::string& text, std::size_t start) {
  const char quote = text[start];
  for (std::size_t i = start + 1; i < text.size(); ++i) {
    if (quote == '"' && text[i] == '\\') {
      ++i;
    } else if (text[i] == quote) {
      if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
        ++i;  // '' is an escaped quote inside a single-quoted scalar
        continue;
      }
      return i + 1;
    }
  }
  return text.size();
}

// End of the scalar or flow collection that starts at `start`. yaml-cpp gives where a node
// starts but not where it ends, so the end is found from YAML's lexical rules.
std::size_t node_end(const std::string& text, std::size_t start, bool in_flow) {
  const char c = text[start];
  if (c == '"' || c == '\'') return quoted_end(text, start);
  if (c == '[' || c == '{') {
    int depth = 0;
    for (std::size_t i = start; i < text.size(); ++i) {
      if (text[i] == '"' || text[i] == '\'') {
        i = quoted_end(text, i) - 1;
      } else if (text[i] == '[' || text[i] == '{') {
        ++depth;
      } else if ((text[i] == ']' || text[i] == '}') && --depth == 0) {
        return i + 1;
      }
    }
    return text.size();
  }
  std::size_t end = start;
  while (end < text.size() && text[end] != '\n' && text[end] != '\r') {
    if (text[end] == '#' && end > start && (text[end - 1] == ' ' || text[end - 1] == '\t')) break;
    if (in_flow && (text[end] == ',' || text[end] == ']' || text[end] == '}')) break;
    ++end;
  }
  while (end > start && (text[end - 1] == ' ' || text[end - 1] == '\t')) --end;
  return end;
}

std::size_t line_end(const std::string& text, std::size_t pos) {
  const std::size_t nl = text.find('\n', pos);
  return nl == std::string::npos ? text.size() : nl + 1;
}

bool is_flow(const YAML::Node& node) { return node.Style() == YAML::EmitterStyle::Flow; }

std::string lever_arm_text(const Eigen::Vector3d& lever_arm_vessel_m) {
  std::string text = "[";
  for (int k = 0; k < 3; ++k) text.append(k ? ", " : "").append(fixed(lever_arm_vessel_m[k], 4));
  return text.append("]");
}

/// The installation keys to write, in the order they are inserted when missing.
std::vector<std::pair<std::string, std::string>> installation_values(const ConfigEdit& edit) {
  const auto angles = positioning::normalized_angles(edit.installation.angles);
  std::vector<std::pair<std::string, std::string>> values{
      {"heading_deg", fixed(core::rad_to_deg(angles.heading_rad), 6)},
      {"pitch_deg", fixed(core::rad_to_deg(angles.pitch_rad), 6)},
      {"roll_deg", fixed(core::rad_to_deg(angles.roll_rad), 6)}};
  if (edit.write_lever_arm) values.emplace_back("lever_arm_m", lever_arm_text(edit.installation.lever_arm_vessel_m));
  return values;
}

void edit_installation(const std::string& text, const YAML::Node& root, const ConfigEdit& edit,
                       std::vector<TextEdit>& edits) {
  const auto values = installation_values(edit);
  const YAML::Node inst = root["installation"];
  if (!inst.IsDefined()) {
    std::string block = (text.empty() || text.back() == '\n') ? "" : "\n";
    block += "installation:\n";
    for (const auto& [key, value] : values) block += "  " + key + ": " + value + "\n";
    edits.push_back({text.size(), text.size(), block});
    return;
  }
  std::string missing;
  const bool flow = inst.IsMap() && is_flow(inst);
  std::optional<int> key_column;
  for (auto it = inst.begin(); inst.IsMap() && it != inst.end(); ++it) {
    if (!key_column) key_column = it->first.Mark().column;
  }
  for (const auto& [key, value] : values) {
    const YAML::Node node = inst.IsMap() ? inst[key] : YAML::Node();
    if (node.IsDefined() && !node.IsNull() && node.Mark().pos >= 0) {
      const auto start = static_cast<std::size_t>(node.Mark().pos);
      edits.push_back({start, node_end(text, start, flow), value});
    } else if (node.IsDefined()) {
      throw core::InputError("installation." + key + " has no value to replace");
    } else {
      // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on a chain of operator+.
      missing.append(flow ? ", " : std::string(static_cast<std::size_t>(key_column.value_or(2)), ' '));
      missing.append(key).append(": ").append(value);
      if (!flow) missing.append("\n");
    }
  }
  if (missing.empty()) return;
  if (flow) {
    const auto start = static_cast<std::size_t>(inst.Mark().pos);
    const std::size_t close = node_end(text, start, true) - 1;  // the closing brace
    if (inst.size() == 0) missing.erase(0, 2);
    edits.push_back({close, close, missing});
    return;
  }
  if (inst.IsMap() || inst.IsNull()) {
    // A block mapping (or an empty `installation:`): new keys go right under its key line.
    const YAML::Node key_line_anchor = inst.IsMap() ? inst.begin()->first : YAML::Node();
    std::size_t insert_at = 0;
    if (inst.IsMap()) {
      const auto first_key = static_cast<std::size_t>(key_line_anchor.Mark().pos);
      insert_at = text.rfind('\n', first_key);
      insert_at = insert_at == std::string::npos ? 0 : insert_at + 1;
    } else {
      const std::size_t at = text.find("installation:");
      insert_at = line_end(text, at == std::string::npos ? 0 : at);
      if (insert_at == text.size() && !text.empty() && text.back() != '\n') missing = "\n" + missing;
    }
    edits.push_back({insert_at, insert_at, missing});
    return;
  }
  throw core::InputError("installation is not a mapping");
}

// A path written relative to the old file's folder, re-expressed relative to the new one's.
std::string rebased(const std::string& path, const ConfigEdit& edit) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  const auto file = std::filesystem::absolute(edit.source_dir / path).lexically_normal();
  return file.lexically_relative(std::filesystem::absolute(edit.target_dir).lexically_normal()).string();
}

void edit_path(const std::string& text, const YAML::Node& parent, const std::string& key, const ConfigEdit& edit,
               std::vector<TextEdit>& edits) {
  if (!parent.IsMap()) return;
  const YAML::Node node = parent[key];
  if (!node.IsDefined() || !node.IsScalar() || node.Mark().pos < 0) return;
  const std::string new_path = rebased(node.Scalar(), edit);
  if (new_path == node.Scalar()) return;
  const auto start = static_cast<std::size_t>(node.Mark().pos);
  const bool plain = new_path.find_first_of(":#'\"{}[],&*!|>%@`") == std::string::npos;
  edits.push_back({start, node_end(text, start, is_flow(parent)), plain ? new_path : "\"" + new_path + "\""});
}

void check_result(const std::string& result, const std::string& source, const ConfigEdit& edit) {
  const SystemConfig written =
      parse_system_config(result, source + " (edited)", edit.target_dir, core::UnknownKeyPolicy::warn);
  const auto want = positioning::normalized_angles(edit.installation.angles);
  const auto& got = written.installation.angles;
  const double tolerance_rad = core::deg_to_rad(1e-6);  // the written precision
  const bool angles_ok = std::abs(got.heading_rad - want.heading_rad) <= tolerance_rad &&
                         std::abs(got.pitch_rad - want.pitch_rad) <= tolerance_rad &&
                         std::abs(got.roll_rad - want.roll_rad) <= tolerance_rad;
  const bool lever_ok =
      !edit.write_lever_arm ||
      (written.installation.lever_arm_vessel_m - edit.installation.lever_arm_vessel_m).cwiseAbs().maxCoeff() <= 1e-4;
  if (!angles_ok || !lever_ok) {
    throw core::InputError(source + ": could not place the new installation in the file's layout");
  }
}

}  // namespace

std::string edit_system_config_text(const std::string& yaml_text, const std::string& source, const ConfigEdit& edit) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw core::InputError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap() || is_flow(root)) throw core::InputError(source + ": expected a block mapping at the top level");
  std::vector<TextEdit> edits;
  try {
    edit_installation(yaml_text, root, edit, edits);
  } catch (const core::InputError& e) {
    throw core::InputError(source + ": " + e.what());
  }
  edit_path(yaml_text, root["pings"], "times_csv", edit, edits);
  edit_path(yaml_text, root["sound_velocity"], "profile_csv", edit, edits);
  if (const YAML::Node transponders = root["transponders"]; transponders.IsSequence()) {
    for (const auto& t : transponders) edit_path(yaml_text, t, "track_csv", edit, edits);
  }
  std::stable_sort(edits.begin(), edits.end(), [](const TextEdit& a, const TextEdit& b) { return a.start > b.start; });
  std::string result = yaml_text;
  for (const auto& e : edits) result.replace(e.start, e.end - e.start, e.text);
  std::string header;
  for (std::string line : edit.provenance) {
    std::replace_if(line.begin(), line.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    header += "# " + line + "\n";
  }
  result.insert(0, header);
  check_result(result, source, edit);
  return result;
}

}  // namespace usbl::io
