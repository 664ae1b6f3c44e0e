#include <usbl/array/plane_wave.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/frontend/motion_correction.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fix_geometry.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace usbl::frontend {
namespace {

struct Line {
  double slope = 0.0;      // at dt = 0
  double intercept = 0.0;  // at dt = 0
  double curvature = 0.0;  // half the second derivative (quadratic fits)
  [[nodiscard]] double at(double dt) const { return intercept + (slope + curvature * dt) * dt; }
};

// Least-squares polynomial (degree 1, or 2 when `quadratic`) through (dt, y), reported as the
// value and slope at dt = 0; empty when the times do not spread. The quadratic term keeps
// the slope unbiased at the ends of a track, where the window is one-sided and the range
// rate changes (0.1 m/s^2 on a 50 m pass at 2.5 m/s would bias a line by 0.05 m/s).
std::optional<Line> fit_line(const std::vector<double>& dt_s, const std::vector<double>& y, bool quadratic = false) {
  const int terms = quadratic ? 3 : 2;
  if (dt_s.size() < static_cast<std::size_t>(terms)) return std::nullopt;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(dt_s.size()), terms);
  Eigen::VectorXd b(static_cast<Eigen::Index>(dt_s.size()));
  for (std::size_t i = 0; i < dt_s.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    A(r, 0) = 1.0;
    A(r, 1) = dt_s[i];
    if (quadratic) A(r, 2) = dt_s[i] * dt_s[i];
    b(r) = y[i];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < terms) return std::nullopt;
  const Eigen::VectorXd x = qr.solve(b);
  return Line{x(1), x(0), quadratic ? x(2) : 0.0};
}

// A direction u^U turned into G: C_U^G u^U, formed as the difference of two point transforms
// (u and the acoustic centre), which equals the rotation to round-off.
Eigen::Vector3d u_local_from_array(const positioning::VesselPose& pose, const positioning::Installation& installation,
                                   const Eigen::Vector3d& u_array) {
  return positioning::p_local_from_array(pose, installation, u_array) -
         positioning::p_local_from_array(pose, installation, Eigen::Vector3d::Zero());
}

// The side of the array a fix is on: below for a planar array; a 3-D array's fix carries it
// in its position.
array::HalfSpace fix_side(const positioning::Fix& f) {
  return f.p_array_m && f.p_array_m->z() > 0.0 ? array::HalfSpace::above : array::HalfSpace::below;
}

}  // namespace

MotionCorrector::MotionCorrector(const io::SystemConfig& config, MotionCorrectionSettings settings)
    : config_(config), settings_(settings) {
  if (!(settings.range_rate_window_s > 0.0)) {
    throw std::invalid_argument("range_rate_window_s must be positive, got " +
                                std::to_string(settings.range_rate_window_s));
  }
  if (!(settings.navigation_velocity_window_s > 0.0)) {
    throw std::invalid_argument("navigation_velocity_window_s must be positive, got " +
                                std::to_string(settings.navigation_velocity_window_s));
  }
  if (settings.min_range_rate_fixes < 2) {
    throw std::invalid_argument("min_range_rate_fixes must be at least 2, got " +
                                std::to_string(settings.min_range_rate_fixes));
  }
  if (!(settings.range_rate_outlier_m > 0.0)) {
    throw std::invalid_argument("range_rate_outlier_m must be positive, got " +
                                std::to_string(settings.range_rate_outlier_m));
  }
  for (const auto& t : config.transponders) {
    t.reply.validate();
    coupling_s_.push_back(dsp::doppler_coupling_s(t.reply));
    epoch_s_.push_back(dsp::direction_epoch_s(t.reply));
  }
}

