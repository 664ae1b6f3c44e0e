#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/simulation/simulator.hpp>

#include <usbl/core/atomic_file.hpp>
#include <usbl/core/csv.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/precision.hpp>
#include <usbl/core/units.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/ocean/eigenray.hpp>
#include <usbl/positioning/rotations.hpp>

#include <algorithm>
#include <array>
#include <span>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace usbl::simulation {
namespace {

// Independent, reproducible random streams for the different uses of the seed.
constexpr std::uint64_t kNoiseStream = 0x9e3779b97f4a7c15ULL;
constexpr std::uint64_t kNavigationStream = 0xc2b2ae3d27d4eb4fULL;

std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Sum over the replica samples of |s|^2: the matched filter's |r|^2 energy (the squared
// window for a chirp or a tone; a code's Gaussian chip edges and a template's envelope count too).
double replica_window_energy(const dsp::ReplySpec& spec, double sample_rate_hz) {
  const std::size_t n = dsp::replica_length_samples(spec, sample_rate_hz);
  double energy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    energy += std::norm(dsp::reply_analytic(spec, core::samples_to_seconds(static_cast<double>(k), sample_rate_hz)));
  }
  return energy;
}

}  // namespace

double thorp_absorption_db_per_km(double frequency_hz) {
  const double f2 = (frequency_hz / 1000.0) * (frequency_hz / 1000.0);
  return 0.11 * f2 / (1.0 + f2) + 44.0 * f2 / (4100.0 + f2) + 2.75e-4 * f2 + 0.003;
}

ScenarioSimulator::ScenarioSimulator(Scenario scenario)
    : scenario_(std::move(scenario)), trajectory_(scenario_.track, scenario_.motion, scenario_.seed) {
  const auto& s = scenario_;
  const double c_mps = s.sound_speed_mps;
  const int elements = channel_count();
  if (elements < 1) throw std::invalid_argument("scenario has no array elements");

  // Points of the array in B: the acoustic centre is the lever arm, elements via C_U^B.
  const Eigen::Matrix3d C_vessel_from_array = positioning::C_array_from_vessel(s.installation).transpose();
  points_vessel_m_.resize(3, elements + 1);
  points_vessel_m_.col(0) = s.installation.lever_arm_vessel_m;
  for (int k = 0; k < elements; ++k) {
    points_vessel_m_.col(k + 1) = C_vessel_from_array * s.elements_array_m.col(k) + s.installation.lever_arm_vessel_m;
  }
  set_up_levels();

  const bool layered = s.sound_velocity.has_value();
  for (std::size_t j = 0; j < s.reference_trajectories.size(); ++j) {
    references_.emplace_back();
    if (!s.reference_trajectories[j]) continue;
    if (layered)
      throw std::invalid_argument("a moving reference (trajectory) is not simulated with a sound-velocity profile");
    references_.back().emplace(*s.reference_trajectories[j], s.seed + 7919 * (j + 1));
  }
  if (layered && s.propagation.surface_reflection) {
    throw std::invalid_argument("surface_reflection is not supported with a sound-velocity profile");
  }
  double depth_sum_m = 0.0;

  // Every reply: interrogation, turnaround, arrival at the centre and at each element.
  const auto t_tx_list = s.pings.transmit_times_s();
  for (std::size_t k = 0; k < t_tx_list.size(); ++k) {
    for (std::size_t j = 0; j < s.transponders.size(); ++j) {
      RayArrival ray;
      TruthRow row = simulate_reply(k, t_tx_list[k], j, ray);
      depth_sum_m += depth_m(point_local_m(-1, row.t_rx_s));
      add_paths(row, ray);
      truth_.push_back(std::move(row));
    }
  }
  std::sort(paths_.begin(), paths_.end(), [](const Path& a, const Path& b) { return a.t_first_s < b.t_first_s; });
  if (!truth_.empty()) mean_array_depth_m_ = depth_sum_m / static_cast<double>(truth_.size());
  if (layered) {
    // The processor turns TDOAs into directions with sound_speed_mps: it should be the speed
    // at the array (what a probe at the transducer head measures).
    const double c_array_mps = s.sound_velocity->profile.speed_at_mps(mean_array_depth_m_);
    if (std::abs(c_array_mps - c_mps) > 0.5) {
      std::ostringstream msg;
      msg << "sound_speed_mps " << c_mps << " differs from the profile's " << c_array_mps << " m/s at the array depth ("
          << mean_array_depth_m_ << " m); system.yaml's speed converts TDOAs to directions";
      warnings_.push_back(msg.str());
    }
  }
  check_schedule(t_tx_list);
}

