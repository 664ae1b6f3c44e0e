#include <usbl/calibration/wahba.hpp>

#include <usbl/calibration/least_squares.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace usbl::calibration {

namespace {

// Median of a 2-D Rayleigh distribution in units of its sigma: sqrt(2 ln 2).
constexpr double kRayleighMedian = 1.1774100225154747;

struct ClosedForm {
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();
  std::size_t used = 0;
};

Eigen::Vector3d unit_or_zero(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 0.0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}

// B = sum u v^T (observed u, predicted v) over the kept fixes, so that the optimum C
// maximises trace(C^T B).
ClosedForm solve(const ObservationSet& set, const std::vector<bool>& keep) {
  ClosedForm out;
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < set.observations.size(); ++i) {
    if (!keep[i]) continue;
    const auto& o = set.observations[i];
    B += unit_or_zero(o.p_array_m) * unit_or_zero(o.p_vessel_m).transpose();
    ++out.used;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d(1.0, 1.0, svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0 ? -1.0 : 1.0);
  out.C = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
  out.singular_values = svd.singularValues();
  return out;
}

// The fixes the closed form may use: a prediction and two non-zero vectors.
std::vector<bool> usable_fixes(const ObservationSet& set) {
  std::vector<bool> usable(set.observations.size(), false);
  for (std::size_t i = 0; i < set.observations.size(); ++i) {
    const auto& o = set.observations[i];
    usable[i] = o.has_prediction && o.p_array_m.norm() > 0.0 && o.p_vessel_m.norm() > 0.0;
  }
  return usable;
}

// The usable fixes within `threshold` robust sigmas of C; the scale is the residuals' median
// over the usable fixes (a breakdown point of one half), so outliers cannot inflate it.
std::vector<bool> inliers_of(const ObservationSet& set, const std::vector<bool>& usable, const Eigen::Matrix3d& C,
                             double threshold) {
  std::vector<double> residual(set.observations.size(), 0.0);
  std::vector<double> pool;
  for (std::size_t i = 0; i < set.observations.size(); ++i) {
    if (!usable[i]) continue;
    const auto& o = set.observations[i];
    residual[i] = (unit_or_zero(o.p_array_m) - C * unit_or_zero(o.p_vessel_m)).norm();
    pool.push_back(residual[i]);
  }
  std::vector<bool> keep = usable;
  if (pool.empty()) return keep;
  const auto mid = pool.begin() + static_cast<std::ptrdiff_t>(pool.size() / 2);
  std::nth_element(pool.begin(), mid, pool.end());
  const double scale = *mid / kRayleighMedian;
  if (!(scale > 0.0)) return keep;  // noise-free directions: nothing to tell outliers by
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (keep[i] && residual[i] > threshold * scale) keep[i] = false;
  }
  return keep;
}

}  // namespace

WahbaEstimator::WahbaEstimator(WahbaConfig config) : config_(config) {
  // assess_geometry() checks the options; run it once on nothing so a bad setting fails here.
  (void)assess_geometry(ObservationSet{}, config_.geometry);
  if (!(config_.rejection_threshold >= 0.0) || !std::isfinite(config_.rejection_threshold)) {
    throw std::invalid_argument("WahbaConfig.rejection_threshold must be finite and >= 0, got " +
                                std::to_string(config_.rejection_threshold));
  }
  if (config_.max_rejection_rounds < 0) {
    throw std::invalid_argument("WahbaConfig.max_rejection_rounds must be >= 0, got " +
                                std::to_string(config_.max_rejection_rounds));
  }
}

std::string_view to_string(WahbaRejection rejection) {
  switch (rejection) {
    case WahbaRejection::none:
      return "none";
    case WahbaRejection::own_loop:
      return "own_loop";
    case WahbaRejection::least_squares_inliers:
      return "least_squares_inliers";
  }
  return "unknown";
}

