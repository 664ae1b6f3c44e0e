#include <usbl/calibration/observability.hpp>
#include <usbl/core/units.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace usbl::calibration {

std::string_view to_string(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::ok: return "ok";
    case CalibrationStatus::too_few_fixes: return "too_few_fixes";
    case CalibrationStatus::single_bearing: return "single_bearing";
    case CalibrationStatus::straight_below: return "straight_below";
    case CalibrationStatus::no_surveyed_transponder: return "no_surveyed_transponder";
    case CalibrationStatus::no_dual_transponder: return "no_dual_transponder";
    case CalibrationStatus::unobservable: return "unobservable";
    case CalibrationStatus::not_converged: return "not_converged";
  }
  return "unknown";
}

namespace {
// Which installation angle turns the array about an axis of B: heading about z, pitch about
// x, roll about y (rotations.hpp).
std::string angle_about(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d a = axis.cwiseAbs();
  if (a.z() >= a.x() && a.z() >= a.y()) return "heading";
  return a.x() >= a.y() ? "pitch" : "roll";
}
}  // namespace

GeometryAssessment assess_geometry(const ObservationSet& set, const GeometryCheckOptions& options) {
  if (options.min_fixes < 2) {
    throw std::invalid_argument("GeometryCheckOptions.min_fixes must be >= 2, got " + std::to_string(options.min_fixes));
  }
  if (!(options.min_direction_spread_rad >= 0.0) || !(options.straight_below_rad >= 0.0)) {
    throw std::invalid_argument("GeometryCheckOptions: spreads must be >= 0, got " +
                                std::to_string(options.min_direction_spread_rad) + " and " +
                                std::to_string(options.straight_below_rad));
  }
  GeometryAssessment out;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  // Observed lines of sight with the nominal mounting undone, so that "below" means below the vessel.
  const Eigen::Matrix3d C_vessel_from_nominal =
      positioning::C_array_from_vessel_nominal(set.installation.mounting).transpose();
  for (const auto& o : set.observations) {
    if (options.use_predictions && !o.has_prediction) continue;
    const Eigen::Vector3d v =
        options.use_predictions ? o.p_vessel_m : Eigen::Vector3d(C_vessel_from_nominal * o.p_array_m);
    const double norm = v.norm();
    if (!(norm > 0.0)) continue;
    const Eigen::Vector3d u = v / norm;
    scatter += u * u.transpose();
    mean += u;
    ++n;
  }
  if (n < options.min_fixes) {
    out.status = CalibrationStatus::too_few_fixes;
    std::ostringstream m;
    m << "too few fixes: " << n << (options.use_predictions ? " fixes of surveyed transponders" : " fixes")
      << ", at least " << options.min_fixes << " needed to separate three angles";
    out.message = m.str();
    return out;
  }
  scatter /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  // Eigenvalues ascending: a narrow bundle of lines of sight has two small eigenvalues;
  // the middle one measures the spread in its widest transverse direction.
  out.direction_spread_rad = std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
  if (out.direction_spread_rad >= options.min_direction_spread_rad) return out;
  const Eigen::Vector3d axis = eig.eigenvectors().col(2);
  const Eigen::Vector3d line = mean.dot(axis) < 0.0 ? Eigen::Vector3d(-axis) : axis;
  std::ostringstream m;
  m.precision(3);
  const double spread_deg = core::rad_to_deg(out.direction_spread_rad);
  if (std::acos(std::clamp(-line.z(), -1.0, 1.0)) <= options.straight_below_rad) {
    out.status = CalibrationStatus::straight_below;
    m << "the transponder is straight below the array at every fix (lines of sight within " << spread_deg
      << " deg of each other, " << core::rad_to_deg(std::acos(std::clamp(-line.z(), -1.0, 1.0)))
      << " deg from vertical): the heading angle cannot be separated; sail so the transponder is seen "
         "at a horizontal offset from several directions";
  } else {
    out.status = CalibrationStatus::single_bearing;
    const double bearing_deg = core::rad_to_deg(std::atan2(line.x(), line.y()));
    const double depression_deg = core::rad_to_deg(std::asin(std::clamp(-line.z(), -1.0, 1.0)));
    m << "all fixes see the transponder from one bearing (" << bearing_deg << " deg from the bow, "
      << depression_deg << " deg below the horizon, spread " << spread_deg
      << " deg): the rotation about that line of sight, mostly the " << angle_about(line)
      << " angle, cannot be separated; sail so the transponder is seen from several directions";
  }
  out.message = m.str();
  return out;
}

}  // namespace usbl::calibration
