#pragma once
/// \file
/// \brief One fix per ping and transponder, and its status.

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
  no_detection,         ///< nothing above the detection threshold in the search window
  low_snr,              ///< a peak, but below the SNR needed for a reliable estimate
  ambiguous,            ///< the integer phase cycles could not be resolved reliably
  clipped,              ///< samples at full scale inside the reply
  outside_recording,    ///< the search window is not inside the recording
  degenerate_geometry,  ///< direction cosines describe no real direction
  no_navigation,        ///< navigation asked for but not available at t_rx (or in a gap over max_nav_gap_s)
  dead_channel,         ///< a channel's rms is far below the others' where the reply is
  stuck_channel,        ///< a channel repeats one non-zero value where the reply is
  dropout,              ///< a run of exact zeros on a channel where the reply is
  reply_overlap,        ///< the reply runs into the next ping's window, or the previous reply into it
  inconsistent_phases,  ///< the elements' phases fit no plane wave (cross closure): a wiring fault, a reversed sweep
  duplicate_channel,    ///< two channels hold identical samples where the reply is (a copied channel)
  bad_sample,           ///< an absurd sample (far beyond full scale) inside the reply
  replica_mismatch,     ///< the matched-filter peak is not compressed: the reply is not the configured one (reversed
                        ///< sweep)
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
  /// Extension column `flags`: ';'-separated notes that leave the fix usable (`dc_offset`).
  std::string flags;
  /// Extension column `tracked`: the cycles were resolved with a prior (surveyed position and
  /// navigation, or the tracker) where the ping alone would have been ambiguous.
  bool tracked = false;
  /// Extension columns `filt_x_m..filt_z_m`, `filt_sigma_x_m..filt_sigma_z_m`: the tracker's
  /// filtered position at t_rx and its 1-sigma per axis, in the frame of the fix's position
  /// (G with navigation, else U); empty without a track.
  std::optional<Eigen::Vector3d> filtered_m;
  std::optional<Eigen::Vector3d> filtered_sigma_m;
};

}  // namespace usbl::positioning
