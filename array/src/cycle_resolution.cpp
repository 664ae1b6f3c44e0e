#include <usbl/array/cycle_resolution.hpp>
#include <usbl/array/plane_wave.hpp>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace usbl::array {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// One solve in D direction unknowns (2: a planar array's u_x, u_y, whose common z folds into
// the offset; 3: a 3-D array's u) plus the common offset: the coarse fit to the envelope
// arrivals, the integer ranges, and the search over them.
template <int D>
class Search {
 public:
  using VecD = Eigen::Matrix<double, D, 1>;
  using MatD = Eigen::Matrix<double, D, D>;
  using Design = Eigen::Matrix<double, Eigen::Dynamic, D + 1>;
  using Fit = Eigen::Matrix<double, D + 1, 1>;

  Search(const Eigen::Matrix3Xd& p, const ElementObservations& obs, double k, double c,
         const CycleResolverSettings& settings, const DirectionPrior* prior)
      : p_(p), obs_(obs), k_(k), c_(c), settings_(settings), prior_(prior), n_(static_cast<int>(p.cols())) {}

  // Every candidate within the admissible region widened by `margin` (no envelope bound).
  std::vector<CycleCandidate> list(double margin) {
    std::vector<CycleCandidate> out;
    listing_ = &out;
    outer_margin_ = margin;
    fit_coarse();
    fit_fine_model();
    if (integer_ranges()) search();
    return out;
  }

  DirectionSolution run() {
    fit_coarse();
    fit_fine_model();
    set_prior();
    if (!integer_ranges()) return result_;
    search();
    if (std::isfinite(best_)) finish();
    return result_;
  }

 private:
  VecD element(int i) const { return p_.col(i).template head<D>(); }

  // Envelope arrivals: t_i = t0 - p_i . u / c.
  void fit_coarse() {
    Design a(n_, D + 1);
    Eigen::VectorXd t(n_);
    for (int i = 0; i < n_; ++i) {
      a(i, 0) = 1.0;
      a.row(i).template tail<D>() = -element(i).transpose() / c_;
      t(i) = obs_.arrival_s[static_cast<std::size_t>(i)] - obs_.arrival_s[0];  // relative: keeps precision
    }
    const Eigen::Matrix<double, D + 1, D + 1> ata_inv = (a.transpose() * a).inverse();
    coarse_ = (ata_inv * a.transpose() * t).template tail<D>();
    cov_coarse_ = obs_.arrival_sigma_s * obs_.arrival_sigma_s * ata_inv.template bottomRightCorner<D, D>();
    info_coarse_ = cov_coarse_.inverse();
    result_.coarse_cosines_xy = coarse_.template head<2>();
    result_.coarse_u_array = coarse_direction();
  }

  // The prior in the solve's unknowns: a planar array's (u_x, u_y) block; a 3-D array's
  // tangent plane at u_pred (the radial direction left to |u| = 1, with a unit variance).
  void set_prior() {
    if (prior_ == nullptr) return;
    const Eigen::Vector3d u = prior_->u_array;
    if constexpr (D == 2) {
      prior_mean_ = u.head<2>();
      info_prior_ = (prior_->covariance.topLeftCorner<2, 2>() + cov_fine_).inverse();
    } else {
      prior_mean_ = u;
      info_prior_ = (prior_->covariance + cov_fine_ + u * u.transpose()).inverse();
    }
  }