void ScenarioSimulator::set_up_levels() {
  const auto& s = scenario_;
  const double fs_hz = s.recording.sample_rate_hz;
  // Source level and absorption per transponder.
  for (const auto& t : s.transponders) {
    if (!t.position_local_m) throw std::invalid_argument("transponder '" + t.id + "' has no position");
    if (!(t.position_local_m->z() < s.propagation.surface_up_m)) {
      std::ostringstream msg;
      msg << "transponder '" << t.id << "' at up = " << t.position_local_m->z() << " m is not below the sea surface ("
          << s.propagation.surface_up_m << " m)";
      throw std::invalid_argument(msg.str());
    }
    double alpha_db_per_km = 0.0;
    if (s.propagation.absorption) {
      alpha_db_per_km = s.propagation.absorption_db_per_km.value_or(thorp_absorption_db_per_km(t.reply.centre_frequency_hz()));
    }
    absorption_db_per_km_.push_back(alpha_db_per_km);
  }
  for (std::size_t j = 0; j < s.transponders.size(); ++j) {
    if (s.noise.amplitude_at_1m_fs) {
      amplitude_at_1m_fs_.push_back(*s.noise.amplitude_at_1m_fs);
      continue;
    }
    // SNR = A^2 E_w / (4 sigma^2) for a real reply of peak amplitude A (dsp/detection.hpp).
    const double energy = replica_window_energy(s.transponders[j].reply, fs_hz);
    const double a_ref_fs = 2.0 * s.noise.rms_fs * std::sqrt(std::pow(10.0, *s.noise.snr_db / 10.0) / energy);
    amplitude_at_1m_fs_.push_back(1.0);
    const double loss_at_reference = amplitude_fs(j, s.noise.reference_range_m);
    amplitude_at_1m_fs_[j] = a_ref_fs / loss_at_reference;
  }
}

