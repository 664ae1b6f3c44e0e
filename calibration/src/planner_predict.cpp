#include <usbl/calibration/planner.hpp>
#include <usbl/core/units.hpp>
#include <usbl/ocean/sound_profile.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace usbl::calibration {

using core::rad_to_deg;

namespace {

// Where the acoustic centre is in G for an observation.
Eigen::Vector3d centre_local_m(const Observation& o, const positioning::Installation& installation) {
  return o.origin_local_m + o.C_local_from_vessel * installation.lever_arm_vessel_m;
}

struct Bending {
  bool reachable = false;
  double bending_rad = 0.0;
  double noise_rad = 0.0;
};

// Eigenray arrival angle against the straight line's, and one fix's direction noise there: the
// radial direction cosine of a level array is sin(theta) from the vertical, so its noise
// sigma(cos) is sigma(cos) / cos(theta) in angle.
Bending bending_at(const ocean::SoundSpeedProfile& profile, double centre_depth_m, double depth_difference_m,
                   double horizontal_m, double direction_cosine_sigma) {
  Bending b;
  const auto ray = ocean::solve_eigenray(profile, centre_depth_m, centre_depth_m + depth_difference_m, horizontal_m);
  if (!ray) return b;
  b.reachable = true;
  const double straight_rad = std::atan2(horizontal_m, depth_difference_m);
  b.bending_rad = ray->launch_angle_rad - straight_rad;
  b.noise_rad = direction_cosine_sigma / std::max(std::cos(straight_rad), 1e-3);
  return b;
}

// Farthest horizontal distance in [near, far] at which the ray reaches and bends within the
// noise (bisection: the bending grows with the distance).
std::optional<double> within_noise_m(const ocean::SoundSpeedProfile& profile, double centre_depth_m, double dz_m,
                                     double near_m, double far_m, double sigma) {
  const auto fits = [&](double h) {
    const Bending b = bending_at(profile, centre_depth_m, dz_m, h, sigma);
    return b.reachable && std::abs(b.bending_rad) <= b.noise_rad;
  };
  if (!fits(near_m)) return std::nullopt;
  if (fits(far_m)) return far_m;
  for (int i = 0; i < 40 && far_m - near_m > 0.5; ++i) {
    const double mid = 0.5 * (near_m + far_m);
    (fits(mid) ? near_m : far_m) = mid;
  }
  return near_m;
}

// For each transponder its farthest fix; the one whose bending is largest against the noise.
std::optional<RefractionCheck> refraction_check(const io::SystemConfig& config, const ObservationSet& set,
                                                double direction_cosine_sigma) {
  if (!config.sound_velocity || !config.sound_velocity->profile) return std::nullopt;
  const auto& profile = *config.sound_velocity->profile;
  std::optional<RefractionCheck> worst;
  double worst_ratio = -1.0;
  for (std::size_t t = 0; t < set.transponder_ids.size(); ++t) {
    const Observation* far = nullptr;
    double far_m = -1.0, near_m = 1e300;
    for (const auto& o : set.observations) {
      if (o.transponder_index != t) continue;
      const double h = (*set.transponder_positions_local_m[t] - centre_local_m(o, set.installation)).head<2>().norm();
      near_m = std::min(near_m, h);
      if (h > far_m) far_m = h, far = &o;
    }
    if (far == nullptr) continue;
    const Eigen::Vector3d centre = centre_local_m(*far, set.installation);
    const double centre_depth_m = ocean::acoustic_centre_depth_m(*config.sound_velocity, centre);
    RefractionCheck check;
    check.transponder = set.transponder_ids[t];
    check.horizontal_m = far_m;
    check.depth_difference_m = centre.z() - set.transponder_positions_local_m[t]->z();
    if (!(check.depth_difference_m > 0.0)) continue;
    const Bending b = bending_at(profile, centre_depth_m, check.depth_difference_m, far_m, direction_cosine_sigma);
    check.reachable = b.reachable;
    check.bending_rad = b.bending_rad;
    check.direction_noise_rad = b.noise_rad;
    const double ratio = b.reachable ? std::abs(b.bending_rad) / b.noise_rad : 1e300;
    if (ratio > 1.0) {
      check.max_horizontal_within_noise_m =
          within_noise_m(profile, centre_depth_m, check.depth_difference_m, near_m, far_m, direction_cosine_sigma);
    }
    if (ratio > worst_ratio) worst_ratio = ratio, worst = check;
  }
  return worst;
}

std::string refraction_warning(const RefractionCheck& r) {
  std::ostringstream w;
  w << std::setprecision(3);
  const std::string keep = r.max_horizontal_within_noise_m
                               ? "keep within " + std::to_string(static_cast<int>(*r.max_horizontal_within_noise_m)) +
                                     " m horizontal of " + r.transponder
                               : "even the nearest fixes exceed it; sail closer or in deeper water";
  if (!r.reachable) {
    w << "water too shallow for this pattern: no downward ray reaches " << r.transponder << " (" << r.depth_difference_m
      << " m below the array) at " << r.horizontal_m << " m horizontal, the ray turns up first; " << keep;
  } else if (std::abs(r.bending_rad) > r.direction_noise_rad) {
    w << "lines too long for the profile: at the farthest fix (" << r.transponder << ", " << r.horizontal_m
      << " m horizontal, " << r.depth_difference_m << " m below) the ray bends " << r.bending_rad * 1e3
      << " mrad from the straight line, " << std::abs(r.bending_rad) / r.direction_noise_rad
      << " x one fix's direction noise; an error in the profile biases the angles there; " << keep;
  }
  return w.str();
}

// Correlations, condition and the weakest combination from the estimator's covariance.
void describe_covariance(const LeastSquaresResult& lsq, PatternPrediction& out) {
  out.parameter_names = lsq.parameter_names;
  out.covariance = lsq.covariance;
  out.angle_sigmas = lsq.angle_sigmas;
  const Eigen::VectorXd sigma = lsq.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  const Eigen::VectorXd inv = sigma.cwiseInverse();
  const Eigen::MatrixXd correlation = inv.asDiagonal() * lsq.covariance * inv.asDiagonal();
  out.angle_correlation = correlation.topLeftCorner<3, 3>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(correlation);
  const Eigen::VectorXd values = eig.eigenvalues();
  out.condition_number = values(values.size() - 1) / std::max(values(0), 1e-300);
  const Eigen::VectorXd v = eig.eigenvectors().col(values.size() - 1);
  std::ostringstream words;
  words << std::fixed << std::setprecision(2);
  for (Eigen::Index a = 0; a < v.size(); ++a) {
    if (std::abs(v(a)) < 0.3) continue;
    const double c = v(a) * (v(0) < 0.0 ? -1.0 : 1.0);
    words << (words.tellp() == 0 ? (c < 0.0 ? "-" : "") : (c < 0.0 ? " - " : " + ")) << std::abs(c) << " "
          << lsq.parameter_names[static_cast<std::size_t>(a)];
  }
  out.weakest_combination = words.str();
}

void warn_near_plane(const io::PlanFile& plan, PatternPrediction& out) {
  const std::size_t lost = out.fixes_above_plane + out.fixes_near_plane;
  if (out.fixes_total == 0 || 10 * lost < out.fixes_total) return;
  std::ostringstream w;
  w << lost << " of " << out.fixes_total << " fixes (" << 100 * lost / out.fixes_total << " %) lie within "
    << std::setprecision(2) << rad_to_deg(std::asin(std::min(1.0, std::sqrt(6.0 * plan.direction_cosine_sigma))))
    << " deg of the array plane or above it and are lost: the water is too shallow for lines this long";
  out.warnings.push_back(w.str());
}

}  // namespace

