// The second look at each fix's integer cycles (processing.cycle_aid): with a direction
// prior from a known transponder position and the navigation, or else from the chained
// cycle aliases of the transponder's pings (cycle_chain.cpp), the cycles are decided by
// their posterior probability; the tracker is fed only with what passed and gives the
// filtered output (docs/front-end.md, "Prior-aided cycles and the tracker").
#include <usbl/core/units.hpp>
#include <usbl/frontend/cycle_chain.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/frontend/track_filter.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <numbers>
#include <thread>
#include <utility>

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

}  // namespace

// What one aid pass derives once from the configuration.
struct CycleAidSettings {
  CycleAidSettings(const io::SystemConfig& config, const array::ArrayGeometry& geometry);

  double gate_direction = 0.0;  // innovation gate of the direction prior (chi-square, 2 dof)
  double gate_position = 0.0;   // innovation gate of a position against the track (3 dof)
  double installation_sigma_rad = 0.0;
  double attitude_sigma_rad = 0.0;
  double nav_sigma_m = 0.0;
  double c_mps = 0.0;
  double max_wrong_cycle_probability = 0.0;
  bool use_position = false;                // a known position (survey or reference track) gives the prior
  bool use_chain = false;                   // else the chained aliases of the transponder's pings decide
  std::vector<double> transponder_sigma_m;  // per transponder, the known position's sigma
  CycleChainSettings chain;
  Eigen::Matrix3d C_array_from_vessel = Eigen::Matrix3d::Identity();
};

CycleAidSettings::CycleAidSettings(const io::SystemConfig& config, const array::ArrayGeometry& geometry) {
  const auto& proc = config.processing;
  // The direction prior's chi-square has 2 degrees of freedom (its tail is exp(-x/2)), the
  // position against the track 3.
  gate_direction = -2.0 * std::log(proc.tracker.gate_probability);
  gate_position = chi2_3_quantile(proc.tracker.gate_probability);
  installation_sigma_rad = core::deg_to_rad(proc.cycle_prior.installation_sigma_deg);
  attitude_sigma_rad = core::deg_to_rad(proc.cycle_prior.attitude_sigma_deg);
  nav_sigma_m = proc.cycle_prior.navigation_sigma_m;
  c_mps = config.sound_speed_mps;
  max_wrong_cycle_probability = proc.max_wrong_cycle_probability;
  use_position = proc.cycle_aid == io::CycleAid::automatic || proc.cycle_aid == io::CycleAid::prior;
  // The chains need no navigation: their aliases are followed in U, where the direction
  // moves with the vessel by far less than an alias spacing between pings.
  use_chain = proc.cycle_aid == io::CycleAid::automatic || proc.cycle_aid == io::CycleAid::tracker;
  // A known position's sigma: the configured one, or a reference track's largest logged sigma.
  transponder_sigma_m.assign(config.transponders.size(), proc.cycle_prior.transponder_sigma_m);
  for (std::size_t k = 0; k < config.transponders.size(); ++k) {
    if (const auto& track = config.transponders[k].track) {
      for (const auto& sigma : track->sigma_m)
        transponder_sigma_m[k] = std::max(transponder_sigma_m[k], sigma.maxCoeff());
    }
  }
  const double elements = static_cast<double>(geometry.element_count());
  chain = CycleChainSettings{proc.cycle_chain.gate,
                             proc.cycle_chain.max_gap_s,
                             static_cast<std::size_t>(proc.cycle_chain.window_pings),
                             proc.cycle_chain.max_ping_chi2,
                             proc.max_wrong_cycle_probability,
                             geometry.is_planar() ? elements - 1.0 : elements,
                             proc.tracker.gate_probability};
  C_array_from_vessel = positioning::C_array_from_vessel(config.installation);
}

