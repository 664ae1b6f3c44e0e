#include <usbl/core/precision.hpp>
#include <usbl/core/units.hpp>
#include <usbl/simulation/validation_run.hpp>

#include <algorithm>
#include <iomanip>
#include <sstream>

namespace usbl::simulation {
namespace {

using core::rad_to_deg;

std::string stats_row(const std::string& label, const ErrorStats& s, double scale, int precision) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(precision) << "| " << label << " | " << s.count << " | " << s.mean * scale
    << " | " << s.rms * scale << " | " << s.p95 * scale << " | " << s.p99 * scale << " | " << s.max * scale << " |\n";
  return o.str();
}

void markdown_stages(std::ostream& md, const ValidationRun& run) {
  md << "## Stages\n\n| stage | result | time (s) |\n|---|---|---|\n";
  const auto seconds = [&run](const std::string& stage) {
    const auto it = run.seconds.find(stage);
    return it == run.seconds.end() ? 0.0 : it->second;
  };
  md << std::setprecision(1) << "| simulate | " << run.replies << " replies, " << run.duration_s << " s of "
     << run.channel_count << "-channel recording | " << seconds("simulate") << " |\n";
  md << "| process | ";
  for (const auto& [name, count] : run.fix_status_counts) md << count << " " << name << "; ";
  md << "| " << seconds("process") << " |\n";
  md << "| calibrate | " << run.calibration_summary << " | " << seconds("calibrate") << " |\n";
  const auto drawn = std::count_if(run.figures.begin(), run.figures.end(), [](const auto& f) { return f.drawn; });
  md << "| plots | " << drawn << " PNG | " << seconds("plots") << " |\n\n";
  for (const auto& [title, items] : {std::pair{"Missing", &run.missing}, std::pair{"Notes", &run.notes}}) {
    if (items->empty()) continue;
    md << "**" << title << ":**\n\n";
    for (const auto& m : *items) md << "- " << m << "\n";
    md << "\n";
  }
}

void markdown_front_end(std::ostream& md, const ValidationRun& run) {
  md << "## Front end against the truth (fixes with status ok)\n\n";
  md << "Errors are fix minus truth. The truth slant range is Eq. 10 from the true times; bearing is the "
        "horizontal azimuth atan2(cos_y, cos_x) in U against the true direction at t_rx. Two effects of the moving "
        "platform are physics, not front-end error (docs/simulator.md): the LFM range-Doppler coupling shifts t_rx "
        "by -f_d T / B, and a moving array sees TDOAs compressed by 1 + v.u/c. ";
  if (run.motion_corrected) {
    md << "The front end corrected both (processing.motion_correction, docs/front-end.md), so the rows compare "
          "with the geometric truth directly; 'range at t_rx' is |P^U| against the true return-leg range.\n\n";
  } else {
    md << "Motion correction was off: rows 'less LFM coupling' remove the coupling, rows 'vs true TDOAs' compare "
          "with the cosines a plane-wave fit of the true element arrival times gives. What remains in those rows "
          "is the front end's own error.\n\n";
  }
  md << "| quantity | n | mean | RMS | 95th | 99th | max |\n|---|---|---|---|---|---|---|\n";
  for (const auto& e : run.front_end) {
    const auto& id = e.transponder;
    md << stats_row(id + " t_rx (us)", e.t_rx_s, 1e6, 2);
    md << stats_row(id + " slant range (mm)", e.slant_range_m, 1e3, 2);
    md << stats_row(id + " bearing (deg)", e.bearing_deg, 1.0, 4);
    md << stats_row(id + " cos_x (1e-3)", e.cos_x, 1e3, 3);
    md << stats_row(id + " cos_y (1e-3)", e.cos_y, 1e3, 3);
    md << stats_row(id + " range at t_rx (mm)", e.range_at_rx_m, 1e3, 2);
    if (run.motion_corrected) continue;
    md << stats_row(id + " t_rx less LFM coupling (us)", e.t_rx_less_lfm_coupling_s, 1e6, 2);
    if (run.cross_pairs) {
      md << stats_row(id + " cos_x vs true TDOAs (1e-3)", e.cos_x_vs_true_tdoa, 1e3, 3);
      md << stats_row(id + " cos_y vs true TDOAs (1e-3)", e.cos_y_vs_true_tdoa, 1e3, 3);
    }
  }
}

void markdown_angles(std::ostream& md, const ValidationRun& run) {
  const auto& angles = run.true_angles;
  md << "\n## Installation angles\n\n";
  md << std::setprecision(6) << "True: heading " << rad_to_deg(angles.heading_rad) << " deg, pitch "
     << rad_to_deg(angles.pitch_rad) << " deg, roll " << rad_to_deg(angles.roll_rad) << " deg.\n\n";
  md << "`lsq_truth_geometry` and `lsq_ideal_front_end` are references, not estimators: the least squares on fixes "
        "rebuilt from the truth, with the true P^U at t_rx, and with what an error-free plane-wave front end "
        "would measure (cosines from the true element arrival times, Eq. 10 range). The first checks the "
        "calibration chain; the difference between the second and the true angles is the bias the physics of "
        "a moving array leaves (TDOA compressed by 1 + v.u/c, motion during the round trip); the difference "
        "between `lsq` and the second is the front end's own.\n\n";
  if (run.straight_rows) {
    md << "The scenario has a sound-velocity profile: `fixes.csv` and the rows without a prefix are processed and "
          "calibrated with ray bending (system.yaml's `sound_velocity` block); the `straight_` rows come from the same "
          "recording processed and calibrated without it (`fixes_straight_line.csv`, straight lines at sound_speed_mps "
          "= "
       << std::setprecision(1) << run.sound_speed_mps
       << " m/s). Positions with a profile are re-traced with "
          "each installation. `lsq_ideal_front_end` traces its ideal fixes through the profile; "
          "`lsq_truth_geometry` uses the true chords with straight-line predictions.\n\n";
  }
  md << "| method | status | heading (deg) | pitch (deg) | roll (deg) | error h/p/r (deg) | 1-sigma h/p/r (deg) "
        "|\n|---|---|---|---|---|---|---|\n";
  for (const auto& outcome : run.installations) {
    if (outcome.name.ends_with("before") || outcome.name.ends_with("true")) continue;
    const auto& a = outcome.installation.angles;
    md << std::setprecision(6) << "| " << outcome.name << " | " << outcome.status << " | " << rad_to_deg(a.heading_rad)
       << " | " << rad_to_deg(a.pitch_rad) << " | " << rad_to_deg(a.roll_rad) << " | "
       << rad_to_deg(a.heading_rad - angles.heading_rad) << " / " << rad_to_deg(a.pitch_rad - angles.pitch_rad) << " / "
       << rad_to_deg(a.roll_rad - angles.roll_rad) << " | ";
    if (outcome.sigma) {
      md << rad_to_deg(outcome.sigma->heading_rad) << " / " << rad_to_deg(outcome.sigma->pitch_rad) << " / "
         << rad_to_deg(outcome.sigma->roll_rad);
    }
    md << " |\n";
  }
  const auto& iterations = run.paper_iterations;
  if (iterations.empty()) return;
  md << "\nPaper method increments (Table 5 layout, degrees):\n\n| iteration | roll | pitch | heading "
        "|\n|---|---|---|---|\n";
  for (std::size_t k = 0; k < std::min<std::size_t>(iterations.size(), 25); ++k) {
    md << std::setprecision(core::angle_decimals) << "| " << k + 1 << " | "
       << rad_to_deg(iterations[k].roll_increment_rad) << " | " << rad_to_deg(iterations[k].pitch_increment_rad)
       << " | " << rad_to_deg(iterations[k].heading_increment_rad) << " |\n";
  }
  if (iterations.size() > 25) md << "\n(" << iterations.size() << " iterations in all; report.json lists every one.)\n";
}

void markdown_positions(std::ostream& md, const ValidationRun& run) {
  md << "\n## Transponder positions in G against the survey\n\n";
  md << "Each ok fix re-positioned with the navigation (with its RTK errors) at t_rx and the installation of the "
        "row.\n\n";
  md << "| installation | transponder | horizontal n | horizontal RMS (m) | 95th | 99th | vertical mean (m) | vertical "
        "RMS (m) | 95th | 99th |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& outcome : run.installations) {
    for (const auto& [id, h] : outcome.horizontal_m) {
      const auto& v = outcome.vertical_m.at(id);
      md << std::setprecision(4) << "| " << outcome.name << " | " << id << " | " << h.count << " | " << h.rms << " | "
         << h.p95 << " | " << h.p99 << " | " << v.mean << " | " << v.rms << " | " << v.p95 << " | " << v.p99 << " |\n";
    }
  }
}