SurveyPlanner::SurveyPlanner(io::SystemConfig config, io::PlanFile plan)
    : config_(std::move(config)), plan_(std::move(plan)) {
  if (plan_.patterns.empty()) throw std::invalid_argument(plan_.source + ": the plan has no patterns");
  (void)LeastSquaresEstimator(planner_estimator_config(plan_));  // checks the noise
  for (const auto& pattern : plan_.patterns) (void)pattern_observations(config_, plan_, pattern, PatternTrack{});
}

PatternPrediction SurveyPlanner::predict(const io::PlanPattern& pattern) const {
  PatternPrediction out;
  out.name = pattern.name;
  out.type = pattern.type;
  const PatternTrack track = pattern_track(pattern, plan_);
  PatternFixCounts counts;
  const ObservationSet set = pattern_observations(config_, plan_, pattern, track, nullptr, &counts);
  out.pings = track.pings.size();
  out.fixes_total = counts.fixes_total;
  out.fixes_above_plane = counts.fixes_above_plane;
  out.duration_s = track.pings.back().time_s - track.pings.front().time_s;
  out.length_m = track.length_m;
  for (const auto& o : set.observations) {
    const Eigen::Vector3d d =
        *set.transponder_positions_local_m[o.transponder_index] - centre_local_m(o, set.installation);
    out.max_horizontal_m = std::max(out.max_horizontal_m, d.head<2>().norm());
  }
  LeastSquaresConfig lsq_config = planner_estimator_config(plan_);
  lsq_config.initial_angles = config_.installation.angles;  // the truth of the noise-free fixes
  // Noise-free fixes have zero residuals: estimating the noise from them would shrink it to the
  // estimator's floor, while the prediction is for the noise the plan states.
  lsq_config.variance_components.enabled = false;
  const LeastSquaresResult lsq = LeastSquaresEstimator(lsq_config).estimate(set);
  out.status = lsq.status;
  out.message = lsq.message;
  out.fixes_near_plane = lsq.fixes_near_horizon;
  out.fixes_used = lsq.fixes_used;
  if (lsq.status == CalibrationStatus::ok && lsq.covariance.size() > 0) {
    describe_covariance(lsq, out);
  } else {
    out.fixes_used = 0;
    if (out.message.empty()) out.message = std::string(to_string(lsq.status));
  }
  warn_near_plane(plan_, out);
  out.refraction = refraction_check(config_, set, plan_.direction_cosine_sigma);
  if (out.refraction) {
    const std::string w = refraction_warning(*out.refraction);
    if (!w.empty()) out.warnings.push_back(w);
  }
  return out;
}

SurveyPlan SurveyPlanner::process() const {
  SurveyPlan plan;
  if (!config_.sound_velocity) {
    plan.notes.push_back("no sound_velocity profile in the configuration: refraction not checked (straight rays)");
  }
  double best = 0.0;
  for (const auto& pattern : plan_.patterns) {
    plan.patterns.push_back(predict(pattern));
    const auto& p = plan.patterns.back();
    if (p.status != CalibrationStatus::ok) continue;
    const double worst = std::max({p.angle_sigmas.heading_rad, p.angle_sigmas.pitch_rad, p.angle_sigmas.roll_rad});
    if (!plan.best || worst < best) {
      plan.best = plan.patterns.size() - 1;
      best = worst;
    }
  }
  return plan;
}

}  // namespace usbl::calibration
