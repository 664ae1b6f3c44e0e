#pragma once
/// \file
/// \brief The survey-plan file of `usbl plan` (docs/formats.md): candidate calibration
/// patterns (lines, crossing lines, a circle, a star, a recorded track), the noise the
/// calibration will assume, and what it will estimate.

#include <usbl/core/unknown_keys.hpp>
#include <usbl/positioning/navigation.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace usbl::io {

/// \brief The shapes a candidate pattern can have.
enum class PlanPatternType { line, crossing_lines, circle, star, track };

[[nodiscard]] std::string_view to_string(PlanPatternType type);
/// \brief Inverse of to_string(); empty for an unknown name.
[[nodiscard]] std::optional<PlanPatternType> plan_pattern_type_from_string(std::string_view name);

/// \brief One candidate pattern. Lines run through `centre_local_m` (east, north) along
/// `heading_deg`; every line is sailed `passes` times, alternating direction.
struct PlanPattern {
  std::string name;
  PlanPatternType type = PlanPatternType::line;
  double speed_mps = 2.0;                 ///< over ground (not used by a recorded track)
  double ping_interval_s = 1.0;           ///< one interrogation of every listed transponder
  std::vector<std::string> transponders;  ///< ids; empty: every transponder of the configuration
  Eigen::Vector2d centre_local_m = Eigen::Vector2d::Zero();
  double length_m = 200.0;                    ///< line, crossing_lines, star: length of each line
  double heading_deg = 0.0;                   ///< bearing of the (first) line, clockwise from north
  double crossing_angle_deg = 90.0;           ///< crossing_lines: angle between the two lines
  int legs = 4;                               ///< star: lines through the centre, evenly spread over 180 deg
  int passes = 1;                             ///< line, crossing_lines, star: times each line is sailed
  double radius_m = 50.0;                     ///< circle
  double turns = 1.0;                         ///< circle: full turns, clockwise seen from above
  std::string navigation_csv;                 ///< track: as written (relative to the plan file's folder)
  std::vector<positioning::NavRecord> track;  ///< track: the records read from navigation_csv
  int line = 0;                               ///< line of the pattern in the plan file, for messages
};

/// \brief Everything in the plan file.
struct PlanFile {
  /// 1-sigma noise the calibration assumes (usbl calibrate's defaults).
  double direction_cosine_sigma = 2e-4;
  double slant_range_sigma_m = 0.01;
  double rtk_horizontal_sigma_m = 0.01;
  double rtk_vertical_sigma_m = 0.02;
  /// What the calibration estimates besides the three angles (usbl calibrate's options).
  bool estimate_transponder_positions = false;
  bool estimate_range_scale = false;
  bool estimate_horizontal_lever_arm = false;
  /// Swell the vessel rolls and pitches with on the synthetic patterns (amplitudes).
  double roll_motion_deg = 0.0;
  double pitch_motion_deg = 0.0;
  std::vector<PlanPattern> patterns;
  std::vector<std::string> warnings;  ///< unknown keys (lenient policy) and other remarks
  std::string source;                 ///< file it came from, for messages
};

/// \brief Parse plan text; `source_name` names it in messages, `base_dir` resolves a
/// track's navigation_csv. Throws core::InputError "file:line: key: reason".
[[nodiscard]] PlanFile parse_plan_file(const std::string& yaml_text, const std::string& source_name,
                                       const std::filesystem::path& base_dir,
                                       core::UnknownKeyPolicy unknown_keys = core::UnknownKeyPolicy::error);
/// \brief The same from a file.
[[nodiscard]] PlanFile read_plan_file(const std::filesystem::path& path,
                                      core::UnknownKeyPolicy unknown_keys = core::UnknownKeyPolicy::error);

}  // namespace usbl::io
