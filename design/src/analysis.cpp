#include <usbl/design/analysis.hpp>

#include <usbl/array/cycle_resolution.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/positioning/error_budget.hpp>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace usbl::design {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kSearchSigmas = array::CycleResolverSettings{}.search_sigmas;

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

// d(u_x, u_y, u_z)/d(u_x, u_y) for a unit vector below the array (u_z = -sqrt(1 - ux^2 - uy^2)).
Eigen::Matrix<double, 3, 2> unit_jacobian(const Eigen::Vector3d& u) {
  Eigen::Matrix<double, 3, 2> j;
  j << 1.0, 0.0, 0.0, 1.0, -u.x() / u.z(), -u.y() / u.z();
  return j;
}

// Rms angle between estimate and truth from the covariance of the unit direction.
double bearing_std_deg(const Eigen::Matrix3d& cov_u) {
  return std::sqrt(std::max(0.0, cov_u.trace())) * kRadToDeg;
}

}  // namespace

double envelope_timing_crb_s(double rms_bandwidth_hz, double snr_linear) {
  if (!(rms_bandwidth_hz > 0.0) || !(snr_linear > 0.0)) {
    throw std::invalid_argument("envelope_timing_crb_s needs a positive bandwidth and SNR, got " +
                                std::to_string(rms_bandwidth_hz) + " Hz and " + std::to_string(snr_linear));
  }
  return 1.0 / (kTwoPi * rms_bandwidth_hz * std::sqrt(2.0 * snr_linear));
}

CycleErrorModel::CycleErrorModel(const array::ArrayGeometry& geometry, double frequency_hz, double sound_speed_mps)
    : geometry_(geometry) {
  if (!(frequency_hz > 0.0) || !std::isfinite(frequency_hz) || !(sound_speed_mps > 0.0) ||
      !std::isfinite(sound_speed_mps)) {
    throw std::invalid_argument("cycle error model needs a positive frequency and sound speed, got " +
                                std::to_string(frequency_hz) + " Hz and " + std::to_string(sound_speed_mps) + " m/s");
  }
  const int n = geometry.element_count();
  const double c = sound_speed_mps;
  const double k = kTwoPi * frequency_hz / c;
  const Eigen::Matrix3Xd& p = geometry.elements_array_m();
  // Fine model of array::CycleResolver: psi_i = theta' + k p_i . u over the measured axes
  // (x, y for a planar array, whose common z folds into theta'; x, y, z for a 3-D one).
  dims_ = geometry.is_planar() ? 2 : 3;
  Eigen::MatrixXd b(n, dims_ + 1), a(n, dims_ + 1);
  for (int i = 0; i < n; ++i) {
    b(i, 0) = a(i, 0) = 1.0;
    b.row(i).tail(dims_) = k * p.col(i).head(dims_).transpose();
    a.row(i).tail(dims_) = -p.col(i).head(dims_).transpose() / c;
  }
  const Eigen::MatrixXd solver = (b.transpose() * b).inverse() * b.transpose();
  const Eigen::MatrixXd g_u = solver.bottomRows(dims_);
  const Eigen::MatrixXd p_perp = Eigen::MatrixXd::Identity(n, n) - b * solver;
  fine_gain_ = g_u * g_u.transpose();
  coarse_gain_ = (a.transpose() * a).inverse().bottomRightCorner(dims_, dims_);

  // Slips dn (element 0 fixed): element i's phase moves by k (p_i - p_0)_xy . du with
  // |du| <= 2 inside the visible region, so |dn_i| <= K_i = ceil(2 k |p_i - p_0|_xy / 2 pi), the
  // reach of the resolver's own search. Above kMaxSlips the largest ranges are trimmed (the
  // dropped slips are the farthest, whose terms are the smallest).
  constexpr double kMaxSlips = 300000.0;
  std::vector<int> reach(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    const double span = 2.0 * k * (p.col(i) - p.col(0)).head(dims_).norm() / kTwoPi;
    reach[static_cast<std::size_t>(i)] = std::max(1, static_cast<int>(std::ceil(span)));
  }
  auto count = [&] {
    double total = 1.0;
    for (int i = 1; i < n; ++i) total *= 2.0 * reach[static_cast<std::size_t>(i)] + 1.0;
    return total;
  };
  while (count() > kMaxSlips) {
    auto widest = std::max_element(reach.begin() + 1, reach.end());
    if (*widest <= 1) break;
    --*widest;
  }
  std::vector<int> dn(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i) dn[static_cast<std::size_t>(i)] = -reach[static_cast<std::size_t>(i)];
  min_slip_cosine_ = std::numeric_limits<double>::infinity();
  for (;;) {
    bool zero = true;
    Eigen::VectorXd shift(n);
    for (int i = 0; i < n; ++i) {
      shift(i) = kTwoPi * dn[static_cast<std::size_t>(i)];
      zero = zero && dn[static_cast<std::size_t>(i)] == 0;
    }
    if (!zero) {
      Slip s;
      s.shift_cosines = g_u * shift;
      s.residual_sq_rad2 = (p_perp * shift).squaredNorm();
      // A slip that leaves the direction unchanged (e.g. +1 cycle on both ends of one cross
      // baseline) only spoils the phase consistency: it can make the search ambiguous but not wrong.
      s.moves_direction = s.shift_cosines.norm() > 1e-9;
      if (s.moves_direction) min_slip_cosine_ = std::min(min_slip_cosine_, s.shift_cosines.norm());
      slips_.push_back(s);
    }
    int digit = 1;
    while (digit < n) {
      const auto sd = static_cast<std::size_t>(digit);
      if (++dn[sd] <= reach[sd]) break;
      dn[sd] = -reach[sd];
      ++digit;
    }
    if (digit >= n) break;
  }
}