TruthRow ScenarioSimulator::simulate_reply(std::size_t ping, double t_tx_s, std::size_t j, RayArrival& ray) const {
  const auto& s = scenario_;
  const double c_mps = s.sound_speed_mps;
  const double fs_hz = s.recording.sample_rate_hz;
  const int elements = channel_count();
  const bool layered = s.sound_velocity.has_value();
  const auto& tc = s.transponders[j];
  TruthRow row;
  row.ping = static_cast<int>(ping);
  row.transponder = tc.id;
  row.transponder_index = j;
  row.t_tx_s = t_tx_s;
  const Eigen::Vector3d a_tx_local_m = point_local_m(-1, row.t_tx_s);
  const ReferenceTrajectory* moving = reference_trajectory(j);
  Eigen::Vector3d P_local_m = moving ? moving->transducer_local_m(t_tx_s) : *tc.position_local_m;
  row.range_at_tx_m = (P_local_m - a_tx_local_m).norm();
  // Outbound leg: straight in uniform water, the eigenray (reciprocal path) with a profile.
  if (moving) {
    // Heard where it is when the interrogation arrives; replies from where it is a turnaround later.
    row.t_interrogated_s = moving->interrogation_arrival_s(t_tx_s, a_tx_local_m, c_mps);
    row.range_at_tx_m = (moving->transducer_local_m(row.t_interrogated_s) - a_tx_local_m).norm();
    P_local_m = moving->transducer_local_m(row.t_interrogated_s + tc.turnaround_s);
  } else {
    row.t_interrogated_s = layered ? row.t_tx_s + eigen_arrival(P_local_m, a_tx_local_m).travel_time_s
                                   : row.t_tx_s + row.range_at_tx_m / c_mps;
  }
  row.t_reply_s = row.t_interrogated_s + tc.turnaround_s;
  if (layered) {
    auto [t_rx_s, arrival] = solve_ray_arrival_s(P_local_m, row.t_reply_s);
    row.t_rx_s = t_rx_s;
    ray = arrival;
  } else {
    row.t_rx_s = solve_arrival_s(-1, P_local_m, row.t_reply_s);
  }
  // With a profile this is what a straight-line front end at sound_speed_mps reports.
  row.slant_range_m = c_mps * (row.t_rx_s - row.t_tx_s - tc.turnaround_s) / 2.0;
  const auto pose = trajectory_.pose_at(row.t_rx_s);
  row.p_array_m = positioning::p_array_from_local(pose, s.installation, P_local_m);
  row.range_at_rx_m = row.p_array_m.norm();
  row.cos_x = row.p_array_m.x() / row.range_at_rx_m;
  row.cos_y = row.p_array_m.y() / row.range_at_rx_m;
  row.p_local_m = P_local_m;
  if (layered) {
    // Back along the arriving ray, rotated into U (difference of two points: rotation only).
    const Eigen::Vector3d back_local = -ray.slowness_s_per_m.normalized();
    const Eigen::Vector3d u_array =
        positioning::p_array_from_local(pose, s.installation, ray.reference_local_m + back_local) -
        positioning::p_array_from_local(pose, s.installation, ray.reference_local_m);
    row.arrival_cos_x = u_array.x();
    row.arrival_cos_y = u_array.y();
  }
  for (int e = 0; e < elements; ++e) {
    row.t_rx_element_s.push_back(layered ? solve_plane_wave_arrival_s(e, ray, row.t_reply_s)
                                         : solve_arrival_s(e, P_local_m, row.t_reply_s));
  }
  // d tau / d t with tau = t - r(t)/c (or t - s.a(t) through a profile), by a central
  // difference over +-1 ms. A moving reference's tau solves tau = t - |a(t) - P(tau)|/c.
  const double h_s = 1e-3;
  if (moving) {
    const auto emission_s = [&](double t_s) {
      const Eigen::Vector3d a_m = point_local_m(-1, t_s);
      double tau_s = row.t_reply_s;
      // Contraction |v_P|/c per step from an error of at most the 1 ms step.
      for (int iteration = 0; iteration < 6; ++iteration) {
        tau_s = t_s - (a_m - moving->transducer_local_m(tau_s)).norm() / c_mps;
      }
      return tau_s;
    };
    row.doppler_factor = (emission_s(row.t_rx_s + h_s) - emission_s(row.t_rx_s - h_s)) / (2.0 * h_s);
  } else if (layered) {
    const Eigen::Vector3d da_m = point_local_m(-1, row.t_rx_s + h_s) - point_local_m(-1, row.t_rx_s - h_s);
    row.doppler_factor = 1.0 - ray.slowness_s_per_m.dot(da_m) / (2.0 * h_s);
  } else {
    const double r_plus_m = (P_local_m - point_local_m(-1, row.t_rx_s + h_s)).norm();
    const double r_minus_m = (P_local_m - point_local_m(-1, row.t_rx_s - h_s)).norm();
    row.doppler_factor = 1.0 - (r_plus_m - r_minus_m) / (2.0 * h_s) / c_mps;
  }
  row.amplitude_fs = amplitude_fs(j, row.range_at_rx_m);
  const double energy = replica_window_energy(tc.reply, fs_hz);
  row.expected_snr_db =
      s.noise.rms_fs > 0.0
          ? 10.0 * std::log10(row.amplitude_fs * row.amplitude_fs * energy / (4.0 * s.noise.rms_fs * s.noise.rms_fs))
          : std::numeric_limits<double>::infinity();

  return row;
}

// The paths a reply reaches the array by: direct, and with surface_reflection the surface
// image; each with the span of times it covers at the elements.
void ScenarioSimulator::add_paths(const TruthRow& row, const RayArrival& ray) {
  const auto& s = scenario_;
  const int elements = channel_count();
  const bool layered = s.sound_velocity.has_value();
  const auto& tc = s.transponders[row.transponder_index];
  const Eigen::Vector3d P_local_m = row.p_local_m;  // where the reply leaves (a moving reference's at t_reply)
  std::vector<std::pair<Eigen::Vector3d, double>> sources{{P_local_m, 1.0}};
  if (s.propagation.surface_reflection) {
    Eigen::Vector3d image_local_m = P_local_m;
    image_local_m.z() = 2.0 * s.propagation.surface_up_m - P_local_m.z();
    sources.emplace_back(image_local_m, s.propagation.surface_reflection_coefficient);
  }
  // A moving reference's motion during the reply: the quadratic through its trajectory at the
  // reply's start, middle and end (its third-order term, jerk x T^3 / 6, is 2e-10 m for a
  // 1.5 m/s boat on a 20 m circle over 5 ms).
  const ReferenceTrajectory* moving = reference_trajectory(row.transponder_index);
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();
  if (moving) {
    const double T_s = tc.reply.duration_s;
    const Eigen::Vector3d to_middle_m = moving->transducer_local_m(row.t_reply_s + 0.5 * T_s) - P_local_m;
    const Eigen::Vector3d to_end_m = moving->transducer_local_m(row.t_reply_s + T_s) - P_local_m;
    velocity_mps = (4.0 * to_middle_m - to_end_m) / T_s;
    acceleration_mps2 = 2.0 * (to_end_m - velocity_mps * T_s) / (T_s * T_s);
  }
  for (std::size_t source = 0; source < sources.size(); ++source) {
    const auto& [source_local_m, coefficient] = sources[source];
    Path path;
    path.truth_index = truth_.size();
    path.source_local_m = source_local_m;
    path.coefficient = coefficient;
    if (moving) {
      // The surface image (the second source) moves as the mirror image of the direct one.
      const double mirror = source == 0 ? 1.0 : -1.0;
      path.moving_source = true;
      path.source_velocity_mps = velocity_mps;
      path.source_velocity_mps.z() *= mirror;
      path.source_acceleration_mps2 = acceleration_mps2;
      path.source_acceleration_mps2.z() *= mirror;
    }
    path.t_first_s = std::numeric_limits<double>::infinity();
    path.t_last_s = -std::numeric_limits<double>::infinity();
    path.has_ray = layered;
    path.ray = ray;
    for (int e = 0; e < elements && layered; ++e) {
      path.t_first_s = std::min(path.t_first_s, solve_plane_wave_arrival_s(e, ray, row.t_reply_s));
      path.t_last_s = std::max(path.t_last_s, solve_plane_wave_arrival_s(e, ray, row.t_reply_s + tc.reply.duration_s));
    }
    for (int e = 0; e < elements && !layered; ++e) {
      path.t_first_s = std::min(path.t_first_s, solve_arrival_s(e, source_local_m, row.t_reply_s));
      path.t_last_s = std::max(path.t_last_s, solve_arrival_s(e, path.source_at_m(tc.reply.duration_s),
                                                              row.t_reply_s + tc.reply.duration_s));
    }
    paths_.push_back(path);
  }
}