namespace {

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
                                                          const FixFrames& frames, const CycleAidSettings& s,
                                                          double transponder_sigma_m,
                                                          std::optional<double> max_nav_gap_s) {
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

/// \brief What feeding one fix to its track did.
enum class TrackFeed { none, fed, restarted, refused };

// Feed the track (the filtered output) with an ok fix's position, through the gate.
TrackFeed feed_track(TrackFilter& track, const positioning::Fix& f, const Eigen::Matrix3d& fine_covariance,
                     double range_sigma_m, bool resolved_without_track, const FixFrames& frames,
                     const CycleAidSettings& s) {
  const double range_m = f.slant_range_m.value_or(0.0);
  if (f.status != positioning::FixStatus::ok || !f.p_array_m) return TrackFeed::none;
  const Eigen::Vector3d u = f.p_array_m->normalized();
  const std::optional<Eigen::Vector3d> z_array_m = *f.p_array_m;
  const Eigen::Matrix3d r_array_m2 =
      range_m * range_m * fine_covariance + range_sigma_m * range_sigma_m * u * u.transpose();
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
    return TrackFeed::fed;
  }
  if (resolved_without_track) {
    // The fix's cycles did not come from the track (its own ping, or the chained aliases)
    // and it disagrees with the track: the track is lost (a manoeuvre beyond its process
    // noise); it restarts from this fix.
    track.reset();
    track.update(*f.t_rx_s, z_track_m, r_track_m2);
    return TrackFeed::restarted;
  }
  // Its cycles needed a known position's prior and the track contradicts it in range.
  return TrackFeed::refused;
}

// The prior that holds a solve to one candidate of the chains' choosing: its direction with
// no spread beyond the phases' own, so no other alias is within reach of the solve.
array::DirectionPrior pinned_prior(const Eigen::Vector3d& u_fit, bool planar, const Eigen::Vector3d& side) {
  array::DirectionPrior prior;
  if (planar) {
    Eigen::Vector2d xy = u_fit.head<2>();
    if (xy.norm() > 1.0) xy.normalize();
    const double z = std::sqrt(std::max(0.0, 1.0 - xy.squaredNorm()));
    prior.u_array = Eigen::Vector3d(xy.x(), xy.y(), side.z() > 0.0 ? z : -z).normalized();
  } else {
    prior.u_array = u_fit.normalized();
  }
  return prior;
}

// Marks every entry within `reach` places of a marked one (itself included): the pings whose
// evidence a chain's window around an unresolved ping can sum, with a window to spare at the
// chain's ends.
std::vector<bool> within_reach_of_any(const std::vector<bool>& marked, std::size_t reach) {
  std::vector<bool> out(marked.size(), false);
  std::size_t last_marked = marked.size();  // none yet
  for (std::size_t j = 0; j < marked.size(); ++j) {
    if (marked[j]) last_marked = j;
    if (last_marked != marked.size() && j - last_marked <= reach) out[j] = true;
  }
  last_marked = marked.size();
  for (std::size_t j = marked.size(); j-- > 0;) {
    if (marked[j]) last_marked = j;
    if (last_marked != marked.size() && last_marked - j <= reach) out[j] = true;
  }
  return out;
}

}  // namespace

PingProcessor::FixEvidence::FixEvidence(array::ElementObservations observations, const array::DirectionSolution& single,
                                        PeakShape peak_shape)
    : obs(std::move(observations)),
      coarse_cosines_xy(single.coarse_cosines_xy),
      coarse_covariance_xy(single.coarse_covariance.topLeftCorner<2, 2>()),
      coarse_u_array(single.coarse_u_array),
      fine_covariance(single.fine_covariance),
      wrong_cycle_probability(single.wrong_cycle_probability),
      single_ping_resolved(single.single_ping_resolved),
      shape(peak_shape) {}

