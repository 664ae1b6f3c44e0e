#include <usbl/calibration/planner.hpp>
#include <usbl/core/units.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace usbl::calibration {

using core::rad_to_deg;

namespace {

bool determined(const PatternPrediction& p) {
  return p.status == CalibrationStatus::ok;
}

// The strongest correlation between two angles, as "heading/roll -0.93".
std::string strongest_angle_correlation(const PatternPrediction& p) {
  static const char* names[3] = {"heading", "pitch", "roll"};
  int a_best = 0, b_best = 1;
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      if (std::abs(p.angle_correlation(a, b)) > std::abs(p.angle_correlation(a_best, b_best))) a_best = a, b_best = b;
    }
  }
  std::ostringstream out;
  out << names[a_best] << "/" << names[b_best] << " " << std::fixed << std::setprecision(2)
      << p.angle_correlation(a_best, b_best);
  return out.str();
}

double sigma_deg(double rad) {
  return rad_to_deg(rad);
}

}  // namespace

std::string survey_plan_table_text(const SurveyPlan& plan) {
  std::ostringstream out;
  out << "Predicted 1-sigma of the installation angles (least-squares covariance on noise-free fixes)\n";
  out << std::left << std::setw(18) << "pattern" << std::setw(15) << "type" << std::right << std::setw(7) << "pings"
      << std::setw(8) << "minutes" << std::setw(11) << "heading" << std::setw(11) << "pitch" << std::setw(11) << "roll"
      << "  " << std::left << std::setw(20) << "strongest corr" << std::right << std::setw(9) << "cond" << std::setw(12)
      << "near plane"
      << "\n";
  out << std::left << std::setw(18) << "" << std::setw(15) << "" << std::right << std::setw(7) << "" << std::setw(8)
      << "" << std::setw(11) << "deg" << std::setw(11) << "deg" << std::setw(11) << "deg"
      << "\n";
  for (std::size_t i = 0; i < plan.patterns.size(); ++i) {
    const auto& p = plan.patterns[i];
    out << std::left << std::setw(18) << (p.name + (plan.best == i ? " *" : "")) << std::setw(15)
        << io::to_string(p.type) << std::right << std::setw(7) << p.pings << std::setw(8) << std::fixed
        << std::setprecision(1) << p.duration_s / 60.0;
    if (determined(p)) {
      out << std::setprecision(5) << std::setw(11) << sigma_deg(p.angle_sigmas.heading_rad) << std::setw(11)
          << sigma_deg(p.angle_sigmas.pitch_rad) << std::setw(11) << sigma_deg(p.angle_sigmas.roll_rad) << "  "
          << std::left << std::setw(20) << strongest_angle_correlation(p) << std::right << std::setw(9)
          << std::setprecision(1) << p.condition_number;
    } else {
      out << "  " << std::left << std::setw(60) << ("not determined: " + std::string(to_string(p.status)))
          << std::right;
    }
    out << std::setw(12) << (p.fixes_above_plane + p.fixes_near_plane) << "\n";
    out.unsetf(std::ios::fixed);
  }
  if (plan.best) out << "* smallest largest-angle sigma\n";
  for (const auto& p : plan.patterns) {
    if (!p.message.empty()) out << p.name << ": " << p.message << "\n";
    if (determined(p) && p.condition_number > 100.0) {
      out << p.name << ": least determined combination " << p.weakest_combination << "\n";
    }
    for (const auto& w : p.warnings) out << p.name << ": warning: " << w << "\n";
  }
  for (const auto& n : plan.notes) out << "note: " << n << "\n";
  return out.str();
}

