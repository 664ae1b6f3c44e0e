#include <usbl/calibration/paper_method.hpp>
#include <usbl/core/units.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace usbl::calibration {

using positioning::InstallationAngles;

PaperMethod::PaperMethod(PaperMethodConfig config) : config_(std::move(config)) {
  const auto check = [](double value, const char* name) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(std::string("PaperMethodConfig.") + name + " must be > 0, got " + std::to_string(value));
    }
  };
  check(config_.roll_threshold_deg, "roll_threshold_deg");
  check(config_.pitch_threshold_deg, "pitch_threshold_deg");
  check(config_.heading_threshold_deg, "heading_threshold_deg");
  if (config_.max_iterations < 1) {
    throw std::invalid_argument("PaperMethodConfig.max_iterations must be >= 1, got " + std::to_string(config_.max_iterations));
  }
  if (config_.upper_transponder.has_value() != config_.lower_transponder.has_value()) {
    throw std::invalid_argument("PaperMethodConfig: name both the upper and the lower roll transponder, or neither");
  }
  if (!(config_.max_pair_tilt >= 0.0)) {
    throw std::invalid_argument("PaperMethodConfig.max_pair_tilt must be >= 0, got " + std::to_string(config_.max_pair_tilt));
  }
  if (config_.min_fixes < 2) {
    throw std::invalid_argument("PaperMethodConfig.min_fixes must be >= 2, got " + std::to_string(config_.min_fixes));
  }
}

