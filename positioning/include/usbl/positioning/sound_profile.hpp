#pragma once
/// \file
/// \brief Sound-velocity profiles and ray tracing through constant-gradient layers.
///
/// Depth z is positive down from the sea surface (metres). Between two profile points the
/// speed varies linearly with depth, so each layer has a constant gradient g and a ray in it
/// is an arc of a circle (straight where g = 0). Ray angles are measured from the vertical
/// (0 = straight down); Snell's law keeps `a = sin(angle) / c` constant along a ray.

#include <usbl/positioning/sound_speed.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

namespace usbl::positioning {

/// \brief One profile point.
struct ProfilePoint {
  double depth_m = 0.0;
  double speed_mps = 1500.0;
};

/// \brief A checked sound-velocity profile. Beyond the last point the last speed holds
/// (zero gradient); above the first point the first speed holds.
class SoundSpeedProfile {
 public:
  /// \brief Throws std::invalid_argument unless there are >= 2 points, depths >= 0 and
  /// strictly increasing, and speeds within 1350-1750 m/s (the message gives the point).
  explicit SoundSpeedProfile(std::vector<ProfilePoint> points);

  [[nodiscard]] double speed_at_mps(double depth_m) const;
  [[nodiscard]] const std::vector<ProfilePoint>& points() const { return points_; }
  /// \brief Harmonic-mean speed between two depths: `|z1 - z0| / integral(dz / c)`, the
  /// equivalent speed of a vertical path.
  [[nodiscard]] double harmonic_mean_speed_mps(double depth_a_m, double depth_b_m) const;
  /// \brief The layer boundaries (profile depths) strictly between two depths, ascending.
  [[nodiscard]] std::vector<double> boundaries_between(double shallow_m, double deep_m) const;

 private:
  std::vector<ProfilePoint> points_;
};

/// \brief Reads a profile CSV with a header: either `depth_m,speed_mps`, or
/// `depth_m,temperature_c,salinity_ppt` (converted with `equation`). Throws InputError
/// naming the file and line.
[[nodiscard]] SoundSpeedProfile read_sound_speed_profile_csv(const std::filesystem::path& path,
                                                             SoundSpeedEquation equation = SoundSpeedEquation::unesco,
                                                             double latitude_deg = 45.0);

/// \brief Where a downward ray ends after a given one-way travel time.
struct RayEnd {
  double horizontal_m = 0.0;  ///< horizontal distance from the start, along the launch azimuth
  double depth_m = 0.0;       ///< depth of the end point
  double angle_rad = 0.0;     ///< angle from the vertical at the end
};

/// \brief Trace a ray launched downward from `start_depth_m` at `launch_angle_rad` from the
/// vertical (0 <= angle < pi/2) for `travel_time_s`, with the arc solution in every layer.
/// Empty when the ray turns upward before the time is used (no downward path).
[[nodiscard]] std::optional<RayEnd> trace_ray(const SoundSpeedProfile& profile, double start_depth_m,
                                              double launch_angle_rad, double travel_time_s);

/// \brief Travel time and horizontal distance of a downward ray from `start_depth_m` to
/// `end_depth_m`; empty when it turns before reaching the end depth.
struct RayToDepth {
  double horizontal_m = 0.0;
  double travel_time_s = 0.0;
};
[[nodiscard]] std::optional<RayToDepth> trace_ray_to_depth(const SoundSpeedProfile& profile, double start_depth_m,
                                                           double launch_angle_rad, double end_depth_m);

/// \brief A fix through a layered water column: where the transponder is relative to the
/// array, in local-level axes (east, north, up), and the equivalent speeds of the path.
struct RefractedFix {
  Eigen::Vector3d offset_local_m = Eigen::Vector3d::Zero();  ///< transponder minus array centre, ENU
  double harmonic_mean_speed_mps = 0.0;  ///< vertical-path equivalent speed between the two depths
  double straight_line_range_m = 0.0;    ///< |offset|, the chord of the curved ray
};

/// \brief Position by ray tracing: the reply arrives at the array (at `array_depth_m` below
/// the surface) from unit direction `u_arrival_local` (ENU, pointing from the array toward
/// where the ray came from, so u_z < 0 for a transponder below), after a one-way travel time.
/// By reciprocity the ray launched from the array along `u_arrival_local` retraces the path.
/// Empty when the ray turns before the time is used or the direction is not downward.
[[nodiscard]] std::optional<RefractedFix> refracted_fix(const SoundSpeedProfile& profile, double array_depth_m,
                                                        const Eigen::Ref<const Eigen::Vector3d>& u_arrival_local,
                                                        double one_way_time_s);

}  // namespace usbl::positioning
