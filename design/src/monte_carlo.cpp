#include <usbl/design/monte_carlo.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>

#include <usbl/array/cycle_resolution.hpp>
#include <usbl/array/plane_wave.hpp>
#include <usbl/design/analysis.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/simulation/simulator.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

namespace usbl::design {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kTurnaround_s = 0.005;

// Robust std (1.4826 x median absolute deviation): a false peak at low SNR would dominate an rms.
double robust_sigma(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  auto median = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  const double centre = median(values);
  for (double& v : values) v = std::abs(v - centre);
  return 1.4826 * median(values);
}

}  // namespace

double MonteCarloPoint::wrong_cycle_probability() const {
  return trials > 0 ? static_cast<double>(wrong_cycle) / trials : 0.0;
}

double MonteCarloPoint::wrong_cycle_se() const {
  if (trials <= 0) return 0.0;
  const double p = wrong_cycle_probability();
  return std::sqrt(p * (1.0 - p) / trials);
}

double MonteCarloPoint::unresolved_probability() const {
  return trials > 0 ? static_cast<double>(trials - correct) / trials : 0.0;
}

MonteCarloRunner::MonteCarloRunner(const array::ArrayGeometry& geometry, const dsp::ReplySpec& reply,
                                   double sound_speed_mps, const Eigen::Ref<const Eigen::Vector3d>& u_array,
                                   MonteCarloSettings settings)
    : geometry_(geometry), reply_(reply), sound_speed_mps_(sound_speed_mps), u_array_(u_array), settings_(settings) {
  reply.validate();
  if (!(sound_speed_mps > 0.0))
    throw std::invalid_argument("sound speed must be positive, got " + std::to_string(sound_speed_mps));
  if (std::abs(u_array.norm() - 1.0) > 1e-9 || !(u_array.z() < 0.0)) {
    throw std::invalid_argument("Monte Carlo direction must be a unit vector below the array, got |u| = " +
                                std::to_string(u_array.norm()) + ", u_z = " + std::to_string(u_array.z()));
  }
  if (settings.trials < 1)
    throw std::invalid_argument("Monte Carlo needs at least 1 trial, got " + std::to_string(settings.trials));
  if (settings.with_error_sources && settings.realisations < 1) {
    throw std::invalid_argument("Monte Carlo needs at least 1 realisation of the error sources, got " +
                                std::to_string(settings.realisations));
  }
  const auto& e = settings.errors;
  if (!(e.phase_sigma_rad >= 0.0) || !(e.sound_speed_sigma_mps >= 0.0) || !(e.time_sigma_s >= 0.0) ||
      !(e.element_position_sigma_m >= 0.0)) {
    throw std::invalid_argument(
        "Monte Carlo error sources must be >= 0, got phase " + std::to_string(e.phase_sigma_rad) +
        " rad, sound speed " + std::to_string(e.sound_speed_sigma_mps) + " m/s, time " +
        std::to_string(e.time_sigma_s) + " s, element position " + std::to_string(e.element_position_sigma_m) + " m");
  }
  if (!(settings.range_m >= 1.0))
    throw std::invalid_argument("Monte Carlo range must be at least 1 m, got " + std::to_string(settings.range_m));
  if (!(reply.band_high_hz() < 0.5 * settings.sample_rate_hz)) {
    throw std::invalid_argument("sample rate " + std::to_string(settings.sample_rate_hz) +
                                " Hz puts the reply's band edge " + std::to_string(reply.band_high_hz()) +
                                " Hz at or above Nyquist");
  }
  if (!(settings.wrong_cycle_cosine > 0.0)) {
    throw std::invalid_argument("wrong_cycle_cosine must be positive, got " +
                                std::to_string(settings.wrong_cycle_cosine));
  }
  rms_bandwidth_hz_ = dsp::waveform_moments(reply).rms_bandwidth_hz;
  // Largest variance of (cos_x, cos_y) from phase noise of 1 rad^2 per element (for a planar
  // array the largest eigenvalue of S^-1 / k^2, S: element scatter in x, y; for a 3-D one the
  // x, y block of the fit on the unit sphere at u).
  const Eigen::Matrix2d cov_unit_phase =
      array::direction_crb(geometry, u_array, 0.5, reply.centre_frequency_hz(), sound_speed_mps).topLeftCorner<2, 2>();
  fine_cosine_var_per_rad2_ = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov_unit_phase).eigenvalues().maxCoeff();
}

