#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/wahba.hpp>
#include <usbl/core/units.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace usbl::calibration {

using positioning::InstallationAngles;

std::string_view to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::none: return "none";
    case RobustLoss::huber: return "huber";
    case RobustLoss::cauchy: return "cauchy";
  }
  return "unknown";
}

LeastSquaresEstimator::LeastSquaresEstimator(LeastSquaresConfig config) : config_(std::move(config)) {
  config_.noise.validate();
  config_.variance_components.validate();
  if (!(config_.robust_threshold > 0.0)) {
    throw std::invalid_argument("LeastSquaresConfig.robust_threshold must be > 0, got " +
                                std::to_string(config_.robust_threshold));
  }
  if (!(config_.rejection_threshold > 0.0)) {
    throw std::invalid_argument("LeastSquaresConfig.rejection_threshold must be > 0, got " +
                                std::to_string(config_.rejection_threshold));
  }
  if (!(config_.navigation_correlation_time_s >= 0.0) || !std::isfinite(config_.navigation_correlation_time_s)) {
    throw std::invalid_argument("LeastSquaresConfig.navigation_correlation_time_s must be finite and >= 0, got " +
                                std::to_string(config_.navigation_correlation_time_s));
  }
  if (config_.max_iterations < 1) {
    throw std::invalid_argument("LeastSquaresConfig.max_iterations must be >= 1, got " +
                                std::to_string(config_.max_iterations));
  }
  if (!(config_.horizon_margin_sigmas >= 0.0) || !std::isfinite(config_.horizon_margin_sigmas)) {
    throw std::invalid_argument("LeastSquaresConfig.horizon_margin_sigmas must be finite and >= 0, got " +
                                std::to_string(config_.horizon_margin_sigmas));
  }
  if (!(config_.step_tolerance > 0.0)) {
    throw std::invalid_argument("LeastSquaresConfig.step_tolerance must be > 0, got " +
                                std::to_string(config_.step_tolerance));
  }
  (void)assess_geometry(ObservationSet{}, config_.geometry);
}

namespace {

// Median of the chi distribution with 3 degrees of freedom: the robust scale of a whitened
// 3-vector norm is median(norm) / 1.5382.
constexpr double kChi3Median = 1.5381722;
constexpr int kMaxActive = 9;  // 3 angles + 3 transponder + scale + 2 lever arm

// d/dtheta of rot(theta) = K rot(theta) with K the axis' skew matrix.
Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d k;
  k << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return k;
}

struct Layout {
  int n_params = 3;
  std::vector<int> transponder_offset;  // -1: position held
  int scale_index = -1;
  int lever_index = -1;
};

struct State {
  InstallationAngles angles;
  std::vector<std::optional<Eigen::Vector3d>> positions;
  double range_scale = 1.0;
  Eigen::Vector3d lever_arm_vessel_m = Eigen::Vector3d::Zero();
  // With a sound-velocity profile each observation carries its ray-traced prediction
  // (observations.hpp), used as it is instead of recomputing P^B from the position.
  bool predictions_held = false;
  // The nominal mounting, fixed: the angles are the misalignment on top of it (frames.hpp).
  Eigen::Matrix3d C_nominal = Eigen::Matrix3d::Identity();
};

// C_B^U at a state: nominal mounting times misalignment.
Eigen::Matrix3d C_of(const State& s) {
  return s.C_nominal * positioning::C_array_from_vessel(s.angles);
}

State apply_step(const State& s, const Layout& layout, const Eigen::VectorXd& step) {
  State out = s;
  out.angles.heading_rad += step(0);
  out.angles.pitch_rad += step(1);
  out.angles.roll_rad += step(2);
  for (std::size_t t = 0; t < layout.transponder_offset.size(); ++t) {
    const int off = layout.transponder_offset[t];
    if (off >= 0) *out.positions[t] += step.segment<3>(off);
  }
  if (layout.scale_index >= 0) out.range_scale += step(layout.scale_index);
  if (layout.lever_index >= 0) {
    out.lever_arm_vessel_m.x() += step(layout.lever_index);
    out.lever_arm_vessel_m.y() += step(layout.lever_index + 1);
  }
  return out;
}

// The model of one fix in the measured quantities: the predicted direction cosines are the
// components of the unit vector C_B^U P^B / |P^B| and the predicted range is k |P^B|. The
// residuals are formed there, where the front end's errors are additive and zero-mean; a z
// derived from noisy cosines is never used.
struct FixModel {
  Eigen::Vector3d p_vessel_m;  // predicted P^B
  Eigen::Vector3d v;           // C_B^U P^B
  double range_m = 0.0;        // |P^B|
  Eigen::Vector3d predicted;   // (cos_x, cos_y, k |P^B|)
};

FixModel model_fix(const Observation& o, const State& s, const Eigen::Matrix3d& C) {
  FixModel m;
  // A moving reference is where its track puts it at its reply time (reference_track.hpp).
  const Eigen::Vector3d& target_local_m =
      o.reference_local_m ? *o.reference_local_m : *s.positions[o.transponder_index];
  m.p_vessel_m = s.predictions_held
                     ? o.p_vessel_m
                     : Eigen::Vector3d(o.C_local_from_vessel.transpose() * (target_local_m - o.origin_local_m) -
                                       s.lever_arm_vessel_m);
  m.v = C * m.p_vessel_m;
  // A transponder at the array's centre has no direction; the floor only keeps the numbers finite.
  m.range_m = std::max(m.p_vessel_m.norm(), 1e-9);
  m.predicted = Eigen::Vector3d(m.v.x() / m.range_m, m.v.y() / m.range_m, s.range_scale * m.range_m);
  return m;
}

Eigen::Vector3d measured_vector(const Observation& o) {
  const AcousticMeasurement m = acoustic_measurement(o);
  return {m.cos_x, m.cos_y, m.range_at_rx_m};
}

// d(predicted measurement)/d(P^B): the cosines through the unit vector's derivative
// C (I - w w^T) / |P^B| (w = P^B / |P^B|), the range through k w^T.
Eigen::Matrix3d measurement_jacobian_vessel(const Eigen::Matrix3d& C, const FixModel& m, double range_scale) {
  const Eigen::Vector3d w = m.p_vessel_m / m.range_m;
  const Eigen::Matrix3d unit = C * (Eigen::Matrix3d::Identity() - w * w.transpose()) / m.range_m;
  Eigen::Matrix3d A;
  A.row(0) = unit.row(0);
  A.row(1) = unit.row(1);
  A.row(2) = range_scale * w.transpose();
  return A;
}

// Covariance factor of two fixes' navigation errors (times the NoiseModel's RTK covariance):
// sum over their records of weight x weight x the records' correlation.
double navigation_covariance_factor(const Observation& a, const Observation& b, NavigationErrors model,
                                    double correlation_time_s) {
  if (model == NavigationErrors::per_fix) return &a == &b ? 1.0 : 0.0;
  const std::size_t ia[2] = {a.nav_record, a.nav_record + 1}, ib[2] = {b.nav_record, b.nav_record + 1};
  const double ta[2] = {a.nav_record_time_s, a.nav_next_record_time_s},
               tb[2] = {b.nav_record_time_s, b.nav_next_record_time_s};
  const double wa[2] = {1.0 - a.nav_fraction, a.nav_fraction}, wb[2] = {1.0 - b.nav_fraction, b.nav_fraction};
  double sum = 0.0;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const double rho = ia[i] == ib[j]             ? 1.0
                         : correlation_time_s > 0.0 ? std::exp(-std::abs(ta[i] - tb[j]) / correlation_time_s)
                                                    : 0.0;
      sum += wa[i] * wb[j] * rho;
    }
  }
  return sum;
}

