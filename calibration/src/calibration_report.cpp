#include <usbl/calibration/calibration_run.hpp>
#include <usbl/calibration/evaluation.hpp>
#include <usbl/core/units.hpp>
#include <usbl/positioning/frames.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace usbl::calibration {
namespace {

using core::rad_to_deg;

// Dimensionless numbers get 10 significant digits: far below any estimate's sigma, stable to read.
core::Json num(double value) {
  return core::json_number(value, 10);
}

// Angles to 1e-6 deg and lengths to 0.1 mm: the physical precision of docs/formats.md.
core::Json fixed(double value, int decimals) {
  if (!std::isfinite(value)) return nullptr;
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return std::strtod(text, nullptr);
}
core::Json deg(double value_deg) {
  return fixed(value_deg, 6);
}
core::Json metres(double value_m) {
  return fixed(value_m, 4);
}

core::Json vector_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  core::Json out = core::Json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back(metres(v[k]));
  return out;
}

void add_angles(core::Json& out, const positioning::InstallationAngles& a,
                const std::optional<positioning::InstallationAngles>& sigma) {
  out["heading_deg"] = deg(rad_to_deg(a.heading_rad));
  out["pitch_deg"] = deg(rad_to_deg(a.pitch_rad));
  out["roll_deg"] = deg(rad_to_deg(a.roll_rad));
  out["sigma_heading_deg"] = sigma ? deg(rad_to_deg(sigma->heading_rad)) : core::Json(nullptr);
  out["sigma_pitch_deg"] = sigma ? deg(rad_to_deg(sigma->pitch_rad)) : core::Json(nullptr);
  out["sigma_roll_deg"] = sigma ? deg(rad_to_deg(sigma->roll_rad)) : core::Json(nullptr);
}

void add_paper_details(core::Json& out, const CalibrationRun& run) {
  out["pairs_used"] = run.paper.pairs_used;
  out["fixes_used"] = run.paper.fixes_used;
  out["thresholds_deg"] = {{"roll", deg(run.paper_config.roll_threshold_deg)},
                           {"pitch", deg(run.paper_config.pitch_threshold_deg)},
                           {"heading", deg(run.paper_config.heading_threshold_deg)}};
  core::Json iterations = core::Json::array();
  for (std::size_t i = 0; i < run.paper.iterations.size(); ++i) {
    const auto& it = run.paper.iterations[i];
    iterations.push_back({{"iteration", i + 1},
                          {"roll_increment_deg", deg(rad_to_deg(it.roll_increment_rad))},
                          {"pitch_increment_deg", deg(rad_to_deg(it.pitch_increment_rad))},
                          {"heading_increment_deg", deg(rad_to_deg(it.heading_increment_rad))}});
  }
  out["iterations"] = iterations;
}

// The noise of each observation group: the prior (the options, or the fixes' SNR) and its
// estimate from the residuals, with the group's redundancy number.
void add_noise_groups(core::Json& out, const CalibrationRun& run) {
  const auto& lsq = run.lsq;
  out["noise_estimation"] = lsq.noise_groups.empty() ? "off" : "variance components";
  core::Json groups = core::Json::array();
  for (const auto& g : lsq.noise_groups) {
    groups.push_back({{"group", std::string(to_string(g.group))},
                      {"unit", g.group == NoiseGroup::direction ? "cosine" : "m"},
                      {"status", std::string(to_string(g.status))},
                      {"prior_sigma", num(g.prior_sigma)},
                      {"estimated_sigma", num(g.estimated_sigma)},
                      {"sigma_of_estimate", num(g.estimated_sigma_sd)},
                      {"scale", num(g.scale)},
                      {"redundancy", fixed(g.redundancy, 1)}});
  }
  out["noise_groups"] = groups;
  if (!lsq.noise_groups.empty()) {
    out["noise_iterations"] = lsq.variance_component_iterations;
    out["noise_converged"] = lsq.variance_components_converged;
  }
}