std::vector<std::pair<positioning::Fix, simulation::TruthRow>> MonteCarloRunner::simulate(double snr_db,
                                                                                          int realisation,
                                                                                          int pings) const {
  const double c = sound_speed_mps_;
  simulation::Scenario sc;
  sc.name = "geometry_monte_carlo";
  // A different noise stream for every SNR point and realisation (the simulator seeds each
  // block from this).
  sc.seed = settings_.seed * 1000003ULL + static_cast<std::uint64_t>(std::llround((snr_db + 1000.0) * 100.0)) +
            7919ULL * static_cast<std::uint64_t>(realisation);
  sc.sound_speed_mps = c;
  sc.elements_array_m = geometry_.elements_array_m();
  // What the processor believes: the nominal layout, sound speed and turnaround.
  const Eigen::Matrix3Xd nominal_elements_m = sc.elements_array_m;
  double believed_sound_speed_mps = c;
  double believed_turnaround_s = kTurnaround_s;
  if (settings_.with_error_sources) {
    // One draw of every Eq. 31 source per realisation: the true array differs from the nominal
    // one by the element-position error, and a channel phase error phi_i is a delay
    // phi_i / (2 pi f0) of that element, i.e. a shift c phi_i / (2 pi f0) along u.
    std::mt19937_64 rng(settings_.seed * 2654435761ULL + static_cast<std::uint64_t>(realisation) + 17ULL);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const auto& e = settings_.errors;
    const double f0 = reply_.centre_frequency_hz();
    for (Eigen::Index i = 0; i < sc.elements_array_m.cols(); ++i) {
      // Named draws (z, y, x: the order GCC 12 evaluated three constructor arguments in, which
      // C++ leaves unspecified), so a seed gives the same arrays on every compiler.
      const double dz = gauss(rng);
      const double dy = gauss(rng);
      const double dx = gauss(rng);
      Eigen::Vector3d shift(dx, dy, dz);
      shift *= e.element_position_sigma_m;
      shift += u_array_ * (c * e.phase_sigma_rad * gauss(rng) / (2.0 * std::numbers::pi * f0));
      sc.elements_array_m.col(i) += shift;
    }
    believed_sound_speed_mps = c + e.sound_speed_sigma_mps * gauss(rng);
    believed_turnaround_s = kTurnaround_s + e.time_sigma_s * gauss(rng);
  }
  io::TransponderConfig tr;
  tr.id = "T";
  tr.reply = reply_;
  tr.turnaround_s = kTurnaround_s;
  // Stationary vessel at the origin, heading 0, zero installation: U is parallel to G.
  tr.position_local_m = u_array_ * settings_.range_m;
  sc.transponders.push_back(tr);
  sc.track.type = simulation::TrackType::stationary;
  sc.track.speed_mps = 0.0;
  sc.track.heading_mode = simulation::HeadingMode::fixed;
  sc.track.heading_deg = 0.0;
  sc.pings.first_s = 0.02;
  sc.pings.interval_s = 2.0 * settings_.range_m / c + kTurnaround_s + reply_.duration_s + 0.01;
  sc.pings.count = pings;
  sc.recording.sample_rate_hz = settings_.sample_rate_hz;
  sc.recording.sample_format = dsp::SampleFormat::float32;
  sc.recording.tail_s = 0.02;
  sc.noise.rms_fs = 0.01;
  sc.noise.snr_db = snr_db;
  sc.noise.reference_range_m = settings_.range_m;
  sc.propagation.absorption = false;
  sc.propagation.surface_reflection = false;
  // The study is about the cycle search, so no SNR gate before it; the window is narrowed to
  // twice the range as an operator would.
  sc.processing.detection_threshold_db = -30.0;
  sc.processing.min_snr_db = -30.0;
  sc.processing.max_range_m = 2.0 * settings_.range_m;
  // The study is the single-ping decision: no prior and no tracker across its pings.
  sc.processing.cycle_aid = io::CycleAid::off;
  const simulation::ScenarioSimulator simulator(sc);

  io::SystemConfig config;
  config.sound_speed_mps = believed_sound_speed_mps;
  config.elements_array_m = nominal_elements_m;
  config.transponders = sc.transponders;
  config.transponders.front().turnaround_s = believed_turnaround_s;
  config.pings.times_s = sc.pings.transmit_times_s();
  config.processing = sc.processing;
  frontend::PingProcessor processor(config, simulator.sample_rate_hz(), simulator.channel_count(),
                                    simulator.frame_count(), settings_.front_end);
  std::vector<double> block;
  std::vector<float> block_f;
  for (std::int64_t b = 0; b < simulator.block_count(); ++b) {
    simulator.render_block(b, block, true);
    block_f.assign(block.begin(), block.end());
    processor.push(block_f);
  }
  const std::vector<positioning::Fix> fixes = processor.finish(nullptr);
  std::vector<std::pair<positioning::Fix, simulation::TruthRow>> pairs;
  for (const auto& f : fixes) pairs.emplace_back(f, simulator.truth().at(static_cast<std::size_t>(f.ping)));
  return pairs;
}