// A moving reference's track error, its own term beside the vessel's navigation error: it
// moves the predicted P^B by C_G^B dP_T as the vessel's error does by -C_G^B dp, so it enters
// through the same M; independent of the vessel's (another receiver), of the other fixes'
// (the track's records are taken as independent, and a ping interval spans several).
Eigen::Matrix3d reference_covariance_measured(const Observation& o, const Eigen::Matrix3d& M,
                                              const Eigen::Matrix3d& navigation_covariance_local) {
  if (!o.reference_local_m) return Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d sigma_local = o.reference_covariance_local
                                          ? *o.reference_covariance_local
                                          : Eigen::Matrix3d(o.reference_variance_factor * navigation_covariance_local);
  return M * sigma_local * M.transpose();
}

// The information matrices of the fixes in the measured quantities: the inverse of the
// acoustic covariance diag(sc^2, sc^2, sR^2) plus the RTK error of the vessel position,
// diag(sh^2, sh^2, sv^2) in G, propagated into (cos_x, cos_y, range) through
// d(measurement)/d(p^G) = -A C_G^B.
std::vector<Eigen::Matrix3d> information_matrices(const ObservationSet& set, const std::vector<std::size_t>& used,
                                                  const State& s, const NoiseModel& noise,
                                                  NavigationErrors model = NavigationErrors::per_fix,
                                                  double correlation_time_s = 0.0) {
  const Eigen::Matrix3d C = C_of(s);
  const Eigen::Matrix3d sigma_local = navigation_covariance_local(noise);
  std::vector<Eigen::Matrix3d> info(used.size());
  for (std::size_t j = 0; j < used.size(); ++j) {
    const auto& o = set.observations[used[j]];
    const FixModel m = model_fix(o, s, C);
    const Eigen::Matrix3d M = measurement_jacobian_vessel(C, m, s.range_scale) * o.C_local_from_vessel.transpose();
    const double nav_factor = navigation_covariance_factor(o, o, model, correlation_time_s);
    Eigen::Matrix3d sigma =
        acoustic_covariance_measured(noise, o.direction_cosine_sigma) + nav_factor * (M * sigma_local * M.transpose());
    sigma += reference_covariance_measured(o, M, sigma_local);
    info[j] = sigma.inverse();
  }
  return info;
}

struct Normal {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double cost = 0.0;
};

// Whitened residual norms of the used fixes.
std::vector<double> whitened_norms(const ObservationSet& set, const std::vector<std::size_t>& used,
                                   const std::vector<Eigen::Matrix3d>& info, const State& s) {
  const Eigen::Matrix3d C = C_of(s);
  std::vector<double> e(used.size());
  for (std::size_t j = 0; j < used.size(); ++j) {
    const auto& o = set.observations[used[j]];
    const Eigen::Vector3d r = measured_vector(o) - model_fix(o, s, C).predicted;
    e[j] = std::sqrt(std::max(0.0, r.dot(info[j] * r)));
  }
  return e;
}

// The rotation C_B^U at a state and its derivatives by the three angles, formed once;
// C(alpha) = rot_z(-alpha), C(beta) = rot_x(-beta), C(gamma) = rot_y(gamma).
struct Rotations {
  Eigen::Matrix3d C;
  Eigen::Matrix3d dC[3];
  explicit Rotations(const State& s) {
    const auto& angles = s.angles;
    const Eigen::Matrix3d Ch = positioning::C_array_from_vessel_heading(angles.heading_rad);
    const Eigen::Matrix3d Cp = positioning::C_array_from_vessel_pitch(angles.pitch_rad);
    const Eigen::Matrix3d Cr = positioning::C_array_from_vessel_roll(angles.roll_rad);
    const Eigen::Matrix3d& N = s.C_nominal;
    C = N * Cr * Cp * Ch;
    dC[0] = N * Cr * Cp * (-skew(Eigen::Vector3d::UnitZ()) * Ch);
    dC[1] = N * Cr * (-skew(Eigen::Vector3d::UnitX()) * Cp) * Ch;
    dC[2] = N * (skew(Eigen::Vector3d::UnitY()) * Cr) * Cp * Ch;
  }
};

Normal normal_equations(const ObservationSet& set, const std::vector<std::size_t>& used,
                        const std::vector<Eigen::Matrix3d>& info, const std::vector<double>& weight, const State& s,
                        const Layout& layout) {
  const Rotations R(s);
  const Eigen::Matrix3d& C = R.C;
  const double k = s.range_scale;
  Normal out;
  out.H = Eigen::MatrixXd::Zero(layout.n_params, layout.n_params);
  out.g = Eigen::VectorXd::Zero(layout.n_params);
  Eigen::Matrix<double, 3, kMaxActive> J;
  int index[kMaxActive];
  Eigen::Matrix3d H3 = Eigen::Matrix3d::Zero();  // angle block, accumulated separately
  Eigen::Vector3d g3 = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < used.size(); ++j) {
    const double w = weight[j];
    if (w <= 0.0) continue;
    const auto& o = set.observations[used[j]];
    const FixModel m = model_fix(o, s, C);
    const Eigen::Vector3d r = measured_vector(o) - m.predicted;
    // J = d(predicted measurement)/d(parameters); the residual is measured - predicted. The
    // rotations do not change |P^B|, so the angles move the cosines only.
    const double inv_range = 1.0 / m.range_m;
    int n = 0;
    const auto angle_column = [&](const Eigen::Matrix3d& dC) {
      const Eigen::Vector3d dv = dC * m.p_vessel_m;
      return Eigen::Vector3d(dv.x() * inv_range, dv.y() * inv_range, 0.0);
    };
    J.col(n) = angle_column(R.dC[0]);
    index[n++] = 0;
    J.col(n) = angle_column(R.dC[1]);
    index[n++] = 1;
    J.col(n) = angle_column(R.dC[2]);
    index[n++] = 2;
    const int off = layout.transponder_offset[o.transponder_index];
    const bool needs_A = off >= 0 || layout.lever_index >= 0;
    const Eigen::Matrix3d A = needs_A ? measurement_jacobian_vessel(C, m, k) : Eigen::Matrix3d::Zero();
    if (off >= 0) {
      J.block<3, 3>(0, n) = A * o.C_local_from_vessel.transpose();
      for (int c = 0; c < 3; ++c) index[n++] = off + c;
    }
    if (layout.scale_index >= 0) {
      J.col(n) = Eigen::Vector3d(0.0, 0.0, m.range_m);
      index[n++] = layout.scale_index;
    }
    if (layout.lever_index >= 0) {
      J.col(n) = -A.col(0);
      index[n++] = layout.lever_index;
      J.col(n) = -A.col(1);
      index[n++] = layout.lever_index + 1;
    }
    // Fixed-size products (unused columns are zero): dynamic-size blocks would send these
    // tiny products through Eigen's general matrix kernel, several times slower.
    if (n == 3) {
      // Angles only (the common case): 3x3 products.
      const Eigen::Matrix3d J3 = J.leftCols<3>();
      const Eigen::Matrix3d JtW3 = J3.transpose() * info[j];
      H3.noalias() += w * (JtW3 * J3);
      g3.noalias() += w * (JtW3 * r);
    } else if (n == 6) {
      // Angles and one transponder position (unsurveyed transponders).
      const Eigen::Matrix<double, 3, 6> J6 = J.leftCols<6>();
      const Eigen::Matrix<double, 6, 3> JtW6 = J6.transpose() * info[j];
      const Eigen::Matrix<double, 6, 6> JtWJ6 = JtW6 * J6;
      const Eigen::Matrix<double, 6, 1> JtWr6 = JtW6 * r;
      for (int a = 0; a < 6; ++a) {
        out.g(index[a]) += w * JtWr6(a);
        for (int b = 0; b < 6; ++b) out.H(index[a], index[b]) += w * JtWJ6(a, b);
      }
    } else {
      for (int c = n; c < kMaxActive; ++c) J.col(c).setZero();
      const Eigen::Matrix<double, kMaxActive, 3> JtW = J.transpose() * info[j];
      const Eigen::Matrix<double, kMaxActive, 1> JtWr = JtW * r;
      const Eigen::Matrix<double, kMaxActive, kMaxActive> JtWJ = JtW * J;
      for (int a = 0; a < n; ++a) {
        out.g(index[a]) += w * JtWr(a);
        for (int b = 0; b < n; ++b) out.H(index[a], index[b]) += w * JtWJ(a, b);
      }
    }
    out.cost += w * r.dot(info[j] * r);
  }
  out.H.topLeftCorner<3, 3>() += H3;
  out.g.head<3>() += g3;
  return out;
}