core::Json survey_plan_json(const SurveyPlan& plan) {
  core::Json doc;
  doc["model"] = "least-squares covariance of usbl calibrate on noise-free fixes (per-record navigation errors)";
  core::Json patterns = core::Json::array();
  for (const auto& p : plan.patterns) {
    core::Json j;
    j["name"] = p.name;
    j["type"] = io::to_string(p.type);
    j["status"] = to_string(p.status);
    j["message"] = p.message;
    j["pings"] = p.pings;
    j["duration_s"] = core::json_number(p.duration_s, 6);
    j["length_m"] = core::json_number(p.length_m, 6);
    j["max_horizontal_m"] = core::json_number(p.max_horizontal_m, 6);
    j["fixes_total"] = p.fixes_total;
    j["fixes_above_plane"] = p.fixes_above_plane;
    j["fixes_near_plane"] = p.fixes_near_plane;
    j["fixes_used"] = p.fixes_used;
    if (determined(p)) {
      j["sigma_deg"] = {{"heading", core::json_number(sigma_deg(p.angle_sigmas.heading_rad), 4)},
                        {"pitch", core::json_number(sigma_deg(p.angle_sigmas.pitch_rad), 4)},
                        {"roll", core::json_number(sigma_deg(p.angle_sigmas.roll_rad), 4)}};
      j["angle_correlation"] = {{"heading_pitch", core::json_number(p.angle_correlation(0, 1), 4)},
                                {"heading_roll", core::json_number(p.angle_correlation(0, 2), 4)},
                                {"pitch_roll", core::json_number(p.angle_correlation(1, 2), 4)}};
      j["condition_number"] = core::json_number(p.condition_number, 4);
      j["weakest_combination"] = p.weakest_combination;
      j["parameters"] = p.parameter_names;
    }
    if (p.refraction) {
      const auto& r = *p.refraction;
      j["refraction"] = {{"transponder", r.transponder},
                         {"horizontal_m", core::json_number(r.horizontal_m, 6)},
                         {"depth_difference_m", core::json_number(r.depth_difference_m, 6)},
                         {"reachable", r.reachable},
                         {"bending_mrad", core::json_number(r.bending_rad * 1e3, 4)},
                         {"direction_noise_mrad", core::json_number(r.direction_noise_rad * 1e3, 4)},
                         {"max_horizontal_within_noise_m", r.max_horizontal_within_noise_m
                                                               ? core::json_number(*r.max_horizontal_within_noise_m, 6)
                                                               : core::Json(nullptr)}};
    }
    j["warnings"] = p.warnings;
    patterns.push_back(j);
  }
  doc["patterns"] = patterns;
  doc["best"] = plan.best ? core::Json(plan.patterns[*plan.best].name) : core::Json(nullptr);
  doc["notes"] = plan.notes;
  return doc;
}

std::string survey_plan_csv_text(const SurveyPlan& plan) {
  std::ostringstream out;
  out << "pattern,type,status,pings,duration_s,max_horizontal_m,sigma_heading_deg,sigma_pitch_deg,sigma_roll_deg,"
         "corr_heading_pitch,corr_heading_roll,corr_pitch_roll,condition_number,fixes_total,fixes_lost_near_plane,"
         "warnings\n";
  out << std::setprecision(6);
  for (const auto& p : plan.patterns) {
    out << p.name << ',' << io::to_string(p.type) << ',' << to_string(p.status) << ',' << p.pings << ',' << p.duration_s
        << ',' << p.max_horizontal_m << ',';
    if (determined(p)) {
      out << sigma_deg(p.angle_sigmas.heading_rad) << ',' << sigma_deg(p.angle_sigmas.pitch_rad) << ','
          << sigma_deg(p.angle_sigmas.roll_rad) << ',' << p.angle_correlation(0, 1) << ',' << p.angle_correlation(0, 2)
          << ',' << p.angle_correlation(1, 2) << ',' << p.condition_number << ',';
    } else {
      out << ",,,,,,,";
    }
    out << p.fixes_total << ',' << (p.fixes_above_plane + p.fixes_near_plane) << ',' << p.warnings.size() << '\n';
  }
  return out.str();
}

io::PlotSpec survey_plan_plot(const SurveyPlan& plan) {
  io::PlotSpec spec;
  spec.title = "usbl plan: predicted 1-sigma of each installation angle";
  std::string labels;
  for (std::size_t i = 0; i < plan.patterns.size(); ++i) {
    labels += (i ? ", " : "") + std::to_string(i + 1) + " " + plan.patterns[i].name;
  }
  spec.x_label = "pattern (" + labels + ")";
  spec.y_label = "sigma (deg)";
  // Lines between the patterns only guide the eye from one candidate to the next.
  spec.points = false;
  spec.log_y = true;
  spec.series = {{"heading", {}, {}}, {"pitch", {}, {}}, {"roll", {}, {}}};
  for (std::size_t i = 0; i < plan.patterns.size(); ++i) {
    const auto& p = plan.patterns[i];
    if (!determined(p)) continue;
    const double sigmas[3] = {p.angle_sigmas.heading_rad, p.angle_sigmas.pitch_rad, p.angle_sigmas.roll_rad};
    for (int a = 0; a < 3; ++a) {
      spec.series[a].x.push_back(static_cast<double>(i + 1));
      spec.series[a].y.push_back(sigma_deg(sigmas[a]));
    }
  }
  return spec;
}

}  // namespace usbl::calibration
