// The second look at each fix's integer cycles (processing.cycle_aid): with a direction
// prior from a known transponder position and the navigation, or from the transponder's
// track, the cycles are decided by their posterior probability, and the tracker is fed
// only with what passed (docs/front-end.md, "Prior-aided cycles and the tracker").
#include <usbl/core/units.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/frontend/track_filter.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace usbl::frontend {
namespace {

// The x where P(chi-square with 3 degrees of freedom > x) = p:
// P = erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2), decreasing in x.
double chi2_3_quantile(double p) {
  double lo = 0.0, hi = 200.0;
  for (int i = 0; i < 100; ++i) {
    const double x = 0.5 * (lo + hi);
    const double tail = std::erfc(std::sqrt(x / 2.0)) + std::sqrt(2.0 * x / std::numbers::pi) * std::exp(-x / 2.0);
    (tail > p ? lo : hi) = x;
  }
  return 0.5 * (lo + hi);
}

// Without navigation the track is in U, which turns with the vessel: roll and pitch of a few
// degrees at 6-9 s periods (2 deg at 8 s: 0.035 rad x (2 pi / 8 s)^2 = 0.02 rad/s^2, with
// 1 deg of pitch at 6 s about 0.03 together) accelerate a transponder 40 m away by 1.2 m/s^2
// in U, six times the default accel_sigma_mps2 of a track in G.
constexpr double kArrayFrameRotationAccel_radps2 = 0.03;

bool aidable(positioning::FixStatus s) {
  return s == positioning::FixStatus::ok || s == positioning::FixStatus::ambiguous ||
         s == positioning::FixStatus::low_snr;
}

void clear_direction(positioning::Fix& f) {
  f.phase_13_rad.reset();
  f.phase_24_rad.reset();
  f.cos_x.reset();
  f.cos_y.reset();
  f.p_array_m.reset();
  f.p_local_m.reset();
  f.tracked = false;
}

// What one aid pass derives once from the configuration.
struct AidSettings {
  double gate_direction = 0.0;  // innovation gate of the direction prior (chi-square, 2 dof)
  double gate_position = 0.0;   // innovation gate of a position against the track (3 dof)
  double installation_sigma_rad = 0.0;
  double attitude_sigma_rad = 0.0;
  double nav_sigma_m = 0.0;
  double c_mps = 0.0;
  bool use_position = false;  // a known position (survey or reference track) gives the prior
  bool use_tracker = false;   // the transponder's track gives the prior
  std::vector<double> transponder_sigma_m;  // per transponder, the known position's sigma
};

AidSettings aid_settings(const io::SystemConfig& config, bool with_navigation) {
  const auto& proc = config.processing;
  AidSettings s;
  // The direction prior's chi-square has 2 degrees of freedom (its tail is exp(-x/2)), the
  // position against the track 3.
  s.gate_direction = -2.0 * std::log(proc.tracker.gate_probability);
  s.gate_position = chi2_3_quantile(proc.tracker.gate_probability);
  s.installation_sigma_rad = core::deg_to_rad(proc.cycle_prior.installation_sigma_deg);
  s.attitude_sigma_rad = core::deg_to_rad(proc.cycle_prior.attitude_sigma_deg);
  s.nav_sigma_m = proc.cycle_prior.navigation_sigma_m;
  s.c_mps = config.sound_speed_mps;
  s.use_position = proc.cycle_aid == io::CycleAid::automatic || proc.cycle_aid == io::CycleAid::prior;
  // A track in U (no navigation) lost in a turn of the vessel can be picked up again on a
  // cycle alias and then follows it consistently (docs/front-end.md: 13.5 % wrong cycles at
  // 16 dB), so `auto` takes the track's prior only in G; `tracker` asks for it in U too.
  s.use_tracker =
      proc.cycle_aid == io::CycleAid::tracker || (proc.cycle_aid == io::CycleAid::automatic && with_navigation);
  // A known position's sigma: the configured one, or a reference track's largest logged sigma.
  s.transponder_sigma_m.assign(config.transponders.size(), proc.cycle_prior.transponder_sigma_m);
  for (std::size_t k = 0; k < config.transponders.size(); ++k) {
    if (const auto& track = config.transponders[k].track) {
      for (const auto& sigma : track->sigma_m) s.transponder_sigma_m[k] = std::max(s.transponder_sigma_m[k], sigma.maxCoeff());
    }
  }
  return s;
}

// One fix's frames: the track's frame is G with navigation (the pose at t_rx), U without.
struct FixFrames {
  const std::optional<positioning::VesselPose>& pose;
  const positioning::Installation& installation;
  Eigen::Matrix3d C_array_from_track = Eigen::Matrix3d::Identity();