// d(predicted measurement)/d(parameters) of one fix (the columns normal_equations() builds
// sparsely; JMatrix is Matrix3d for the angles alone, else MatrixXd), and
// d(measurement)/d(vessel position in G) up to sign.
template <typename JMatrix>
void fix_jacobians(const Observation& o, const State& s, const Layout& layout, const Rotations& R, JMatrix& J,
                   Eigen::Matrix3d& M_nav) {
  const FixModel m = model_fix(o, s, R.C);
  const Eigen::Matrix3d A = measurement_jacobian_vessel(R.C, m, s.range_scale);
  J = JMatrix::Zero(3, layout.n_params);
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d dv = R.dC[a] * m.p_vessel_m;
    J.col(a) = Eigen::Vector3d(dv.x() / m.range_m, dv.y() / m.range_m, 0.0);
  }
  if constexpr (!std::is_same_v<JMatrix, Eigen::Matrix3d>) {
    const int off = layout.transponder_offset[o.transponder_index];
    if (off >= 0) J.template block<3, 3>(0, off) = A * o.C_local_from_vessel.transpose();
    if (layout.scale_index >= 0) J.col(layout.scale_index) = Eigen::Vector3d(0.0, 0.0, m.range_m);
    if (layout.lever_index >= 0) {
      J.col(layout.lever_index) = -A.col(0);
      J.col(layout.lever_index + 1) = -A.col(1);
    }
  }
  M_nav = A * o.C_local_from_vessel.transpose();
}

// Cross terms sum_{a != b} c_ab G_a Sigma_nav G_b^T, G = J^T W M_nav, c_ab the two fixes'
// navigation covariance factor (NavigationErrors::per_record), over the used fixes. GMatrix is
// Matrix3d for the angles alone (no allocation per fix: 1e6 fixes), MatrixXd otherwise.
template <typename GMatrix>
Eigen::MatrixXd shared_navigation_terms_as(const ObservationSet& set, const std::vector<std::size_t>& used,
                                           const std::vector<Eigen::Matrix3d>& info, const std::vector<double>& weight,
                                           const State& s, const Layout& layout, const NoiseModel& noise,
                                           double correlation_time_s, std::size_t* pairs) {
  std::vector<std::size_t> order;
  for (std::size_t j = 0; j < used.size(); ++j) {
    if (weight[j] > 0.0) order.push_back(j);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return set.observations[used[a]].t_rx_s < set.observations[used[b]].t_rx_s;
  });
  std::vector<GMatrix> G(order.size());
  const Rotations rotations(s);
  GMatrix J;
  Eigen::Matrix3d M_nav;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t j = order[k];
    fix_jacobians(set.observations[used[j]], s, layout, rotations, J, M_nav);
    G[k] = J.transpose() * info[j] * M_nav;
  }
  const Eigen::Matrix3d sigma_local = navigation_covariance_local(noise);
  GMatrix B = GMatrix::Zero(layout.n_params, layout.n_params);
  // Records further apart than 7 correlation times (exp(-7) < 1e-3) are taken as independent.
  const double reach_s = 7.0 * correlation_time_s;
  for (std::size_t a = 0; a < order.size(); ++a) {
    const Observation& oa = set.observations[used[order[a]]];
    const GMatrix GaS = G[a] * sigma_local;
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const Observation& ob = set.observations[used[order[b]]];
      const bool shares_record = ob.nav_record <= oa.nav_record + 1;
      if (!shares_record && ob.nav_record_time_s - oa.nav_next_record_time_s > reach_s) break;
      const double factor = navigation_covariance_factor(oa, ob, NavigationErrors::per_record, correlation_time_s);
      if (factor <= 0.0) continue;
      const GMatrix cross = factor * (GaS * G[b].transpose());
      B += cross + cross.transpose();
      ++*pairs;
    }
  }
  return B;
}

Eigen::MatrixXd shared_navigation_terms(const ObservationSet& set, const std::vector<std::size_t>& used,
                                        const std::vector<Eigen::Matrix3d>& info, const std::vector<double>& weight,
                                        const State& s, const Layout& layout, const NoiseModel& noise,
                                        NavigationErrors model, double correlation_time_s, std::size_t* pairs) {
  *pairs = 0;
  if (model != NavigationErrors::per_record) return Eigen::MatrixXd::Zero(layout.n_params, layout.n_params);
  if (layout.n_params == 3) {
    return shared_navigation_terms_as<Eigen::Matrix3d>(set, used, info, weight, s, layout, noise, correlation_time_s,
                                                       pairs);
  }
  return shared_navigation_terms_as<Eigen::MatrixXd>(set, used, info, weight, s, layout, noise, correlation_time_s,
                                                     pairs);
}