namespace {

struct PairIndex {
  std::size_t upper = 0;  // observation indices of the same ping
  std::size_t lower = 0;
};

std::optional<std::size_t> find_id(const ObservationSet& set, const std::string& id) {
  for (std::size_t i = 0; i < set.transponder_ids.size(); ++i) {
    if (set.transponder_ids[i] == id) return i;
  }
  return std::nullopt;
}

// The roll pair (Eq. 58-59): the configured transponders, else the first two surveyed; the
// upper one first. Empty, with status and message set, when there is no usable pair.
std::optional<std::pair<std::size_t, std::size_t>> roll_pair(const ObservationSet& set, const PaperMethodConfig& config,
                                                             PaperMethodResult& result) {
  // Transponders: the pair for roll, transponder 1 (the upper) for pitch and heading.
  std::vector<std::size_t> surveyed;
  for (std::size_t i = 0; i < set.transponder_positions_local_m.size(); ++i) {
    if (set.transponder_positions_local_m[i]) surveyed.push_back(i);
  }
  if (surveyed.empty()) {
    result.status = CalibrationStatus::no_surveyed_transponder;
    result.message = "the paper's method needs surveyed transponder positions (position_enu_m) and none is configured";
    return std::nullopt;
  }
  std::optional<std::size_t> upper;
  std::optional<std::size_t> lower;
  if (config.upper_transponder) {
    upper = find_id(set, *config.upper_transponder);
    lower = find_id(set, *config.lower_transponder);
    if (!upper || !lower || !set.transponder_positions_local_m[*upper] || !set.transponder_positions_local_m[*lower]) {
      result.status = CalibrationStatus::no_dual_transponder;
      result.message = "roll transponders '" + *config.upper_transponder + "' and '" + *config.lower_transponder +
                       "' must both be configured with a surveyed position";
      return std::nullopt;
    }
  } else if (surveyed.size() >= 2) {
    upper = surveyed[0];
    lower = surveyed[1];
  }
  if (!upper || !lower) {
    result.status = CalibrationStatus::no_dual_transponder;
    result.message = "the paper's roll step (Eq. 58-59) needs two surveyed, vertically stacked transponders; only '" +
                     set.transponder_ids[surveyed[0]] + "' is surveyed";
    return std::nullopt;
  }
  // The upper one is the shallower of the two (paper: transponder 1 at h1 < h2).
  if (set.transponder_positions_local_m[*upper]->z() < set.transponder_positions_local_m[*lower]->z()) {
    std::swap(*upper, *lower);
  }
  // Eq. 58-59 assume the pair is stacked vertically: the roll is read off the tilt of a
  // vertical difference. A pair far from vertical mixes heading into the roll step and the
  // iteration need not converge.
  {
    const Eigen::Vector3d d = *set.transponder_positions_local_m[*upper] - *set.transponder_positions_local_m[*lower];
    if (!(d.head<2>().norm() <= config.max_pair_tilt * std::abs(d.z())) || !(std::abs(d.z()) > 0.0)) {
      result.status = CalibrationStatus::no_dual_transponder;
      std::ostringstream m;
      m << "the paper's roll step (Eq. 58-59) needs two vertically stacked transponders; '"
        << set.transponder_ids[*upper] << "' and '" << set.transponder_ids[*lower] << "' are " << d.head<2>().norm()
        << " m apart horizontally and " << std::abs(d.z()) << " m vertically (at most " << config.max_pair_tilt
        << " m horizontally per metre vertically)";
      result.message = m.str();
      return std::nullopt;
    }
  }
  return std::make_pair(*upper, *lower);
}

// The fixes the steps use: the pairs of one ping for roll, the upper transponder's fixes (or
// every transponder's) for pitch and heading.
struct PaperFixes {
  std::vector<PairIndex> pairs;
  std::vector<std::size_t> single;
};

PaperFixes paper_fixes(const ObservationSet& set, const PaperMethodConfig& config, std::size_t upper,
                       std::size_t lower) {
  PaperFixes fixes;
  std::vector<std::size_t>& single = fixes.single;
  std::map<int, std::pair<std::optional<std::size_t>, std::optional<std::size_t>>> by_ping;
  for (std::size_t i = 0; i < set.observations.size(); ++i) {
    const auto& o = set.observations[i];
    if (!o.has_prediction) continue;
    if (o.transponder_index == upper) by_ping[o.ping].first = i;
    if (o.transponder_index == lower) by_ping[o.ping].second = i;
    if (config.pitch_heading_from_all_transponders || o.transponder_index == upper) single.push_back(i);
  }
  for (const auto& [ping, p] : by_ping) {
    if (p.first && p.second) fixes.pairs.push_back({*p.first, *p.second});
  }
  return fixes;
}

// The paper's iteration from zero: roll, then pitch, then heading, until every increment is
// below its threshold.
void iterate_single_axis(const ObservationSet& set, const PaperMethodConfig& config, const PaperFixes& fixes,
                         PaperMethodResult& result) {
  const auto& pairs = fixes.pairs;
  const auto& single = fixes.single;
  InstallationAngles angles;  // accumulated; the paper starts from zero
  const double roll_threshold_rad = core::deg_to_rad(config.roll_threshold_deg);
  const double pitch_threshold_rad = core::deg_to_rad(config.pitch_threshold_deg);
  const double heading_threshold_rad = core::deg_to_rad(config.heading_threshold_deg);
  // The correction: q = C_U^B(accumulated) C_U^B(nominal) P^U. The nominal mounting is undone
  // first, so that the single-axis steps see the misalignment about the vessel's axes alone.
  const Eigen::Matrix3d C_vessel_from_nominal =
      positioning::C_array_from_vessel_nominal(set.installation.mounting).transpose();
  const auto corrected = [&set, C_vessel_from_nominal](const Eigen::Matrix3d& C_vessel_from_array,
                                                       std::size_t i) -> Eigen::Vector3d {
    return C_vessel_from_array * (C_vessel_from_nominal * set.observations[i].p_array_m);
  };
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    PaperIteration row;
    // Each increment is the single-axis angle, in the plane of axes (u, v), that turns the
    // predicted vectors p onto the corrected observations q: atan2(sum p_v q_u - p_u q_v, sum p_u q_u + p_v q_v).
    auto plane_angle_rad = [](int u, int v, const auto& for_each_pair_pq) {
      double cross = 0.0;
      double dot = 0.0;
      for_each_pair_pq([&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
        cross += p(v) * q(u) - p(u) * q(v);
        dot += p(u) * q(u) + p(v) * q(v);
      });
      return std::atan2(cross, dot);
    };
    auto over_single = [&](const Eigen::Matrix3d& C_inv) {
      return [&, C_inv](const auto& add) {
        for (const std::size_t i : single) add(set.observations[i].p_vessel_m, corrected(C_inv, i));
      };
    };
    // Roll (Eq. 58-59): x-z plane, from the predicted to the corrected pair difference.
    row.roll_increment_rad = plane_angle_rad(0, 2, [&](const auto& add) {
      const Eigen::Matrix3d C_inv = positioning::C_array_from_vessel(angles).transpose();
      for (const auto& pair : pairs) {
        add(Eigen::Vector3d(set.observations[pair.upper].p_vessel_m - set.observations[pair.lower].p_vessel_m),
            Eigen::Vector3d(corrected(C_inv, pair.upper) - corrected(C_inv, pair.lower)));
      }
    });
    angles.roll_rad += row.roll_increment_rad;
    // Pitch (Eq. 63): y-z plane; C_B^U(beta) turns +y toward +z, i.e. rot_x(-beta).
    row.pitch_increment_rad =
        plane_angle_rad(1, 2, over_single(positioning::C_array_from_vessel(angles).transpose()));
    angles.pitch_rad += row.pitch_increment_rad;
    // Heading (Eq. 67): x-y plane; C_B^U(alpha) = rot_z(-alpha).
    row.heading_increment_rad =
        plane_angle_rad(0, 1, over_single(positioning::C_array_from_vessel(angles).transpose()));
    angles.heading_rad += row.heading_increment_rad;
    result.iterations.push_back(row);
    if (std::abs(row.roll_increment_rad) < roll_threshold_rad && std::abs(row.pitch_increment_rad) < pitch_threshold_rad &&
        std::abs(row.heading_increment_rad) < heading_threshold_rad) {
      result.angles = angles;
      return;
    }
  }
  result.angles = angles;
  result.status = CalibrationStatus::not_converged;
  std::ostringstream m;
  const auto& last = result.iterations.back();
  m << "no convergence in " << config.max_iterations << " iterations (last increments roll "
    << core::rad_to_deg(last.roll_increment_rad) << ", pitch " << core::rad_to_deg(last.pitch_increment_rad)
    << ", heading " << core::rad_to_deg(last.heading_increment_rad) << " deg)";
  result.message = m.str();
}

}  // namespace

