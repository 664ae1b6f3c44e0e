#include <usbl/core/csv.hpp>
#include <usbl/calibration/calibration_summary.hpp>
#include <usbl/core/units.hpp>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace usbl::calibration {
namespace {

using core::rad_to_deg;

std::string format(const char* pattern, double a) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, a);
  return buffer;
}

std::string padded(std::string_view text, std::size_t width) {
  std::string s(text);
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

/// "  1.978055 +- 0.000412" or "  1.978055 (no sigma)", 24 characters.
std::string angle_cell(double angle_rad, std::optional<double> sigma_rad) {
  std::string cell = format("%10.6f", rad_to_deg(angle_rad));
  cell += sigma_rad && std::isfinite(*sigma_rad) ? " +- " + format("%-9.6f", rad_to_deg(*sigma_rad)) : " (no sigma)   ";
  return cell;
}

std::optional<double> sigma_of(const MethodOutcome& m, int axis) {
  if (!m.sigma) return std::nullopt;
  return axis == 0 ? m.sigma->heading_rad : axis == 1 ? m.sigma->pitch_rad : m.sigma->roll_rad;
}

double angle_of(const positioning::InstallationAngles& a, int axis) {
  return axis == 0 ? a.heading_rad : axis == 1 ? a.pitch_rad : a.roll_rad;
}

void method_rows(std::ostringstream& out, const CalibrationRun& run,
                 const std::optional<positioning::InstallationAngles>& truth) {
  if (run.request.all_methods) {
    out << "method all: paper, wahba and lsq side by side; the top level of the report, the residuals and "
           "--write-config are "
        << to_string(run.request.method) << "'s (*)\n";
  }
  out << "method    heading (deg)            pitch (deg)              roll (deg)               horizontal rms (m)\n";
  for (const auto& m : run.methods) {
    out << padded(to_string(m.method), 6) << (m.method == run.request.method ? "* " : "  ");
    if (!m.has_estimate()) {
      out << "no estimate: " << to_string(m.status) << (m.message.empty() ? "" : " (" + m.message + ")") << "\n";
      continue;
    }
    for (int axis = 0; axis < 3; ++axis)
      out << angle_cell(angle_of(m.installation.angles, axis), sigma_of(m, axis)) << " ";
    out << format("%.4f", run.before_rms_m) << " -> " << format("%.4f", m.after_rms_m) << "  (" << m.used_count()
        << " fixes)\n";
  }
  if (!truth) return;
  out << "truth     ";
  for (int axis = 0; axis < 3; ++axis) out << format("%10.6f", rad_to_deg(angle_of(*truth, axis))) << "              ";
  out << "\n";
  for (const auto& m : run.methods) {
    if (!m.has_estimate()) continue;
    out << "  " << padded(to_string(m.method), 6) << "error ";
    for (int axis = 0; axis < 3; ++axis) {
      const double error_deg = rad_to_deg(angle_of(m.installation.angles, axis) - angle_of(*truth, axis));
      const auto sigma = sigma_of(m, axis);
      out << format("%+10.6f", error_deg);
      out << (sigma && *sigma > 0.0 ? " = " + format("%5.1f", std::abs(error_deg) / rad_to_deg(*sigma)) + " sigma   "
                                    : "              ");
    }
    out << "\n";
  }
}

void residual_rows(std::ostringstream& out, const CalibrationRun& run) {
  std::map<std::string, std::pair<double, std::size_t>> by_transponder;
  for (const auto& row : run.residuals) {
    if (!row.used || !row.residual_array_m) continue;
    auto& [sum, count] = by_transponder[row.transponder];
    sum += row.residual_array_m->squaredNorm();
    ++count;
  }
  if (by_transponder.empty()) return;
  out << "residual rms (" << to_string(run.request.method) << ", array frame):";
  for (const auto& [id, sum_count] : by_transponder) {
    out << " " << id << " " << format("%.4f", std::sqrt(sum_count.first / static_cast<double>(sum_count.second)))
        << " m (" << sum_count.second << " fixes)";
  }
  out << "\n";
}

/// Each observation group's noise: the prior, the estimate from the residuals and its redundancy.
void noise_rows(std::ostringstream& out, const CalibrationRun& run) {
  if (run.lsq.noise_groups.empty()) return;
  out << "noise (lsq, estimated from the residuals; the options are the priors):\n";
  for (const auto& g : run.lsq.noise_groups) {
    const bool cosine = g.group == NoiseGroup::direction;
    const char* unit = cosine ? "" : " m";
    out << "  " << padded(to_string(g.group), 22) << "prior " << format("%.3g", g.prior_sigma) << unit;
    if (g.status == NoiseGroupStatus::estimated || g.status == NoiseGroupStatus::at_floor) {
      out << ", estimated " << format("%.3g", g.estimated_sigma) << " +- " << format("%.2g", g.estimated_sigma_sd)
          << unit << " (x" << format("%.2f", g.scale) << ")";
      // An estimate less certain than half its value says the fixes cannot tell this group apart.
      if (!(g.estimated_sigma_sd < 0.5 * g.estimated_sigma)) out << ", not determined by these fixes";
      if (g.status == NoiseGroupStatus::at_floor) out << ", at the floor";
    } else {
      out << ", held (" << to_string(g.status) << ")";
    }
    out << ", redundancy " << format("%.0f", g.redundancy) << "\n";
  }
}

/// Angles that are not determined, and the strongly correlated pairs of the least squares.
void warning_rows(std::ostringstream& out, const CalibrationRun& run) {
  static const char* const names[3] = {"heading", "pitch", "roll"};
  const auto& chosen = run.chosen();
  if (chosen.has_estimate()) {
    for (int axis = 0; axis < 3; ++axis) {
      const auto sigma = sigma_of(chosen, axis);
      if (!sigma || !std::isfinite(*sigma) || rad_to_deg(*sigma) > kNotDeterminedSigmaDeg) {
        out << "NOT DETERMINED: " << names[axis] << " (1-sigma "
            << (sigma && std::isfinite(*sigma) ? format("%.3g", rad_to_deg(*sigma)) + " deg" : std::string("unknown"))
            << "): these fixes do not fix it; survey more bearings and depths before using it\n";
      }
    }
  }
  const auto& c = run.lsq.covariance;
  const auto n = std::min<Eigen::Index>(c.rows(), static_cast<Eigen::Index>(run.lsq.parameter_names.size()));
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = a + 1; b < n; ++b) {
      const double denominator = std::sqrt(c(a, a) * c(b, b));
      if (!(denominator > 0.0)) continue;
      const double correlation = c(a, b) / denominator;
      if (std::abs(correlation) < kStrongCorrelation) continue;
      out << "correlated: " << run.lsq.parameter_names[static_cast<std::size_t>(a)] << " and "
          << run.lsq.parameter_names[static_cast<std::size_t>(b)] << " (" << format("%+.2f", correlation)
          << "): the fixes tell them apart poorly; an error in one is taken up by the other\n";
    }
  }
  if (!run.lsq.message.empty()) out << "lsq note: " << run.lsq.message << "\n";
}

}  // namespace