// Replies that arrive after the next interrogation confuse a processor that searches each
// ping's window up to the next ping: say so. The recording runs to the last arrival plus
// the tail.
void ScenarioSimulator::check_schedule(const std::vector<double>& t_tx_list) {
  const auto& s = scenario_;
  const double fs_hz = s.recording.sample_rate_hz;
  double last_arrival_s = 0.0;
  for (const auto& p : paths_) last_arrival_s = std::max(last_arrival_s, p.t_last_s);
  for (const auto& row : truth_) {
    const auto next = static_cast<std::size_t>(row.ping) + 1;
    if (next < t_tx_list.size() && row.t_rx_s + s.transponders[row.transponder_index].reply.duration_s >
                                       t_tx_list[next] + s.transponders[row.transponder_index].turnaround_s) {
      std::ostringstream msg;
      msg << "ping " << row.ping << " transponder " << row.transponder << ": the reply (t_rx = " << row.t_rx_s
          << " s) ends after the next ping's earliest reply could begin; lengthen pings.interval_s";
      warnings_.push_back(msg.str());
      if (warnings_.size() > 20) break;
    }
  }
  double interval_s = s.pings.interval_s;
  if (t_tx_list.size() > 1) interval_s = t_tx_list.back() - t_tx_list[t_tx_list.size() - 2];
  const double end_s = std::max(t_tx_list.back() + interval_s, last_arrival_s + s.recording.tail_s);
  // The scenario parser bounds the schedule; a transponder far from the track can still push
  // the last arrival out by hours, so the same limit (frames x channels) is checked here.
  constexpr double kMaxRecordingSamples = 6.0e9;
  const double samples = core::seconds_to_samples(end_s, fs_hz) * static_cast<double>(s.elements_array_m.cols());
  if (!(samples <= kMaxRecordingSamples)) {
    std::ostringstream msg;
    msg << s.source << ": transponders: the last reply arrives at " << last_arrival_s << " s, so the recording ("
        << samples << " samples) would be over the limit of " << kMaxRecordingSamples
        << "; is a transponder's position_enu_m far from the track?";
    throw core::InputError(msg.str());
  }
  frame_count_ = static_cast<std::int64_t>(std::ceil(core::seconds_to_samples(end_s, fs_hz))) + 1;
}

double ScenarioSimulator::duration_s() const {
  return core::samples_to_seconds(static_cast<double>(frame_count_), sample_rate_hz());
}

double ScenarioSimulator::amplitude_fs(std::size_t transponder, double range_m) const {
  double a = amplitude_at_1m_fs_[transponder];
  if (scenario_.propagation.spherical_spreading) a /= std::max(range_m, 1.0);
  return a * std::pow(10.0, -absorption_db_per_km_[transponder] * range_m / 20000.0);
}

Eigen::Vector3d ScenarioSimulator::point_local_m(int element, double time_s) const {
  const auto pose = trajectory_.pose_at(time_s);
  return positioning::C_local_from_vessel(pose.attitude) * points_vessel_m_.col(element + 1) + pose.origin_local_m;
}

