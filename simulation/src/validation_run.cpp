#include <usbl/simulation/validation_run.hpp>

#include <usbl/calibration/evaluation.hpp>
#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/paper_method.hpp>
#include <usbl/calibration/wahba.hpp>
#include <usbl/core/units.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/fix_geometry.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/simulation/simulator.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace usbl::simulation {
namespace {

using core::rad_to_deg;
using TruthIndex = std::map<std::pair<int, std::string>, const TruthRow*>;

class Clock {
 public:
  double lap_s() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

TruthIndex index_truth(const std::vector<TruthRow>& truth) {
  TruthIndex by_key;
  for (const auto& row : truth) by_key[{row.ping, row.transponder}] = &row;
  return by_key;
}

/// The processed fixes: with a profile also the same recording along straight lines
/// (system.yaml without its sound_velocity block), the "without ray bending" rows.
struct Processed {
  io::SystemConfig config;
  positioning::Navigation navigation;
  std::vector<positioning::Fix> fixes;
  std::optional<io::SystemConfig> straight_config;
  std::vector<positioning::Fix> straight_fixes;
};

Processed process_like_field_data(const SimulationFiles& files, const std::filesystem::path& dir,
                                  const ValidationRequest& request) {
  const auto progress_for = [&request](const std::string& stage) -> std::function<void(double)> {
    if (!request.progress) return nullptr;
    return [&request, stage](double fraction) { request.progress(stage, fraction); };
  };
  Processed p{io::load_system_config(files.system), io::read_navigation_csv(files.navigation), {}, {}, {}};
  {
    dsp::WavReader reader(files.recording);
    p.fixes = frontend::process_recording(p.config, reader, &p.navigation, progress_for("process"));
  }
  io::write_fixes_csv(dir / "fixes.csv", p.fixes);
  if (p.config.sound_velocity) {
    p.straight_config = p.config;
    p.straight_config->sound_velocity.reset();
    dsp::WavReader reader(files.recording);
    p.straight_fixes =
        frontend::process_recording(*p.straight_config, reader, &p.navigation, progress_for("process straight"));
    io::write_fixes_csv(dir / "fixes_straight_line.csv", p.straight_fixes);
  }
  return p;
}

std::vector<FrontEndErrors> front_end_errors(const Scenario& scenario, const io::SystemConfig& config,
                                             const std::vector<positioning::Fix>& fixes,
                                             const std::vector<TruthRow>& truth) {
  const auto comparisons = compare_fixes(fixes, truth);
  std::map<std::string, std::vector<double>> range_err, bearing_err, cosx_err, cosy_err, trx_err;
  // The same with the two effects of a moving platform taken out (docs/simulator.md): the LFM
  // range-Doppler coupling -f_d T / B of the arrival time, and the TDOA compression
  // 1 + v.u/c of the direction (cosines against those of the true element arrival times).
  std::map<std::string, std::vector<double>> trx_err_decoupled, cosx_err_plane, cosy_err_plane, range_at_rx_err;
  const bool motion_corrected = config.processing.motion_correction;
  const auto truth_by_key = index_truth(truth);
  const auto cross_pairs = config.geometry().cross_pairs();
  for (std::size_t k = 0; k < comparisons.size(); ++k) {
    const auto& c = comparisons[k];
    if (c.status != positioning::FixStatus::ok) continue;
    const auto& row = *truth_by_key.at({c.ping, c.transponder});
    const auto& reply = config.transponders[*config.transponder_index(c.transponder)].reply;
    if (fixes[k].p_array_m) range_at_rx_err[c.transponder].push_back(fixes[k].p_array_m->norm() - row.range_at_rx_m);
    // The decoupled rows describe the uncorrected matched filter.
    if (!motion_corrected && c.t_rx_error_s) {
      double coupling_s = 0.0;
      if (reply.type == dsp::ReplyType::lfm) {
        coupling_s = -reply.centre_frequency_hz() * (row.doppler_factor - 1.0) * reply.duration_s /
                     (reply.f_end_hz - reply.f_start_hz);
      }
      trx_err_decoupled[c.transponder].push_back(*c.t_rx_error_s - coupling_s);
    }
    if (!motion_corrected && cross_pairs && fixes[k].cos_x && fixes[k].cos_y) {
      const auto t = [&](int e) { return row.t_rx_element_s[static_cast<std::size_t>(e)]; };
      const double c_mps = config.sound_speed_mps;
      cosx_err_plane[c.transponder].push_back(*fixes[k].cos_x +
                                              c_mps * (t(cross_pairs->pair_13.i) - t(cross_pairs->pair_13.j)) /
                                                  cross_pairs->baseline_13_m);
      cosy_err_plane[c.transponder].push_back(*fixes[k].cos_y +
                                              c_mps * (t(cross_pairs->pair_24.i) - t(cross_pairs->pair_24.j)) /
                                                  cross_pairs->baseline_24_m);
    }
    if (c.slant_range_error_m) range_err[c.transponder].push_back(*c.slant_range_error_m);
    if (c.bearing_error_deg) bearing_err[c.transponder].push_back(*c.bearing_error_deg);
    if (c.cos_x_error) cosx_err[c.transponder].push_back(*c.cos_x_error);
    if (c.cos_y_error) cosy_err[c.transponder].push_back(*c.cos_y_error);
    if (c.t_rx_error_s) trx_err[c.transponder].push_back(*c.t_rx_error_s);
  }
  std::vector<FrontEndErrors> out;
  for (const auto& t : scenario.transponders) {
    out.push_back({t.id, error_stats(trx_err[t.id]), error_stats(range_err[t.id]), error_stats(bearing_err[t.id]),
                   error_stats(cosx_err[t.id]), error_stats(cosy_err[t.id]), error_stats(range_at_rx_err[t.id]),
                   error_stats(trx_err_decoupled[t.id]), error_stats(cosx_err_plane[t.id]),
                   error_stats(cosy_err_plane[t.id])});
  }
  return out;
}

InstallationOutcome outcome(std::string name, std::string status, std::string message, bool has_angles,
                            positioning::Installation installation, const positioning::InstallationAngles& angles,
                            std::optional<positioning::InstallationAngles> sigma) {
  InstallationOutcome o;
  o.name = std::move(name);
  o.status = std::move(status);
  o.message = std::move(message);
  o.has_angles = has_angles;
  o.installation = std::move(installation);
  o.installation.angles = angles;
  o.sigma = std::move(sigma);
  return o;
}

enum class Reference { truth_geometry, ideal_front_end };

/// The fixes rebuilt from the truth: (truth_geometry) the true P^U at t_rx, which must give
/// the true angles up to the navigation noise; (ideal_front_end) what an error-free
/// plane-wave front end measures, direction cosines from the true element arrival times
/// (cross pairs) and the Eq. 10 range from the true times. The second keeps the physics of a
/// moving array (TDOA compressed by 1 + v.u/c, the vessel's motion during the round trip).
std::vector<positioning::Fix> reference_fixes(Reference variant, const io::SystemConfig& config,
                                              const positioning::Navigation& navigation,
                                              const std::vector<positioning::Fix>& fixes, const TruthIndex& by_key) {
  const auto geometry = config.geometry();
  const auto& cross = geometry.cross_pairs();
  std::vector<positioning::Fix> ideal = fixes;
  for (auto& fix : ideal) {
    const auto& row = *by_key.at({fix.ping, fix.transponder});
    fix.status = positioning::FixStatus::ok;
    fix.t_rx_s = row.t_rx_s;
    if (variant == Reference::truth_geometry) {
      // The calibration forms its residuals in the cosines: they must be the true ones too.
      fix.p_array_m = row.p_array_m;
      fix.cos_x = row.cos_x;
      fix.cos_y = row.cos_y;
      continue;
    }
    const auto t = [&](int element) { return row.t_rx_element_s[static_cast<std::size_t>(element)]; };
    const double cos_x = -config.sound_speed_mps * (t(cross->pair_13.i) - t(cross->pair_13.j)) / cross->baseline_13_m;
    const double cos_y = -config.sound_speed_mps * (t(cross->pair_24.i) - t(cross->pair_24.j)) / cross->baseline_24_m;
    const auto p_ideal = positioning::position_array_m(row.slant_range_m, cos_x, cos_y,
                                                       positioning::target_half_space(config.installation.mounting));
    fix.cos_x = cos_x;
    fix.cos_y = cos_y;
    fix.slant_range_m = row.slant_range_m;
    if (p_ideal) {
      fix.p_array_m = *p_ideal;
    } else {
      fix.status = positioning::FixStatus::degenerate_geometry;
    }
    if (p_ideal && config.sound_velocity) {
      // Through a profile the ideal front end's fix is traced as usbl process does it.
      const auto pose = navigation.pose_at(row.t_rx_s);
      const auto traced =
          pose ? ocean::ray_traced_position(*config.sound_velocity, *pose, config.installation, p_ideal->normalized(),
                                            row.slant_range_m / config.sound_speed_mps)
               : std::nullopt;
      if (traced) {
        fix.p_array_m = traced->p_array_m;
      } else {
        fix.status = positioning::FixStatus::degenerate_geometry;
      }
    }
  }
  return ideal;
}

/// Every estimator on one set of fixes, outcome names prefixed with `prefix`.
struct CalibrationPass {
  calibration::ObservationBuildResult built;
  std::vector<InstallationOutcome> outcomes;
  std::vector<calibration::PaperIteration> paper_iterations;
};

CalibrationPass calibrate_all(const Scenario& scenario, const Processed& processed, const io::SystemConfig& config,
                              const std::vector<positioning::Fix>& fixes, const std::string& prefix,
                              const TruthIndex* references) {
  CalibrationPass pass;
  // As `usbl calibrate` does by default: each fix's direction sigma from its SNR, and the
  // covariance counting the navigation error the fixes between two records share.
  calibration::ObservationOptions observation_options;
  observation_options.direction_sigma_from_snr = true;
  pass.built = calibration::build_observations(config, processed.navigation, fixes, observation_options);
  if (pass.built.status != calibration::ObservationStatus::ok) return pass;
  const auto& set = pass.built.set;
  calibration::NoiseModel noise;
  noise.horizontal_position_sigma_m = scenario.navigation.horizontal_sigma_m;
  noise.vertical_position_sigma_m = scenario.navigation.vertical_sigma_m;
  const auto status_name = [](calibration::CalibrationStatus s) { return std::string(calibration::to_string(s)); };
  const auto paper = calibration::PaperMethod(calibration::PaperMethodConfig{}).estimate(set);
  pass.paper_iterations = paper.iterations;
  pass.outcomes.push_back(outcome(prefix + "paper", status_name(paper.status), paper.message, true, config.installation,
                                  paper.angles, calibration::angle_sigmas_at(set, paper.angles, noise)));
  const auto wahba = calibration::WahbaEstimator(calibration::WahbaConfig{}).estimate(set);
  pass.outcomes.push_back(outcome(prefix + "wahba", status_name(wahba.status), wahba.message,
                                  wahba.status == calibration::CalibrationStatus::ok, config.installation, wahba.angles,
                                  calibration::angle_sigmas_at(set, wahba.angles, noise)));
  calibration::LeastSquaresConfig lsq_config;
  lsq_config.noise = noise;
  lsq_config.navigation_errors = calibration::NavigationErrors::per_record;
  lsq_config.navigation_correlation_time_s = scenario.navigation.correlation_time_s;
  const auto lsq = calibration::LeastSquaresEstimator(lsq_config).estimate(set);
  pass.outcomes.push_back(outcome(prefix + "lsq", status_name(lsq.status), lsq.message,
                                  lsq.status == calibration::CalibrationStatus::ok, config.installation, lsq.angles,
                                  lsq.angle_sigmas));
  if (references == nullptr) return pass;
  // References that separate the front end's errors from the physics and from the estimator.
  const bool cross = config.geometry().cross_pairs().has_value();
  for (const auto variant : {Reference::truth_geometry, Reference::ideal_front_end}) {
    if (variant == Reference::ideal_front_end && !cross) continue;
    const auto ideal = reference_fixes(variant, config, processed.navigation, fixes, *references);
    // The true geometry is straight-line geometry (chords): with a profile, check it as such.
    const bool chords = variant == Reference::truth_geometry && processed.straight_config;
    const auto ideal_built = calibration::build_observations(chords ? *processed.straight_config : config,
                                                             processed.navigation, ideal, observation_options);
    if (ideal_built.status != calibration::ObservationStatus::ok) continue;
    const auto r = calibration::LeastSquaresEstimator(lsq_config).estimate(ideal_built.set);
    // Angles only: a reference does not re-position the measured fixes.
    pass.outcomes.push_back(outcome(variant == Reference::truth_geometry ? "lsq_truth_geometry" : "lsq_ideal_front_end",
                                    status_name(r.status), r.message, false, config.installation, r.angles,
                                    r.angle_sigmas));
  }
  return pass;
}

void evaluate_positions(InstallationOutcome& outcome, const std::vector<positioning::Fix>& fixes,
                        const positioning::Navigation& navigation, const io::SystemConfig& config) {
  std::map<std::string, std::vector<double>> horizontal, vertical;
  for (const auto& fix : fixes) {
    if (fix.status != positioning::FixStatus::ok) continue;
    const auto index = config.transponder_index(fix.transponder);
    if (!index || !config.transponders[*index].position_local_m) continue;
    const auto p = config.sound_velocity ? reposition_refracted_local_m(fix, navigation, outcome.installation,
                                                                        *config.sound_velocity, config.sound_speed_mps)
                                         : reposition_local_m(fix, navigation, outcome.installation);
    if (!p) continue;
    const Eigen::Vector3d error = *p - *config.transponders[*index].position_local_m;
    horizontal[fix.transponder].push_back(error.head<2>().norm());
    vertical[fix.transponder].push_back(error.z());
    outcome.east_m[fix.transponder].push_back(error.x());
    outcome.north_m[fix.transponder].push_back(error.y());
    outcome.up_error_m[fix.transponder].push_back(error.z());
    outcome.ping[fix.transponder].push_back(static_cast<double>(fix.ping));
  }
  for (const auto& [id, values] : horizontal) outcome.horizontal_m[id] = error_stats(values);
  for (const auto& [id, values] : vertical) outcome.vertical_m[id] = error_stats(values);
}

/// Before and after calibration of the first transponder (Fig. 23, 24), the paper method's
/// increments (Fig. 22), or a note why there are none.
void add_figures(ValidationRun& run, const std::string& first_id) {
  auto& outcomes = run.installations;
  // After calibration: the least squares, else the paper method.
  const InstallationOutcome* after = nullptr;
  for (const auto& o : outcomes) {
    if (o.name == "lsq" && o.has_angles) after = &o;
  }
  for (const auto& o : outcomes) {
    if (!after && o.name == "paper" && o.has_angles) after = &o;
  }
  const auto series = [](const std::string& title, const std::map<std::string, std::vector<double>>& x,
                         const std::map<std::string, std::vector<double>>& y, const std::string& id) {
    const auto at = [&id](const std::map<std::string, std::vector<double>>& m) {
      const auto it = m.find(id);
      return it == m.end() ? std::vector<double>{} : it->second;
    };
    return io::PlotSeries{title, at(x), at(y)};
  };
  const auto& before = outcomes.front();
  io::PlotSpec fig23{"Horizontal position of " + first_id + " relative to its surveyed position (paper Fig. 23)",
                     "east error (m)",
                     "north error (m)",
                     {},
                     true,
                     true,
                     false};
  fig23.series.push_back(series("before calibration (angles 0)", before.east_m, before.north_m, first_id));
  fig23.series.back().style = io::SeriesStyle::points;
  fig23.series.back().in_zoom = false;
  if (after) {
    fig23.series.push_back(series("after calibration (" + after->name + ")", after->east_m, after->north_m, first_id));
    fig23.series.back().style = io::SeriesStyle::points;
    // At the before scale the after cloud is a blob over the truth: its own panel and scale.
    fig23.zoom_title = "after calibration (" + after->name + "), own scale";
  }
  fig23.series.push_back({"truth", {0.0}, {0.0}, io::SeriesStyle::marker});  // last: on top
  run.figures.push_back({"fig23_horizontal.png",
                         "Horizontal position of " + first_id + " before and after calibration (paper Fig. 23)",
                         fig23});
  io::PlotSpec fig24{
      "Vertical error of " + first_id + " (paper Fig. 24)", "ping", "up error (m)", {}, true, false, false};
  fig24.series.push_back(series("before calibration (angles 0)", before.ping, before.up_error_m, first_id));
  if (after)
    fig24.series.push_back(series("after calibration (" + after->name + ")", after->ping, after->up_error_m, first_id));
  run.figures.push_back(
      {"fig24_vertical.png", "Vertical error of " + first_id + " before and after calibration (paper Fig. 24)", fig24});
  if (run.paper_iterations.empty()) {
    std::string why = "no plot fig22_increments.png: the paper method did not iterate";
    for (const auto& o : outcomes) {
      if (o.name == "paper") why += " (" + o.status + (o.message.empty() ? "" : ": " + o.message) + ")";
    }
    run.notes.push_back(why);
    return;
  }
  io::PlotSpec fig22{"Paper method: installation angle increments per iteration (paper Fig. 22 / Table 5)",
                     "iteration",
                     "|increment| (deg)",
                     {},
                     false,
                     false,
                     true};
  io::PlotSeries roll{"roll", {}, {}}, pitch{"pitch", {}, {}}, heading{"heading", {}, {}};
  // A log axis cannot show 0: an exactly zero increment is drawn at 1e-12 deg.
  const auto value = [](double rad) { return std::max(std::abs(rad_to_deg(rad)), 1e-12); };
  for (std::size_t k = 0; k < run.paper_iterations.size(); ++k) {
    const double it = static_cast<double>(k + 1);
    roll.x.push_back(it), roll.y.push_back(value(run.paper_iterations[k].roll_increment_rad));
    pitch.x.push_back(it), pitch.y.push_back(value(run.paper_iterations[k].pitch_increment_rad));
    heading.x.push_back(it), heading.y.push_back(value(run.paper_iterations[k].heading_increment_rad));
  }
  fig22.series = {roll, pitch, heading};
  run.figures.push_back(
      {"fig22_increments.png", "Increments of the paper's iteration (paper Fig. 22 / Table 5)", fig22});
}

void calibrate_and_reposition(ValidationRun& run, const Scenario& scenario, const Processed& processed,
                              const std::vector<TruthRow>& truth) {
  const auto& config = processed.config;
  InstallationOutcome before = outcome("before", "ok", "installation angles zero (system.yaml)", true,
                                       config.installation, config.installation.angles, std::nullopt);
  InstallationOutcome truth_outcome = outcome("true", "ok", "the scenario's true angles", true, config.installation,
                                              scenario.installation.angles, std::nullopt);
  const auto by_key = index_truth(truth);
  auto main = calibrate_all(scenario, processed, config, processed.fixes, "", &by_key);
  if (main.built.status != calibration::ObservationStatus::ok)
    run.missing.push_back("calibration: " + main.built.message);
  run.calibration_summary = main.built.status == calibration::ObservationStatus::ok
                                ? std::to_string(main.built.set.observations.size()) + " observations"
                                : "not run: " + main.built.message;
  run.paper_iterations = main.paper_iterations;
  std::vector<InstallationOutcome> outcomes{before, truth_outcome};
  outcomes.insert(outcomes.end(), main.outcomes.begin(), main.outcomes.end());
  for (auto& o : outcomes) {
    if (o.has_angles) evaluate_positions(o, processed.fixes, processed.navigation, config);
  }
  if (processed.straight_config) {
    auto straight =
        calibrate_all(scenario, processed, *processed.straight_config, processed.straight_fixes, "straight_", nullptr);
    if (straight.built.status != calibration::ObservationStatus::ok) {
      run.missing.push_back("straight_calibration: " + straight.built.message);
    }
    before.name = "straight_before";
    truth_outcome.name = "straight_true";
    std::vector<InstallationOutcome> rows{before, truth_outcome};
    rows.insert(rows.end(), straight.outcomes.begin(), straight.outcomes.end());
    for (auto& o : rows) {
      if (o.has_angles)
        evaluate_positions(o, processed.straight_fixes, processed.navigation, *processed.straight_config);
    }
    // Straight-line rows go after the main ones (the plots use the main "lsq").
    outcomes.insert(outcomes.end(), rows.begin(), rows.end());
  }
  run.installations = std::move(outcomes);
}

}  // namespace

ValidationRun run_validation(const ValidationRequest& request) {
  const auto say = [&request](const std::string& text) {
    if (request.message) request.message(text);
  };
  const std::filesystem::path dir(request.out_dir);
  std::filesystem::create_directories(dir);
  Clock clock;
  ValidationRun run;
  run.scenario_path = request.scenario_path.string();
  run.out_dir = request.out_dir.string();

  auto scenario = load_scenario(request.scenario_path);
  for (const auto& w : scenario.warnings) say("warning: " + w);
  const ScenarioSimulator simulator(scenario);
  for (const auto& w : simulator.warnings()) say("warning: " + w);
  std::function<void(double)> simulate_progress;
  if (request.progress) simulate_progress = [&request](double fraction) { request.progress("simulate", fraction); };
  run.files = write_simulation(simulator, dir / "simulated", simulate_progress);
  run.seconds["simulate"] = clock.lap_s();
  run.scenario_name = scenario.name;
  run.scenario_description = scenario.description;
  run.true_angles = scenario.installation.angles;
  run.replies = simulator.truth().size();
  run.duration_s = simulator.duration_s();
  run.channel_count = simulator.channel_count();
  say("simulated " + std::to_string(run.replies) + " replies into " + (dir / "simulated").string());

  // Processed exactly as field data: from the files, not the simulator's memory.
  const auto processed = process_like_field_data(run.files, dir, request);
  run.seconds["process"] = clock.lap_s();
  for (const auto& f : processed.fixes) ++run.fix_status_counts[std::string(positioning::to_string(f.status))];
  run.sound_speed_mps = processed.config.sound_speed_mps;
  run.motion_corrected = processed.config.processing.motion_correction;
  run.cross_pairs = processed.config.geometry().cross_pairs().has_value();
  run.straight_rows = processed.straight_config.has_value();
  say("processed " + std::to_string(processed.fixes.size()) + " fixes");

  const auto truth = read_truth_csv(run.files.truth_csv);
  run.front_end = front_end_errors(scenario, processed.config, processed.fixes, truth);
  calibrate_and_reposition(run, scenario, processed, truth);
  run.seconds["calibrate"] = clock.lap_s();
  say("calibrated");
  add_figures(run, scenario.transponders.front().id);
  return run;
}

}  // namespace usbl::simulation
