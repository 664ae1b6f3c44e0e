#pragma once
/// \file
/// \brief Variance-component estimation (Foerstner's iterative form of Helmert's estimator)
/// for the observation groups of the least-squares calibration.
///
/// The covariance of one fix's measured (cos_x, cos_y, range) is a sum of group parts,
/// `Sigma_j = sum_g Sigma_gj`: the direction cosines, the slant range, and the horizontal and
/// vertical navigation error propagated into the three quantities. With `P_j = Sigma_j^-1`,
/// the fix's residual `v_j`, its Jacobian `A_j` (3 x u) and `N = sum A_j^T P_j A_j`, the
/// group's redundancy number and weighted square sum are
///
///     r_g = sum_j tr(Sigma_gj P_j) - tr(N^-1 sum_j A_j^T P_j Sigma_gj P_j A_j)
///     q_g = sum_j v_j^T P_j Sigma_gj P_j v_j
///
/// (for a group of whole observations these are tr(R_g) and v_g^T P_g v_g; the r_g add up to
/// the degrees of freedom). The group's variance is then scaled by `q_g / r_g` and the
/// estimate solved again, until every factor is 1: then each group's residuals are as large as
/// its assumed noise predicts. Foerstner's factor is never negative (q_g >= 0), so only a
/// floor is needed, and a group whose redundancy is too small to say anything is held at its
/// prior.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <string_view>

namespace usbl::calibration {

/// \brief The observation groups whose variances are estimated.
enum class NoiseGroup { direction, range, navigation_horizontal, navigation_vertical };

inline constexpr std::size_t kNoiseGroups = 4;

[[nodiscard]] std::string_view to_string(NoiseGroup group);

/// \brief What became of one group's variance.
enum class NoiseGroupStatus {
  estimated,       ///< scaled to its residuals
  prior_zero,      ///< assumed noise-free (sigma 0): nothing to scale, held at 0
  low_redundancy,  ///< redundancy below VarianceComponentConfig::min_redundancy: held at the prior
  at_floor,        ///< the residuals ask for less than the floor: held at the floor
};

[[nodiscard]] std::string_view to_string(NoiseGroupStatus status);

/// \brief Settings of the variance-component loop of the least-squares estimator.
struct VarianceComponentConfig {
  bool enabled = true;
  /// Groups with less redundancy than this are held at their prior: a variance from r
  /// degrees of freedom has a relative sd of sqrt(2 / r), 0.45 at 10.
  double min_redundancy = 10.0;
  int max_iterations = 30;
  /// Stop when every group's factor is within this of 1 (variance, so half of it in sigma), or
  /// within a tenth of its variance's sd (the Helmert matrix's), whichever is larger.
  double tolerance = 1e-3;
  /// A group's sigma is never scaled below this fraction of its prior.
  double floor_fraction = 1e-3;