  [[nodiscard]] Eigen::Vector3d p_array_from_track(const Eigen::Vector3d& p_track_m) const {
    return pose ? positioning::p_array_from_local(*pose, installation, p_track_m) : p_track_m;
  }
  [[nodiscard]] Eigen::Vector3d p_track_from_array(const Eigen::Vector3d& p_array_m) const {
    return pose ? positioning::p_local_from_array(*pose, installation, p_array_m) : p_array_m;
  }
};

// The prior from a known position in G (surveyed, or a reference track at its reply time).
std::optional<array::DirectionPrior> known_position_prior(const io::TransponderConfig& tr, const positioning::Fix& f,
                                                          const FixFrames& frames, const AidSettings& s,
                                                          double transponder_sigma_m, std::optional<double> max_nav_gap_s) {
  std::optional<Eigen::Vector3d> p_known_local_m;
  if (tr.position_local_m) {
    p_known_local_m = *tr.position_local_m;
  } else if (tr.track) {
    // Where the reference was when it replied (one one-way time before t_rx).
    const double range_guess_m = f.slant_range_m.value_or(0.0);
    if (const auto at = tr.track->path.pose_at(*f.t_rx_s - range_guess_m / s.c_mps, max_nav_gap_s)) {
      p_known_local_m = at->origin_local_m + positioning::C_local_from_vessel(at->attitude) * tr.track_offset_m;
    }
  }
  if (!p_known_local_m) return std::nullopt;
  const double variance_m2 = transponder_sigma_m * transponder_sigma_m + s.nav_sigma_m * s.nav_sigma_m;
  const Eigen::Vector3d p_array_m = frames.p_array_from_track(*p_known_local_m);
  if (!(p_array_m.norm() > 0.0)) return std::nullopt;
  return direction_prior(p_array_m, variance_m2 * Eigen::Matrix3d::Identity(),
                         std::hypot(s.installation_sigma_rad, s.attitude_sigma_rad));
}

// The prior from the track's prediction. The track was formed through the same installation,
// so its angles cancel; the attitude's noise does not.
std::optional<array::DirectionPrior> track_prior(const TrackFilter& track, double t_rx_s, const FixFrames& frames,
                                                 const AidSettings& s) {
  const auto predicted = track.predict(t_rx_s);
  if (!predicted) return std::nullopt;
  const Eigen::Vector3d p_array_m = frames.p_array_from_track(predicted->position_m);
  if (!(p_array_m.norm() > 0.0)) return std::nullopt;
  const Eigen::Matrix3d cov_array_m2 =
      frames.C_array_from_track * predicted->covariance_m2 * frames.C_array_from_track.transpose();
  return direction_prior(p_array_m, cov_array_m2, frames.pose ? s.attitude_sigma_rad : 0.0);
}

/// \brief What feeding one fix to its track did.
enum class TrackFeed { none, fed, restarted, refused };

// Feed the track: the fix's position when ok, else (while a track that gives priors has no
// fine fix) the envelope direction, which carries no cycle; only through the gate.
TrackFeed feed_track(TrackFilter& track, bool& track_has_fine, const positioning::Fix& f,
                     const array::DirectionSolution& solution, double range_sigma_m, bool single_ping_resolved,
                     const FixFrames& frames, const AidSettings& s) {
  const double range_m = f.slant_range_m.value_or(0.0);
  std::optional<Eigen::Vector3d> z_array_m;
  Eigen::Matrix3d r_array_m2 = Eigen::Matrix3d::Zero();
  bool fine = false;
  if (f.status == positioning::FixStatus::ok && f.p_array_m) {
    const Eigen::Vector3d u = f.p_array_m->normalized();
    z_array_m = *f.p_array_m;
    r_array_m2 = range_m * range_m * solution.fine_covariance + range_sigma_m * range_sigma_m * u * u.transpose();
    fine = true;
  } else if (s.use_tracker && !track_has_fine && range_m > 0.0) {
    const Eigen::Vector3d u = solution.coarse_u_array;
    z_array_m = range_m * u;
    r_array_m2 = range_m * range_m * solution.coarse_covariance + range_sigma_m * range_sigma_m * u * u.transpose();
  }
  if (!z_array_m) return TrackFeed::none;
  const Eigen::Vector3d z_track_m = frames.p_track_from_array(*z_array_m);
  Eigen::Matrix3d r_track_m2 = frames.C_array_from_track.transpose() * r_array_m2 * frames.C_array_from_track;
  if (frames.pose) {
    const Eigen::Vector3d u_local = (frames.C_array_from_track.transpose() * z_array_m->normalized()).normalized();
    r_track_m2 += s.attitude_sigma_rad * s.attitude_sigma_rad * range_m * range_m *
                      (Eigen::Matrix3d::Identity() - u_local * u_local.transpose()) +
                  s.nav_sigma_m * s.nav_sigma_m * Eigen::Matrix3d::Identity();
  }
  const auto chi2 = track.innovation_chi2(*f.t_rx_s, z_track_m, r_track_m2);
  if (!chi2 || *chi2 <= s.gate_position) {
    track.update(*f.t_rx_s, z_track_m, r_track_m2);
    if (fine) track_has_fine = true;
    if (!chi2) track_has_fine = fine;  // a new track starts from this fix alone
    return TrackFeed::fed;
  }
  if (fine && single_ping_resolved) {
    // The ping resolved on its own and disagrees with the track: the track is lost (a
    // manoeuvre beyond its process noise); it restarts from this fix.
    track.reset();
    track.update(*f.t_rx_s, z_track_m, r_track_m2);
    track_has_fine = true;
    return TrackFeed::restarted;
  }
  // Its cycles needed a prior it now contradicts in range: not a fix to trust.
  return fine ? TrackFeed::refused : TrackFeed::none;
}

}  // namespace

