#include <usbl/calibration/variance_components.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace usbl::calibration {

std::string_view to_string(NoiseGroup group) {
  switch (group) {
    case NoiseGroup::direction:
      return "direction";
    case NoiseGroup::range:
      return "range";
    case NoiseGroup::navigation_horizontal:
      return "navigation_horizontal";
    case NoiseGroup::navigation_vertical:
      return "navigation_vertical";
  }
  return "unknown";
}

std::string_view to_string(NoiseGroupStatus status) {
  switch (status) {
    case NoiseGroupStatus::estimated:
      return "estimated";
    case NoiseGroupStatus::prior_zero:
      return "prior_zero";
    case NoiseGroupStatus::low_redundancy:
      return "low_redundancy";
    case NoiseGroupStatus::at_floor:
      return "at_floor";
  }
  return "unknown";
}

void VarianceComponentConfig::validate() const {
  if (!(min_redundancy >= 1.0) || !std::isfinite(min_redundancy)) {
    throw std::invalid_argument("VarianceComponentConfig.min_redundancy must be finite and >= 1, got " +
                                std::to_string(min_redundancy));
  }
  if (max_iterations < 1) {
    throw std::invalid_argument("VarianceComponentConfig.max_iterations must be >= 1, got " +
                                std::to_string(max_iterations));
  }
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    throw std::invalid_argument("VarianceComponentConfig.tolerance must be in (0, 1), got " +
                                std::to_string(tolerance));
  }
  if (!(floor_fraction > 0.0 && floor_fraction < 1.0)) {
    throw std::invalid_argument("VarianceComponentConfig.floor_fraction must be in (0, 1), got " +
                                std::to_string(floor_fraction));
  }
}

VarianceComponentSums::VarianceComponentSums(int n_params) : N_(Eigen::MatrixXd::Zero(n_params, n_params)) {
  if (n_params < 1)
    throw std::invalid_argument("VarianceComponentSums: n_params must be >= 1, got " + std::to_string(n_params));
  for (auto& s : S_) s = Eigen::MatrixXd::Zero(n_params, n_params);
}

template <class Matrix, class Vector>
void VarianceComponentSums::accumulate(const Matrix& P, const Eigen::Ref<const Eigen::MatrixXd>& jacobian,
                                       const Vector& residual,
                                       const std::array<Matrix, kNoiseGroups>& group_covariance) {
  const Eigen::MatrixXd PA = P * jacobian;
  N_.noalias() += jacobian.transpose() * PA;
  const Vector Pv = P * residual;
  std::array<Matrix, kNoiseGroups> PS;
  for (std::size_t g = 0; g < kNoiseGroups; ++g) {
    PS[g] = P * group_covariance[g];
    trace_[g] += PS[g].trace();
    q_[g] += Pv.dot(group_covariance[g] * Pv);
    S_[g].noalias() += PA.transpose() * group_covariance[g] * PA;
  }
  for (std::size_t g = 0; g < kNoiseGroups; ++g) {
    for (std::size_t h = g; h < kNoiseGroups; ++h) {
      const double t = (PS[g].array() * PS[h].transpose().array()).sum();  // tr(PS_g PS_h)
      helmert_(static_cast<Eigen::Index>(g), static_cast<Eigen::Index>(h)) += t;
      if (h != g) helmert_(static_cast<Eigen::Index>(h), static_cast<Eigen::Index>(g)) += t;
    }
  }
}

void VarianceComponentSums::add(const Eigen::Ref<const Eigen::Vector3d>& residual,
                                const Eigen::Ref<const Eigen::MatrixXd>& jacobian,
                                const std::array<Eigen::Matrix3d, kNoiseGroups>& group_covariance,
                                const Eigen::Matrix3d& known_covariance) {
  Eigen::Matrix3d sigma = known_covariance;
  for (const auto& part : group_covariance) sigma += part;
  const Eigen::Matrix3d P = sigma.inverse();
  if (!P.allFinite()) return;  // a fix without noise in some direction carries no variance information
  accumulate(P, jacobian, Eigen::Vector3d(residual), group_covariance);
  ++fixes_;
}

void VarianceComponentSums::add_cluster(const Eigen::Ref<const Eigen::VectorXd>& residual,
                                        const Eigen::Ref<const Eigen::MatrixXd>& jacobian,
                                        const std::array<Eigen::MatrixXd, kNoiseGroups>& group_covariance,
                                        const Eigen::MatrixXd& known_covariance) {
  const Eigen::Index m = residual.size();
  Eigen::MatrixXd sigma = known_covariance.size() == 0 ? Eigen::MatrixXd::Zero(m, m) : known_covariance;
  for (const auto& part : group_covariance) sigma += part;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(sigma);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) return;
  const Eigen::MatrixXd P = ldlt.solve(Eigen::MatrixXd::Identity(m, m));
  if (!P.allFinite()) return;
  accumulate(P, jacobian, Eigen::VectorXd(residual), group_covariance);
  fixes_ += static_cast<std::size_t>(m / 3);
}