double ScenarioSimulator::solve_arrival_s(int element, const Eigen::Ref<const Eigen::Vector3d>& source_local_m,
                                          double t_emit_s) const {
  const double c_mps = scenario_.sound_speed_mps;
  double t_s = t_emit_s + (point_local_m(element, t_emit_s) - source_local_m).norm() / c_mps;
  // Fixed point t = t_emit + r(t)/c: the error shrinks by |dr/dt|/c (< 1e-2) per step.
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double next_s = t_emit_s + (point_local_m(element, t_s) - source_local_m).norm() / c_mps;
    const double change_s = std::abs(next_s - t_s);
    t_s = next_s;
    if (change_s < 1e-14 * std::max(1.0, std::abs(t_s))) break;
  }
  return t_s;
}

double ScenarioSimulator::depth_m(const Eigen::Ref<const Eigen::Vector3d>& point_local_m) const {
  return scenario_.propagation.surface_up_m - point_local_m.z();
}

ScenarioSimulator::RayArrival ScenarioSimulator::eigen_arrival(
    const Eigen::Ref<const Eigen::Vector3d>& source_local_m,
    const Eigen::Ref<const Eigen::Vector3d>& point_local_m) const {
  if (!scenario_.sound_velocity) {
    throw std::invalid_argument("eigen_arrival: the scenario has no sound-velocity profile");
  }
  const auto& profile = scenario_.sound_velocity->profile;
  const double point_depth_m = depth_m(point_local_m);
  const double source_depth_m = depth_m(source_local_m);
  const Eigen::Vector2d horizontal_m = (source_local_m - point_local_m).head<2>();
  const double distance_m = horizontal_m.norm();
  const bool source_deeper = source_depth_m > point_depth_m;
  std::optional<ocean::Eigenray> ray;
  if (source_depth_m != point_depth_m) {
    ray = source_deeper ? ocean::find_eigenray(profile, point_depth_m, source_depth_m, distance_m)
                        : ocean::find_eigenray(profile, source_depth_m, point_depth_m, distance_m);
  }
  if (!ray) {
    std::ostringstream msg;
    msg << "no direct ray through the sound-velocity profile joins depth " << source_depth_m << " m and depth "
        << point_depth_m << " m at " << distance_m << " m horizontally";
    throw std::invalid_argument(msg.str());
  }
  // The angle from the vertical at the point's end: the launch angle when the point is the
  // shallow end, the arrival angle when it is the deep end.
  const double angle_rad = source_deeper ? ray->launch_angle_rad : ray->arrival_angle_rad;
  const Eigen::Vector2d toward_source =
      distance_m > 0.0 ? Eigen::Vector2d(horizontal_m / distance_m) : Eigen::Vector2d::Zero();
  Eigen::Vector3d direction;  // of propagation at the point: away from the source horizontally
  direction.head<2>() = -std::sin(angle_rad) * toward_source;
  direction.z() = source_deeper ? std::cos(angle_rad) : -std::cos(angle_rad);
  RayArrival out;
  out.travel_time_s = ray->travel_time_s;
  out.reference_local_m = point_local_m;
  out.slowness_s_per_m = direction / profile.speed_at_mps(point_depth_m);
  return out;
}

double ScenarioSimulator::solve_plane_wave_arrival_s(int element, const RayArrival& ray, double t_emit_s) const {
  const auto arrival_s = [&](double t_s) {
    return t_emit_s + ray.travel_time_s + ray.slowness_s_per_m.dot(point_local_m(element, t_s) - ray.reference_local_m);
  };
  double t_s = arrival_s(t_emit_s + ray.travel_time_s);
  // The same contraction as solve_arrival_s(): factor |v.s| ~ |v|/c per step.
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double next_s = arrival_s(t_s);
    const double change_s = std::abs(next_s - t_s);
    t_s = next_s;
    if (change_s < 1e-14 * std::max(1.0, std::abs(t_s))) break;
  }
  return t_s;
}

std::pair<double, ScenarioSimulator::RayArrival> ScenarioSimulator::solve_ray_arrival_s(
    const Eigen::Ref<const Eigen::Vector3d>& source_local_m, double t_emit_s) const {
  // Start from the straight-line guess, then alternate: eigenray to where the centre is,
  // plane-wave arrival time from it, until the centre at that time is where the ray ends.
  // The plane wave's error at an offset delta is ~ delta^2 / (2 R), so two rays do (thermocline scenario).
  double t_s = solve_arrival_s(-1, source_local_m, t_emit_s);
  RayArrival ray = eigen_arrival(source_local_m, point_local_m(-1, t_s));
  for (int iteration = 0; iteration < 10; ++iteration) {
    t_s = solve_plane_wave_arrival_s(-1, ray, t_emit_s);
    const Eigen::Vector3d a_local_m = point_local_m(-1, t_s);
    if ((a_local_m - ray.reference_local_m).norm() < 1e-6) break;
    ray = eigen_arrival(source_local_m, a_local_m);
  }
  return {t_s, ray};
}

