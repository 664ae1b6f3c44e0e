#pragma once
/// \file
/// \brief Where a moving reference (io::ReferenceTrack, a transponder on a boat or buoy with
/// GNSS) was when it replied.
///
/// The array hears a reply from where the transponder was when it sent it, not where it is at
/// t_rx: the interrogation leaves the acoustic centre a at t_tx, reaches the transponder at
/// t_i solving `c (t_i - t_tx) = |P(t_i) - a|`, and the reply leaves at
/// `t_reply = t_i + turnaround` from P(t_reply). At 2 m/s and 0.1 s of travel each way the
/// transponder moves 0.2-0.4 m between t_reply and t_rx: 0.4 deg at 50 m, 100 times the
/// calibration's accuracy.

#include <usbl/io/reference_track.hpp>

#include <Eigen/Core>
#include <optional>

namespace usbl::calibration {

/// \brief A moving reference's reply: its times and the transducer's position at t_reply.
struct ReplyPrediction {
  double t_interrogated_s = 0.0;                        ///< the interrogation reaches the transducer
  double t_reply_s = 0.0;                               ///< the reply leaves it (after the turnaround)
  Eigen::Vector3d p_local_m = Eigen::Vector3d::Zero();  ///< transducer in G at t_reply
  /// Covariance in G of p_local_m from the track's sigma columns (records independent, so a
  /// time between records with weights 1 - f and f has ((1 - f)^2 s0^2 + f^2 s1^2)); empty
  /// when the track has no sigma column.
  std::optional<Eigen::Matrix3d> covariance_local;
  /// (1 - f)^2 + f^2: the same interpolation applied to one sigma for every record (the
  /// noise model's RTK sigmas when the track has none).
  double variance_factor = 1.0;
};

/// \brief The transducer in G at `time_s`: the antenna's interpolated position plus the offset
/// turned by the interpolated attitude. Empty outside the track or in a gap over `max_gap_s`.
[[nodiscard]] std::optional<Eigen::Vector3d> reference_position_local_m(
    const io::ReferenceTrack& track, const Eigen::Ref<const Eigen::Vector3d>& offset_carrier_m, double time_s,
    std::optional<double> max_gap_s = std::nullopt);

/// \brief Solves the reply of a moving reference from the geometry (file comment) by
/// fixed-point iteration on t_i (a contraction by |v| / c, 1e-3 for a boat). Straight sound at
/// `sound_speed_mps`: through a profile the outbound time differs by well under a millisecond
/// at these ranges, a millimetre of boat travel. Empty when t_reply is outside the track (or in
/// a gap over `max_gap_s`). Throws std::invalid_argument for a non-positive sound speed or a
/// negative turnaround.
[[nodiscard]] std::optional<ReplyPrediction> predict_reply(
    const io::ReferenceTrack& track, const Eigen::Ref<const Eigen::Vector3d>& offset_carrier_m, double turnaround_s,
    double t_tx_s, const Eigen::Ref<const Eigen::Vector3d>& centre_at_tx_local_m, double sound_speed_mps,
    std::optional<double> max_gap_s = std::nullopt);

}  // namespace usbl::calibration