  // 3x3 covariance in U of a direction whose solve unknowns have covariance `cov`: a planar
  // array's z follows from |u| = 1 (dz = -(x dx + y dy) / z, with z's sigma bounded near the plane).
  Eigen::Matrix3d to_u_covariance(const MatD& cov, const Eigen::Vector3d& u) const {
    if constexpr (D == 2) {
      // Near the plane u_z = sqrt(1 - |u_xy|^2) is far from linear in |u_xy|: its sigma is
      // half the larger step from u_z to the ends of the u_z interval that |u_xy| +- 2 sigma_r
      // maps to (|u_xy| at most 1: a direction on the plane), which is what a 2-sigma
      // interval of |u_xy| covers. Far from the plane that is the linearised r sigma_r / u_z.
      const double rho = std::min(u.head<2>().norm(), 1.0);
      const double sigma_r = radial_sigma(cov, u.head<2>());
      const double z_abs = std::abs(u.z());
      const double z_high = std::sqrt(1.0 - std::pow(std::max(rho - 2.0 * sigma_r, 0.0), 2));
      const double z_low = std::sqrt(std::max(1.0 - std::pow(rho + 2.0 * sigma_r, 2), 0.0));
      const double sigma_z = 0.5 * std::max(z_high - z_abs, z_abs - z_low);
      // The linearisation's z that gives that sigma (u_z itself without noise).
      const double z_eff = sigma_z > 0.0 ? rho * sigma_r / sigma_z : z_abs;
      const double z = std::copysign(std::max(z_eff, 1e-9), u.z() > 0.0 ? 1.0 : -1.0);
      Eigen::Matrix<double, 3, 2> g;
      g << 1.0, 0.0, 0.0, 1.0, -u.x() / z, -u.y() / z;
      return g * cov * g.transpose();
    } else {
      return cov;
    }
  }

  // Sigma of a planar array's cosines along their own direction (the radius of the unit circle).
  static double radial_sigma(const Eigen::Matrix2d& cov, const Eigen::Vector2d& u_xy) {
    const double norm = u_xy.norm();
    const Eigen::Vector2d r = norm > 0.0 ? Eigen::Vector2d(u_xy / norm) : Eigen::Vector2d(1.0, 0.0);
    return std::sqrt(std::max(r.dot(cov * r), 0.0));
  }

  Eigen::Vector3d coarse_direction() const {
    if constexpr (D == 2) {
      const Eigen::Vector3d straight(0.0, 0.0, settings_.half_space == HalfSpace::above ? 1.0 : -1.0);
      return direction_from_cosines(coarse_.x(), coarse_.y(), settings_.half_space, 1.0).value_or(straight);
    } else {
      return coarse_.norm() > 0.0 ? Eigen::Vector3d(coarse_.normalized()) : Eigen::Vector3d(0.0, 0.0, -1.0);
    }
  }

  // Phases: psi_i = theta' + k p_i . u.
  void fit_fine_model() {
    b_.resize(n_, D + 1);
    for (int i = 0; i < n_; ++i) {
      b_(i, 0) = 1.0;
      b_.row(i).template tail<D>() = k_ * element(i).transpose();
    }
    const Eigen::Matrix<double, D + 1, D + 1> btb_inv = (b_.transpose() * b_).inverse();
    fine_solver_ = btb_inv * b_.transpose();
    cov_fine_ = obs_.phase_sigma_rad * obs_.phase_sigma_rad * btb_inv.template bottomRightCorner<D, D>();
    if constexpr (D == 2) {
      unit_tolerance_ = 1.0 + 3.0 * std::sqrt(cov_fine_.trace());
    } else {
      // |u| of the right cycles is 1 within its own sigma; beyond search_sigmas of the
      // largest one no candidate is worth scoring.
      const double sigma_max = std::sqrt(Eigen::SelfAdjointEigenSolver<MatD>(cov_fine_).eigenvalues().maxCoeff());
      unit_tolerance_ = 1.0 + settings_.search_sigmas * sigma_max;
    }
  }

  // Integer range per reference pair (i, 0).
  bool integer_ranges() {
    wrapped_.assign(static_cast<std::size_t>(n_), 0.0);
    n_low_.assign(static_cast<std::size_t>(n_), 0);
    n_high_.assign(static_cast<std::size_t>(n_), 0);
    double combinations = 1.0;
    const double pair_phase_sigma = std::sqrt(2.0) * obs_.phase_sigma_rad;
    for (int i = 1; i < n_; ++i) {
      const auto si = static_cast<std::size_t>(i);
      wrapped_[si] = wrap_phase_rad(obs_.phase_rad[si] - obs_.phase_rad[0]);
      const VecD baseline = element(i) - element(0);
      const double reach = k_ * baseline.norm() * (unit_tolerance_ + outer_margin_) + 3.0 * pair_phase_sigma;
      const double predicted = k_ * baseline.dot(coarse_);
      const double predicted_sigma = k_ * std::sqrt(baseline.dot(cov_coarse_ * baseline));
      const double spread = settings_.search_sigmas * predicted_sigma + kTwoPi;
      const double lo = listing_ != nullptr ? -reach : std::max(-reach, predicted - spread);
      const double hi = listing_ != nullptr ? reach : std::min(reach, predicted + spread);
      n_low_[si] = static_cast<long>(std::ceil((lo - wrapped_[si]) / kTwoPi));
      n_high_[si] = static_cast<long>(std::floor((hi - wrapped_[si]) / kTwoPi));
      if (n_high_[si] < n_low_[si]) return false;  // no_candidate
      combinations *= static_cast<double>(n_high_[si] - n_low_[si] + 1);
    }
    if (combinations > static_cast<double>(settings_.max_candidates)) {
      result_.status = CycleStatus::too_many_candidates;
      result_.candidates = static_cast<std::size_t>(combinations);
      return false;
    }
    return true;
  }