double ScenarioSimulator::path_contribution(const Path& path, const Eigen::Vector3d& x_local_m, double time_s) const {
  const TruthRow& row = truth_[path.truth_index];
  const auto& spec = scenario_.transponders[row.transponder_index].reply;
  const double c_mps = scenario_.sound_speed_mps;
  double range_m = (x_local_m - path.source_local_m).norm();
  double tau_s = path.has_ray ? time_s - row.t_reply_s - path.ray.travel_time_s -
                                    path.ray.slowness_s_per_m.dot(x_local_m - path.ray.reference_local_m)
                              : time_s - row.t_reply_s - range_m / c_mps;
  if (path.moving_source) {
    // Emitted at t_reply + tau from where the source is then: tau = t - t_reply - |x - P(tau)|/c,
    // a contraction |v_P|/c (1e-3) from an error of at most |v_P| T / c (7 us): three steps
    // reach 1e-14 s.
    for (int iteration = 0; iteration < 3; ++iteration) {
      range_m = (x_local_m - path.source_at_m(tau_s)).norm();
      tau_s = time_s - row.t_reply_s - range_m / c_mps;
    }
  }
  if (!(tau_s >= 0.0 && tau_s < spec.duration_s)) return 0.0;
  return path.coefficient * amplitude_fs(row.transponder_index, range_m) * dsp::reply_real(spec, tau_s);
}

double ScenarioSimulator::signal_fs(int element, double time_s) const {
  const Eigen::Vector3d x_local_m = point_local_m(element, time_s);
  double value = 0.0;
  for (const auto& path : paths_) {
    if (time_s < path.t_first_s - 1e-6 || time_s > path.t_last_s + 1e-6) continue;
    value += path_contribution(path, x_local_m, time_s);
  }
  return value;
}

void ScenarioSimulator::render_block(std::int64_t block_index, std::vector<double>& interleaved, bool with_noise) const {
  const double fs_hz = sample_rate_hz();
  const int channels = channel_count();
  const std::int64_t n0 = block_index * kBlockFrames;
  const std::int64_t n1 = std::min(n0 + kBlockFrames, frame_count_);
  if (block_index < 0 || n0 >= frame_count_) throw std::invalid_argument("render_block: no block " + std::to_string(block_index));
  interleaved.assign(static_cast<std::size_t>(n1 - n0) * static_cast<std::size_t>(channels), 0.0);
  if (with_noise && scenario_.noise.rms_fs > 0.0) {
    std::mt19937_64 rng(mix(scenario_.seed ^ kNoiseStream) ^ mix(static_cast<std::uint64_t>(block_index)));
    std::normal_distribution<double> gauss(0.0, scenario_.noise.rms_fs);
    const double sign = scenario_.antithetic ? -1.0 : 1.0;
    for (double& v : interleaved) v = sign * gauss(rng);
  }
  const double t_block_first_s = core::samples_to_seconds(static_cast<double>(n0), fs_hz);
  const double t_block_last_s = core::samples_to_seconds(static_cast<double>(n1 - 1), fs_hz);
  for (const auto& path : paths_) {
    if (path.t_first_s > t_block_last_s + 1e-3) break;  // sorted by t_first_s
    if (path.t_last_s < t_block_first_s - 1e-3) continue;
    const auto first = std::max<std::int64_t>(
        n0, static_cast<std::int64_t>(std::floor(core::seconds_to_samples(path.t_first_s, fs_hz))) - 2);
    const auto last = std::min<std::int64_t>(
        n1 - 1, static_cast<std::int64_t>(std::ceil(core::seconds_to_samples(path.t_last_s, fs_hz))) + 2);
    for (std::int64_t n = first; n <= last; ++n) {
      const double t_s = core::samples_to_seconds(static_cast<double>(n), fs_hz);
      const auto pose = trajectory_.pose_at(t_s);
      const Eigen::Matrix3d C_local_from_vessel = positioning::C_local_from_vessel(pose.attitude);
      double* frame = interleaved.data() + static_cast<std::size_t>(n - n0) * static_cast<std::size_t>(channels);
      for (int e = 0; e < channels; ++e) {
        const Eigen::Vector3d x_local_m = C_local_from_vessel * points_vessel_m_.col(e + 1) + pose.origin_local_m;
        frame[e] += path_contribution(path, x_local_m, t_s);
      }
    }
  }
}