MonteCarloPoint MonteCarloRunner::run(double snr_db) const {
  std::vector<std::pair<positioning::Fix, simulation::TruthRow>> pairs;
  const int realisations = settings_.with_error_sources ? std::min(settings_.realisations, settings_.trials) : 1;
  for (int r = 0; r < realisations; ++r) {
    // Pings split as evenly as possible over the realisations.
    const int pings = settings_.trials / realisations + (r < settings_.trials % realisations ? 1 : 0);
    auto part = simulate(snr_db, r, pings);
    pairs.insert(pairs.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
  }

  MonteCarloPoint out;
  out.snr_db = snr_db;
  // A direction error is a cycle slip only beyond half the smallest slip shift and beyond 6
  // fine-noise sigmas (a Gaussian fine error exceeds that with probability exp(-18)): for layouts
  // with tiny (strongly inconsistent) slip shifts the first alone would count noise as slips.
  const double sigma_fine = std::sqrt(1.0 / (2.0 * std::pow(10.0, snr_db / 10.0)) * fine_cosine_var_per_rad2_);
  out.wrong_cycle_cosine = std::max(settings_.wrong_cycle_cosine, 6.0 * sigma_fine);
  out.trials = static_cast<int>(pairs.size());
  double sum_cx2 = 0.0, sum_cy2 = 0.0, sum_cxy = 0.0, sum_a2 = 0.0, sum_a4 = 0.0, sum_r2 = 0.0, sum_h2 = 0.0,
         sum_v2 = 0.0;
  double sum_snr = 0.0;
  int snr_count = 0;
  std::vector<double> tdoa_errors_s;
  const auto& cross = geometry_.cross_pairs();
  for (const auto& [f, t] : pairs) {
    if (f.snr_db) {
      sum_snr += *f.snr_db;
      ++snr_count;
    }
    if (cross && f.tdoa_13_s && f.tdoa_24_s) {
      const auto& te = t.t_rx_element_s;
      tdoa_errors_s.push_back(*f.tdoa_13_s - (te[static_cast<std::size_t>(cross->pair_13.i)] -
                                              te[static_cast<std::size_t>(cross->pair_13.j)]));
      tdoa_errors_s.push_back(*f.tdoa_24_s - (te[static_cast<std::size_t>(cross->pair_24.i)] -
                                              te[static_cast<std::size_t>(cross->pair_24.j)]));
    }
    if (f.status == positioning::FixStatus::ambiguous) {
      ++out.ambiguous;
      continue;
    }
    if (f.status != positioning::FixStatus::ok || !f.cos_x || !f.cos_y || !f.p_array_m || !f.slant_range_m) {
      ++out.lost;
      continue;
    }
    ++out.resolved;
    const double dcx = *f.cos_x - t.cos_x, dcy = *f.cos_y - t.cos_y;
    if (std::hypot(dcx, dcy) > out.wrong_cycle_cosine) {
      ++out.wrong_cycle;
      continue;
    }
    ++out.correct;
    const Eigen::Vector3d u_true = t.p_array_m.normalized();
    const Eigen::Vector3d u_fix = f.p_array_m->normalized();
    const double angle_rad = std::atan2(u_fix.cross(u_true).norm(), u_fix.dot(u_true));
    const Eigen::Vector3d dp = *f.p_array_m - t.p_array_m;
    sum_cx2 += dcx * dcx;
    sum_cy2 += dcy * dcy;
    sum_cxy += dcx * dcy;
    sum_a2 += angle_rad * angle_rad;
    sum_a4 += std::pow(angle_rad, 4);
    sum_r2 += std::pow(*f.slant_range_m - t.slant_range_m, 2);
    sum_h2 += dp.head<2>().squaredNorm();
    sum_v2 += dp.z() * dp.z();
  }
  out.measured_snr_db = snr_count > 0 ? sum_snr / snr_count : std::numeric_limits<double>::quiet_NaN();
  if (out.correct > 0) {
    const double n = out.correct;
    out.sigma_cos_x = std::sqrt(sum_cx2 / n);
    out.sigma_cos_y = std::sqrt(sum_cy2 / n);
    out.cov_cos_xy = sum_cxy / n;
    const double mean_a2 = sum_a2 / n;
    out.bearing_rms_deg = std::sqrt(mean_a2) * kRadToDeg;
    const double var_a2 = std::max(0.0, sum_a4 / n - mean_a2 * mean_a2);
    out.bearing_rms_se_deg = mean_a2 > 0.0 ? std::sqrt(var_a2 / n) / (2.0 * std::sqrt(mean_a2)) * kRadToDeg : 0.0;
    out.range_rms_m = std::sqrt(sum_r2 / n);
    out.horizontal_rms_m = std::sqrt(sum_h2 / n);
    out.vertical_rms_m = std::sqrt(sum_v2 / n);
  } else {
    out.sigma_cos_x = out.sigma_cos_y = out.cov_cos_xy = out.bearing_rms_deg = out.bearing_rms_se_deg =
        out.range_rms_m = out.horizontal_rms_m = out.vertical_rms_m = std::numeric_limits<double>::quiet_NaN();
  }
  const double snr = std::pow(10.0, snr_db / 10.0);
  out.envelope_timing_factor =
      robust_sigma(tdoa_errors_s) / (std::sqrt(2.0) * envelope_timing_crb_s(rms_bandwidth_hz_, snr));
  return out;
}

}  // namespace usbl::design