  // Chi-square of one candidate's direction beyond its phase residual, +inf when inadmissible.
  double direction_cost(const VecD& u) const {
    const VecD du = u - coarse_;
    const double coarse_term = du.dot(info_coarse_ * du);
    if constexpr (D == 2) {
      return u.norm() <= unit_tolerance_ ? coarse_term : std::numeric_limits<double>::infinity();
    } else {
      const double norm = u.norm();
      if (!(std::abs(norm - 1.0) <= unit_tolerance_ - 1.0)) return std::numeric_limits<double>::infinity();
      const VecD r = u / norm;
      return coarse_term + (norm - 1.0) * (norm - 1.0) / r.dot(cov_fine_ * r);
    }
  }

  // Within the admissible region widened by the listing's margin. Most of the integer ranges'
  // combinations fall outside it, so this is tested before the residual and the candidate.
  bool listable(const VecD& u) const {
    const double norm = u.norm();
    if constexpr (D == 2) {
      return norm <= unit_tolerance_ + outer_margin_;
    } else {
      return std::abs(norm - 1.0) <= unit_tolerance_ - 1.0 + outer_margin_;
    }
  }

  // A listable candidate for the list: its envelope (and |u| = 1) terms whatever the tolerance.
  void list_candidate(const std::vector<long>& cycles, const VecD& u, double phase_chi2) const {
    const VecD du = u - coarse_;
    CycleCandidate c;
    c.cycles.assign(cycles.begin() + 1, cycles.end());
    c.u_fit.head<D>() = u;
    c.phase_chi2 = phase_chi2;
    c.direction_chi2 = du.dot(info_coarse_ * du);
    const double norm = u.norm();
    if constexpr (D == 2) {
      c.admissible = norm <= unit_tolerance_;
    } else {
      const double off = std::abs(norm - 1.0);
      c.admissible = off <= unit_tolerance_ - 1.0;
      c.direction_chi2 += (norm - 1.0) * (norm - 1.0) / (u / norm).dot(cov_fine_ * (u / norm));
    }
    listing_->push_back(std::move(c));
  }

  double prior_cost(const VecD& u) const {
    if (prior_ == nullptr) return 0.0;
    const VecD du = u - prior_mean_;
    return du.dot(info_prior_ * du);
  }

  // Every combination of the integer ranges, in odometer order: f(cycles, psi, fit) with the
  // unwrapped phases psi and their least-squares fit.
  template <class F>
  void for_each_candidate(F&& f) const {
    Eigen::VectorXd psi(n_);
    Eigen::Matrix<double, D + 1, 1> fit;
    std::vector<long> cycles(n_low_);
    for (;;) {
      psi(0) = 0.0;
      for (int i = 1; i < n_; ++i) {
        const auto si = static_cast<std::size_t>(i);
        psi(i) = wrapped_[si] + kTwoPi * static_cast<double>(cycles[si]);
      }
      fit.noalias() = fine_solver_ * psi;
      f(cycles, psi, fit);
      int digit = 1;
      while (digit < n_) {
        const auto sd = static_cast<std::size_t>(digit);
        if (++cycles[sd] <= n_high_[sd]) break;
        cycles[sd] = n_low_[sd];
        ++digit;
      }
      if (digit >= n_ || n_ == 1) break;
    }
  }

