#pragma once
/// \file
/// \brief The true path of a moving reference (ReferenceTrajectorySpec) and the GNSS log a user
/// would get from it.

#include <usbl/io/reference_track.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/simulation/scenario.hpp>
#include <usbl/simulation/trajectory.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace usbl::simulation {

/// \brief A carrier sailing a track at constant speed (no ship motion: a small boat's roll
/// would swing a hanging transducer, which the track's attitude columns could carry but the
/// simulator does not model), the transducer at `offset_m` from its antenna.
class ReferenceTrajectory {
 public:
  /// \brief Throws std::invalid_argument for a degenerate track or a rate/sigma out of range.
  ReferenceTrajectory(const ReferenceTrajectorySpec& spec, std::uint64_t seed);

  [[nodiscard]] positioning::VesselPose antenna_pose_at(double time_s) const;
  [[nodiscard]] Eigen::Vector3d transducer_local_m(double time_s) const;
  /// \brief When an interrogation leaving `centre_local_m` at `t_tx_s` reaches the transducer:
  /// solves `c (t - t_tx) = |P(t) - centre|` by fixed-point iteration (a contraction, |v| / c).
  [[nodiscard]] double interrogation_arrival_s(double t_tx_s, const Eigen::Ref<const Eigen::Vector3d>& centre_local_m,
                                               double sound_speed_mps) const;
  /// \brief GNSS records every 1 / gnss_rate_hz from 0 to `end_s`: the antenna plus white
  /// errors of gnss_sigma_m per axis (deterministic from the seed; negated when `antithetic`),
  /// the true heading, sigma_m.
  [[nodiscard]] std::vector<io::ReferenceTrackRecord> gnss_records(double end_s, bool antithetic = false) const;
  [[nodiscard]] const ReferenceTrajectorySpec& spec() const { return spec_; }

 private:
  ReferenceTrajectorySpec spec_;
  VesselTrajectory path_;
  std::uint64_t seed_;
};

}  // namespace usbl::simulation