double median_of(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

double loss_weight(RobustLoss loss, double threshold, double x) {
  switch (loss) {
    case RobustLoss::none: return 1.0;
    case RobustLoss::huber: return x <= threshold ? 1.0 : threshold / x;
    case RobustLoss::cauchy: return 1.0 / (1.0 + (x / threshold) * (x / threshold));
  }
  return 1.0;
}

// One Gauss-Newton solve with halving when the weighted cost grows; returns the step taken.
Eigen::VectorXd gauss_newton_step(const ObservationSet& set, const std::vector<std::size_t>& used,
                                  const std::vector<Eigen::Matrix3d>& info, const std::vector<double>& weight,
                                  const Layout& layout, State& s, Normal* normal_out,
                                  std::vector<double>* norms_after = nullptr) {
  // norms_after: the whitened norms at the new state when they were computed (else emptied),
  // so the next reweighting need not recompute them.
  if (norms_after) norms_after->clear();
  const Normal normal = normal_equations(set, used, info, weight, s, layout);
  if (normal_out) *normal_out = normal;
  Eigen::VectorXd step = normal.H.ldlt().solve(normal.g);
  if (!step.allFinite()) return Eigen::VectorXd::Zero(layout.n_params);
  // Predicted decrease of the cost, g^T step. When it is a tiny fraction of the cost the
  // linear model is exact to rounding and comparing costs would only compare rounding errors.
  if (normal.g.dot(step) < 1e-9 * normal.cost) {
    s = apply_step(s, layout, step);
    return step;
  }
  for (int halving = 0; halving < 10; ++halving) {
    const State trial = apply_step(s, layout, step);
    auto e = whitened_norms(set, used, info, trial);
    double cost = 0.0;
    for (std::size_t j = 0; j < used.size(); ++j) cost += weight[j] * e[j] * e[j];
    if (cost <= normal.cost * (1.0 + 1e-12) + 1e-300) {
      s = trial;
      if (norms_after) *norms_after = e;
      return step;
    }
    step *= 0.5;
  }
  return Eigen::VectorXd::Zero(layout.n_params);
}

// A step is negligible when below the absolute tolerance or a small fraction of the
// parameter's model sigma (sqrt of H^-1): with 1e6 fixes rounding in the sums stops an
// absolute tolerance from ever being met, while a step of 1e-6 sigma changes nothing.
bool negligible(const Eigen::VectorXd& step, const Eigen::MatrixXd& H, double tolerance, double fraction_of_sigma) {
  const Eigen::VectorXd model_sigma = H.inverse().diagonal().cwiseMax(0.0).cwiseSqrt();
  for (int j = 0; j < step.size(); ++j) {
    if (!(std::abs(step(j)) < std::max(tolerance, fraction_of_sigma * model_sigma(j)))) return false;
  }
  return true;
}

std::vector<std::string> parameter_names(const ObservationSet& set, const Layout& layout) {
  std::vector<std::string> names(layout.n_params);
  names[0] = "heading";
  names[1] = "pitch";
  names[2] = "roll";
  for (std::size_t t = 0; t < layout.transponder_offset.size(); ++t) {
    const int off = layout.transponder_offset[t];
    if (off < 0) continue;
    names[off] = set.transponder_ids[t] + " east";
    names[off + 1] = set.transponder_ids[t] + " north";
    names[off + 2] = set.transponder_ids[t] + " up";
  }
  if (layout.scale_index >= 0) names[layout.scale_index] = "range scale";
  if (layout.lever_index >= 0) {
    names[layout.lever_index] = "lever arm x";
    names[layout.lever_index + 1] = "lever arm y";
  }
  return names;
}

// Which parameters are estimated: the angles, every unsurveyed transponder with fixes (and the
// surveyed ones on request), the range scale and the horizontal lever arm on request.
struct Plan {
  Layout layout;
  bool any_surveyed_used = false;
  bool held = false;  // ray-traced predictions (a sound-velocity profile)
  std::string held_notes;
};

Plan plan_parameters(const ObservationSet& set, const LeastSquaresConfig& config) {
  Plan plan;
  const std::size_t n_transponders = set.transponder_ids.size();
  Layout& layout = plan.layout;
  layout.transponder_offset.assign(n_transponders, -1);
  std::vector<std::size_t> fix_count(n_transponders, 0);
  for (const auto& o : set.observations) {
    if (o.transponder_index < n_transponders) ++fix_count[o.transponder_index];
  }
  plan.held = set.sound_velocity.has_value();
  for (std::size_t t = 0; t < n_transponders; ++t) {
    if (fix_count[t] == 0) continue;
    const bool moving = t < set.transponder_moving.size() && set.transponder_moving[t];
    const bool surveyed = set.transponder_positions_local_m[t].has_value() || moving;
    plan.any_surveyed_used = plan.any_surveyed_used || surveyed;
    if (plan.held || moving)
      continue;  // a moving reference's positions come from its track  // ray-traced predictions: positions held,
                 // unsurveyed transponders unused
    if (!surveyed || config.estimate_transponder_positions) {
      layout.transponder_offset[t] = layout.n_params;
      layout.n_params += 3;
    }
  }
  if (config.estimate_range_scale) layout.scale_index = layout.n_params++;
  if (config.estimate_horizontal_lever_arm && !plan.held) {
    layout.lever_index = layout.n_params;
    layout.n_params += 2;
  }
  if (plan.held && (config.estimate_transponder_positions || config.estimate_horizontal_lever_arm)) {
    plan.held_notes =
        "with a sound-velocity profile the transponder positions and the lever arm are held at their "
        "surveyed and configured values (not estimated); ";
  }
  return plan;
}

// The starting point: the closed form (or the given angles), then the unsurveyed transponders
// at the median of their observed positions (robust to outliers).
State starting_state(const ObservationSet& set, const LeastSquaresConfig& config, const Plan& plan) {
  State state;
  state.angles = set.installation.angles;
  state.C_nominal = positioning::C_array_from_vessel_nominal(set.installation.mounting);
  state.lever_arm_vessel_m = set.installation.lever_arm_vessel_m;
  state.predictions_held = plan.held;
  if (config.initial_angles) {
    state.angles = *config.initial_angles;
  } else if (plan.any_surveyed_used) {
    WahbaConfig wahba_config;
    wahba_config.geometry = config.geometry;
    const auto closed = WahbaEstimator(wahba_config).estimate(set);
    if (closed.status == CalibrationStatus::ok) state.angles = closed.angles;
  }
  state.positions = set.transponder_positions_local_m;
  const Eigen::Matrix3d C_vessel_from_array = C_of(state).transpose();
  for (std::size_t t = 0; t < set.transponder_ids.size(); ++t) {
    if (plan.layout.transponder_offset[t] < 0 || state.positions[t]) continue;
    std::vector<double> east, north, up;
    for (const auto& o : set.observations) {
      if (o.transponder_index != t) continue;
      const Eigen::Vector3d p =
          o.origin_local_m + o.C_local_from_vessel * (C_vessel_from_array * o.p_array_m + state.lever_arm_vessel_m);
      east.push_back(p.x());
      north.push_back(p.y());
      up.push_back(p.z());
    }
    state.positions[t] = Eigen::Vector3d(median_of(east), median_of(north), median_of(up));
  }
  return state;
}

// The sine of the smallest angle off the array plane, on the transponders' side, a fix may be predicted at.
double horizon_sine(const LeastSquaresConfig& config) {
  return std::sqrt(2.0 * config.horizon_margin_sigmas * config.noise.direction_cosine_sigma);
}

// Near the array plane the front end loses the fixes whose noise pushes cx^2 + cy^2 past 1
// (1 - |c|^2 = s^2 against a radial noise of sigma(cos): lost when it exceeds s^2 / 2), so
// the fixes it keeps there are biased toward the vertical. Leaves that band out, chosen from
// the prediction at the starting point, never from the fix's own noisy cosines; returns how
// many fixes it left out.
std::size_t drop_near_horizon(const ObservationSet& set, const State& state, double s_min,
                              std::vector<std::size_t>& used) {
  const Eigen::Matrix3d C = C_of(state);
  // Off-plane sine on the side of the array plane the transponders are configured to be.
  const double side = positioning::z_sign(positioning::target_half_space(set.installation.mounting));
  const auto before = used.size();
  used.erase(std::remove_if(used.begin(), used.end(),
                            [&](std::size_t i) {
                              const FixModel m = model_fix(set.observations[i], state, C);
                              return side * m.v.z() / m.range_m < s_min;
                            }),
             used.end());
  return before - used.size();
}

// The fixes' weights and the iterations' bookkeeping, shared by the robust and final phases.
struct Solve {
  std::vector<Eigen::Matrix3d> info;
  std::vector<double> weight;
  std::vector<bool> inlier;
  int iterations = 0;
  double scale = 1.0;
  Normal normal;
  bool converged = false;
};

std::vector<Eigen::Matrix3d> information_at(const ObservationSet& set, const std::vector<std::size_t>& used,
                                            const State& state, const LeastSquaresConfig& config) {
  return information_matrices(set, used, state, config.noise, config.navigation_errors,
                              config.navigation_correlation_time_s);
}

// Robust phase: iteratively reweighted Gauss-Newton with rejection beyond the threshold.
void robust_iterations(const ObservationSet& set, const std::vector<std::size_t>& used, const Layout& layout,
                       const LeastSquaresConfig& config, State& state, Solve& solve) {
  std::vector<double> e;
  for (; solve.iterations < config.max_iterations; ++solve.iterations) {
    if (e.empty()) e = whitened_norms(set, used, solve.info, state);
    std::vector<double> kept;
    kept.reserve(e.size());
    for (std::size_t j = 0; j < e.size(); ++j) {
      if (solve.inlier[j]) kept.push_back(e[j]);
    }
    // Floor: residuals far below the noise model (noise-free data) must not make ordinary
    // fixes look like outliers; the model may overstate the noise up to 100 times.
    solve.scale = std::max(median_of(kept) / kChi3Median, 0.01);
    bool changed = false;
    for (std::size_t j = 0; j < e.size(); ++j) {
      const bool keep = e[j] / solve.scale <= config.rejection_threshold;
      changed = changed || keep != solve.inlier[j];
      solve.inlier[j] = keep;
      solve.weight[j] = keep ? loss_weight(config.loss, config.robust_threshold, e[j] / solve.scale) : 0.0;
    }
    Normal robust_normal;
    const Eigen::VectorXd step =
        gauss_newton_step(set, used, solve.info, solve.weight, layout, state, &robust_normal, &e);
    if (solve.iterations == 0) {
      solve.info = information_at(set, used, state, config);  // at a state near the optimum
      e.clear();
    }
    if (!changed && negligible(step, robust_normal.H, config.step_tolerance, 1e-3)) {
      ++solve.iterations;
      break;
    }
  }
}

// Final phase: plain weighted least squares on the kept fixes. After a negligible step the
// last normal equations stand for the estimate's covariance.
void final_solve(const ObservationSet& set, const std::vector<std::size_t>& used, const Layout& layout,
                 const LeastSquaresConfig& config, State& state, Solve& solve) {
  for (std::size_t j = 0; j < used.size(); ++j) solve.weight[j] = solve.inlier[j] ? 1.0 : 0.0;
  for (int final_iteration = 0; final_iteration < config.max_iterations; ++final_iteration, ++solve.iterations) {
    const Eigen::VectorXd step = gauss_newton_step(set, used, solve.info, solve.weight, layout, state, &solve.normal);
    if (negligible(step, solve.normal.H, config.step_tolerance, 1e-6)) {
      solve.converged = true;
      ++solve.iterations;
      break;
    }
  }
  if (!solve.converged) solve.normal = normal_equations(set, used, solve.info, solve.weight, state, layout);
}

// The estimate, the fixes kept and the posterior variance factor into the result.
void fill_estimate(const ObservationSet& set, const std::vector<std::size_t>& used, const Layout& layout,
                   const State& state, const Solve& solve, LeastSquaresResult& result) {
  result.iterations = solve.iterations;
  result.angles = state.angles;
  result.transponder_positions_local_m = state.positions;
  result.range_scale = state.range_scale;
  result.lever_arm_vessel_m = state.lever_arm_vessel_m;
  result.inlier.assign(set.observations.size(), false);
  for (std::size_t j = 0; j < used.size(); ++j) {
    result.inlier[used[j]] = solve.inlier[j];
    result.fixes_used += solve.inlier[j] ? 1U : 0U;
  }
  result.fixes_rejected = set.observations.size() - result.fixes_used;
  result.robust_scale = solve.scale;
  const double dof = 3.0 * static_cast<double>(result.fixes_used) - layout.n_params;
  result.posterior_variance_factor = dof > 0.0 ? solve.normal.cost / dof : 1.0;
}

// Observability of the information matrix, normalised to unit diagonal: false (status and
// message set, naming the parameters) when the fixes cannot determine every parameter.
bool check_observability(const Eigen::MatrixXd& H, int n_params, std::ostringstream& notes,
                         LeastSquaresResult& result) {
  const Eigen::VectorXd diag = H.diagonal();
  if ((diag.array() <= 0.0).any()) {
    result.status = CalibrationStatus::unobservable;
    for (int a = 0; a < n_params; ++a) {
      if (diag(a) <= 0.0) notes << "the fixes carry no information on " << result.parameter_names[a] << "; ";
    }
    result.message = notes.str();
    return false;
  }
  const Eigen::VectorXd d = diag.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Hn = d.asDiagonal() * H * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hn);
  if (eig.eigenvalues()(0) < 1e-10) {
    result.status = CalibrationStatus::unobservable;
    notes << "the track cannot separate";
    const Eigen::VectorXd v = eig.eigenvectors().col(0);
    const char* sep = " ";
    for (int a = 0; a < n_params; ++a) {
      if (std::abs(v(a)) > 0.3) {
        notes << sep << result.parameter_names[a];
        sep = " from ";
      }
    }
    notes << " (they change the fixes the same way); sail other headings and distances, or hold some fixed";
    result.message = notes.str();
    return false;
  }
  return true;
}