  void search() {
    const double inv_phase_var = 1.0 / (obs_.phase_sigma_rad * obs_.phase_sigma_rad);
    Eigen::VectorXd residual(n_);
    if (listing_ != nullptr) {
      // Counted first, so the list is allocated once at its size: a growing list would move
      // every candidate several times, more than the fits cost.
      std::size_t listed = 0;
      for_each_candidate([&](const std::vector<long>&, const Eigen::VectorXd&, const Fit& fit) {
        listed += listable(fit.template tail<D>()) ? 1 : 0;
      });
      listing_->reserve(listing_->size() + listed);
      for_each_candidate([&](const std::vector<long>& cycles, const Eigen::VectorXd& psi, const Fit& fit) {
        const VecD u = fit.template tail<D>();
        ++result_.candidates;
        if (!listable(u)) return;
        residual.noalias() = psi - b_ * fit;
        list_candidate(cycles, u, residual.squaredNorm() * inv_phase_var);
      });
      return;
    }
    for_each_candidate([&](const std::vector<long>&, const Eigen::VectorXd& psi, const Fit& fit) {
      const VecD u = fit.template tail<D>();
      ++result_.candidates;
      const double extra = direction_cost(u);
      if (!std::isfinite(extra)) return;
      residual.noalias() = psi - b_ * fit;
      const double single = residual.squaredNorm() * inv_phase_var + extra;
      if (single < single_best_) {
        single_second_ = single_best_;
        single_best_ = single;
      } else if (single < single_second_) {
        single_second_ = single;
      }
      const double prior_term = prior_cost(u);
      const double cost = single + prior_term;
      // Running sum of exp(-(c_k - c_best)/2), rescaled when the best changes.
      if (cost < best_) {
        weight_sum_ = (std::isfinite(best_) ? weight_sum_ * std::exp(-0.5 * (best_ - cost)) : 0.0) + 1.0;
        second_ = best_;
        best_ = cost;
        best_psi_ = psi;
        best_u_ = u;
        best_prior_chi2_ = prior_term;
      } else {
        weight_sum_ += std::exp(-0.5 * (cost - best_));
        if (cost < second_) second_ = cost;
      }
    });
  }

  void finish() {
    result_.best_cost = best_;
    result_.second_cost = second_;
    result_.wrong_cycle_probability = std::clamp((weight_sum_ - 1.0) / weight_sum_, 0.0, 1.0);
    result_.single_ping_resolved = single_second_ - single_best_ >= settings_.decision_margin;
    result_.prior_chi2 = best_prior_chi2_;
    if constexpr (D == 2) {
      result_.cosines_xy = best_u_;
      // The excess allowed beyond the unit circle, in |u_xy|^2 (direction_from_cosines' test).
      const double limit = 1.0 + settings_.plane_excess_sigmas * radial_sigma(cov_fine_, best_u_);
      result_.u_array = direction_from_cosines(best_u_.x(), best_u_.y(), settings_.half_space,
                                               std::max(limit * limit - 1.0, 1e-9));
      result_.on_plane = result_.u_array && best_u_.squaredNorm() > 1.0;
    } else {
      // Onto |u| = 1 along the fit's covariance (linearised constrained least squares).
      const VecD r = best_u_.normalized();
      const VecD moved = best_u_ - cov_fine_ * r * (r.dot(best_u_) - 1.0) / r.dot(cov_fine_ * r);
      const Eigen::Vector3d u = moved.normalized();
      result_.u_array = u;
      result_.cosines_xy = u.head<2>();
    }
    result_.unwrapped_phase_rad.resize(static_cast<std::size_t>(n_));
    for (int i = 0; i < n_; ++i) {
      result_.unwrapped_phase_rad[static_cast<std::size_t>(i)] = obs_.phase_rad[0] + best_psi_(i);
    }
    const bool resolved = settings_.max_wrong_cycle_probability
                              ? result_.wrong_cycle_probability < *settings_.max_wrong_cycle_probability
                              : result_.single_ping_resolved;
    result_.status = resolved ? CycleStatus::resolved : CycleStatus::ambiguous;
    const Eigen::Vector3d u_dir = result_.u_array.value_or(result_.coarse_u_array);
    result_.fine_covariance = to_u_covariance(cov_fine_, u_dir);
    result_.coarse_covariance = to_u_covariance(cov_coarse_, u_dir);
  }