// What each fix is decided from: its evidence and the chains' decision (only whether the
// chains decided and resolved, and their candidate's direction: this is one record per fix).
struct PingProcessor::FixAid {
  const FixEvidence* evidence = nullptr;
  bool chained = false;         // the chains decided it (from at least kChainMinPings pings)
  bool chain_resolved = false;  // and resolved it, on the candidate at best_u_fit
  Eigen::Vector3d best_u_fit = Eigen::Vector3d::Zero();
};

// A fix's pose (with navigation; empty without, or where the navigation does not cover
// t_rx), its track's frames, and a known position's prior.
struct PingProcessor::FixContext {
  bool posed = true;  // false: navigation given but no pose at t_rx
  std::optional<positioning::VesselPose> pose;
  std::optional<array::DirectionPrior> prior;

  // The track's frame at this fix: G with a pose, U without.
  [[nodiscard]] FixFrames frames(const positioning::Installation& installation,
                                 const Eigen::Matrix3d& C_array_from_vessel) const {
    FixFrames f{pose, installation};
    if (pose) f.C_array_from_track = C_array_from_vessel * positioning::C_local_from_vessel(pose->attitude).transpose();
    return f;
  }
};

PingProcessor::FixContext PingProcessor::fix_context(const positioning::Fix& f,
                                                     const positioning::Navigation* navigation,
                                                     const CycleAidSettings& s) const {
  const auto& proc = config_.processing;
  FixContext c;
  if (navigation != nullptr) {
    c.pose = navigation->pose_at(*f.t_rx_s, proc.max_nav_gap_s);
    c.posed = c.pose.has_value();
  }
  if (s.use_position && c.pose) {
    const std::size_t k = *config_.transponder_index(f.transponder);
    c.prior = known_position_prior(config_.transponders[k], f, c.frames(config_.installation, s.C_array_from_vessel), s,
                                   s.transponder_sigma_m[k], proc.max_nav_gap_s);
  }
  return c;
}