std::optional<double> MotionCorrector::range_rate_mps(const std::vector<const positioning::Fix*>& same_transponder,
                                                      const std::vector<std::optional<double>>& navigation_rate_mps,
                                                      std::size_t index) const {
  const double t_ref = *same_transponder[index]->t_rx_s;
  const double half = 0.5 * settings_.range_rate_window_s;
  // The window: [first, last] around the fix, sorted by t_rx.
  std::size_t first = index, last = index;
  while (first > 0 && *same_transponder[first - 1]->t_rx_s - t_ref >= -half) --first;
  while (last + 1 < same_transponder.size() && *same_transponder[last + 1]->t_rx_s - t_ref <= half) ++last;
  // With the navigation's range rate at every fix of the window, the ranges only anchor it:
  // what is fitted is range minus the integral of the navigation's rate, whose slope is the
  // navigation's error (the configured installation's error in the direction, slowly
  // varying). Turns and heave, which a quadratic in time cannot follow over the window
  // (0.29 m/s off in a 25 deg/s turn), are in the navigation's rate.
  bool anchored = true;
  for (std::size_t j = first; j <= last && anchored; ++j) anchored = navigation_rate_mps[j].has_value();
  std::vector<double> integral_m(last - first + 1, 0.0);
  if (anchored) {
    const std::size_t centre = index - first;
    for (std::size_t j = centre + 1; j < integral_m.size(); ++j) {
      const std::size_t a = first + j - 1, b = first + j;
      integral_m[j] = integral_m[j - 1] + 0.5 * (*navigation_rate_mps[a] + *navigation_rate_mps[b]) *
                                              (*same_transponder[b]->t_rx_s - *same_transponder[a]->t_rx_s);
    }
    for (std::size_t j = centre; j-- > 0;) {
      const std::size_t a = first + j, b = first + j + 1;
      integral_m[j] = integral_m[j + 1] - 0.5 * (*navigation_rate_mps[a] + *navigation_rate_mps[b]) *
                                              (*same_transponder[b]->t_rx_s - *same_transponder[a]->t_rx_s);
    }
  }
  std::vector<double> dt_s, range_m;
  for (std::size_t j = first; j <= last; ++j) {
    dt_s.push_back(*same_transponder[j]->t_rx_s - t_ref);
    range_m.push_back(*same_transponder[j]->slant_range_m - integral_m[j - first]);
  }
  if (dt_s.size() < settings_.min_range_rate_fixes) return std::nullopt;
  auto line = fit_line(dt_s, range_m, dt_s.size() >= 4);
  if (!line) return std::nullopt;
  // One pass of outlier removal (a wrong detection is metres off, the noise millimetres).
  std::vector<double> kept_dt, kept_range;
  for (std::size_t i = 0; i < dt_s.size(); ++i) {
    if (std::abs(range_m[i] - line->at(dt_s[i])) <= settings_.range_rate_outlier_m) {
      kept_dt.push_back(dt_s[i]);
      kept_range.push_back(range_m[i]);
    }
  }
  if (kept_dt.size() < settings_.min_range_rate_fixes) return std::nullopt;
  line = fit_line(kept_dt, kept_range, kept_dt.size() >= 4);
  if (!line) return std::nullopt;
  const double rate_mps = line->slope + (anchored ? *navigation_rate_mps[index] : 0.0);
  // A vessel does not close on a transponder at 20 m/s: such a slope is a bad fit.
  constexpr double kMaxPlausibleRangeRate_mps = 20.0;
  if (std::abs(rate_mps) > kMaxPlausibleRangeRate_mps) return std::nullopt;
  return rate_mps;
}

namespace {

// A moving reference's (io::ReferenceTrack) velocity in G: a difference of its transducer
// (the track's antenna plus track_offset_m turned by the logged attitude) over +-1 s, where
// 2 cm of GNSS noise per record is 0.01 m/s (7e-6 of c), cut to the track at its ends (at
// least 1 s of it). The antenna's own velocity is not enough: a carrier turning at omega
// moves the transducer omega x offset faster or slower (0.03 m/s for 0.45 m at 0.075 rad/s),
// which the aperture's compression and the epoch step would take as the reference's, a
// cosine error of 2e-5 x u . (omega x offset) / 0.03 m/s. Empty for a fixed transponder or
// outside its track.
std::optional<Eigen::Vector3d> reference_velocity_local_mps(const io::TransponderConfig& transponder, double t_s) {
  if (!transponder.track) return std::nullopt;
  constexpr double kHalf_s = 1.0;
  const auto& path = transponder.track->path;
  const double t0_s = std::max(t_s - kHalf_s, path.first_time_s());
  const double t1_s = std::min(t_s + kHalf_s, path.last_time_s());
  if (!(t1_s - t0_s >= kHalf_s)) return std::nullopt;
  const auto before = path.pose_at(t0_s);
  const auto after = path.pose_at(t1_s);
  if (!before || !after) return std::nullopt;
  const Eigen::Vector3d& offset_m = transponder.track_offset_m;
  const Eigen::Vector3d p0_m = before->origin_local_m + positioning::C_local_from_vessel(before->attitude) * offset_m;
  const Eigen::Vector3d p1_m = after->origin_local_m + positioning::C_local_from_vessel(after->attitude) * offset_m;
  return Eigen::Vector3d((p1_m - p0_m) / (t1_s - t0_s));
}

}  // namespace

