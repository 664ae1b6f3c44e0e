#pragma once
/// \file
/// \brief The `installation.mounting` and `installation.target_half_space` keys shared by the
/// system configuration and the scenario files (formats.md, conventions.md "Mounting").

#include <usbl/core/yaml_reader.hpp>
#include <usbl/positioning/frames.hpp>

#include <optional>
#include <string>
#include <string_view>

namespace usbl::io {

/// \brief The installation keys this reader owns, for check_keys().
inline constexpr const char* kMountingKey = "mounting";
inline constexpr const char* kTargetHalfSpaceKey = "target_half_space";

/// \brief Reads `mounting:` (a preset name, or `{heading_deg, pitch_deg, roll_deg}` nominal
/// angles) and `target_half_space:` (negative_z | positive_z) from the installation map;
/// absent keys leave the standard mounting and the implied half-space. Fails through `r`
/// (file:line: key: reason) naming the presets or the half-spaces.
[[nodiscard]] positioning::Mounting read_mounting(const core::YamlReader& r, const YAML::Node& installation);

/// \brief "negative_z" / "positive_z".
[[nodiscard]] std::string_view to_string(positioning::TargetHalfSpace half_space);
/// \brief Inverse of to_string(); empty for another name.
[[nodiscard]] std::optional<positioning::TargetHalfSpace> target_half_space_from_string(std::string_view name);

}  // namespace usbl::io