void add_lsq_details(core::Json& out, const CalibrationRun& run) {
  const auto& lsq = run.lsq;
  const auto& set = run.observations.set;
  out["fixes_used"] = lsq.fixes_used;
  out["fixes_rejected"] = lsq.fixes_rejected;
  // Of the rejected: the band near the array plane where the front end keeps fixes selectively.
  out["fixes_near_plane"] = lsq.fixes_near_horizon;
  out["near_plane_limit_deg"] = deg(lsq.near_plane_limit_deg);
  out["loss"] = std::string(to_string(run.lsq_config.loss));
  out["iterations"] = lsq.iterations;
  out["posterior_variance_factor"] = num(lsq.posterior_variance_factor);
  out["direction_noise"] = run.request.direction_sigma_from_snr ? "snr" : "fixed";
  out["fixes_with_snr_sigma"] = set.fixes_with_snr_sigma;
  out["navigation_errors"] = "per_record";
  out["rtk_correlation_time_s"] = num(run.lsq_config.navigation_correlation_time_s);
  out["correlated_navigation_pairs"] = lsq.correlated_navigation_pairs;
  out["direction_sigma_floor"] = num(run.request.direction_sigma_floor);
  add_noise_groups(out, run);
  out["range_scale"] = num(lsq.range_scale);
  out["sigma_range_scale"] = num(lsq.range_scale_sigma);
  out["lever_arm_m"] = vector_json(lsq.lever_arm_vessel_m);
  out["sigma_lever_arm_xy_m"] = vector_json(lsq.lever_arm_sigma_m);
  core::Json transponders = core::Json::array();
  for (std::size_t t = 0; t < set.transponder_ids.size(); ++t) {
    if (!lsq.transponder_positions_local_m[t]) continue;
    core::Json entry{{"id", set.transponder_ids[t]},
                     {"position_enu_m", vector_json(*lsq.transponder_positions_local_m[t])},
                     {"estimated", lsq.transponder_position_sigmas_m[t].has_value()}};
    if (lsq.transponder_position_sigmas_m[t]) entry["sigma_enu_m"] = vector_json(*lsq.transponder_position_sigmas_m[t]);
    transponders.push_back(entry);
  }
  out["transponders"] = transponders;
}

core::Json method_json(const CalibrationRun& run, const MethodOutcome& m) {
  core::Json out{{"status", std::string(to_string(m.status))}, {"message", m.message}};
  if (m.has_estimate()) {
    add_angles(out, m.installation.angles, m.sigma);
    out["horizontal_error_after_rms_m"] = metres(m.after_rms_m);
    if (m.method != CalibrationMethod::lsq) out["sigma_source"] = "least-squares information at this estimate";
  }
  if (m.method == CalibrationMethod::paper) add_paper_details(out, run);
  if (m.method == CalibrationMethod::wahba) {
    out["fixes_used"] = run.wahba.fixes_used;
    out["fixes_rejected"] = run.wahba.fixes_rejected;
    out["rejection"] = std::string(to_string(run.wahba.rejection));
  }
  if (m.method == CalibrationMethod::lsq && m.has_estimate()) add_lsq_details(out, run);
  return out;
}

/// Fig. 23 and 24 of transponder `t`: its fixes about its reference before and after.
std::pair<io::PlotSpec, io::PlotSpec> error_figures(const CalibrationRun& run, std::size_t t) {
  const auto& set = run.observations.set;
  const auto& chosen = run.chosen();
  const std::string& id = set.transponder_ids[t];
  io::PlotSpec horizontal{"Transponder " + id + ": horizontal position about its reference (Fig. 23)",
                          "east (m)",
                          "north (m)",
                          {},
                          true,
                          true,
                          false};
  io::PlotSpec vertical{
      "Transponder " + id + ": vertical error (Fig. 24)", "fix", "up error (m)", {}, true, false, false};
  const std::string after_title = "after (" + std::string(to_string(chosen.method)) + ")";
  io::PlotSeries h_before{"before calibration", {}, {}}, h_after{after_title, {}, {}};
  io::PlotSeries v_before{"before calibration", {}, {}}, v_after{after_title, {}, {}};
  for (const auto& ob : set.observations) {
    if (ob.transponder_index != t) continue;
    // Re-positioned as the report's horizontal errors are (ray-traced again with a profile).
    const auto before_local = repositioned_local_m(set, ob, set.installation, 1.0);
    const auto after_local = repositioned_local_m(set, ob, chosen.installation, chosen.range_scale);
    if (!before_local || !after_local) continue;
    const Eigen::Vector3d before = *before_local - *run.reference_local_m[t];
    const Eigen::Vector3d after = *after_local - *run.reference_local_m[t];
    const auto n = static_cast<double>(v_before.x.size());
    h_before.x.push_back(before.x()), h_before.y.push_back(before.y());
    h_after.x.push_back(after.x()), h_after.y.push_back(after.y());
    v_before.x.push_back(n), v_before.y.push_back(before.z());
    v_after.x.push_back(n), v_after.y.push_back(after.z());
  }
  // Drawn last so that the clouds do not hide where the transponder is; the after cloud gets
  // its own panel and scale, at the before scale it is a blob over the transponder.
  const io::PlotSeries reference{run.reference_surveyed ? "transponder (survey)" : "transponder (estimated)",
                                 {0.0},
                                 {0.0},
                                 io::SeriesStyle::marker};
  h_before.style = h_after.style = io::SeriesStyle::points;
  h_before.in_zoom = false;
  horizontal.series = {h_before, h_after, reference};
  horizontal.zoom_title = "after calibration, own scale";
  vertical.series = {v_before, v_after};
  return {horizontal, vertical};
}