CycleErrorProbability CycleErrorModel::probability(const Eigen::Ref<const Eigen::Vector3d>& u_array,
                                                   const CycleNoise& noise) const {
  if (!(noise.phase_sigma_true_rad > 0.0) || !(noise.phase_sigma_assumed_rad > 0.0) ||
      !(noise.arrival_sigma_true_s > 0.0) || !(noise.arrival_sigma_assumed_s > 0.0) ||
      !(noise.decision_margin >= 0.0)) {
    throw std::invalid_argument("cycle error model needs positive sigmas and a margin >= 0, got phase " +
                                std::to_string(noise.phase_sigma_true_rad) + "/" +
                                std::to_string(noise.phase_sigma_assumed_rad) + " rad, arrival " +
                                std::to_string(noise.arrival_sigma_true_s) + "/" +
                                std::to_string(noise.arrival_sigma_assumed_s) + " s");
  }
  const double var_phi_a = noise.phase_sigma_assumed_rad * noise.phase_sigma_assumed_rad;
  const double var_phi_t = noise.phase_sigma_true_rad * noise.phase_sigma_true_rad;
  const Eigen::MatrixXd info_assumed =
      (noise.arrival_sigma_assumed_s * noise.arrival_sigma_assumed_s * coarse_gain_).inverse();
  const Eigen::MatrixXd cov_true =
      noise.arrival_sigma_true_s * noise.arrival_sigma_true_s * coarse_gain_ + var_phi_t * fine_gain_;
  const Eigen::MatrixXd cov_fine_assumed = var_phi_a * fine_gain_;
  // The resolver only scores directions inside its unit-circle tolerance (planar) or near the
  // unit sphere (3-D), as in cycle_resolution.cpp.
  const bool planar = dims_ == 2;
  const double unit_tolerance =
      planar ? 1.0 + 3.0 * std::sqrt(cov_fine_assumed.trace())
             : 1.0 + kSearchSigmas *
                         std::sqrt(
                             Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(cov_fine_assumed).eigenvalues().maxCoeff());
  const Eigen::VectorXd u = u_array.head(dims_);
  const double margin = noise.decision_margin;
  CycleErrorProbability out;
  for (const auto& s : slips_) {
    const Eigen::VectorXd moved = u + s.shift_cosines;
    double norm_term = 0.0;  // 3-D: the resolver's (|u| - 1)^2 / var(|u|) of the slipped direction
    if (planar) {
      if (moved.norm() > unit_tolerance) continue;
    } else {
      if (std::abs(moved.norm() - 1.0) > unit_tolerance - 1.0) continue;
      const Eigen::VectorXd r = moved.normalized();
      norm_term = std::pow(moved.norm() - 1.0, 2) / r.dot(cov_fine_assumed * r);
    }
    const Eigen::VectorXd iv = info_assumed * s.shift_cosines;
    const double a = s.residual_sq_rad2 / var_phi_a;
    const double q = s.shift_cosines.dot(iv);
    const double var = 4.0 * var_phi_t * s.residual_sq_rad2 / (var_phi_a * var_phi_a) + 4.0 * iv.dot(cov_true * iv) +
                       4.0 * norm_term * var_phi_t / var_phi_a;
    const double mean = a + q + norm_term;
    const double sd = std::sqrt(var);
    if (s.moves_direction) {
      out.wrong_best += normal_cdf(-mean / sd);
      out.wrong += normal_cdf((-margin - mean) / sd);
    }
    out.unresolved += normal_cdf((margin - mean) / sd);
  }
  out.wrong_best = std::min(out.wrong_best, 1.0);
  out.wrong = std::min(out.wrong, 1.0);
  out.unresolved = std::min(std::max(out.unresolved, out.wrong), 1.0);
  return out;
}