std::optional<double> MotionCorrector::navigation_range_rate_mps(const positioning::Fix& fix,
                                                                 const positioning::Navigation& navigation,
                                                                 std::optional<double> max_gap_s) const {
  const auto u_array = array::direction_from_cosines(*fix.cos_x, *fix.cos_y, fix_side(fix));
  const auto pose = navigation.pose_at(*fix.t_rx_s, max_gap_s);
  if (!u_array || !pose) return std::nullopt;
  const auto v_local = velocity_local_mps(navigation, *fix.t_rx_s, TrackedPoint::acoustic_centre);
  if (!v_local) return std::nullopt;
  const Eigen::Vector3d u_local = u_local_from_array(*pose, config_.installation, *u_array);
  return -v_local->dot(u_local);
}

std::optional<Eigen::Vector3d> MotionCorrector::velocity_local_mps(const positioning::Navigation& navigation,
                                                                   double t_s, TrackedPoint point) const {
  constexpr int kHalfSamples = 10;
  const double half = 0.5 * settings_.navigation_velocity_window_s;
  const double step = half / kHalfSamples;
  std::vector<double> dt_s;
  std::vector<Eigen::Vector3d> centre_m;
  for (int j = -kHalfSamples; j <= kHalfSamples; ++j) {
    const double t = t_s + j * step;
    if (t < navigation.first_time_s() || t > navigation.last_time_s()) continue;
    const auto pose = navigation.pose_at(t);
    if (!pose) continue;
    dt_s.push_back(t - t_s);
    centre_m.push_back(point == TrackedPoint::acoustic_centre
                           ? positioning::p_local_from_array(*pose, config_.installation, Eigen::Vector3d::Zero())
                           : pose->origin_local_m);
  }
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> y;
    y.reserve(centre_m.size());
    for (const auto& c : centre_m) y.push_back(c(axis));
    const auto line = fit_line(dt_s, y);
    if (!line) return std::nullopt;
    v(axis) = line->slope;
  }
  return v;
}

namespace {

// Per transponder, its ok fixes with a range and cosines (the ones the corrections need),
// sorted by t_rx as they were measured.
std::vector<std::vector<std::size_t>> ok_fixes_by_transponder(const io::SystemConfig& config,
                                                              const std::vector<positioning::Fix>& fixes) {
  std::vector<std::vector<std::size_t>> order(config.transponders.size());
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const positioning::Fix& f = fixes[i];
    if (f.status != positioning::FixStatus::ok || !f.t_rx_s || !f.slant_range_m || !f.cos_x || !f.cos_y) continue;
    const auto k = config.transponder_index(f.transponder);
    if (k) order[*k].push_back(i);
  }
  for (auto& list : order) {
    std::sort(list.begin(), list.end(),
              [&](std::size_t a, std::size_t b) { return *fixes[a].t_rx_s < *fixes[b].t_rx_s; });
  }
  return order;
}

}  // namespace

std::vector<std::optional<double>> MotionCorrector::range_rates_mps(
    const std::vector<positioning::Fix>& fixes, const std::vector<std::vector<std::size_t>>& order,
    const std::vector<std::optional<double>>& navigation_rate_mps) const {
  std::vector<std::optional<double>> range_rate(fixes.size());
  for (const auto& list : order) {
    std::vector<const positioning::Fix*> same;
    std::vector<std::optional<double>> same_navigation_rate;
    same.reserve(list.size());
    for (std::size_t i : list) {
      same.push_back(&fixes[i]);
      same_navigation_rate.push_back(navigation_rate_mps[i]);
    }
    for (std::size_t j = 0; j < list.size(); ++j) range_rate[list[j]] = range_rate_mps(same, same_navigation_rate, j);
  }
  return range_rate;
}