// The covariance and the sigmas of every parameter.
void fill_covariance(const ObservationSet& set, const std::vector<std::size_t>& used, const Layout& layout,
                     const LeastSquaresConfig& config, const State& state, const Solve& solve,
                     LeastSquaresResult& result) {
  // Scaled up when the residuals exceed the assumed noise, never down: with the noise
  // assumed too large in one part (say the directions) the factor drops below 1 and would
  // shrink the part that is right (the RTK), making the sigmas optimistic (end to end, 50
  // runs of the paper scenario: 2-sigma coverage 83 % scaled both ways, 90 % never down).
  // Fixes sharing navigation records share its error: the sandwich H^-1 (H + B) H^-1.
  const Eigen::MatrixXd H_inverse = solve.normal.H.inverse();
  const Eigen::MatrixXd B = shared_navigation_terms(set, used, solve.info, solve.weight, state, layout, config.noise,
                                                    config.navigation_errors, config.navigation_correlation_time_s,
                                                    &result.correlated_navigation_pairs);
  result.covariance = std::max(1.0, result.posterior_variance_factor) * (H_inverse + H_inverse * B * H_inverse);
  const auto sigma = [&result](int a) { return std::sqrt(std::max(0.0, result.covariance(a, a))); };
  result.angle_sigmas.heading_rad = sigma(0);
  result.angle_sigmas.pitch_rad = sigma(1);
  result.angle_sigmas.roll_rad = sigma(2);
  const std::size_t n_transponders = set.transponder_ids.size();
  result.transponder_position_sigmas_m.assign(n_transponders, std::nullopt);
  for (std::size_t t = 0; t < n_transponders; ++t) {
    const int off = layout.transponder_offset[t];
    if (off >= 0) result.transponder_position_sigmas_m[t] = Eigen::Vector3d(sigma(off), sigma(off + 1), sigma(off + 2));
  }
  if (layout.scale_index >= 0) result.range_scale_sigma = sigma(layout.scale_index);
  if (layout.lever_index >= 0) result.lever_arm_sigma_m = {sigma(layout.lever_index), sigma(layout.lever_index + 1)};
}