std::vector<positioning::NavRecord> ScenarioSimulator::navigation(bool with_errors) const {
  const auto& nav = scenario_.navigation;
  const double end_s = duration_s();
  const auto count = static_cast<std::size_t>(std::floor(end_s * nav.rate_hz)) + 1;
  std::vector<double> times_s(count);
  for (std::size_t k = 0; k < count; ++k) times_s[k] = static_cast<double>(k) / nav.rate_hz;
  if (times_s.back() < end_s - 1e-9) times_s.push_back(end_s);

  std::mt19937_64 rng(mix(scenario_.seed ^ kNavigationStream));
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double sign = scenario_.antithetic ? -1.0 : 1.0;
  std::array<double, 6> z{};  // unit-variance Gauss-Markov states: east, north, up, heading, pitch, roll
  std::vector<positioning::NavRecord> records;
  records.reserve(times_s.size());
  for (std::size_t k = 0; k < times_s.size(); ++k) {
    const double dt_s = k == 0 ? 0.0 : times_s[k] - times_s[k - 1];
    const double a = (k == 0 || nav.correlation_time_s <= 0.0) ? 0.0 : std::exp(-dt_s / nav.correlation_time_s);
    const double b = std::sqrt(1.0 - a * a);
    for (double& state : z) state = a * state + b * sign * gauss(rng);
    const auto pose = trajectory_.pose_at(times_s[k]);
    positioning::NavRecord r;
    r.time_s = times_s[k];
    r.origin_local_m = pose.origin_local_m;
    r.heading_deg = core::rad_to_deg(pose.attitude.heading_rad);
    r.pitch_deg = core::rad_to_deg(pose.attitude.pitch_rad);
    r.roll_deg = core::rad_to_deg(pose.attitude.roll_rad);
    if (with_errors) {
      const double baseline_m = (pose.origin_local_m - nav.rtk_base_local_m).norm();
      const double sigma_h_m = nav.horizontal_sigma_m + 1e-6 * nav.horizontal_ppm * baseline_m;
      const double sigma_v_m = nav.vertical_sigma_m + 1e-6 * nav.vertical_ppm * baseline_m;
      r.origin_local_m += Eigen::Vector3d(sigma_h_m * z[0], sigma_h_m * z[1], sigma_v_m * z[2]);
      r.heading_deg += nav.heading_sigma_deg * z[3];
      r.pitch_deg += nav.pitch_sigma_deg * z[4];
      r.roll_deg += nav.roll_sigma_deg * z[5];
    }
    r.heading_deg = std::fmod(r.heading_deg, 360.0);
    if (r.heading_deg < 0.0) r.heading_deg += 360.0;
    records.push_back(r);
  }
  return records;
}

std::vector<positioning::NavRecord> ScenarioSimulator::navigation_records() const { return navigation(true); }
std::vector<positioning::NavRecord> ScenarioSimulator::true_navigation_records() const { return navigation(false); }