std::vector<std::optional<MotionCorrectionRecord>> MotionCorrector::apply(std::vector<positioning::Fix>& fixes,
                                                                          const positioning::Navigation& navigation,
                                                                          std::optional<double> max_gap_s) const {
  const auto order = ok_fixes_by_transponder(config_, fixes);
  // The navigation's range rate of each such fix: minus the acoustic centre's velocity along
  // the measured direction (rotated into G by the configured installation).
  std::vector<std::optional<double>> navigation_rate(fixes.size());
  for (const auto& list : order) {
    for (std::size_t i : list) navigation_rate[i] = navigation_range_rate_mps(fixes[i], navigation, max_gap_s);
  }
  const auto range_rate = range_rates_mps(fixes, order, navigation_rate);
  std::vector<std::optional<MotionCorrectionRecord>> records(fixes.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    for (std::size_t i : order[k]) {
      records[i] = correct_fix(fixes[i], k, {range_rate[i], navigation_rate[i]}, navigation, max_gap_s);
    }
  }
  return records;
}

std::optional<MotionCorrector::RadialSpeeds> MotionCorrector::radial_speeds(const positioning::Fix& fix,
                                                                            std::size_t transponder,
                                                                            MeasuredRates rates,
                                                                            const positioning::Navigation& navigation,
                                                                            std::optional<double> max_gap_s) const {
  const auto u_array = array::direction_from_cosines(*fix.cos_x, *fix.cos_y, fix_side(fix));
  const auto pose = navigation.pose_at(*fix.t_rx_s, max_gap_s);
  if (!u_array || !pose) return std::nullopt;
  RadialSpeeds speeds;
  // A tracked reference's velocity and its speed along the line of sight (array to it, in G).
  speeds.v_reference_local_mps = reference_velocity_local_mps(config_.transponders[transponder], *fix.t_rx_s);
  if (speeds.v_reference_local_mps) {
    const Eigen::Vector3d u_local = u_local_from_array(*pose, config_.installation, *u_array);
    speeds.reference_radial_mps = u_local.dot(*speeds.v_reference_local_mps);
  }
  if (rates.range_rate_mps) {
    // The ranges' rate is the relative one: the reference's own motion is in it.
    speeds.closing_mps = -*rates.range_rate_mps;
    speeds.source = RadialSpeedSource::range_rate;
  } else if (rates.navigation_rate_mps) {
    // The navigation gives the array's motion only; the reference's is added from its track.
    speeds.closing_mps = -*rates.navigation_rate_mps - speeds.reference_radial_mps;
    speeds.source = RadialSpeedSource::navigation;
  } else {
    return std::nullopt;
  }
  return speeds;
}

MotionCorrector::EpochFix MotionCorrector::fix_at_epoch(const positioning::Fix& fix, std::size_t transponder,
                                                        const RadialSpeeds& speeds, double eta) const {
  const double c_mps = config_.sound_speed_mps;
  const auto& t = config_.transponders[transponder];
  const double range_rate_mps = -speeds.closing_mps;
  EpochFix out;
  // (1) The peak moved by coupling x (eta - 1) (an HFM: exactly coupling x (1 - 1/eta)).
  out.t_rx_s = *fix.t_rx_s - dsp::doppler_peak_shift_s(t.reply, coupling_s_[transponder], eta);
  // (2) Cosines at the epoch, undoing the aperture compression. Only the array's own
  // motion compresses the aperture: a moving reference's speed along the line of sight is
  // in the range rate (and the Doppler of (1)) but not here (1e-3 of the cosines at 1.5 m/s).
  const double aperture_eta = 1.0 + (speeds.closing_mps + speeds.reference_radial_mps) / c_mps;
  const double cos_x_epoch = aperture_eta * *fix.cos_x;
  const double cos_y_epoch = aperture_eta * *fix.cos_y;
  // (3) Eq. 10 with the corrected t_rx is the mean of the legs; the return leg at t_rx
  // is longer by range_rate (t_rx - t_tx) / 2, and at the epoch by range_rate x epoch more.
  // A moving reference's share of the range rate acts only over the turnaround (the legs
  // join it at t_i and t_reply): over the two legs' travel time it is taken back, or the
  // return leg comes out v_radial R / c long (4 cm at 1.5 m/s and 40 m).
  out.slant_range_m = positioning::slant_range_m(c_mps, fix.t_tx_s, out.t_rx_s, t.turnaround_s);
  const double travel_s = out.t_rx_s - fix.t_tx_s - t.turnaround_s;
  const double range_at_rx_m = out.slant_range_m + range_rate_mps * (out.t_rx_s - fix.t_tx_s) / 2.0 -
                               speeds.reference_radial_mps * travel_s / 2.0;
  const double range_at_epoch_m = range_at_rx_m + range_rate_mps * epoch_s_[transponder];
  // The cosines were a direction's (on the unit circle at most); scaled by the aperture's
  // eta they may leave it by eta^2 - 1 in |u_xy|^2, which puts the direction on the plane,
  // not out of existence (the fix's own noise was judged by the cycle search).
  const auto u_epoch = array::direction_from_cosines(cos_x_epoch, cos_y_epoch, fix_side(fix),
                                                     std::max(aperture_eta * aperture_eta - 1.0, 0.0) + 1e-9);
  if (range_at_epoch_m > 0.0 && u_epoch) out.p_array_m = range_at_epoch_m * *u_epoch;
  return out;
}