// Diagnostics in words: strongly correlated pairs (the estimate stands), the fixes left out
// near the array plane, and no convergence (status set).
void describe_diagnostics(const LeastSquaresConfig& config, int n_params, const Solve& solve, std::ostringstream& notes,
                          LeastSquaresResult& result) {
  const auto sigma = [&result](int a) { return std::sqrt(std::max(0.0, result.covariance(a, a))); };
  for (int a = 0; a < n_params; ++a) {
    for (int b = a + 1; b < n_params; ++b) {
      const double corr = result.covariance(a, b) / (sigma(a) * sigma(b));
      if (std::abs(corr) > 0.99) {
        notes << result.parameter_names[a] << " and " << result.parameter_names[b] << " are " << std::abs(corr) * 100.0
              << "% correlated: the track barely separates them; ";
      }
    }
  }
  if (result.fixes_near_horizon > 0) {
    notes << result.fixes_near_horizon << " fixes predicted within "
          << core::rad_to_deg(std::asin(std::min(1.0, horizon_sine(config))))
          << " deg of the array plane left out (the front end loses fixes there to noise selectively); ";
  }
  if (!solve.converged) {
    result.status = CalibrationStatus::not_converged;
    notes << "no convergence in " << config.max_iterations << " iterations";
  }
  result.message = notes.str();
}

// ---- Variance components of the observation groups (variance_components.hpp) ----

// The four group parts of one fix's covariance of (cos_x, cos_y, range): their sum is what
// information_matrices() inverts.
std::array<Eigen::Matrix3d, kNoiseGroups> group_covariances(const Observation& o, const Eigen::Matrix3d& M_nav,
                                                            const LeastSquaresConfig& config) {
  const NoiseModel& noise = config.noise;
  const double sc = noise.direction_cosine_scale * o.direction_cosine_sigma.value_or(noise.direction_cosine_sigma);
  const double nav_factor =
      navigation_covariance_factor(o, o, config.navigation_errors, config.navigation_correlation_time_s);
  const double h2 = noise.horizontal_position_sigma_m * noise.horizontal_position_sigma_m;
  const double v2 = noise.vertical_position_sigma_m * noise.vertical_position_sigma_m;
  std::array<Eigen::Matrix3d, kNoiseGroups> parts;
  parts[0] = Eigen::Vector3d(sc * sc, sc * sc, 0.0).asDiagonal();
  parts[1] = Eigen::Vector3d(0.0, 0.0, noise.slant_range_sigma_m * noise.slant_range_sigma_m).asDiagonal();
  parts[2] = nav_factor * (M_nav * Eigen::Vector3d(h2, h2, 0.0).asDiagonal() * M_nav.transpose());
  parts[3] = nav_factor * (M_nav * Eigen::Vector3d(0.0, 0.0, v2).asDiagonal() * M_nav.transpose());
  return parts;
}

// Fixes whose navigation errors come from the same records (NavigationErrors::per_record): the
// two transponders of a ping between the same two records. Runs of fixes in time order, each
// sharing a record with one before it in the run; at most kMaxCluster fixes (beyond that the
// weaker links are dropped: a slow navigation under a fast ping rate). Records correlated
// only through the correlation time are left apart (the covariance's sandwich counts them).
constexpr std::size_t kMaxCluster = 32;

// The clusters flat (1e6 fixes: no allocation per cluster): cluster c is
// order[start[c]] .. order[start[c + 1] - 1], indices into `used`.
struct NavigationClusters {
  std::vector<std::size_t> order;
  std::vector<std::size_t> start;
};

NavigationClusters navigation_clusters(const ObservationSet& set, const std::vector<std::size_t>& used,
                                       const std::vector<double>& weight) {
  NavigationClusters out;
  for (std::size_t j = 0; j < used.size(); ++j) {
    if (weight[j] > 0.0) out.order.push_back(j);
  }
  const auto earlier = [&](std::size_t a, std::size_t b) {
    return set.observations[used[a]].t_rx_s < set.observations[used[b]].t_rx_s;
  };
  if (!std::is_sorted(out.order.begin(), out.order.end(), earlier)) {
    std::sort(out.order.begin(), out.order.end(), earlier);
  }
  for (std::size_t i = 0; i < out.order.size(); ++i) {
    const Observation& o = set.observations[used[out.order[i]]];
    bool joined = false;
    if (!out.start.empty() && i - out.start.back() < kMaxCluster) {
      for (std::size_t k = out.start.back(); k < i && !joined; ++k) {
        joined = navigation_covariance_factor(set.observations[used[out.order[k]]], o, NavigationErrors::per_record,
                                              0.0) > 0.0;
      }
    }
    if (!joined) out.start.push_back(i);
  }
  out.start.push_back(out.order.size());
  return out;
}

