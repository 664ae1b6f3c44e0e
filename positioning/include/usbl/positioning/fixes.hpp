#pragma once
/// \file
/// \brief One fix per ping and transponder, and the fixes CSV of formats.md.

#include <Eigen/Core>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace usbl::positioning {

/// \brief Why a fix is (not) usable. Written to files as the snake_case name.
enum class FixStatus {
  ok,
  no_detection,        ///< nothing above the detection threshold in the search window
  low_snr,             ///< a peak, but below the SNR needed for a reliable estimate
  ambiguous,           ///< the integer phase cycles could not be resolved reliably
  clipped,             ///< samples at full scale inside the reply
  outside_recording,   ///< the search window is not inside the recording
  degenerate_geometry, ///< direction cosines describe no real direction
  no_navigation,       ///< navigation asked for but not available at t_rx
};

[[nodiscard]] std::string_view to_string(FixStatus status);
/// \brief Inverse of to_string(); empty for an unknown name.
[[nodiscard]] std::optional<FixStatus> fix_status_from_string(std::string_view name);

/// \brief One row of the fixes file. Times on the recording clock (s from sample 0).
/// `tdoa_13_s = t_1 - t_3`, `phase_13_rad = phi_1 - phi_3` (unwrapped), likewise 24.
struct Fix {
  int ping = 0;
  std::string transponder;
  FixStatus status = FixStatus::no_detection;
  double t_tx_s = 0.0;
  std::optional<double> t_rx_s;
  std::optional<double> snr_db;
  std::optional<double> slant_range_m;
  std::optional<double> tdoa_13_s;
  std::optional<double> tdoa_24_s;
  std::optional<double> phase_13_rad;
  std::optional<double> phase_24_rad;
  std::optional<double> cos_x;
  std::optional<double> cos_y;
  std::optional<Eigen::Vector3d> p_array_m;  ///< x_u_m, y_u_m, z_u_m
  std::optional<Eigen::Vector3d> p_local_m;  ///< east_m, north_m, up_m
};

/// \brief The column names, in order (formats.md).
[[nodiscard]] const std::vector<std::string>& fixes_csv_columns();
/// \brief Write all fixes atomically (temporary file renamed on success).
void write_fixes_csv(const std::filesystem::path& path, const std::vector<Fix>& fixes);
/// \brief Read a fixes CSV; throws InputError naming the file and line.
[[nodiscard]] std::vector<Fix> read_fixes_csv(const std::filesystem::path& path);
/// \brief The same from a stream; `source` names it in messages.
[[nodiscard]] std::vector<Fix> read_fixes_csv(std::istream& in, const std::string& source);

}  // namespace usbl::positioning