/// `decimals`: the physical precision of the quantity (core/precision.hpp).
core::Json stats_json(const ErrorStats& s, int decimals) {
  using core::json_fixed;
  return {{"count", s.count},
          {"mean", json_fixed(s.mean, decimals)},
          {"rms", json_fixed(s.rms, decimals)},
          {"p95", json_fixed(s.p95, decimals)},
          {"p99", json_fixed(s.p99, decimals)},
          {"max", json_fixed(s.max, decimals)}};
}

core::Json deg(double angle_rad) {
  return core::json_fixed(rad_to_deg(angle_rad), core::angle_decimals);
}

core::Json installation_json(const InstallationOutcome& outcome) {
  using core::json_number;
  const auto& a = outcome.installation.angles;
  core::Json o{{"name", outcome.name},          {"status", outcome.status},
               {"message", outcome.message},    {"heading_deg", deg(a.heading_rad)},
               {"pitch_deg", deg(a.pitch_rad)}, {"roll_deg", deg(a.roll_rad)}};
  if (outcome.sigma) {
    o["sigma_heading_deg"] = deg(outcome.sigma->heading_rad);
    o["sigma_pitch_deg"] = deg(outcome.sigma->pitch_rad);
    o["sigma_roll_deg"] = deg(outcome.sigma->roll_rad);
  }
  core::Json horizontal = core::Json::object(), vertical = core::Json::object();
  for (const auto& [id, h] : outcome.horizontal_m) horizontal[id] = stats_json(h, core::length_decimals);
  for (const auto& [id, v] : outcome.vertical_m) vertical[id] = stats_json(v, core::length_decimals);
  o["horizontal_error_m"] = horizontal;
  o["vertical_error_m"] = vertical;
  return o;
}

}  // namespace