namespace {

// The status and message of the checks every solve starts with; ok when the closed form may run.
bool check_inputs(const ObservationSet& set, const WahbaConfig& config, WahbaResult& result) {
  if (set.predicted_count() == 0) {
    result.status = CalibrationStatus::no_surveyed_transponder;
    result.message = "the closed form needs a surveyed transponder position (position_enu_m) and no fix has one";
    return false;
  }
  GeometryCheckOptions geometry = config.geometry;
  geometry.use_predictions = true;
  const auto assessment = assess_geometry(set, geometry);
  if (assessment.status != CalibrationStatus::ok) {
    result.status = assessment.status;
    result.message = assessment.message;
    return false;
  }
  return true;
}

void fill(const ObservationSet& set, const std::vector<bool>& usable, const std::vector<bool>& keep,
          const ClosedForm& closed, WahbaResult& result) {
  result.C_array_from_vessel = closed.C;
  result.singular_values = closed.singular_values;
  result.fixes_used = closed.used;
  result.fixes_rejected = static_cast<std::size_t>(std::count(usable.begin(), usable.end(), true)) - closed.used;
  result.inlier = keep;
  // The misalignment on top of the nominal mounting: C = C_nominal C_misalignment.
  const Eigen::Matrix3d C_misalignment =
      positioning::C_array_from_vessel_nominal(set.installation.mounting).transpose() * closed.C;
  result.angles = positioning::installation_angles_from_matrix(C_misalignment);
}

}  // namespace

WahbaResult WahbaEstimator::estimate(const ObservationSet& set) const {
  WahbaResult result;
  if (!check_inputs(set, config_, result)) return result;
  const std::vector<bool> usable = usable_fixes(set);
  std::vector<bool> keep = usable;
  ClosedForm closed = solve(set, keep);
  if (config_.rejection_threshold > 0.0) {
    result.rejection = WahbaRejection::own_loop;
    for (int round = 0; round < config_.max_rejection_rounds; ++round) {
      std::vector<bool> next = inliers_of(set, usable, closed.C, config_.rejection_threshold);
      const auto kept = static_cast<std::size_t>(std::count(next.begin(), next.end(), true));
      if (next == keep || kept < config_.geometry.min_fixes) break;
      keep = std::move(next);
      closed = solve(set, keep);
      result.rejection_rounds = round + 1;
    }
  }
  fill(set, usable, keep, closed, result);
  return result;
}

WahbaResult WahbaEstimator::estimate(const ObservationSet& set, const std::vector<bool>& keep) const {
  if (keep.size() != set.observations.size()) {
    throw std::invalid_argument("WahbaEstimator::estimate: keep has " + std::to_string(keep.size()) + " flags for " +
                                std::to_string(set.observations.size()) + " observations");
  }
  WahbaResult result;
  result.rejection = WahbaRejection::least_squares_inliers;
  if (!check_inputs(set, config_, result)) return result;
  const std::vector<bool> usable = usable_fixes(set);
  std::vector<bool> kept(usable.size(), false);
  for (std::size_t i = 0; i < usable.size(); ++i) kept[i] = usable[i] && keep[i];
  const auto n_kept = static_cast<std::size_t>(std::count(kept.begin(), kept.end(), true));
  if (n_kept < config_.geometry.min_fixes) {
    result.status = CalibrationStatus::too_few_fixes;
    result.message = "too few fixes: " + std::to_string(n_kept) + " of the given inliers have a prediction, at least " +
                     std::to_string(config_.geometry.min_fixes) + " needed";
    return result;
  }
  fill(set, usable, kept, solve(set, kept), result);
  return result;
}

WahbaResult wahba_on_least_squares_inliers(const ObservationSet& set, const WahbaConfig& config,
                                           const LeastSquaresConfig& lsq_config, const LeastSquaresResult* lsq) {
  const WahbaEstimator wahba(config);
  LeastSquaresResult own;
  if (lsq == nullptr) {
    own = LeastSquaresEstimator(lsq_config).estimate(set);
    lsq = &own;
  }
  if (lsq->inlier.size() != set.observations.size()) {
    WahbaResult result = wahba.estimate(set);
    if (result.status == CalibrationStatus::ok) {
      result.message = "the least squares stopped before choosing its inliers (" + std::string(to_string(lsq->status)) +
                       "); solved with the closed form's own rejection on the direction residual";
    }
    return result;
  }
  return wahba.estimate(set, lsq->inlier);
}

}  // namespace usbl::calibration