  const Eigen::Matrix3Xd& p_;
  const ElementObservations& obs_;
  double k_, c_;
  const CycleResolverSettings& settings_;
  const DirectionPrior* prior_;
  int n_;
  DirectionSolution result_;
  VecD coarse_ = VecD::Zero();
  MatD cov_coarse_ = MatD::Zero(), info_coarse_ = MatD::Zero(), cov_fine_ = MatD::Zero();
  Design b_;
  Eigen::Matrix<double, D + 1, Eigen::Dynamic> fine_solver_;
  double unit_tolerance_ = 1.0;
  std::vector<CycleCandidate>* listing_ = nullptr;
  double outer_margin_ = 0.0;
  std::vector<double> wrapped_;
  std::vector<long> n_low_, n_high_;
  double best_ = std::numeric_limits<double>::infinity(), second_ = std::numeric_limits<double>::infinity();
  double single_best_ = std::numeric_limits<double>::infinity();
  double single_second_ = std::numeric_limits<double>::infinity();
  double weight_sum_ = 0.0, best_prior_chi2_ = 0.0;
  VecD prior_mean_ = VecD::Zero();
  MatD info_prior_ = MatD::Zero();
  Eigen::VectorXd best_psi_;
  VecD best_u_ = VecD::Zero();
};

}  // namespace

CycleResolver::CycleResolver(const ArrayGeometry& geometry, double frequency_hz, double sound_speed_mps,
                             CycleResolverSettings settings)
    : geometry_(geometry), frequency_hz_(frequency_hz), sound_speed_mps_(sound_speed_mps), settings_(settings) {
  if (!(frequency_hz > 0.0) || !std::isfinite(frequency_hz)) {
    throw std::invalid_argument("cycle resolver frequency must be positive, got " + std::to_string(frequency_hz) +
                                " Hz");
  }
  if (!(sound_speed_mps > 0.0) || !std::isfinite(sound_speed_mps)) {
    throw std::invalid_argument("cycle resolver sound speed must be positive, got " + std::to_string(sound_speed_mps) +
                                " m/s");
  }
  if (settings.max_wrong_cycle_probability &&
      !(*settings.max_wrong_cycle_probability > 0.0 && *settings.max_wrong_cycle_probability < 1.0)) {
    throw std::invalid_argument("cycle resolver max_wrong_cycle_probability must be in (0, 1), got " +
                                std::to_string(*settings.max_wrong_cycle_probability));
  }
  if (!(settings.plane_excess_sigmas >= 0.0) || !std::isfinite(settings.plane_excess_sigmas)) {
    throw std::invalid_argument("cycle resolver plane_excess_sigmas must be finite and not negative, got " +
                                std::to_string(settings.plane_excess_sigmas));
  }
  if (!(settings.decision_margin >= 0.0) || !(settings.search_sigmas > 0.0) || settings.max_candidates == 0) {
    throw std::invalid_argument("cycle resolver settings invalid: decision_margin " +
                                std::to_string(settings.decision_margin) + ", search_sigmas " +
                                std::to_string(settings.search_sigmas));
  }
}

DirectionSolution CycleResolver::solve(const ElementObservations& obs) const {
  return solve(obs, nullptr);
}

void CycleResolver::check(const ElementObservations& obs, const DirectionPrior* prior) const {
  if (prior != nullptr && (!(std::abs(prior->u_array.norm() - 1.0) < 1e-6) || !prior->covariance.allFinite())) {
    throw std::invalid_argument("cycle resolver prior needs a unit direction and a finite covariance, got |u| = " +
                                std::to_string(prior->u_array.norm()));
  }
  const int n = geometry_.element_count();
  if (static_cast<int>(obs.phase_rad.size()) != n || static_cast<int>(obs.arrival_s.size()) != n) {
    throw std::invalid_argument("cycle resolver needs one phase and one arrival per element (" + std::to_string(n) +
                                "), got " + std::to_string(obs.phase_rad.size()) + " and " +
                                std::to_string(obs.arrival_s.size()));
  }
  if (!(obs.phase_sigma_rad > 0.0) || !(obs.arrival_sigma_s > 0.0)) {
    throw std::invalid_argument("cycle resolver sigmas must be positive, got phase " +
                                std::to_string(obs.phase_sigma_rad) + " rad, arrival " +
                                std::to_string(obs.arrival_sigma_s) + " s");
  }
}