std::string validation_report_markdown(const ValidationRun& run) {
  std::ostringstream md;
  md << std::fixed;
  md << "# Validation report: " << (run.scenario_name.empty() ? run.scenario_path : run.scenario_name) << "\n\n";
  md << "Made by `usbl validate --scenario " << run.scenario_path << " --out " << run.out_dir
     << "`: the scenario is simulated (`simulated/`), the recording processed with the front end exactly as field "
        "data (`fixes.csv`), the fixes calibrated with every method, and each stage compared with the truth.\n\n";
  if (!run.scenario_description.empty()) md << run.scenario_description << "\n\n";
  markdown_stages(md, run);
  markdown_front_end(md, run);
  markdown_angles(md, run);
  markdown_positions(md, run);
  md << "\n## Figures\n\n";
  for (const auto& f : run.figures) {
    if (f.drawn) md << "![" << f.caption << "](" << f.file << ")\n\n";
  }
  return md.str();
}

core::Json validation_report_json(const ValidationRun& run) {
  using core::json_number;
  core::Json js;
  js["scenario"] = run.scenario_name;
  js["scenario_file"] = run.scenario_path;
  js["true_angles_deg"] = {{"heading", deg(run.true_angles.heading_rad)},
                           {"pitch", deg(run.true_angles.pitch_rad)},
                           {"roll", deg(run.true_angles.roll_rad)}};
  js["seconds"] = core::Json::object();
  for (const auto& [stage, s] : run.seconds) js["seconds"][stage] = core::json_fixed(s, 3);  // wall time, 1 ms
  js["fix_status"] = core::Json::object();
  for (const auto& [name, count] : run.fix_status_counts) js["fix_status"][name] = count;
  js["front_end"] = core::Json::object();
  for (const auto& e : run.front_end) {
    core::Json t{{"t_rx_s", stats_json(e.t_rx_s, core::time_decimals)},
                 {"slant_range_m", stats_json(e.slant_range_m, core::length_decimals)},
                 {"bearing_deg", stats_json(e.bearing_deg, core::angle_decimals)},
                 {"cos_x", stats_json(e.cos_x, core::unit_decimals)},
                 {"cos_y", stats_json(e.cos_y, core::unit_decimals)},
                 {"range_at_rx_m", stats_json(e.range_at_rx_m, core::length_decimals)}};
    if (!run.motion_corrected) {
      t["t_rx_less_lfm_coupling_s"] = stats_json(e.t_rx_less_lfm_coupling_s, core::time_decimals);
      t["cos_x_vs_true_tdoa"] = stats_json(e.cos_x_vs_true_tdoa, core::unit_decimals);
      t["cos_y_vs_true_tdoa"] = stats_json(e.cos_y_vs_true_tdoa, core::unit_decimals);
    }
    js["front_end"][e.transponder] = t;
  }
  js["installations"] = core::Json::array();
  for (const auto& outcome : run.installations) js["installations"].push_back(installation_json(outcome));
  js["paper_iterations_deg"] = core::Json::array();
  for (const auto& it : run.paper_iterations) {
    js["paper_iterations_deg"].push_back(
        core::Json::array({deg(it.roll_increment_rad), deg(it.pitch_increment_rad), deg(it.heading_increment_rad)}));
  }
  js["figures"] = core::Json::array();
  for (const auto& f : run.figures) {
    if (f.drawn) js["figures"].push_back(f.file);
  }
  js["missing"] = run.missing;
  js["notes"] = run.notes;
  return js;
}

}  // namespace usbl::simulation
