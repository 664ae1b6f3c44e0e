#include <usbl/core/precision.hpp>
#include <usbl/core/units.hpp>
#include <usbl/positioning/influence.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

namespace usbl::positioning {
namespace {

void check_geometry(double horizontal_distance_m, double depth_m, double angle_deg) {
  if (!(horizontal_distance_m > 0.0) || !std::isfinite(horizontal_distance_m)) {
    throw std::invalid_argument("horizontal distance must be positive, got " + std::to_string(horizontal_distance_m) +
                                " m");
  }
  if (!(depth_m >= 0.0) || !std::isfinite(depth_m)) {
    throw std::invalid_argument("depth must be zero or positive, got " + std::to_string(depth_m) + " m");
  }
  if (!std::isfinite(angle_deg)) throw std::invalid_argument("installation error angle must be finite");
}

InfluenceRow make_row(InstallationAxis axis, double angle_deg, double horizontal_distance_m,
                      const Eigen::Vector3d& eps_m) {
  InfluenceRow row;
  row.axis = axis;
  row.angle_deg = angle_deg;
  row.eps_x_m = std::abs(eps_m.x());
  row.eps_y_m = std::abs(eps_m.y());
  row.eps_z_m = std::abs(eps_m.z());
  row.eps_h_m = std::hypot(eps_m.x(), eps_m.y());
  row.rel_x = row.eps_x_m / horizontal_distance_m;
  row.rel_y = row.eps_y_m / horizontal_distance_m;
  row.rel_z = row.eps_z_m / horizontal_distance_m;
  row.rel_h = row.eps_h_m / horizontal_distance_m;
  return row;
}

}  // namespace

std::string_view to_string(InstallationAxis axis) {
  switch (axis) {
    case InstallationAxis::heading: return "heading";
    case InstallationAxis::pitch: return "pitch";
    case InstallationAxis::roll: return "roll";
  }
  return "unknown";
}

InfluenceRow influence_row(InstallationAxis axis, double angle_deg, double horizontal_distance_m, double depth_m) {
  check_geometry(horizontal_distance_m, depth_m, angle_deg);
  const double angle_rad = core::deg_to_rad(angle_deg);
  Eigen::Matrix3d C_array_from_vessel_single = Eigen::Matrix3d::Identity();
  switch (axis) {
    case InstallationAxis::heading: C_array_from_vessel_single = C_array_from_vessel_heading(angle_rad); break;
    case InstallationAxis::pitch: C_array_from_vessel_single = C_array_from_vessel_pitch(angle_rad); break;
    case InstallationAxis::roll: C_array_from_vessel_single = C_array_from_vessel_roll(angle_rad); break;
  }
  const Eigen::Vector3d p_vessel_m(horizontal_distance_m, 0.0, -depth_m);  // Eq. 38
  const Eigen::Vector3d p_array_m = C_array_from_vessel_single * p_vessel_m;
  return make_row(axis, angle_deg, horizontal_distance_m, p_vessel_m - p_array_m);  // Eq. 44-46
}

InfluenceRow influence_row_closed_form(InstallationAxis axis, double angle_deg, double horizontal_distance_m,
                                       double depth_m) {
  check_geometry(horizontal_distance_m, depth_m, angle_deg);
  const double a = core::deg_to_rad(angle_deg);
  const double L = horizontal_distance_m, h = depth_m;
  Eigen::Vector3d eps_m = Eigen::Vector3d::Zero();
  switch (axis) {
    case InstallationAxis::heading: eps_m << L * (1.0 - std::cos(a)), L * std::sin(a), 0.0; break;  // Eq. 47-48
    case InstallationAxis::pitch: eps_m << 0.0, h * std::sin(a), h * (std::cos(a) - 1.0); break;    // Eq. 50-51
    case InstallationAxis::roll:  // Eq. 52-53 with the corrected roll sign
      eps_m << L * (1.0 - std::cos(a)) + h * std::sin(a), 0.0, L * std::sin(a) - h * (1.0 - std::cos(a));
      break;
  }
  return make_row(axis, angle_deg, horizontal_distance_m, eps_m);
}

std::vector<InfluenceRow> influence_table(const std::vector<InstallationAxis>& axes,
                                          const std::vector<double>& angles_deg, double horizontal_distance_m,
                                          double depth_m) {
  std::vector<InfluenceRow> rows;
  rows.reserve(axes.size() * angles_deg.size());
  for (const auto axis : axes) {
    for (const double angle_deg : angles_deg) rows.push_back(influence_row(axis, angle_deg, horizontal_distance_m, depth_m));
  }
  return rows;
}

std::string influence_csv_text(const std::vector<InfluenceRow>& rows) {
  std::ostringstream out;
  out << "axis,angle_deg,eps_x_m,eps_y_m,eps_z_m,eps_h_m,rel_x,rel_y,rel_z,rel_h\n";
  // Angles to 1e-6 deg, errors to 0.1 mm, relative errors to 1e-9 (0.1 mm in 100 km).
  using core::fixed_text;
  for (const auto& r : rows) {
    out << to_string(r.axis) << ',' << fixed_text(r.angle_deg, core::angle_decimals);
    for (const double eps_m : {r.eps_x_m, r.eps_y_m, r.eps_z_m, r.eps_h_m}) {
      out << ',' << fixed_text(eps_m, core::length_decimals);
    }
    for (const double rel : {r.rel_x, r.rel_y, r.rel_z, r.rel_h}) out << ',' << fixed_text(rel, core::unit_decimals);
    out << '\n';
  }
  return out.str();
}

std::string influence_table_text(const std::vector<InfluenceRow>& rows, double horizontal_distance_m, double depth_m) {
  std::ostringstream out;
  out << "Positioning error from one installation angle alone: transponder at P^B = (L, 0, -h), L = "
      << horizontal_distance_m << " m, h = " << depth_m << " m\n";
  out << "eps = |P^B - C_B^U P^B| (m); rel = eps / L\n";
  std::string current;
  for (const auto& r : rows) {
    if (current != to_string(r.axis)) {
      current = to_string(r.axis);
      out << "\n" << current << "\n";
      out << std::setw(9) << "angle_deg" << std::setw(12) << "eps_x_m" << std::setw(12) << "eps_y_m" << std::setw(12)
          << "eps_z_m" << std::setw(12) << "eps_h_m" << std::setw(13) << "rel_x" << std::setw(13) << "rel_y"
          << std::setw(13) << "rel_z" << std::setw(13) << "rel_h"
          << "\n";
    }
    out << std::setw(9) << r.angle_deg << std::fixed << std::setprecision(4) << std::setw(12) << r.eps_x_m
        << std::setw(12) << r.eps_y_m << std::setw(12) << r.eps_z_m << std::setw(12) << r.eps_h_m << std::scientific
        << std::setprecision(4) << std::setw(13) << r.rel_x << std::setw(13) << r.rel_y << std::setw(13) << r.rel_z
        << std::setw(13) << r.rel_h << std::defaultfloat << "\n";
  }
  return out.str();
}

}  // namespace usbl::positioning