void PingProcessor::aid_cycles(const positioning::Navigation* navigation, std::size_t threads) {
  const auto& proc = config_.processing;
  std::sort(evidence_.begin(), evidence_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const TrackFilterSettings track_settings{proc.tracker.accel_sigma_mps2, proc.tracker.max_gap_s,
                                           proc.tracker.speed_sigma_mps,
                                           navigation != nullptr ? 0.0 : kArrayFrameRotationAccel_radps2};
  const CycleAidSettings s(config_, geometry_);
  const std::size_t n_tr = config_.transponders.size();
  std::vector<std::vector<std::size_t>> fixes_of(n_tr);
  for (std::size_t i = 0; i < fixes_.size(); ++i) {
    if (fixes_[i].t_rx_s) fixes_of[*config_.transponder_index(fixes_[i].transponder)].push_back(i);
  }
  std::vector<FixAid> aids(fixes_.size());
  // A transponder's chains and track read and write only its own fixes and aids (the
  // evidence, settings and navigation are read-only here), so the transponders may be
  // decided on separate threads with results identical to one.
  const auto decide_transponder = [&](std::size_t k) {
    TrackFilter track(track_settings);
    decide_chains(k, collect_aids(fixes_of[k], navigation, s, aids), s, aids);
    for (const std::size_t i : fixes_of[k]) aid_fix(fixes_[i], aids[i], track, s, navigation);
  };
  const std::size_t n_threads = std::min(std::max<std::size_t>(threads, 1), n_tr);
  if (n_threads <= 1) {
    for (std::size_t k = 0; k < n_tr; ++k) decide_transponder(k);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> failures(n_threads);
  const auto take_transponders = [&](std::size_t t) {
    try {
      for (std::size_t k = next++; k < n_tr; k = next++) decide_transponder(k);
    } catch (...) {
      failures[t] = std::current_exception();
    }
  };
  std::vector<std::thread> workers;
  try {
    for (std::size_t t = 1; t < n_threads; ++t) workers.emplace_back(take_transponders, t);
  } catch (...) {
    // A thread that cannot start: the started ones finish what they took, then the error.
    next = n_tr;
    for (auto& w : workers) w.join();
    throw;
  }
  take_transponders(0);
  for (auto& w : workers) w.join();
  for (const auto& e : failures) {
    if (e) std::rethrow_exception(e);
  }
}

std::vector<std::size_t> PingProcessor::collect_aids(const std::vector<std::size_t>& fixes,
                                                     const positioning::Navigation* navigation,
                                                     const CycleAidSettings& s, std::vector<FixAid>& aids) const {
  const std::size_t n_tr = config_.transponders.size();
  std::vector<std::size_t> chain_fixes;
  for (const std::size_t i : fixes) {
    const auto& f = fixes_[i];
    FixAid& a = aids[i];
    const std::size_t k = *config_.transponder_index(f.transponder);
    const std::int64_t key =
        static_cast<std::int64_t>(f.ping) * static_cast<std::int64_t>(n_tr) + static_cast<std::int64_t>(k);
    const FixContext context = fix_context(f, navigation, s);
    // A fix without a pose is left to the placement (no_navigation).
    if (!context.posed) continue;
    const auto it = std::lower_bound(evidence_.begin(), evidence_.end(), key,
                                     [](const auto& entry, std::int64_t v) { return entry.first < v; });
    if (it == evidence_.end() || it->first != key || !aidable(f.status)) continue;
    a.evidence = &it->second;
    if (!context.prior && s.use_chain) chain_fixes.push_back(i);
  }
  return chain_fixes;
}

void PingProcessor::decide_chains(std::size_t transponder, const std::vector<std::size_t>& chain_fixes,
                                  const CycleAidSettings& s, std::vector<FixAid>& aids) const {
  // Only pings within a window's length of a ping that did not resolve alone are listed:
  // elsewhere every ping decides by itself, and listing every alias of every ping would
  // cost more than the whole matched filter on a clean recording.
  std::vector<bool> unresolved(chain_fixes.size());
  for (std::size_t j = 0; j < unresolved.size(); ++j) {
    // Resolved alone: ok in the first pass and within the aided decision's wrong-cycle limit.
    const std::size_t i = chain_fixes[j];
    unresolved[j] = fixes_[i].status != positioning::FixStatus::ok ||
                    !(aids[i].evidence->wrong_cycle_probability < s.max_wrong_cycle_probability);
  }
  const auto needed = within_reach_of_any(unresolved, s.chain.window_pings);
  std::vector<std::size_t> listed;
  std::vector<ChainPing> pings;
  for (std::size_t j = 0; j < chain_fixes.size(); ++j) {
    if (!needed[j]) continue;
    const std::size_t i = chain_fixes[j];
    const FixEvidence& ev = *aids[i].evidence;
    listed.push_back(i);
    pings.push_back(ChainPing{fixes_[i].t_tx_s, ev.coarse_cosines_xy, ev.coarse_covariance_xy});
  }
  // Listed a little beyond the admissible region, so that an alias is followed there before
  // it may become the direction (cycle_chain.hpp).
  const auto decisions = decide_chain_runs(
      s.chain, pings,
      [&](std::size_t j) {
        return aided_resolvers_[transponder].candidates(aids[listed[j]].evidence->obs, 2.0 * s.chain.gate);
      },
      s.gate_direction);
  for (std::size_t j = 0; j < listed.size(); ++j) {
    if (const auto& d = decisions[j].chain) {
      FixAid& a = aids[listed[j]];
      a.chained = true;
      a.chain_resolved = d->resolved && d->best.has_value();
      a.best_u_fit = d->best_u_fit;
    }
  }
}

void PingProcessor::aid_fix(positioning::Fix& f, const FixAid& a, TrackFilter& track, const CycleAidSettings& s,
                            const positioning::Navigation* navigation) const {
  const std::size_t k = *config_.transponder_index(f.transponder);
  // Before this fix is decided again: the same pose and prior as collect_aids found.
  const FixContext context = fix_context(f, navigation, s);
  if (!context.posed) return;
  const FixFrames frames = context.frames(config_.installation, s.C_array_from_vessel);
  if (a.evidence != nullptr) {
    const FixEvidence& ev = *a.evidence;
    Eigen::Matrix3d fine_covariance;
    bool resolved_without_track = true;
    if (a.chained) {
      // The chains' choice held by a pinned prior: the solve completes that candidate, and
      // its innovation test refuses it should the solve find another within reach.
      std::optional<array::DirectionPrior> pinned;
      if (a.chain_resolved) {
        pinned = pinned_prior(a.best_u_fit, geometry_.is_planar(), ev.coarse_u_array);
      }
      // Where the chains resolve nothing (too little evidence, or a window failing the fit
      // test, as a high-SNR ping's unmodelled few-sigma biases do) the ping's own posterior
      // probability decides, as without any aid.
      fine_covariance =
          decide_cycles(f, k, ev, pinned ? &*pinned : nullptr, false, s.gate_direction).fine_covariance;
    } else if (!context.prior && f.status == positioning::FixStatus::ok &&
               ev.wrong_cycle_probability < s.max_wrong_cycle_probability) {
      // Resolved alone within the aided limit and nothing to add: deciding again would
      // repeat the first pass's solve and fix (the aided resolver differs only in that
      // limit). The track takes the first solve's covariance, before the near-field step.
      fine_covariance = ev.fine_covariance;
    } else {
      fine_covariance =
          decide_cycles(f, k, ev, context.prior ? &*context.prior : nullptr, context.prior.has_value(), s.gate_direction)
              .fine_covariance;
      resolved_without_track = !context.prior || ev.single_ping_resolved;
    }
    const double range_sigma_m =
        0.5 * s.c_mps * ev.obs.arrival_sigma_s / std::sqrt(static_cast<double>(ev.obs.arrival_s.size()));
    if (feed_track(track, f, fine_covariance, range_sigma_m, resolved_without_track, frames, s) == TrackFeed::refused) {
      f.status = positioning::FixStatus::ambiguous;
      clear_direction(f);
    }
  }
  if (const auto estimate = track.predict(*f.t_rx_s)) {
    f.filtered_m = estimate->position_m;
    f.filtered_sigma_m = estimate->covariance_m2.diagonal().cwiseMax(0.0).cwiseSqrt();
  }
}

array::DirectionSolution PingProcessor::decide_cycles(positioning::Fix& f, std::size_t transponder,
                                                      const FixEvidence& ev, const array::DirectionPrior* prior,
                                                      bool position_prior, double gate_direction) const {
  const auto& resolver = aided_resolvers_[transponder];
  const bool low = f.status == positioning::FixStatus::low_snr;
  PlaneWaveDirection d;
  d.solution = resolver.solve(ev.obs, prior);
  // The innovation test refuses a prior the phases contradict: a wrong survey leaves the fix
  // ambiguous, whichever cycle would win.
  const bool innovation_ok = prior == nullptr || d.solution.prior_chi2 <= gate_direction;
  d.arrival_s = ev.obs.arrival_s;
  d.curvature_phase_rad.assign(d.arrival_s.size(), 0.0);
  clear_direction(f);
  set_range(f, transponder, centre_arrival_s(d.arrival_s, d.solution.coarse_u_array));
  // Below min_snr_db only a prior may resolve.
  const bool resolved = d.solution.status == array::CycleStatus::resolved && (!low || prior != nullptr);
  if (resolved && innovation_ok) {
    complete_fix(f, resolver, prior, transponder, ev.obs, d, ev.shape, position_prior);
    if (f.status == positioning::FixStatus::ok) f.tracked = prior != nullptr && !ev.single_ping_resolved;
  } else {
    f.status = low ? positioning::FixStatus::low_snr : positioning::FixStatus::ambiguous;
  }
  return d.solution;
}

}  // namespace usbl::frontend