CandidateAnalyzer::CandidateAnalyzer(const array::ArrayGeometry& geometry, const dsp::ReplySpec& reply,
                                     double sound_speed_mps, const ErrorSources& errors, const FrontEndModel& front_end)
    : geometry_(geometry),
      reply_(reply),
      sound_speed_mps_(sound_speed_mps),
      errors_(errors),
      front_end_(front_end),
      cycle_model_((reply.validate(), geometry), reply.centre_frequency_hz(), sound_speed_mps) {
  if (!(errors.phase_sigma_rad >= 0.0) || !(errors.sound_speed_sigma_mps >= 0.0) || !(errors.time_sigma_s >= 0.0) ||
      !(errors.element_position_sigma_m >= 0.0)) {
    throw std::invalid_argument("error sources must be >= 0, got phase " + std::to_string(errors.phase_sigma_rad) +
                                " rad, sound speed " + std::to_string(errors.sound_speed_sigma_mps) + " m/s, time " +
                                std::to_string(errors.time_sigma_s) + " s, element position " +
                                std::to_string(errors.element_position_sigma_m) + " m");
  }
  if (!(front_end.coarse_sigma_factor >= 1.0) || !(front_end.envelope_timing_factor > 0.0) ||
      !(front_end.decision_margin >= 0.0)) {
    throw std::invalid_argument("front-end model invalid: coarse_sigma_factor " +
                                std::to_string(front_end.coarse_sigma_factor) + ", envelope_timing_factor " +
                                std::to_string(front_end.envelope_timing_factor) + ", decision_margin " +
                                std::to_string(front_end.decision_margin));
  }
  moments_ = dsp::waveform_moments(reply);
}