void PingProcessor::aid_cycles(const positioning::Navigation* navigation) {
  const auto& proc = config_.processing;
  const std::size_t n_tr = config_.transponders.size();
  std::sort(evidence_.begin(), evidence_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const TrackFilterSettings track_settings{proc.tracker.accel_sigma_mps2, proc.tracker.max_gap_s,
                                           proc.tracker.speed_sigma_mps,
                                           navigation != nullptr ? 0.0 : kArrayFrameRotationAccel_radps2};
  std::vector<TrackFilter> tracks(n_tr, TrackFilter(track_settings));
  std::vector<bool> track_has_fine(n_tr, false);
  const AidSettings s = aid_settings(config_, navigation != nullptr);
  const Eigen::Matrix3d C_array_from_vessel = positioning::C_array_from_vessel(config_.installation);

  for (auto& f : fixes_) {
    const std::size_t k = *config_.transponder_index(f.transponder);
    const std::int64_t key =
        static_cast<std::int64_t>(f.ping) * static_cast<std::int64_t>(n_tr) + static_cast<std::int64_t>(k);
    if (!f.t_rx_s) continue;
    std::optional<positioning::VesselPose> pose;
    if (navigation != nullptr) pose = navigation->pose_at(*f.t_rx_s, proc.max_nav_gap_s);
    // A fix without a pose is left to the placement (no_navigation).
    if (navigation != nullptr && !pose) continue;
    FixFrames frames{pose, config_.installation};
    if (pose) frames.C_array_from_track = C_array_from_vessel * positioning::C_local_from_vessel(pose->attitude).transpose();

    const auto it = std::lower_bound(evidence_.begin(), evidence_.end(), key,
                                     [](const auto& entry, std::int64_t v) { return entry.first < v; });
    if (it != evidence_.end() && it->first == key && aidable(f.status)) {
      const FixEvidence& ev = it->second;
      // The prior: the known position through the navigation, else the track's prediction.
      std::optional<array::DirectionPrior> prior;
      if (s.use_position && pose) {
        prior = known_position_prior(config_.transponders[k], f, frames, s, s.transponder_sigma_m[k], proc.max_nav_gap_s);
      }
      bool prior_from_track = false;
      if (!prior && s.use_tracker) {
        prior = track_prior(tracks[k], *f.t_rx_s, frames, s);
        prior_from_track = prior.has_value();
      }
      const array::DirectionSolution solution =
          decide_cycles(f, k, ev, prior ? &*prior : nullptr, prior_from_track, s.gate_direction);
      const double range_sigma_m =
          0.5 * s.c_mps * ev.obs.arrival_sigma_s / std::sqrt(static_cast<double>(ev.obs.arrival_s.size()));
      bool has_fine = track_has_fine[k];
      if (feed_track(tracks[k], has_fine, f, solution, range_sigma_m, ev.single.single_ping_resolved, frames, s) ==
          TrackFeed::refused) {
        f.status = positioning::FixStatus::ambiguous;
        clear_direction(f);
      }
      track_has_fine[k] = has_fine;
    }
    if (const auto estimate = tracks[k].predict(*f.t_rx_s)) {
      f.filtered_m = estimate->position_m;
      f.filtered_sigma_m = estimate->covariance_m2.diagonal().cwiseMax(0.0).cwiseSqrt();
    }
  }
}

array::DirectionSolution PingProcessor::decide_cycles(positioning::Fix& f, std::size_t transponder,
                                                      const FixEvidence& ev, const array::DirectionPrior* prior,
                                                      bool prior_from_track, double gate_direction) const {
  const auto& proc = config_.processing;
  const auto& resolver = aided_resolvers_[transponder];
  const bool low = f.status == positioning::FixStatus::low_snr;
  PlaneWaveDirection d;
  d.solution = resolver.solve(ev.obs, prior);
  // The innovation test refuses a prior the phases contradict. A wrong survey leaves the fix
  // ambiguous; a track that a ping resolving on its own contradicts is lost (the ping's own
  // cycles stand, and the track restarts from it when fed).
  bool innovation_ok = prior == nullptr || d.solution.prior_chi2 <= gate_direction;
  if (!innovation_ok && prior_from_track && !low &&
      ev.single.wrong_cycle_probability < proc.max_wrong_cycle_probability) {
    prior = nullptr;
    d.solution = resolver.solve(ev.obs, nullptr);
    innovation_ok = true;
  }
  d.arrival_s = ev.obs.arrival_s;
  d.curvature_phase_rad.assign(d.arrival_s.size(), 0.0);
  clear_direction(f);
  set_range(f, transponder, centre_arrival_s(d.arrival_s, d.solution.coarse_u_array));
  // Below min_snr_db only a prior may resolve.
  const bool resolved = d.solution.status == array::CycleStatus::resolved && (!low || prior != nullptr);
  if (resolved && innovation_ok) {
    complete_fix(f, resolver, prior, transponder, ev.obs, d, ev.compressed);
    if (f.status == positioning::FixStatus::ok) f.tracked = prior != nullptr && !ev.single.single_ping_resolved;
  } else {
    f.status = low ? positioning::FixStatus::low_snr : positioning::FixStatus::ambiguous;
  }
  return d.solution;
}

}  // namespace usbl::frontend