// The sums of one variance-component step over the fixes the final solve kept. Fixes that share
// navigation records go in together with the cross blocks of their common error: the two
// transponders of a ping see one vessel error, and the difference of their ranges (nearly the
// same line of sight) is free of it, which is what tells the range noise from the vertical
// navigation noise. Taken one by one, the range's share of the range residual is a few percent
// under 40 mm of vertical RTK noise and its variance is barely determined.
VarianceComponentSums variance_component_sums(const ObservationSet& set, const std::vector<std::size_t>& used,
                                              const std::vector<double>& weight, const Layout& layout,
                                              const State& state, const LeastSquaresConfig& config) {
  VarianceComponentSums sums(layout.n_params);
  const Rotations rotations(state);
  Eigen::MatrixXd J;
  Eigen::Matrix3d M_nav;
  // A moving reference's track error is in the fix's covariance as information_matrices()
  // has it: with its own sigma a known part that no group scales (else the navigation groups
  // take the reference's GNSS noise as their own and the final solve counts it twice);
  // without one, a share of the navigation groups.
  const auto reference_parts = [&config](const Observation& o, const Eigen::Matrix3d& M,
                                         std::array<Eigen::Matrix3d, kNoiseGroups>& parts) {
    Eigen::Matrix3d known = Eigen::Matrix3d::Zero();
    if (o.reference_local_m && o.reference_covariance_local) {
      known = M * *o.reference_covariance_local * M.transpose();
    } else if (o.reference_local_m) {
      const double nav_factor =
          navigation_covariance_factor(o, o, config.navigation_errors, config.navigation_correlation_time_s);
      if (nav_factor > 0.0) {
        parts[2] *= (nav_factor + o.reference_variance_factor) / nav_factor;
        parts[3] *= (nav_factor + o.reference_variance_factor) / nav_factor;
      }
    }
    return known;
  };
  const auto add_single = [&](const Observation& o) {
    fix_jacobians(o, state, layout, rotations, J, M_nav);
    const Eigen::Vector3d r = measured_vector(o) - model_fix(o, state, rotations.C).predicted;
    auto parts = group_covariances(o, M_nav, config);
    const Eigen::Matrix3d known = reference_parts(o, M_nav, parts);
    sums.add(r, J, parts, known);
  };
  if (config.navigation_errors != NavigationErrors::per_record) {
    for (std::size_t j = 0; j < used.size(); ++j) {
      if (weight[j] <= 0.0) continue;
      add_single(set.observations[used[j]]);
    }
    return sums;
  }
  const NoiseModel& noise = config.noise;
  const Eigen::Vector3d horizontal(noise.horizontal_position_sigma_m * noise.horizontal_position_sigma_m,
                                   noise.horizontal_position_sigma_m * noise.horizontal_position_sigma_m, 0.0);
  const Eigen::Vector3d vertical(0.0, 0.0, noise.vertical_position_sigma_m * noise.vertical_position_sigma_m);
  std::vector<Eigen::Matrix3d> M(kMaxCluster);
  const NavigationClusters clusters = navigation_clusters(set, used, weight);
  for (std::size_t c = 0; c + 1 < clusters.start.size(); ++c) {
    const std::size_t* cluster = clusters.order.data() + clusters.start[c];
    const std::size_t size = clusters.start[c + 1] - clusters.start[c];
    if (size == 1) {
      add_single(set.observations[used[cluster[0]]]);
      continue;
    }
    const auto m = static_cast<Eigen::Index>(3 * size);
    Eigen::VectorXd r(m);
    Eigen::MatrixXd Jc(m, layout.n_params);
    std::array<Eigen::MatrixXd, kNoiseGroups> parts;
    for (auto& part : parts) part = Eigen::MatrixXd::Zero(m, m);
    Eigen::MatrixXd known = Eigen::MatrixXd::Zero(m, m);
    for (std::size_t a = 0; a < size; ++a) {
      const auto& o = set.observations[used[cluster[a]]];
      fix_jacobians(o, state, layout, rotations, J, M[a]);
      const auto ia = static_cast<Eigen::Index>(3 * a);
      r.segment<3>(ia) = measured_vector(o) - model_fix(o, state, rotations.C).predicted;
      Jc.middleRows(ia, 3) = J;
      auto own = group_covariances(o, M[a], config);
      parts[0].block<3, 3>(ia, ia) = own[0];
      parts[1].block<3, 3>(ia, ia) = own[1];
      // The references of one cluster are different transponders, so their track errors are
      // independent: only the fix's own block gains the reference's part.
      const Eigen::Matrix3d nav_h = own[2];
      const Eigen::Matrix3d nav_v = own[3];
      known.block<3, 3>(ia, ia) = reference_parts(o, M[a], own);
      for (std::size_t b = 0; b <= a; ++b) {
        const auto& ob = set.observations[used[cluster[b]]];
        const double factor =
            navigation_covariance_factor(o, ob, NavigationErrors::per_record, config.navigation_correlation_time_s);
        const auto ib = static_cast<Eigen::Index>(3 * b);
        const Eigen::Matrix3d h = factor * (M[a] * horizontal.asDiagonal() * M[b].transpose());
        const Eigen::Matrix3d v = factor * (M[a] * vertical.asDiagonal() * M[b].transpose());
        parts[2].block<3, 3>(ia, ib) = h;
        parts[3].block<3, 3>(ia, ib) = v;
        if (b != a) {
          parts[2].block<3, 3>(ib, ia) = h.transpose();
          parts[3].block<3, 3>(ib, ia) = v.transpose();
        }
      }
      parts[2].block<3, 3>(ia, ia) += own[2] - nav_h;
      parts[3].block<3, 3>(ia, ia) += own[3] - nav_v;
    }
    sums.add_cluster(r, Jc, parts, known);
  }
  return sums;
}

// The prior sigma of each group: the direction's is the rms of the kept fixes' own sigmas.
std::array<double, kNoiseGroups> prior_group_sigmas(const ObservationSet& set, const std::vector<std::size_t>& used,
                                                    const std::vector<double>& weight, const NoiseModel& prior) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t j = 0; j < used.size(); ++j) {
    if (weight[j] <= 0.0) continue;
    const double sc = set.observations[used[j]].direction_cosine_sigma.value_or(prior.direction_cosine_sigma);
    sum += sc * sc;
    ++n;
  }
  const double direction = n > 0 ? prior.direction_cosine_scale * std::sqrt(sum / static_cast<double>(n)) : 0.0;
  return {direction, prior.slant_range_sigma_m, prior.horizontal_position_sigma_m, prior.vertical_position_sigma_m};
}

// The configured noise with each group's sigma at `scale` times its prior.
NoiseModel scaled_noise(const NoiseModel& prior, const std::array<double, kNoiseGroups>& scale) {
  NoiseModel n = prior;
  n.direction_cosine_scale = prior.direction_cosine_scale * scale[0];
  n.slant_range_sigma_m = prior.slant_range_sigma_m * scale[1];
  n.horizontal_position_sigma_m = prior.horizontal_position_sigma_m * scale[2];
  n.vertical_position_sigma_m = prior.vertical_position_sigma_m * scale[3];
  return n;
}

void robust_iterations(const ObservationSet& set, const std::vector<std::size_t>& used, const Layout& layout,
                       const LeastSquaresConfig& config, State& state, Solve& solve);
void final_solve(const ObservationSet& set, const std::vector<std::size_t>& used, const Layout& layout,
                 const LeastSquaresConfig& config, State& state, Solve& solve);

// The robust phase (when a loss or rejection is set) and the final plain solve with `config`'s
// noise; returns the Gauss-Newton iterations they took.
int solve_with_noise(const ObservationSet& set, const std::vector<std::size_t>& used, const Layout& layout,
                     const LeastSquaresConfig& config, State& state, Solve& solve) {
  solve.iterations = 0;
  solve.converged = false;
  solve.info = information_at(set, used, state, config);
  solve.weight.assign(used.size(), 1.0);
  solve.inlier.assign(used.size(), true);
  // The robust phase also recomputes the information matrices near the optimum.
  if (config.loss != RobustLoss::none || std::isfinite(config.rejection_threshold)) {
    robust_iterations(set, used, layout, config, state, solve);
  }
  final_solve(set, used, layout, config, state, solve);
  return solve.iterations;
}