std::array<double, kNoiseGroups> VarianceComponentSums::redundancies() const {
  std::array<double, kNoiseGroups> r = trace_;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(N_);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) return r;
  for (std::size_t g = 0; g < kNoiseGroups; ++g) r[g] -= ldlt.solve(S_[g]).trace();
  return r;
}

Eigen::Matrix4d VarianceComponentSums::relative_variance_covariance(
    const std::array<bool, kNoiseGroups>& estimated) const {
  std::vector<Eigen::Index> index;
  for (std::size_t g = 0; g < kNoiseGroups; ++g) {
    if (estimated[g]) index.push_back(static_cast<Eigen::Index>(g));
  }
  Eigen::Matrix4d out = Eigen::Matrix4d::Zero();
  const auto n = static_cast<Eigen::Index>(index.size());
  if (n == 0) return out;
  Eigen::MatrixXd H(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = 0; b < n; ++b) H(a, b) = helmert_(index[a], index[b]);
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(H);
  if (!lu.isInvertible()) {
    out.setConstant(std::numeric_limits<double>::infinity());
    return out;
  }
  const Eigen::MatrixXd C = 2.0 * lu.inverse();
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = 0; b < n; ++b) out(index[a], index[b]) = C(a, b);
  }
  return out;
}

namespace {

// The Newton step of the factors: E[q_g] = sum_h H_gh f_h for true variances f_h times the
// current ones, and r_g = sum_h H_gh, so f = 1 + H^-1 (q - r) over the groups estimated. It
// has Foerstner's fixed point (q = r) but converges in a few steps where his q / r creeps
// (a range noise hidden under the vertical navigation noise: 30 steps were not enough).
// Empty when H is singular or a factor is not positive.
std::optional<Eigen::VectorXd> newton_factors(const VarianceComponentSums& sums,
                                              const std::array<double, kNoiseGroups>& r,
                                              const std::vector<std::size_t>& groups) {
  const auto n = static_cast<Eigen::Index>(groups.size());
  if (n == 0) return std::nullopt;
  Eigen::MatrixXd H(n, n);
  Eigen::VectorXd d(n);
  for (Eigen::Index a = 0; a < n; ++a) {
    d(a) = sums.square_sums()[groups[a]] - r[groups[a]];
    for (Eigen::Index b = 0; b < n; ++b) H(a, b) = sums.helmert(groups[a], groups[b]);
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(H);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::VectorXd f = Eigen::VectorXd::Ones(n) + lu.solve(d);
  if (!f.allFinite() || (f.array() <= 0.0).any()) return std::nullopt;
  return f;
}

}  // namespace

VarianceComponentStep variance_component_step(const VarianceComponentSums& sums,
                                              const std::array<double, kNoiseGroups>& prior_sigma,
                                              const std::array<double, kNoiseGroups>& scale_now,
                                              const VarianceComponentConfig& config,
                                              const std::array<bool, kNoiseGroups>& held) {
  VarianceComponentStep step;
  step.redundancy = sums.redundancies();
  std::vector<std::size_t> groups;
  for (std::size_t g = 0; g < kNoiseGroups; ++g) {
    if (!(prior_sigma[g] > 0.0)) {
      step.status[g] = NoiseGroupStatus::prior_zero;
    } else if (held[g] || !(step.redundancy[g] >= config.min_redundancy)) {
      step.status[g] = NoiseGroupStatus::low_redundancy;
    } else {
      step.status[g] = NoiseGroupStatus::estimated;
      groups.push_back(g);
    }
  }
  const auto newton = newton_factors(sums, step.redundancy, groups);
  std::array<bool, kNoiseGroups> estimated{};
  for (const std::size_t g : groups) estimated[g] = true;
  const Eigen::Matrix4d relative_cov = sums.relative_variance_covariance(estimated);
  step.converged = true;
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const std::size_t g = groups[k];
    // Foerstner's factor, always positive, when the Newton step is not.
    const double factor = newton ? (*newton)(static_cast<Eigen::Index>(k)) : sums.square_sums()[g] / step.redundancy[g];
    const double floor_factor = (config.floor_fraction * config.floor_fraction) / (scale_now[g] * scale_now[g]);
    if (factor <= floor_factor) {
      step.factor[g] = floor_factor;
      step.status[g] = NoiseGroupStatus::at_floor;
    } else {
      step.factor[g] = factor;
    }
    // A change below a tenth of the variance's own sd is noise: a group the fixes barely
    // determine (the range under the vertical RTK noise) would otherwise wander for ever.
    const auto i = static_cast<Eigen::Index>(g);
    const double sd = std::isfinite(relative_cov(i, i)) ? std::sqrt(std::max(0.0, relative_cov(i, i))) : 0.0;
    step.converged = step.converged && std::abs(step.factor[g] - 1.0) < std::max(config.tolerance, 0.1 * sd);
  }
  return step;
}

}  // namespace usbl::calibration
