#include <usbl/calibration/reference_track.hpp>
#include <usbl/positioning/rotations.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace usbl::calibration {

std::optional<Eigen::Vector3d> reference_position_local_m(const io::ReferenceTrack& track,
                                                          const Eigen::Ref<const Eigen::Vector3d>& offset_carrier_m,
                                                          double time_s, std::optional<double> max_gap_s) {
  const auto pose = track.path.pose_at(time_s, max_gap_s);
  if (!pose) return std::nullopt;
  return Eigen::Vector3d(pose->origin_local_m + positioning::C_local_from_vessel(pose->attitude) * offset_carrier_m);
}

std::optional<ReplyPrediction> predict_reply(const io::ReferenceTrack& track,
                                             const Eigen::Ref<const Eigen::Vector3d>& offset_carrier_m,
                                             double turnaround_s, double t_tx_s,
                                             const Eigen::Ref<const Eigen::Vector3d>& centre_at_tx_local_m,
                                             double sound_speed_mps, std::optional<double> max_gap_s) {
  if (!(sound_speed_mps > 0.0) || !std::isfinite(sound_speed_mps)) {
    throw std::invalid_argument("predict_reply: sound_speed_mps must be positive, got " +
                                std::to_string(sound_speed_mps));
  }
  if (!(turnaround_s >= 0.0) || !std::isfinite(turnaround_s)) {
    throw std::invalid_argument("predict_reply: turnaround_s must be >= 0, got " + std::to_string(turnaround_s));
  }
  // The track may start after t_tx (the interrogation is heard later): start from the first
  // record then.
  const double t0_s = std::max(t_tx_s, track.path.first_time_s());
  auto p = reference_position_local_m(track, offset_carrier_m, t0_s, max_gap_s);
  if (!p) return std::nullopt;
  double t_i_s = t_tx_s + (*p - centre_at_tx_local_m).norm() / sound_speed_mps;
  for (int iteration = 0; iteration < 50; ++iteration) {
    p = reference_position_local_m(track, offset_carrier_m, t_i_s, max_gap_s);
    if (!p) return std::nullopt;
    const double next_s = t_tx_s + (*p - centre_at_tx_local_m).norm() / sound_speed_mps;
    const double change_s = std::abs(next_s - t_i_s);
    t_i_s = next_s;
    if (change_s < 1e-13) break;
  }
  ReplyPrediction out;
  out.t_interrogated_s = t_i_s;
  out.t_reply_s = t_i_s + turnaround_s;
  const auto bracket = track.path.bracket_at(out.t_reply_s, max_gap_s);
  const auto at_reply = reference_position_local_m(track, offset_carrier_m, out.t_reply_s, max_gap_s);
  if (!bracket || !at_reply) return std::nullopt;
  out.p_local_m = *at_reply;
  const double f = bracket->fraction;
  out.variance_factor = (1.0 - f) * (1.0 - f) + f * f;
  if (!track.sigma_m.empty()) {
    const Eigen::Vector2d& s0 = track.sigma_m[bracket->lower];
    const Eigen::Vector2d& s1 = track.sigma_m[bracket->lower + 1];
    const Eigen::Vector2d variance = (1.0 - f) * (1.0 - f) * s0.cwiseAbs2() + f * f * s1.cwiseAbs2();
    out.covariance_local = Eigen::Vector3d(variance.x(), variance.x(), variance.y()).asDiagonal();
  }
  return out;
}

}  // namespace usbl::calibration