// The variance-component loop: after each solve scale every group by its factor
// (variance_component_step) and solve again with the new weights (inliers decided again)
// until the factors are 1. `config.noise` ends as the estimate; the groups' outcomes go into
// the result.
void estimate_variance_components(const ObservationSet& set, const std::vector<std::size_t>& used, const Layout& layout,
                                  LeastSquaresConfig& config, State& state, Solve& solve, LeastSquaresResult& result,
                                  int& iterations) {
  const VarianceComponentConfig& vc = config.variance_components;
  const NoiseModel prior = config.noise;
  std::array<double, kNoiseGroups> scale{1.0, 1.0, 1.0, 1.0};
  std::array<bool, kNoiseGroups> held{};
  result.variance_components_converged = false;
  for (int k = 0;; ++k) {
    const VarianceComponentSums sums = variance_component_sums(set, used, solve.weight, layout, state, config);
    const VarianceComponentStep step =
        variance_component_step(sums, prior_group_sigmas(set, used, solve.weight, prior), scale, vc, held);
    if (k == 0) {
      for (std::size_t g = 0; g < kNoiseGroups; ++g) held[g] = step.status[g] == NoiseGroupStatus::low_redundancy;
    }
    const bool last = step.converged || k >= vc.max_iterations;
    if (last) {
      result.variance_components_converged = step.converged;
      result.variance_component_iterations = k;
      const auto prior_sigma = prior_group_sigmas(set, used, solve.weight, prior);
      std::array<bool, kNoiseGroups> estimated{};
      for (std::size_t g = 0; g < kNoiseGroups; ++g) estimated[g] = step.status[g] == NoiseGroupStatus::estimated;
      const Eigen::Matrix4d C = sums.relative_variance_covariance(estimated);
      result.noise_groups.clear();
      for (std::size_t g = 0; g < kNoiseGroups; ++g) {
        NoiseGroupEstimate e;
        e.group = static_cast<NoiseGroup>(g);
        e.status = step.status[g];
        e.prior_sigma = prior_sigma[g];
        e.scale = scale[g];
        e.estimated_sigma = prior_sigma[g] * scale[g];
        e.redundancy = step.redundancy[g];
        const auto i = static_cast<Eigen::Index>(g);
        e.estimated_sigma_sd = estimated[g] ? e.estimated_sigma * 0.5 * std::sqrt(std::max(0.0, C(i, i))) : 0.0;
        result.noise_groups.push_back(e);
      }
      return;
    }
    for (std::size_t g = 0; g < kNoiseGroups; ++g) scale[g] *= std::sqrt(step.factor[g]);
    config.noise = scaled_noise(prior, scale);
    iterations += solve_with_noise(set, used, layout, config, state, solve);
  }
}

bool too_few(std::size_t n_used, const Layout& layout, const GeometryCheckOptions& geometry) {
  return 3 * n_used < static_cast<std::size_t>(layout.n_params) + 3 || n_used < geometry.min_fixes;
}

}  // namespace

LeastSquaresResult LeastSquaresEstimator::estimate(const ObservationSet& set) const {
  LeastSquaresResult result;
  const Plan plan = plan_parameters(set, config_);
  const Layout& layout = plan.layout;
  if (plan.held && !plan.any_surveyed_used) {
    result.status = CalibrationStatus::no_surveyed_transponder;
    result.message = "with a sound-velocity profile the predictions need a surveyed transponder";
    return result;
  }
  result.parameter_names = parameter_names(set, layout);

  // Geometry in words first: lines of sight from the predictions when surveyed, else observed.
  GeometryCheckOptions geometry = config_.geometry;
  geometry.use_predictions = plan.any_surveyed_used;
  const auto assessment = assess_geometry(set, geometry);
  if (assessment.status != CalibrationStatus::ok) {
    result.status = assessment.status;
    result.message = assessment.message;
    return result;
  }
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < set.observations.size(); ++i) used.push_back(i);
  if (too_few(used.size(), layout, geometry)) {
    result.status = CalibrationStatus::too_few_fixes;
    result.message =
        "too few fixes: " + std::to_string(used.size()) + " for " + std::to_string(layout.n_params) + " parameters";
    return result;
  }
  State state = starting_state(set, config_, plan);
  used.erase(std::remove_if(used.begin(), used.end(),
                            [&](std::size_t i) {
                              const auto& o = set.observations[i];
                              return plan.held ? !o.has_prediction
                                               : !o.reference_local_m && !state.positions[o.transponder_index];
                            }),
             used.end());
  std::size_t near_horizon = 0;
  if (config_.horizon_margin_sigmas > 0.0 && config_.noise.direction_cosine_sigma > 0.0) {
    const double s_min = horizon_sine(config_);
    near_horizon = drop_near_horizon(set, state, s_min, used);
    result.near_plane_limit_deg = core::rad_to_deg(std::asin(std::min(1.0, s_min)));
    if (too_few(used.size(), layout, geometry)) {
      result.status = CalibrationStatus::too_few_fixes;
      std::ostringstream m;
      m << "too few fixes: " << used.size() << " of " << set.observations.size() << " are more than "
        << core::rad_to_deg(std::asin(std::min(1.0, s_min)))
        << " deg off the array plane on the transponders' side (closer, the front end loses fixes to direction noise "
           "selectively)";
      result.message = m.str();
      return result;
    }
  }

  Solve solve;
  LeastSquaresConfig config = config_;  // its noise becomes the estimate with variance components
  int iterations = solve_with_noise(set, used, layout, config, state, solve);
  if (config.variance_components.enabled) {
    estimate_variance_components(set, used, layout, config, state, solve, result, iterations);
  }
  result.estimated_noise = config.noise;
  solve.iterations = iterations;
  fill_estimate(set, used, layout, state, solve, result);
  result.fixes_near_horizon = near_horizon;

  std::ostringstream notes;
  notes << plan.held_notes;
  if (!check_observability(solve.normal.H, layout.n_params, notes, result)) return result;
  fill_covariance(set, used, layout, config, state, solve, result);
  if (!result.variance_components_converged) {
    notes << "the noise of the observation groups did not settle in " << config.variance_components.max_iterations
          << " re-solves (the last estimate is used); ";
  }
  describe_diagnostics(config, layout.n_params, solve, notes, result);
  return result;
}

std::optional<InstallationAngles> angle_sigmas_at(const ObservationSet& set, const InstallationAngles& angles,
                                                  const NoiseModel& noise) {
  Layout layout;
  layout.transponder_offset.assign(set.transponder_ids.size(), -1);
  State state;
  state.angles = angles;
  state.C_nominal = positioning::C_array_from_vessel_nominal(set.installation.mounting);
  state.positions = set.transponder_positions_local_m;
  state.lever_arm_vessel_m = set.installation.lever_arm_vessel_m;
  state.predictions_held = set.sound_velocity.has_value();
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < set.observations.size(); ++i) {
    if (set.observations[i].has_prediction) used.push_back(i);
  }
  if (used.size() < 2) return std::nullopt;
  const auto info = information_matrices(set, used, state, noise);
  const std::vector<double> weight(used.size(), 1.0);
  const Normal normal = normal_equations(set, used, info, weight, state, layout);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(normal.H);
  if (!lu.isInvertible()) return std::nullopt;
  const double dof = 3.0 * static_cast<double>(used.size()) - 3.0;
  const Eigen::MatrixXd cov = (normal.cost / dof) * lu.inverse();
  InstallationAngles out;
  out.heading_rad = std::sqrt(std::max(0.0, cov(0, 0)));
  out.pitch_rad = std::sqrt(std::max(0.0, cov(1, 1)));
  out.roll_rad = std::sqrt(std::max(0.0, cov(2, 2)));
  return out;
}

}  // namespace usbl::calibration
