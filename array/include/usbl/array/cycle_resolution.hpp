#pragma once
/// \file
/// \brief Carrier-phase direction finding with integer-cycle resolution, for the cross,
/// any planar array of 3 or more elements and any 3-D array of 4 or more, and the
/// Cramer-Rao bound of the direction (derivation in docs/front-end.md, docs/geometry.md).
///
/// Model (signs of plane_wave.hpp): element i at p_i receives at t_i = t_0 - p_i . u / c and
/// measures the wrapped carrier phase phi_i = -2*pi*f0*t_i + theta (theta: the reply's
/// unknown start phase, common to all elements). With k = 2*pi*f0/c,
///   phi_i = theta' + k * p_i . u        (theta' = theta - 2*pi*f0*t_0).
/// Element phases are known modulo 2*pi only. Differences against element 0 (pairs
/// (i, 0): phase_i0 = phi_i - phi_0) carry unknown integers n_i. Every integer vector n
/// within reach of the coarse (envelope) arrival times and of the unit-vector constraint
/// |u_xy| <= 1 is scored by the chi-square
///   cost(n) = sum_i (psi_i(n) - fit)^2 / sigma_phi^2            (phase consistency)
///           + (u(n) - u_coarse)^T Cov_coarse^-1 (u(n) - u_coarse) (agreement with envelope)
/// where u(n) is the least-squares direction over all elements (equivalently over all
/// pairs) of the unwrapped phases psi(n). A planar array measures u_xy (u_z from |u| = 1 on
/// the configured half-space); a 3-D array measures all of u, and |u| = 1 becomes one more
/// chi-square term, (|u(n)| - 1)^2 / var(|u|), which with the phases' consistency picks the
/// cycles and leaves no half-space to configure. Its direction is u(n) moved onto the unit
/// sphere along its covariance (the constrained least-squares solution), normalised. The best candidate is accepted
/// only when the second best costs at least `decision_margin` more: with Gaussian errors the odds of the second against
/// the best are exp(-(c2 - c1)/2), so a margin of 2 ln(1000) = 13.8 keeps the chance that a wrong cycle is reported
/// below 1e-3 per accepted fix near the decision boundary (and far lower on average).

#include <usbl/array/geometry.hpp>

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