PointAnalysis CandidateAnalyzer::analyse(double snr_db, const TargetSpec& target) const {
  if (!std::isfinite(snr_db)) throw std::invalid_argument("SNR must be finite, got " + std::to_string(snr_db));
  if (!(target.depth_m > 0.0) || !(target.horizontal_m >= 0.0)) {
    throw std::invalid_argument("target needs depth_m > 0 and horizontal_m >= 0, got " +
                                std::to_string(target.depth_m) + " and " + std::to_string(target.horizontal_m));
  }
  PointAnalysis out;
  out.snr_db = snr_db;
  const double snr = std::pow(10.0, snr_db / 10.0);
  const double c = sound_speed_mps_;
  const double f0 = reply_.centre_frequency_hz();
  const double k = kTwoPi * f0 / c;
  const int n = geometry_.element_count();
  const Eigen::Vector3d u = target.direction_array();
  const Eigen::Vector2d u_xy = u.head<2>();
  const double range_m = target.slant_range_m();
  const auto j = unit_jacobian(u);

  // Direction: least squares over the element phases, Cov = sigma_phi^2 / k^2 * S^-1 on the
  // measured axes, carried onto the unit sphere (array::direction_crb with phase-only data).
  const double var_phi_noise = 1.0 / (2.0 * snr);
  const double var_phi_extra = errors_.phase_sigma_rad * errors_.phase_sigma_rad +
                               std::pow(k * errors_.element_position_sigma_m, 2);  // k dp_i . u, |u| = 1
  auto phase_covariance = [&](double var_phi) {
    return array::direction_crb(geometry_, u, 1.0 / (2.0 * var_phi), f0, c);
  };
  const Eigen::Matrix3d cov_noise = phase_covariance(var_phi_noise);
  const double rel_c = errors_.sound_speed_sigma_mps / c;
  const Eigen::Matrix3d cov_random = phase_covariance(var_phi_noise + var_phi_extra);
  // lambda = c / f0 scales what the phases measure: a planar array's cosines by dC/C (the same
  // dC as in the range); a 3-D array's u is normalised, so only its range sees dC.
  const Eigen::Vector3d du_sound = geometry_.is_planar() ? Eigen::Vector3d(j * u_xy) : Eigen::Vector3d::Zero();
  const Eigen::Matrix3d cov_budget = cov_random + rel_c * rel_c * du_sound * du_sound.transpose();
  const Eigen::Matrix3d cov_crb = array::direction_crb(geometry_, u, snr, moments_.rms_frequency_hz, c);
  out.sigma_cos_x_noise = std::sqrt(cov_noise(0, 0));
  out.sigma_cos_y_noise = std::sqrt(cov_noise(1, 1));
  out.bearing_std_noise_deg = bearing_std_deg(cov_noise);
  out.bearing_std_budget_deg = bearing_std_deg(cov_budget);
  out.bearing_std_crb_deg = bearing_std_deg(cov_crb);

  // Range: R = c (t_rx - t_tx - turnaround) / 2 with t_rx the mean envelope arrival.
  const double sigma_t_crb = envelope_timing_crb_s(moments_.rms_bandwidth_hz, snr);
  out.envelope_timing_std_s = front_end_.envelope_timing_factor * sigma_t_crb;
  const double var_t_rx = out.envelope_timing_std_s * out.envelope_timing_std_s / n;
  const double var_range_random = 0.25 * c * c * (errors_.time_sigma_s * errors_.time_sigma_s + var_t_rx);
  out.range_std_m = std::sqrt(var_range_random + std::pow(range_m * rel_c, 2));

  // Position p = R u(u_xy): random part plus the sound-speed part, which moves R and u together.
  const Eigen::Vector3d g_sound = range_m * rel_c * (u + du_sound);
  const Eigen::Matrix3d cov_p =
      range_m * range_m * cov_random + var_range_random * u * u.transpose() + g_sound * g_sound.transpose();
  out.horizontal_std_m = std::sqrt(cov_p(0, 0) + cov_p(1, 1));
  out.vertical_std_m = std::sqrt(cov_p(2, 2));
  const double var_range_noise = 0.25 * c * c * var_t_rx;
  const Eigen::Matrix3d cov_p_noise = range_m * range_m * cov_noise + var_range_noise * u * u.transpose();
  out.horizontal_std_noise_m = std::sqrt(cov_p_noise(0, 0) + cov_p_noise(1, 1));
  out.vertical_std_noise_m = std::sqrt(cov_p_noise(2, 2));
  const double var_range_crb = 0.25 * c * c * sigma_t_crb * sigma_t_crb / n;
  const Eigen::Matrix3d cov_p_crb = range_m * range_m * cov_crb + var_range_crb * u * u.transpose();
  out.horizontal_std_crb_m = std::sqrt(cov_p_crb(0, 0) + cov_p_crb(1, 1));
  out.vertical_std_crb_m = std::sqrt(cov_p_crb(2, 2));

  // Eq. 31 as printed (cross only): pair phase error sqrt(2) x the element's, dd = dx_1 - dx_3.
  const auto& cross = geometry_.cross_pairs();
  if (cross) {
    positioning::ErrorBudgetInputs in;
    in.frequency_hz = f0;
    in.sound_speed_mps = c;
    in.round_trip_s = 2.0 * range_m / c;
    in.sigma_phase_rad = std::sqrt(2.0 * (var_phi_noise + errors_.phase_sigma_rad * errors_.phase_sigma_rad));
    in.sigma_sound_speed_mps = errors_.sound_speed_sigma_mps;
    in.sigma_time_s = std::sqrt(errors_.time_sigma_s * errors_.time_sigma_s + var_t_rx);
    in.sigma_baseline_m = std::sqrt(2.0) * errors_.element_position_sigma_m;
    // The cross's x axis carries pair 13 (+x minus -x), its y axis pair 24.
    in.baseline_m = cross->baseline_13_m;
    in.direction_cosine = u.x();
    out.eq31_relative_x = positioning::relative_position_error(in).relative_error;
    in.baseline_m = cross->baseline_24_m;
    in.direction_cosine = u.y();
    out.eq31_relative_y = positioning::relative_position_error(in).relative_error;
    out.eq31_horizontal_m = range_m * std::hypot(out.eq31_relative_x, out.eq31_relative_y);
  } else {
    out.eq31_relative_x = out.eq31_relative_y = out.eq31_horizontal_m = std::numeric_limits<double>::quiet_NaN();
  }

  // Cycle search: the resolver assumes 1/sqrt(2 SNR) and coarse_sigma_factor x the timing CRB.
  CycleNoise noise;
  noise.phase_sigma_assumed_rad = std::sqrt(var_phi_noise);
  noise.phase_sigma_true_rad = std::sqrt(var_phi_noise + var_phi_extra);
  noise.arrival_sigma_assumed_s = front_end_.coarse_sigma_factor * sigma_t_crb;
  noise.arrival_sigma_true_s = out.envelope_timing_std_s;
  noise.decision_margin = front_end_.decision_margin;
  out.cycle = cycle_model_.probability(u, noise);
  return out;
}

}  // namespace usbl::design