  /// \brief Throws std::invalid_argument naming the bad value.
  void validate() const;
};

/// \brief One group's outcome: the prior and estimated 1-sigma (in the group's unit: the
/// cosine, or metres), the redundancy number and the estimate's standard deviation.
struct NoiseGroupEstimate {
  NoiseGroup group = NoiseGroup::direction;
  NoiseGroupStatus status = NoiseGroupStatus::estimated;
  double prior_sigma = 0.0;      ///< the model's value the loop started from
  double estimated_sigma = 0.0;  ///< used for the final weights and covariance
  double scale = 1.0;            ///< estimated / prior sigma (1 when held)
  double redundancy = 0.0;       ///< r_g at the final weights
  /// sd of estimated_sigma from the Helmert matrix `H_gh = sum_j tr(P Sigma_g P Sigma_h)`
  /// (cov of the variances 2 H^-1): large when the groups are hard to tell apart.
  double estimated_sigma_sd = 0.0;
};

/// \brief Sums over the fixes for one variance-component step.
class VarianceComponentSums {
 public:
  explicit VarianceComponentSums(int n_params);
  /// \brief One fix: its residual (measured - predicted), its Jacobian (3 x n_params), the
  /// four group covariances at the current variances and a known part no group scales (a
  /// moving reference's track error); their sum is the fix's covariance.
  void add(const Eigen::Ref<const Eigen::Vector3d>& residual, const Eigen::Ref<const Eigen::MatrixXd>& jacobian,
           const std::array<Eigen::Matrix3d, kNoiseGroups>& group_covariance,
           const Eigen::Matrix3d& known_covariance = Eigen::Matrix3d::Zero());
  /// \brief A cluster of k fixes whose errors are correlated (fixes sharing navigation records):
  /// the stacked residual (3k), Jacobian (3k x n_params), the four group covariances
  /// (3k x 3k, with the cross blocks) and the known part no group scales (3k x 3k, or empty for
  /// none), so that the common part of their errors is told apart from each fix's own. A
  /// cluster of one fix is the same as add().
  void add_cluster(const Eigen::Ref<const Eigen::VectorXd>& residual, const Eigen::Ref<const Eigen::MatrixXd>& jacobian,
                   const std::array<Eigen::MatrixXd, kNoiseGroups>& group_covariance,
                   const Eigen::MatrixXd& known_covariance = Eigen::MatrixXd());
  /// \brief r_g of every group (needs the fixes' N to be invertible; else the naive sum tr(Sigma_g P)).
  [[nodiscard]] std::array<double, kNoiseGroups> redundancies() const;
  /// \brief q_g of every group.
  [[nodiscard]] const std::array<double, kNoiseGroups>& square_sums() const { return q_; }
  /// \brief 2 H^-1 over the `estimated` groups, H_gh = sum_j tr(P Sigma_g P Sigma_h): the
  /// covariance of the groups' variance factors (relative to the current variances; the
  /// others' rows and columns 0). Takes the residuals' redundancy as that of the observations
  /// (right to O(u / n)).
  [[nodiscard]] Eigen::Matrix4d relative_variance_covariance(const std::array<bool, kNoiseGroups>& estimated) const;
  [[nodiscard]] std::size_t fixes() const { return fixes_; }
  /// \brief H_gh = sum_j tr(P Sigma_g P Sigma_h) at the current variances.
  [[nodiscard]] double helmert(std::size_t g, std::size_t h) const {
    return helmert_(static_cast<Eigen::Index>(g), static_cast<Eigen::Index>(h));
  }

 private:
  // The sums of one fix or cluster with its weight matrix P = Sigma^-1 (add and add_cluster
  // differ only in the size of the blocks).
  template <class Matrix, class Vector>
  void accumulate(const Matrix& P, const Eigen::Ref<const Eigen::MatrixXd>& jacobian, const Vector& residual,
                  const std::array<Matrix, kNoiseGroups>& group_covariance);

  Eigen::MatrixXd N_;
  std::array<Eigen::MatrixXd, kNoiseGroups> S_;
  std::array<double, kNoiseGroups> trace_{};
  std::array<double, kNoiseGroups> q_{};
  Eigen::Matrix4d helmert_ = Eigen::Matrix4d::Zero();
  std::size_t fixes_ = 0;
};

/// \brief The factors to apply to the groups' current variances (1 for groups held: zero
/// prior, low redundancy), and each group's status. The factor is the Newton step
/// `1 + H^-1 (q - r)` (same fixed point q_g = r_g as Foerstner's q_g / r_g, far fewer steps
/// when groups are hard to tell apart), or q_g / r_g when that step is not positive.
/// `scale_now` is each group's current sigma over its prior (to apply the floor); `held`
/// groups are not estimated (low_redundancy): the caller holds, for the whole loop, the groups
/// the first step (at the prior weights) found too weak, so that a group never ends scaled
/// by earlier steps while reported as held.
struct VarianceComponentStep {
  std::array<double, kNoiseGroups> factor{1.0, 1.0, 1.0, 1.0};
  std::array<NoiseGroupStatus, kNoiseGroups> status{};
  std::array<double, kNoiseGroups> redundancy{};
  bool converged = false;
};

[[nodiscard]] VarianceComponentStep variance_component_step(const VarianceComponentSums& sums,
                                                            const std::array<double, kNoiseGroups>& prior_sigma,
                                                            const std::array<double, kNoiseGroups>& scale_now,
                                                            const VarianceComponentConfig& config,
                                                            const std::array<bool, kNoiseGroups>& held = {});

}  // namespace usbl::calibration