Eigen::Vector3d MotionCorrector::p_array_at_rx_m(const Eigen::Vector3d& p_epoch_array_m, double t_rx_s, double epoch_s,
                                                 const std::optional<Eigen::Vector3d>& v_reference_local_mps,
                                                 const positioning::Navigation& navigation,
                                                 std::optional<double> max_gap_s) const {
  const auto pose_rx = navigation.pose_at(t_rx_s, max_gap_s);
  auto pose_epoch = navigation.pose_at(t_rx_s + epoch_s, max_gap_s);
  const auto v_origin = velocity_local_mps(navigation, t_rx_s, TrackedPoint::vessel_origin);
  if (!pose_rx || !pose_epoch || !v_origin) return p_epoch_array_m;
  // Attitude interpolated (attitude sensors are quiet), position stepped by the fitted
  // velocity (positions carry white noise).
  pose_epoch->origin_local_m = pose_rx->origin_local_m + *v_origin * epoch_s;
  Eigen::Vector3d reference_local_m =
      positioning::p_local_from_array(*pose_epoch, config_.installation, p_epoch_array_m);
  // A moving reference sent the reply's energy centroid an epoch after its first sample,
  // from v x epoch further on (3.9 mm at 1.5 m/s): the fix is where the reply started.
  if (v_reference_local_mps) reference_local_m -= *v_reference_local_mps * epoch_s;
  return positioning::p_array_from_local(*pose_rx, config_.installation, reference_local_m);
}

std::optional<MotionCorrectionRecord> MotionCorrector::correct_fix(positioning::Fix& fix, std::size_t transponder,
                                                                   MeasuredRates rates,
                                                                   const positioning::Navigation& navigation,
                                                                   std::optional<double> max_gap_s) const {
  const auto speeds = radial_speeds(fix, transponder, rates, navigation, max_gap_s);
  if (!speeds) return std::nullopt;
  MotionCorrectionRecord record;
  record.source = speeds->source;
  record.eta = 1.0 + speeds->closing_mps / config_.sound_speed_mps;
  record.epoch_s = epoch_s_[transponder];
  const EpochFix at_epoch = fix_at_epoch(fix, transponder, *speeds, record.eta);
  fix.t_rx_s = at_epoch.t_rx_s;
  fix.slant_range_m = at_epoch.slant_range_m;
  if (!at_epoch.p_array_m) {
    fix.status = positioning::FixStatus::degenerate_geometry;
    fix.p_array_m.reset();
    return record;
  }
  // (4) From the pose at the epoch to the pose at t_rx.
  const Eigen::Vector3d p_m = p_array_at_rx_m(*at_epoch.p_array_m, at_epoch.t_rx_s, record.epoch_s,
                                              speeds->v_reference_local_mps, navigation, max_gap_s);
  const double range_m = p_m.norm();
  fix.p_array_m = p_m;
  fix.cos_x = p_m.x() / range_m;
  fix.cos_y = p_m.y() / range_m;
  return record;
}

}  // namespace usbl::frontend