namespace usbl::array {

/// \brief Settings of the cycle search.
struct CycleResolverSettings {
  /// Chi-square difference needed between the best and second-best candidate.
  double decision_margin = 13.815510557964274;  // 2 ln(1000)
  /// Candidate integers are searched within +- (this many sigma + 1 cycle) of the coarse prediction.
  double search_sigmas = 6.0;
  /// Above this many candidates the search gives up (status too_many_candidates).
  std::size_t max_candidates = 200000;
  /// The side of a planar array's plane the transponders are on (3-D arrays see all sides).
  HalfSpace half_space = HalfSpace::below;
  /// When set, a solve is resolved when the posterior probability that the best candidate's
  /// cycles are wrong (DirectionSolution::wrong_cycle_probability) is below this, instead of
  /// by decision_margin; the margin still gives DirectionSolution::single_ping_resolved.
  std::optional<double> max_wrong_cycle_probability;
  /// A planar array's cosines may leave the unit circle through noise when the transponder
  /// is near the array's plane: up to this many of their radial sigmas outside it, the
  /// direction is the constrained one, on the plane (u_z = 0, its covariance saying how poorly
  /// the elevation is then known); further out no direction exists (u_array empty).
  double plane_excess_sigmas = 3.0;
};

/// \brief A Gaussian prior on the direction (from a surveyed position and the navigation, or
/// from a tracker): its mean, a unit vector in U, and covariance (3x3, singular along u).
/// It adds (u(n) - u_pred)^T (Cov_pred + Cov_fine)^-1 (u(n) - u_pred) to each candidate's
/// cost (the x, y block for a planar array; for a 3-D array the tangent plane).
struct DirectionPrior {
  Eigen::Vector3d u_array = Eigen::Vector3d(0.0, 0.0, -1.0);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// \brief Per-element measurements of one reply.
struct ElementObservations {
  std::vector<double> phase_rad;  ///< wrapped carrier phase phi_i = -2 pi f0 t_i (+ common offset)
  std::vector<double> arrival_s;  ///< coarse (envelope) arrival time t_i
  double phase_sigma_rad = 0.0;   ///< std of one element's phase
  double arrival_sigma_s = 0.0;   ///< std of one element's coarse arrival
};

/// \brief Outcome of the cycle search.
enum class CycleStatus {
  resolved,             ///< best candidate clearly better than the second
  ambiguous,            ///< two candidates within the decision margin
  no_candidate,         ///< no integer vector gives a direction inside the unit circle
  too_many_candidates,  ///< coarse arrivals too uncertain to bound the search
};

/// \brief Direction and unwrapped phases of the best candidate (meaningful when resolved;
/// when ambiguous they describe the best candidate, for diagnostics).
struct DirectionSolution {
  CycleStatus status = CycleStatus::no_candidate;
  Eigen::Vector2d cosines_xy = Eigen::Vector2d::Zero();         ///< (cos_x, cos_y) from the phases
  Eigen::Vector2d coarse_cosines_xy = Eigen::Vector2d::Zero();  ///< from the envelope arrivals alone
  /// Unit direction in U from the phases; empty when a planar array's cosines leave the unit
  /// circle by more than CycleResolverSettings::plane_excess_sigmas of their radial sigma (no
  /// real direction). Within that excess it is (cosines_xy / |cosines_xy|, 0).
  std::optional<Eigen::Vector3d> u_array;
  /// A planar array's cosines were outside the unit circle (within the allowed excess) and
  /// the direction was put on the array's plane.
  bool on_plane = false;
  /// Unit direction from the envelope arrivals alone (a planar array's cosines clamped to
  /// the unit circle; straight down or up when they are far outside it).
  Eigen::Vector3d coarse_u_array = Eigen::Vector3d(0.0, 0.0, -1.0);
  /// Per element: phi_0 as measured, phi_i = phi_0 + unwrapped (phi_i - phi_0).
  std::vector<double> unwrapped_phase_rad;
  double best_cost = 0.0;
  double second_cost = 0.0;  ///< +inf when there was a single candidate
  std::size_t candidates = 0;
  /// Posterior probability that the best candidate's cycles are wrong, from the candidates'
  /// costs c_k (likelihood x prior): sum_{k != best} exp(-(c_k - c_best)/2) / sum_k exp(...).
  double wrong_cycle_probability = 1.0;
  /// The single-ping decision (phases and envelope alone, decision_margin) would resolve.
  bool single_ping_resolved = false;
  /// The prior's chi-square at the best candidate (2 degrees of freedom; 0 without a prior):
  /// the innovation of the chosen direction against the prediction.
  double prior_chi2 = 0.0;
  /// Covariance of the direction from the phases (fine) and from the envelope (coarse), 3x3
  /// in U; a planar array's z row and column follow from |u| = 1: linearised away from the
  /// plane, and near it u_z's sigma is half the larger step from u_z to the ends of the interval
  /// that |u_xy| +- 2 sigma_r (sigma_r: the cosines' radial sigma) maps to, so that a 2-sigma
  /// interval of u_z holds the truth as often as the cosines' does (empty direction: zero).
  Eigen::Matrix3d fine_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d coarse_covariance = Eigen::Matrix3d::Zero();
};

/// \brief One integer candidate of a reply, scored on its own (for decisions over several
/// pings, which chain the aliases of consecutive replies by direction).
struct CycleCandidate {
  std::vector<long> cycles;  ///< n_i of the pairs (i, 0), i = 1..n-1
  /// The least-squares direction of the candidate's unwrapped phases: a planar array's
  /// (cos_x, cos_y, 0), a 3-D array's u (not moved onto the unit sphere).
  Eigen::Vector3d u_fit = Eigen::Vector3d::Zero();
  double phase_chi2 = 0.0;      ///< the phases' misfit to a plane wave (equal for all aliases)
  double direction_chi2 = 0.0;  ///< agreement with the envelope (3-D arrays: plus |u| = 1)
  /// Inside the unit circle (planar) or on the unit sphere (3-D) within the solve's own
  /// tolerance: only an admissible candidate can be the reply's direction.
  bool admissible = false;
};

/// \brief Integer-cycle resolution and least-squares direction from element phases.
class CycleResolver {
 public:
  /// \brief Throws std::invalid_argument for a non-positive or non-finite frequency or sound speed.
  CycleResolver(const ArrayGeometry& geometry, double frequency_hz, double sound_speed_mps,
                CycleResolverSettings settings = {});