PaperMethodResult PaperMethod::estimate(const ObservationSet& set) const {
  PaperMethodResult result;
  const auto pair = roll_pair(set, config_, result);
  if (!pair) return result;
  const auto [upper, lower] = *pair;
  const PaperFixes fixes = paper_fixes(set, config_, upper, lower);
  const auto& pairs = fixes.pairs;
  const auto& single = fixes.single;
  result.pairs_used = pairs.size();
  result.fixes_used = single.size();
  if (pairs.size() < config_.min_fixes) {
    result.status = CalibrationStatus::no_dual_transponder;
    result.message = "the paper's roll step needs both transponders '" + set.transponder_ids[upper] + "' and '" +
                     set.transponder_ids[lower] + "' in the same ping: " + std::to_string(pairs.size()) +
                     " such pings, at least " + std::to_string(config_.min_fixes) + " needed";
    return result;
  }
  // The single-axis steps cannot see what the lines of sight do not separate either.
  GeometryCheckOptions geometry;
  geometry.min_fixes = config_.min_fixes;
  const auto assessment = assess_geometry(set, geometry);
  if (assessment.status != CalibrationStatus::ok) {
    result.status = assessment.status;
    result.message = assessment.message;
    return result;
  }
  if (single.size() < config_.min_fixes) {
    result.status = CalibrationStatus::too_few_fixes;
    result.message = "too few fixes of '" + set.transponder_ids[upper] +
                     "' for pitch and heading: " + std::to_string(single.size()) + ", at least " +
                     std::to_string(config_.min_fixes) + " needed";
    return result;
  }

  iterate_single_axis(set, config_, fixes, result);
  return result;
}

}  // namespace usbl::calibration