// The configured mounting the angles are a misalignment on top of (conventions.md).
core::Json mounting_json(const positioning::Installation& installation) {
  const auto& m = installation.mounting;
  core::Json out{{"preset", m.preset.empty() ? core::Json(nullptr) : core::Json(m.preset)},
                 {"heading_deg", deg(rad_to_deg(m.nominal.heading_rad))},
                 {"pitch_deg", deg(rad_to_deg(m.nominal.pitch_rad))},
                 {"roll_deg", deg(rad_to_deg(m.nominal.roll_rad))}};
  const auto half_space = positioning::target_half_space(m);
  out["target_half_space"] = half_space == positioning::TargetHalfSpace::positive_z ? "positive_z" : "negative_z";
  out["target_half_space_source"] = m.half_space ? "configured" : "implied by the mounting";
  return out;
}

// --method all: one row per method, in the order paper, wahba, lsq.
core::Json side_by_side_json(const CalibrationRun& run) {
  core::Json rows = core::Json::array();
  for (const auto& m : run.methods) {
    core::Json row{{"method", std::string(to_string(m.method))}, {"status", std::string(to_string(m.status))}};
    if (m.has_estimate()) {
      add_angles(row, m.installation.angles, m.sigma);
      row["fixes_used"] = m.used_count();
      row["horizontal_error_after_rms_m"] = metres(m.after_rms_m);
    } else {
      row["message"] = m.message;
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

core::Json calibration_report_json(const CalibrationRun& run) {
  const auto& set = run.observations.set;
  const auto& chosen = run.chosen();
  const std::size_t used = chosen.used_count();
  core::Json js;
  js["method"] = run.request.all_methods ? std::string("all") : std::string(to_string(run.request.method));
  if (run.request.all_methods) {
    js["top_level_method"] = std::string(to_string(run.request.method));
    js["side_by_side"] = side_by_side_json(run);
  }
  add_angles(js, chosen.installation.angles, chosen.sigma);
  js["mounting"] = mounting_json(set.installation);
  js["fixes_used"] = used;
  js["fixes_rejected"] = set.fixes_total - used;
  js["horizontal_error_m"] = {{"before_rms", metres(run.before_rms_m)},
                              {"after_rms", metres(chosen.after_rms_m)},
                              {"reference", run.reference_surveyed ? "surveyed" : "estimated"}};
  if (set.sound_velocity) {
    js["sound_velocity"] = {{"profile_csv", set.sound_velocity->profile_csv},
                            {"predictions", "eigenrays through the profile"},
                            {"fixes_without_eigenray", set.fixes_without_eigenray}};
  }
  js["fixes_total"] = set.fixes_total;
  js["fixes_not_ok"] = set.fixes_not_ok;
  js["fixes_outside_navigation"] = set.fixes_outside_navigation;
  js["fixes_excluded"] = set.fixes_excluded.total();
  js["conventions"] =
      "angles in degrees; heading alpha, pitch beta, roll gamma of the array (U) relative to the vessel (B), C_B^U = "
      "C(roll) C(pitch) C(heading) with the corrected roll matrix, the misalignment on top of the nominal mounting: "
      "C_B^U = C(mounting) C(misalignment); each angle in (-180, 180] (conventions.md)";
  js["methods"] = core::Json::object();
  for (const auto& m : run.methods) js["methods"][std::string(to_string(m.method))] = method_json(run, m);
  return js;
}

std::vector<CalibrationFigure> calibration_figures(const CalibrationRun& run) {
  std::vector<CalibrationFigure> figures;
  const auto& set = run.observations.set;
  if (!run.paper.iterations.empty()) {
    io::PlotSpec angles{
        "Paper method (Fig. 20): accumulated installation angles", "iteration", "angle (deg)", {}, false, false, false};
    io::PlotSeries roll{"roll", {}, {}}, pitch{"pitch", {}, {}}, heading{"heading", {}, {}};
    double r = 0.0, p = 0.0, h = 0.0;
    for (std::size_t k = 0; k < run.paper.iterations.size(); ++k) {
      r += rad_to_deg(run.paper.iterations[k].roll_increment_rad);
      p += rad_to_deg(run.paper.iterations[k].pitch_increment_rad);
      h += rad_to_deg(run.paper.iterations[k].heading_increment_rad);
      for (auto* series : {&roll, &pitch, &heading}) series->x.push_back(static_cast<double>(k + 1));
      roll.y.push_back(r);
      pitch.y.push_back(p);
      heading.y.push_back(h);
    }
    angles.series = {roll, pitch, heading};
    figures.push_back({"fig22_paper_iterations.png", angles});
  }
  // Every referenced transponder: the first keeps the paper's file names, the others add their id.
  bool first = true;
  for (std::size_t t = 0; t < run.reference_local_m.size(); ++t) {
    if (!run.reference_local_m[t]) continue;
    const std::string suffix = first ? "" : "_" + set.transponder_ids[t];
    first = false;
    auto [horizontal, vertical] = error_figures(run, t);
    figures.push_back({"fig23_horizontal" + suffix + ".png", std::move(horizontal)});
    figures.push_back({"fig24_vertical" + suffix + ".png", std::move(vertical)});
  }
  return figures;
}

}  // namespace usbl::calibration