std::string calibration_summary_text(const CalibrationRun& run,
                                     const std::optional<positioning::InstallationAngles>& truth) {
  std::ostringstream out;
  const auto& set = run.observations.set;
  out << "fixes: " << set.fixes_total << " in the file, " << run.chosen().used_count() << " used by "
      << to_string(run.request.method) << ", " << run.lsq.fixes_rejected << " rejected by lsq, " << set.fixes_not_ok
      << " not ok, " << set.fixes_outside_navigation << " outside the navigation\n";
  if (const auto& mounting = set.installation.mounting; mounting.preset != "standard") {
    out << "mounting: " << (mounting.preset.empty() ? std::string("nominal angles") : mounting.preset)
        << "; the angles are the misalignment on top of it\n";
  }
  method_rows(out, run, truth);
  residual_rows(out, run);
  noise_rows(out, run);
  warning_rows(out, run);
  return out.str();
}

std::string calibration_residuals_csv(const CalibrationRun& run) {
  std::ostringstream out;
  out << "ping,transponder,t_rx_s,used,residual_x_u_m,residual_y_u_m,residual_z_u_m,horizontal_error_before_m,"
         "horizontal_error_after_m\n";
  const auto metres = [](const std::optional<double>& v) {
    return v && std::isfinite(*v) ? format("%.4f", *v) : std::string();
  };
  for (const auto& row : run.residuals) {
    out << row.ping << ',' << core::csv_field(row.transponder) << ',' << format("%.9f", row.t_rx_s) << ',' << (row.used ? 1 : 0) << ',';
    if (row.residual_array_m) {
      out << metres(row.residual_array_m->x()) << ',' << metres(row.residual_array_m->y()) << ','
          << metres(row.residual_array_m->z()) << ',';
    } else {
      out << ",,,";
    }
    out << metres(row.horizontal_error_before_m) << ',' << metres(row.horizontal_error_after_m) << '\n';
  }
  return out.str();
}

io::ConfigEdit installation_config_edit(const CalibrationRun& run, bool write_lever_arm, const std::string& inputs) {
  const auto& chosen = run.chosen();
  const auto& a = chosen.installation.angles;
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &utc);
  std::string angles =
      std::string(to_string(chosen.method)) + ": heading " + format("%.6f", rad_to_deg(a.heading_rad)) + ", pitch " +
      format("%.6f", rad_to_deg(a.pitch_rad)) + ", roll " + format("%.6f", rad_to_deg(a.roll_rad)) + " deg";
  if (chosen.sigma) {
    angles += " (1-sigma " + format("%.6f", rad_to_deg(chosen.sigma->heading_rad)) + " / " +
              format("%.6f", rad_to_deg(chosen.sigma->pitch_rad)) + " / " +
              format("%.6f", rad_to_deg(chosen.sigma->roll_rad)) + ")";
  }
  io::ConfigEdit edit;
  edit.installation = chosen.installation;
  edit.write_lever_arm = write_lever_arm;
  edit.provenance = {std::string("installation written by usbl calibrate, ") + date, angles, "from " + inputs,
                     "horizontal error rms " + format("%.4f", run.before_rms_m) + " -> " +
                         format("%.4f", chosen.after_rms_m) + " m, " + std::to_string(chosen.used_count()) + " fixes"};
  return edit;
}

}  // namespace usbl::calibration
