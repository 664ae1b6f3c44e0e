#pragma once
/// \file
/// \brief The true vessel trajectory: pose (B origin in G and attitude) at any time.

#include <usbl/positioning/frames.hpp>
#include <usbl/simulation/scenario.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace usbl::simulation {

/// \brief Pose of the vessel at any time, from a track sailed at constant speed plus
/// sinusoidal motion. Every track is a closed loop c(u), u in [0, 1), parameterised by arc
/// length through a table (so the speed is constant to ~1e-6); the along-track heading is
/// the direction of the chord c(s + 0.25 m) - c(s - 0.25 m), which is the exact tangent on a
/// circle and turns polygon corners over 0.5 m of track instead of instantly.
class VesselTrajectory {
 public:
  /// \brief Throws std::invalid_argument when the track is degenerate (zero length).
  VesselTrajectory(const TrackSpec& track, const MotionSpec& motion, std::uint64_t seed);

  /// \brief True pose at `time_s` (any real time; the loop repeats).
  [[nodiscard]] positioning::VesselPose pose_at(double time_s) const;
  /// \brief Horizontal position (east, north) on the loop at arc length `arc_m`.
  [[nodiscard]] Eigen::Vector2d track_point_local_m(double arc_m) const;
  /// \brief Length of one loop in metres (0 for a stationary vessel).
  [[nodiscard]] double loop_length_m() const { return loop_length_m_; }
  /// \brief Smallest radius of curvature of the loop (infinite for a stationary vessel).
  [[nodiscard]] double tightest_turn_radius_m() const { return tightest_turn_radius_m_; }

 private:
  [[nodiscard]] Eigen::Vector2d curve(double u) const;

  TrackSpec track_;
  MotionSpec motion_;
  std::vector<Eigen::Vector2d> polygon_local_m_;  // closed polygon tracks
  std::vector<double> polygon_cumulative_m_;      // arc length at each polygon vertex (and back at the first)
  std::vector<double> wander_cos_east_, wander_sin_east_, wander_cos_north_, wander_sin_north_;
  std::vector<double> table_u_, table_arc_m_;
  double loop_length_m_ = 0.0;
  double tightest_turn_radius_m_ = 0.0;
  void build_table();
  double roll_phase_rad_ = 0.0, pitch_phase_rad_ = 0.0, yaw_phase_rad_ = 0.0, heave_phase_rad_ = 0.0;
};

}  // namespace usbl::simulation
