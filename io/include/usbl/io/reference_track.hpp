#pragma once
/// \file
/// \brief The track of a moving reference (formats.md "Reference track"): a transponder carried
/// by a boat, a buoy or a surfaced vehicle whose GNSS antenna position is logged over time.
///
/// Columns by name (extra columns allowed): a time (`time_s` on the recording clock, or
/// `time_utc` with recording.start_utc), a position (`east_m,north_m,up_m` in G, or
/// `lat_deg,lon_deg,height_m` on WGS84 with geodesy.origin), optionally the carrier's attitude
/// (`heading_deg,pitch_deg,roll_deg`, all three) and optionally the position's 1-sigma per
/// record (`sigma_m` for every axis, or `horizontal_sigma_m` and `vertical_sigma_m`).

#include <usbl/io/geodesy.hpp>
#include <usbl/io/utc_time.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

namespace usbl::io {

/// \brief A reference's logged positions (and attitude, sigmas) on the recording clock, in G.
struct ReferenceTrack {
  /// The antenna's position and, when logged, the carrier's attitude (zero otherwise), as
  /// navigation records so they are interpolated like the vessel's (angles on the shorter arc).
  positioning::Navigation path;
  bool has_attitude = false;  ///< heading/pitch/roll columns were given
  /// Per record (horizontal per axis, vertical) 1-sigma in m; empty without sigma columns.
  std::vector<Eigen::Vector2d> sigma_m;
  std::string source;  ///< the file, for messages
};

/// \brief What a track needs to be put into G on the recording clock (the configuration's
/// geodesy.origin and recording.start_utc; each needed only by geodetic or UTC columns).
struct TrackContext {
  std::optional<LocalFrame> frame;
  std::optional<UtcTime> start_utc;
};

/// \brief Reads a reference track. Throws core::InputError naming the file and the line (a
/// value that is not a number, time that does not increase, a negative sigma) or the missing
/// column, and naming what the context lacks for geodetic or UTC columns.
[[nodiscard]] ReferenceTrack read_reference_track(const std::filesystem::path& path, const TrackContext& context);
/// \brief The same from a stream; `source` names it in messages.
[[nodiscard]] ReferenceTrack read_reference_track(std::istream& in, const std::string& source,
                                                  const TrackContext& context);

/// \brief One record as written by write_reference_track_csv().
struct ReferenceTrackRecord {
  double time_s = 0.0;
  Eigen::Vector3d antenna_local_m = Eigen::Vector3d::Zero();
  positioning::VesselAttitude attitude;
  double sigma_m = 0.0;  ///< the `sigma_m` column (every axis)
};

/// \brief Writes the ENU form with attitude and `sigma_m` (what the simulator gives a user).
void write_reference_track_csv(const std::filesystem::path& path, const std::vector<ReferenceTrackRecord>& records);

}  // namespace usbl::io