void ScenarioSimulator::write_recording(const std::filesystem::path& path,
                                        const std::function<void(double)>& progress) const {
  auto temporary = path;
  temporary += ".tmp." + std::to_string(::getpid());
  const core::RegisteredTemporary removed_on_signal(temporary);
  try {
    dsp::WavWriter writer(temporary, sample_rate_hz(), channel_count(), scenario_.recording.sample_format,
                          frame_count_ * channel_count() * 8 > (std::int64_t{1} << 32) ? dsp::Container::rf64
                                                                                      : dsp::Container::wav);
    std::vector<double> block;
    const std::int64_t blocks = block_count();
    for (std::int64_t b = 0; b < blocks; ++b) {
      render_block(b, block);
      writer.write(std::span<const double>(block));
      if (progress) progress(static_cast<double>(b + 1) / static_cast<double>(blocks));
    }
    writer.close();
    std::filesystem::rename(temporary, path);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
}

std::vector<std::string> truth_csv_columns(int element_count) {
  std::vector<std::string> columns{"ping",          "transponder",   "t_tx_s",          "t_interrogated_s",
                                   "t_reply_s",     "t_rx_s",        "slant_range_m",   "range_at_tx_m",
                                   "range_at_rx_m", "cos_x",         "cos_y",           "x_u_m",
                                   "y_u_m",         "z_u_m",         "east_m",          "north_m",
                                   "up_m",          "doppler_factor", "amplitude_fs",   "expected_snr_db"};
  for (int e = 0; e < element_count; ++e) columns.push_back("t_rx_e" + std::to_string(e + 1) + "_s");
  return columns;
}

void write_truth_csv(const std::filesystem::path& path, const std::vector<TruthRow>& rows, int element_count) {
  core::AtomicOutputFile file(path);
  auto& out = file.stream();
  auto columns = truth_csv_columns(element_count);
  // Only a profile adds the arrival direction, so uniform-water files keep their old layout.
  const bool arrival = !rows.empty() && rows.front().arrival_cos_x.has_value();
  if (arrival) columns.insert(columns.end(), {"arrival_cos_x", "arrival_cos_y"});
  for (std::size_t k = 0; k < columns.size(); ++k) out << (k ? "," : "") << columns[k];
  out << '\n';
  using core::fixed_text;
  // Physical precision (times 1 ns, lengths 0.1 mm, SNR 0.01 dB); the per-element arrivals to
  // 1 ps because their differences are the TDOAs.
  const auto put = [&out](double value, int decimals) { out << ',' << fixed_text(value, decimals); };
  for (const auto& r : rows) {
    out << r.ping << ',' << core::csv_field(r.transponder);
    for (const double t_s : {r.t_tx_s, r.t_interrogated_s, r.t_reply_s, r.t_rx_s}) put(t_s, core::time_decimals);
    for (const double d_m : {r.slant_range_m, r.range_at_tx_m, r.range_at_rx_m}) put(d_m, core::length_decimals);
    put(r.cos_x, core::unit_decimals);
    put(r.cos_y, core::unit_decimals);
    for (int k = 0; k < 3; ++k) put(r.p_array_m[k], core::length_decimals);
    for (int k = 0; k < 3; ++k) put(r.p_local_m[k], core::length_decimals);
    put(r.doppler_factor, core::element_time_decimals);  // 1e-12: a speed of 1.5 nm/s
    put(r.amplitude_fs, core::unit_decimals);
    out << ',';
    if (std::isfinite(r.expected_snr_db)) out << fixed_text(r.expected_snr_db, core::snr_decimals);
    for (int e = 0; e < element_count; ++e) {
      put(r.t_rx_element_s[static_cast<std::size_t>(e)], core::element_time_decimals);
    }
    if (arrival) {
      put(r.arrival_cos_x.value_or(NAN), core::unit_decimals);
      put(r.arrival_cos_y.value_or(NAN), core::unit_decimals);
    }
    out << '\n';
  }
  file.commit();
}

std::vector<TruthRow> read_truth_csv(const std::filesystem::path& path) {
  const core::CsvTable table(path);
  table.require_columns(truth_csv_columns(0));
  int elements = 0;
  while (table.has_column("t_rx_e" + std::to_string(elements + 1) + "_s")) ++elements;
  std::vector<TruthRow> rows;
  for (std::size_t k = 0; k < table.row_count(); ++k) {
    TruthRow r;
    r.ping = static_cast<int>(table.number(k, "ping"));
    r.transponder = table.identifier(k, "transponder");
    r.t_tx_s = table.number(k, "t_tx_s");
    r.t_interrogated_s = table.number(k, "t_interrogated_s");
    r.t_reply_s = table.number(k, "t_reply_s");
    r.t_rx_s = table.number(k, "t_rx_s");
    r.slant_range_m = table.number(k, "slant_range_m");
    r.range_at_tx_m = table.number(k, "range_at_tx_m");
    r.range_at_rx_m = table.number(k, "range_at_rx_m");
    r.cos_x = table.number(k, "cos_x");
    r.cos_y = table.number(k, "cos_y");
    r.p_array_m = {table.number(k, "x_u_m"), table.number(k, "y_u_m"), table.number(k, "z_u_m")};
    r.p_local_m = {table.number(k, "east_m"), table.number(k, "north_m"), table.number(k, "up_m")};
    r.doppler_factor = table.number(k, "doppler_factor");
    r.amplitude_fs = table.number(k, "amplitude_fs");
    r.expected_snr_db =
        table.optional_number(k, "expected_snr_db").value_or(std::numeric_limits<double>::infinity());
    for (int e = 0; e < elements; ++e) r.t_rx_element_s.push_back(table.number(k, "t_rx_e" + std::to_string(e + 1) + "_s"));
    if (table.has_column("arrival_cos_x")) {
      r.arrival_cos_x = table.number(k, "arrival_cos_x");
      r.arrival_cos_y = table.number(k, "arrival_cos_y");
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace usbl::simulation