  /// \brief Throws std::invalid_argument when the vectors do not have one entry per element
  /// or the sigmas are not positive.
  [[nodiscard]] DirectionSolution solve(const ElementObservations& observations) const;
  /// \brief The same with a direction prior (null: none). Throws std::invalid_argument for a
  /// prior whose direction is not a unit vector or whose covariance is not finite.
  [[nodiscard]] DirectionSolution solve(const ElementObservations& observations, const DirectionPrior* prior) const;

  /// \brief Every integer candidate whose direction lies within the unit circle (planar) or
  /// the unit sphere's shell (3-D) widened by `outer_margin`, whatever the envelope says:
  /// the aliases just outside the admissible region are listed (not admissible) so that
  /// an alias is followed from ping to ping before it can become the direction. Throws
  /// std::invalid_argument for bad observations (as solve) or a negative margin; an empty
  /// list when there are more than max_candidates integer vectors to score.
  [[nodiscard]] std::vector<CycleCandidate> candidates(const ElementObservations& observations,
                                                       double outer_margin) const;

  [[nodiscard]] const ArrayGeometry& geometry() const { return geometry_; }
  [[nodiscard]] double frequency_hz() const { return frequency_hz_; }

 private:
  ArrayGeometry geometry_;
  double frequency_hz_;
  double sound_speed_mps_;
  CycleResolverSettings settings_;
  void check(const ElementObservations& observations, const DirectionPrior* prior) const;
};

/// \brief Cramer-Rao bound of (cos_x, cos_y) for a planar array with independent white
/// noise on every element, each at post-matched-filter SNR `snr_per_element` (linear,
/// = E/N0), unknown reply amplitude, phase and start time:
///   Cov >= [ 2 * SNR * (2*pi*f_rms/c)^2 * sum_i (p_i - p_mean)(p_i - p_mean)^T ]^-1
/// with f_rms the rms frequency of the reply about 0 Hz (sqrt(f_c^2 + B_rms^2)).
/// For the cross of spacing d: var(cos_x) = c^2 / (4 pi^2 f_rms^2 d^2 SNR).
[[nodiscard]] Eigen::Matrix2d direction_cosine_crb(const ArrayGeometry& geometry, double snr_per_element,
                                                   double rms_frequency_hz, double sound_speed_mps);

/// \brief Cramer-Rao bound of the unit direction u (3x3, singular along u) for any array,
/// planar or 3-D, same noise model: the information 2 SNR (2 pi f_rms / c)^2 S3 (S3:
/// ArrayGeometry::scatter_m2()) restricted to the plane tangent to the sphere at u,
///   Cov >= T (T^T J T)^-1 T^T,   T: 3x2 orthonormal basis orthogonal to u.
/// Its trace is the variance of the angle between estimate and truth (rad^2); its x, y block
/// is the covariance of (cos_x, cos_y), equal to direction_cosine_crb() for a planar array.
/// Throws std::invalid_argument for a direction a planar array cannot measure (in its plane).
[[nodiscard]] Eigen::Matrix3d direction_crb(const ArrayGeometry& geometry,
                                            const Eigen::Ref<const Eigen::Vector3d>& u_array, double snr_per_element,
                                            double rms_frequency_hz, double sound_speed_mps);

}  // namespace usbl::array
