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
  // Innovation gates: the direction prior's chi-square has 2 degrees of freedom (its tail is
  // exp(-x/2)), the position against the track 3.
  const double gate_direction = -2.0 * std::log(proc.tracker.gate_probability);
  const double gate_position = chi2_3_quantile(proc.tracker.gate_probability);
  const double installation_sigma_rad = core::deg_to_rad(proc.cycle_prior.installation_sigma_deg);
  const double attitude_sigma_rad = core::deg_to_rad(proc.cycle_prior.attitude_sigma_deg);
  const double nav_sigma_m = proc.cycle_prior.navigation_sigma_m;
  const double c_mps = config_.sound_speed_mps;
  const bool use_position = proc.cycle_aid == io::CycleAid::automatic || proc.cycle_aid == io::CycleAid::prior;
  // A track in U (no navigation) lost in a turn of the vessel can be picked up again on a
  // cycle alias and then follows it consistently (docs/front-end.md: 13.5 % wrong cycles at
  // 16 dB), so `auto` takes the track's prior only in G; `tracker` asks for it in U too.
  const bool use_tracker =
      proc.cycle_aid == io::CycleAid::tracker || (proc.cycle_aid == io::CycleAid::automatic && navigation != nullptr);
  // A known position's sigma: the configured one, or a reference track's largest logged sigma.
  std::vector<double> transponder_sigma_m(n_tr, proc.cycle_prior.transponder_sigma_m);
  for (std::size_t k = 0; k < n_tr; ++k) {
    if (const auto& track = config_.transponders[k].track) {
      for (const auto& s : track->sigma_m) transponder_sigma_m[k] = std::max(transponder_sigma_m[k], s.maxCoeff());
    }
  }
  const Eigen::Matrix3d C_array_from_vessel = positioning::C_array_from_vessel(config_.installation);

  for (auto& f : fixes_) {
    const std::size_t k = *config_.transponder_index(f.transponder);
    const std::int64_t key =
        static_cast<std::int64_t>(f.ping) * static_cast<std::int64_t>(n_tr) + static_cast<std::int64_t>(k);
    if (!f.t_rx_s) continue;
    std::optional<positioning::VesselPose> pose;
    if (navigation != nullptr) pose = navigation->pose_at(*f.t_rx_s, proc.max_nav_gap_s);
    // The track's frame is G with navigation (U without); a fix without a pose is left to
    // the placement (no_navigation).
    if (navigation != nullptr && !pose) continue;
    Eigen::Matrix3d C_array_from_track = Eigen::Matrix3d::Identity();
    if (pose) C_array_from_track = C_array_from_vessel * positioning::C_local_from_vessel(pose->attitude).transpose();
    const auto to_array = [&](const Eigen::Vector3d& p_track_m) -> Eigen::Vector3d {
      return pose ? positioning::p_array_from_local(*pose, config_.installation, p_track_m) : p_track_m;
    };
    const auto to_track = [&](const Eigen::Vector3d& p_array_m) -> Eigen::Vector3d {
      return pose ? positioning::p_local_from_array(*pose, config_.installation, p_array_m) : p_array_m;
    };

    const auto it = std::lower_bound(evidence_.begin(), evidence_.end(), key,
                                     [](const auto& entry, std::int64_t v) { return entry.first < v; });
    const bool has_evidence = it != evidence_.end() && it->first == key && aidable(f.status);
    if (has_evidence) {
      const FixEvidence& ev = it->second;
      // The prior: the known position through the navigation, else the track's prediction.
      std::optional<array::DirectionPrior> prior;
      bool prior_from_track = false;
      const auto& tr = config_.transponders[k];
      if (use_position && pose) {
        std::optional<Eigen::Vector3d> p_known;
        const double range_guess_m = f.slant_range_m.value_or(0.0);
        if (tr.position_local_m) {
          p_known = *tr.position_local_m;
        } else if (tr.track) {
          // Where the reference was when it replied (one one-way time before t_rx).
          if (const auto at = tr.track->path.pose_at(*f.t_rx_s - range_guess_m / c_mps, proc.max_nav_gap_s)) {
            p_known = at->origin_local_m + positioning::C_local_from_vessel(at->attitude) * tr.track_offset_m;
          }
        }
        if (p_known) {
          const double s2 = transponder_sigma_m[k] * transponder_sigma_m[k] + nav_sigma_m * nav_sigma_m;
          const Eigen::Vector3d p_a = to_array(*p_known);
          if (p_a.norm() > 0.0) {
            prior = direction_prior(p_a, s2 * Eigen::Matrix3d::Identity(),
                                    std::hypot(installation_sigma_rad, attitude_sigma_rad));
          }
        }
      }
      if (!prior && use_tracker) {
        if (const auto predicted = tracks[k].predict(*f.t_rx_s)) {
          // The track was formed through the same installation, so its angles cancel; the
          // attitude's noise does not.
          const Eigen::Vector3d p_a = to_array(predicted->position_m);
          const Eigen::Matrix3d cov_a = C_array_from_track * predicted->covariance_m2 * C_array_from_track.transpose();
          if (p_a.norm() > 0.0) {
            prior = direction_prior(p_a, cov_a, pose ? attitude_sigma_rad : 0.0);
            prior_from_track = true;
          }
        }
      }

      const bool low = f.status == positioning::FixStatus::low_snr;
      const array::DirectionPrior* prior_ptr = prior ? &*prior : nullptr;
      PlaneWaveDirection d;
      d.solution = aided_resolvers_[k].solve(ev.obs, prior_ptr);
      // The innovation test refuses a prior the phases contradict. A wrong survey leaves the
      // fix ambiguous; a track that a ping resolving on its own contradicts is lost (the
      // ping's own cycles stand, and the track restarts from it below).
      bool innovation_ok = prior_ptr == nullptr || d.solution.prior_chi2 <= gate_direction;
      if (!innovation_ok && prior_from_track && !low &&
          ev.single.wrong_cycle_probability < proc.max_wrong_cycle_probability) {
        prior_ptr = nullptr;
        d.solution = aided_resolvers_[k].solve(ev.obs, nullptr);
        innovation_ok = true;
      }
      d.arrival_s = ev.obs.arrival_s;
      d.curvature_phase_rad.assign(d.arrival_s.size(), 0.0);
      clear_direction(f);
      set_range(f, k, centre_arrival_s(d.arrival_s, d.solution.coarse_u_array));
      // Below min_snr_db only a prior may resolve.
      const bool resolved = d.solution.status == array::CycleStatus::resolved && (!low || prior_ptr != nullptr);
      if (resolved && innovation_ok) {
        complete_fix(f, aided_resolvers_[k], prior_ptr, k, ev.obs, d, ev.compressed);
        if (f.status == positioning::FixStatus::ok) f.tracked = prior_ptr != nullptr && !ev.single.single_ping_resolved;
      } else {
        f.status = low ? positioning::FixStatus::low_snr : positioning::FixStatus::ambiguous;
      }

      // Feed the track: the fix's position when ok, else (while a track that gives priors
      // has no fine fix) the envelope direction, which carries no cycle; only through the gate.
      const double range_m = f.slant_range_m.value_or(0.0);
      const double range_sigma_m =
          0.5 * c_mps * ev.obs.arrival_sigma_s / std::sqrt(static_cast<double>(ev.obs.arrival_s.size()));
      std::optional<Eigen::Vector3d> z_array;
      Eigen::Matrix3d r_array = Eigen::Matrix3d::Zero();
      bool fine = false;
      if (f.status == positioning::FixStatus::ok && f.p_array_m) {
        const Eigen::Vector3d u = f.p_array_m->normalized();
        z_array = *f.p_array_m;
        r_array = range_m * range_m * d.solution.fine_covariance + range_sigma_m * range_sigma_m * u * u.transpose();
        fine = true;
      } else if (use_tracker && !track_has_fine[k] && range_m > 0.0) {
        const Eigen::Vector3d u = d.solution.coarse_u_array;
        z_array = range_m * u;
        r_array = range_m * range_m * d.solution.coarse_covariance + range_sigma_m * range_sigma_m * u * u.transpose();
      }
      if (z_array) {
        Eigen::Vector3d z = to_track(*z_array);
        Eigen::Matrix3d r = C_array_from_track.transpose() * r_array * C_array_from_track;
        if (pose) {
          const Eigen::Vector3d u_g = (C_array_from_track.transpose() * z_array->normalized()).normalized();
          r += attitude_sigma_rad * attitude_sigma_rad * range_m * range_m *
                   (Eigen::Matrix3d::Identity() - u_g * u_g.transpose()) +
               nav_sigma_m * nav_sigma_m * Eigen::Matrix3d::Identity();
        }
        const auto chi2 = tracks[k].innovation_chi2(*f.t_rx_s, z, r);
        if (!chi2 || *chi2 <= gate_position) {
          tracks[k].update(*f.t_rx_s, z, r);
          if (fine) track_has_fine[k] = true;
          if (!chi2) track_has_fine[k] = fine;  // a new track starts from this fix alone
        } else if (fine && ev.single.single_ping_resolved) {
          // The ping resolved on its own and disagrees with the track: the track is lost
          // (a manoeuvre beyond its process noise); it restarts from this fix.
          tracks[k].reset();
          tracks[k].update(*f.t_rx_s, z, r);
          track_has_fine[k] = true;
        } else if (fine) {
          // Its cycles needed a prior it now contradicts in range: not a fix to trust.
          f.status = positioning::FixStatus::ambiguous;
          clear_direction(f);
        }
      }
    }
    if (const auto estimate = tracks[k].predict(*f.t_rx_s)) {
      f.filtered_m = estimate->position_m;
      f.filtered_sigma_m = estimate->covariance_m2.diagonal().cwiseMax(0.0).cwiseSqrt();
    }
  }
}

}  // namespace usbl::frontend