std::vector<CycleCandidate> CycleResolver::candidates(const ElementObservations& obs, double outer_margin) const {
  check(obs, nullptr);
  if (!(outer_margin >= 0.0) || !std::isfinite(outer_margin)) {
    throw std::invalid_argument("cycle resolver candidate margin must be >= 0, got " + std::to_string(outer_margin));
  }
  const double k = kTwoPi * frequency_hz_ / sound_speed_mps_;
  if (geometry_.is_planar()) {
    return Search<2>(geometry_.elements_array_m(), obs, k, sound_speed_mps_, settings_, nullptr).list(outer_margin);
  }
  return Search<3>(geometry_.elements_array_m(), obs, k, sound_speed_mps_, settings_, nullptr).list(outer_margin);
}

DirectionSolution CycleResolver::solve(const ElementObservations& obs, const DirectionPrior* prior) const {
  check(obs, prior);
  const double k = kTwoPi * frequency_hz_ / sound_speed_mps_;  // wavenumber, rad/m
  if (geometry_.is_planar()) {
    return Search<2>(geometry_.elements_array_m(), obs, k, sound_speed_mps_, settings_, prior).run();
  }
  return Search<3>(geometry_.elements_array_m(), obs, k, sound_speed_mps_, settings_, prior).run();
}

Eigen::Matrix2d direction_cosine_crb(const ArrayGeometry& geometry, double snr_per_element, double rms_frequency_hz,
                                     double sound_speed_mps) {
  if (!(snr_per_element > 0.0) || !(rms_frequency_hz > 0.0) || !(sound_speed_mps > 0.0)) {
    throw std::invalid_argument("direction_cosine_crb needs positive SNR, frequency and sound speed, got " +
                                std::to_string(snr_per_element) + ", " + std::to_string(rms_frequency_hz) + " Hz, " +
                                std::to_string(sound_speed_mps) + " m/s");
  }
  const Eigen::Matrix2d scatter = geometry.horizontal_scatter_m2();
  const double k_rms = kTwoPi * rms_frequency_hz / sound_speed_mps;
  return (2.0 * snr_per_element * k_rms * k_rms * scatter).inverse();
}

Eigen::Matrix3d direction_crb(const ArrayGeometry& geometry, const Eigen::Ref<const Eigen::Vector3d>& u_array,
                              double snr_per_element, double rms_frequency_hz, double sound_speed_mps) {
  if (!(snr_per_element > 0.0) || !(rms_frequency_hz > 0.0) || !(sound_speed_mps > 0.0)) {
    throw std::invalid_argument("direction_crb needs positive SNR, frequency and sound speed, got " +
                                std::to_string(snr_per_element) + ", " + std::to_string(rms_frequency_hz) + " Hz, " +
                                std::to_string(sound_speed_mps) + " m/s");
  }
  if (!(std::abs(u_array.norm() - 1.0) < 1e-6)) {
    throw std::invalid_argument("direction_crb needs a unit direction, got |u| = " + std::to_string(u_array.norm()));
  }
  const double k_rms = kTwoPi * rms_frequency_hz / sound_speed_mps;
  const Eigen::Matrix3d information = 2.0 * snr_per_element * k_rms * k_rms * geometry.scatter_m2();
  // Orthonormal tangent basis at u.
  const Eigen::Vector3d u = u_array.normalized();
  const Eigen::Vector3d seed = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> t;
  t.col(0) = u.cross(seed).normalized();
  t.col(1) = u.cross(t.col(0));
  const Eigen::Matrix2d tangent_information = t.transpose() * information * t;
  const double det = tangent_information.determinant();
  if (!(det > 1e-12 * tangent_information.trace() * tangent_information.trace())) {
    throw std::invalid_argument("direction_crb: the array cannot measure direction [" + std::to_string(u.x()) + ", " +
                                std::to_string(u.y()) + ", " + std::to_string(u.z()) + "] (in a planar array's plane)");
  }
  return t * tangent_information.inverse() * t.transpose();
}

}  // namespace usbl::array
