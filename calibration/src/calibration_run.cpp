#include <usbl/calibration/calibration_run.hpp>

#include <usbl/calibration/evaluation.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace usbl::calibration {
namespace {

constexpr std::array<std::pair<CalibrationMethod, std::string_view>, 3> kMethodNames{{
    {CalibrationMethod::paper, "paper"},
    {CalibrationMethod::wahba, "wahba"},
    {CalibrationMethod::lsq, "lsq"},
}};

ObservationOptions observation_options(const io::SystemConfig& config, const CalibrationRequest& request) {
  ObservationOptions options;
  options.min_fixes = request.min_fixes;
  options.direction_sigma_from_snr = request.direction_sigma_from_snr;
  options.direction_sigma_floor = request.direction_sigma_floor;
  if (!request.max_nav_gap_s) {
    options.max_nav_gap_s = config.processing.max_nav_gap_s;
  } else if (*request.max_nav_gap_s > 0.0) {
    options.max_nav_gap_s = *request.max_nav_gap_s;
  } else {
    options.max_nav_gap_s.reset();
  }
  return options;
}

void run_estimators(CalibrationRun& run) {
  const auto& request = run.request;
  const auto& set = run.observations.set;
  run.paper_config.min_fixes = request.min_fixes;
  run.paper_config.max_pair_tilt = 0.1;  // Eq. 58-59 need a vertical pair: refuse rather than diverge
  run.paper = PaperMethod(run.paper_config).estimate(set);
  auto& lsq_config = run.lsq_config;
  lsq_config.noise = request.noise;
  lsq_config.estimate_transponder_positions = request.estimate_transponder_positions;
  lsq_config.estimate_range_scale = request.estimate_range_scale;
  lsq_config.estimate_horizontal_lever_arm = request.estimate_horizontal_lever_arm;
  lsq_config.loss = request.loss;
  lsq_config.rejection_threshold = request.rejection_threshold;
  lsq_config.geometry.min_fixes = std::max<std::size_t>(request.min_fixes, 2);
  // Fixes between the same two navigation records share those records' errors.
  lsq_config.navigation_errors = NavigationErrors::per_record;
  lsq_config.navigation_correlation_time_s = request.navigation_correlation_time_s;
  lsq_config.variance_components.enabled = request.estimate_noise;
  run.lsq = LeastSquaresEstimator(lsq_config).estimate(set);
  // The closed form on the least squares' inliers: its own rejection, one scale on the
  // unweighted direction residual, also drops good close-range fixes.
  WahbaConfig wahba_config;
  wahba_config.geometry.min_fixes = std::max<std::size_t>(request.min_fixes, 2);
  run.wahba = wahba_on_least_squares_inliers(set, wahba_config, lsq_config, &run.lsq);
}

void collect_outcomes(CalibrationRun& run) {
  const auto& set = run.observations.set;
  // Every method estimates the misalignment on top of the configured mounting; the angles
  // are reported in (-180, 180].
  const auto make = [&set](CalibrationMethod method, CalibrationStatus status, std::string message,
                           const positioning::InstallationAngles& angles, const Eigen::Vector3d& lever_arm_vessel_m) {
    MethodOutcome m;
    m.method = method;
    m.status = status;
    m.message = std::move(message);
    m.installation = set.installation;
    m.installation.angles = positioning::normalized_angles(angles);
    m.installation.lever_arm_vessel_m = lever_arm_vessel_m;
    return m;
  };
  const Eigen::Vector3d& lever_arm = set.installation.lever_arm_vessel_m;
  MethodOutcome paper =
      make(CalibrationMethod::paper, run.paper.status, run.paper.message, run.paper.angles, lever_arm);
  MethodOutcome wahba =
      make(CalibrationMethod::wahba, run.wahba.status, run.wahba.message, run.wahba.angles, lever_arm);
  for (const auto& ob : set.observations) paper.used.push_back(ob.has_prediction);
  wahba.used = run.wahba.inlier;
  wahba.used.resize(set.observations.size(), false);
  MethodOutcome lsq =
      make(CalibrationMethod::lsq, run.lsq.status, run.lsq.message, run.lsq.angles, run.lsq.lever_arm_vessel_m);
  lsq.range_scale = run.lsq.range_scale;
  lsq.used = run.lsq.inlier;
  if (run.lsq.covariance.size() > 0) lsq.sigma = run.lsq.angle_sigmas;
  run.methods = {paper, wahba, lsq};
  for (auto& m : run.methods) {
    if (m.method != CalibrationMethod::lsq && m.has_estimate()) {
      // The least squares' noise estimate when it has one: the same noise for every method's sigma.
      m.sigma = angle_sigmas_at(set, m.installation.angles,
                                run.lsq.noise_groups.empty() ? run.request.noise : run.lsq.estimated_noise);
    }
    m.after_rms_m = m.has_estimate()
                        ? rms(horizontal_errors_m(set, m.installation, m.range_scale, &run.reference_local_m))
                        : std::nan("");
  }
}

std::vector<ResidualRow> residual_rows(const CalibrationRun& run) {
  const auto& set = run.observations.set;
  const auto& chosen = run.chosen();
  const auto& reference = run.reference_local_m;
  const auto before = horizontal_errors_m(set, set.installation, 1.0, &reference);
  const auto after = horizontal_errors_m(set, chosen.installation, chosen.range_scale, &reference);
  std::vector<ResidualRow> rows;
  for (std::size_t i = 0; i < set.observations.size(); ++i) {
    const auto& ob = set.observations[i];
    ResidualRow row{
        ob.ping, set.transponder_ids[ob.transponder_index], ob.t_rx_s, chosen.used[i], std::nullopt, before[i],
        after[i]};
    if (set.sound_velocity) {
      row.residual_array_m = residual_array_m(ob, set.installation, chosen.installation, chosen.range_scale);
    } else if (ob.reference_local_m || reference[ob.transponder_index]) {
      const Eigen::Vector3d p_vessel_m =
          predicted_p_vessel_m(ob.C_local_from_vessel, ob.origin_local_m,
                               ob.reference_local_m ? *ob.reference_local_m : *reference[ob.transponder_index],
                               chosen.installation.lever_arm_vessel_m);
      row.residual_array_m =
          ob.p_array_m - chosen.range_scale * (positioning::C_array_from_vessel(chosen.installation) * p_vessel_m);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::string_view to_string(CalibrationMethod method) {
  for (const auto& [m, name] : kMethodNames) {
    if (m == method) return name;
  }
  return "unknown";
}

std::optional<CalibrationMethod> calibration_method_from_string(std::string_view name) {
  for (const auto& [m, n] : kMethodNames) {
    if (n == name) return m;
  }
  return std::nullopt;
}

std::size_t MethodOutcome::used_count() const {
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), true));
}

const MethodOutcome& CalibrationRun::chosen() const {
  for (const auto& m : methods) {
    if (m.method == request.method) return m;
  }
  throw std::logic_error("CalibrationRun::chosen: no outcome for method " + std::string(to_string(request.method)));
}

CalibrationRun run_calibration(const io::SystemConfig& config, const positioning::Navigation& navigation,
                               const std::vector<positioning::Fix>& fixes, const CalibrationRequest& request) {
  CalibrationRun run;
  run.request = request;
  if (config.sound_velocity && (request.estimate_transponder_positions || request.estimate_horizontal_lever_arm)) {
    run.status = CalibrationRunStatus::unavailable_option;
    run.message =
        "sound_velocity: with a profile the predictions are ray-traced to the surveyed transponders and held; "
        "--estimate-transponder and --estimate-lever-arm are not available (--estimate-range-scale is: it scales "
        "the whole profile)";
    return run;
  }
  run.observations = build_observations(config, navigation, fixes, observation_options(config, request));
  if (run.observations.status != ObservationStatus::ok) {
    run.status = run.observations.status == ObservationStatus::unknown_transponder
                     ? CalibrationRunStatus::unknown_transponder
                     : CalibrationRunStatus::no_observations;
    run.message = run.observations.message;
    return run;
  }
  run_estimators(run);
  const auto& set = run.observations.set;
  run.reference_surveyed = set.predicted_count() > 0;
  run.reference_local_m =
      run.reference_surveyed ? set.transponder_positions_local_m : run.lsq.transponder_positions_local_m;
  run.before_rms_m = rms(horizontal_errors_m(set, set.installation, 1.0, &run.reference_local_m));
  collect_outcomes(run);
  const auto& chosen = run.chosen();
  if (chosen.status != CalibrationStatus::ok) {
    run.status = CalibrationRunStatus::method_failed;
    run.message = "method " + std::string(to_string(request.method)) + ": " + std::string(to_string(chosen.status)) +
                  ": " + chosen.message;
    return run;
  }
  run.residuals = residual_rows(run);
  return run;
}

namespace {
std::string not_in(const std::string& key, const std::string& value, const char* allowed) {
  return key + ": '" + value + "' is not one of " + allowed;
}
}  // namespace

CalibrationRequest request_from_options(const CalibrationOptionValues& v) {
  CalibrationRequest r;
  // "all" reports every method side by side; least squares stays the one at the top level.
  const bool all_methods = v.method == "all";
  const auto method = all_methods ? CalibrationMethod::lsq : calibration_method_from_string(v.method);
  if (!method) throw std::invalid_argument(not_in("method", v.method, "paper, wahba, lsq, all"));
  if (v.direction_noise != "snr" && v.direction_noise != "fixed") {
    throw std::invalid_argument(not_in("direction_noise", v.direction_noise, "snr, fixed"));
  }
  if (v.loss != "huber" && v.loss != "cauchy" && v.loss != "none") {
    throw std::invalid_argument(not_in("loss", v.loss, "huber, cauchy, none"));
  }
  if (v.min_fixes < 2) throw std::invalid_argument("min_fixes: must be at least 2, got " + std::to_string(v.min_fixes));
  r.method = *method;
  r.all_methods = all_methods;
  r.min_fixes = v.min_fixes;
  r.direction_sigma_from_snr = v.direction_noise == "snr";
  r.direction_sigma_floor = v.direction_sigma_floor;
  r.max_nav_gap_s = v.max_nav_gap_s;
  r.noise.direction_cosine_sigma = v.direction_sigma;
  r.noise.slant_range_sigma_m = v.range_sigma_m;
  r.noise.horizontal_position_sigma_m = v.rtk_horizontal_sigma_m;
  r.noise.vertical_position_sigma_m = v.rtk_vertical_sigma_m;
  r.estimate_transponder_positions = v.estimate_transponder;
  r.estimate_range_scale = v.estimate_range_scale;
  r.estimate_horizontal_lever_arm = v.estimate_lever_arm;
  r.loss = v.loss == "none" ? RobustLoss::none : v.loss == "cauchy" ? RobustLoss::cauchy : RobustLoss::huber;
  r.rejection_threshold = v.rejection_sigmas;
  r.navigation_correlation_time_s = v.rtk_correlation_time_s;
  r.estimate_noise = v.estimate_noise;
  return r;
}

std::string run_failure_message(const CalibrationRun& run, const std::string& config_name,
                                const std::string& fixes_name, const std::string& nav_name) {
  switch (run.status) {
    case CalibrationRunStatus::unavailable_option:
      return config_name + ": " + run.message;
    case CalibrationRunStatus::unknown_transponder:
      return fixes_name + ": " + run.message + " (" + config_name + ")";
    case CalibrationRunStatus::no_observations:
      // Name the navigation file too when it is why fixes were skipped.
      return fixes_name + ": " + run.message +
             (run.observations.set.fixes_outside_navigation > 0 ? "; navigation file " + nav_name : "");
    case CalibrationRunStatus::method_failed:
    case CalibrationRunStatus::ok:
      break;
  }
  return fixes_name + ": " + run.message;
}

}  // namespace usbl::calibration
