// Validation of the installation-angle calibration: the paper's
// Section V scenario, Monte Carlo sigma honesty, horizontal error after calibration, the
// paper's convergence (Table 5), the Table 4 depth study, unknown transponder position and
// 30 % outliers. Prints Markdown tables; not run by ctest (it takes tens of seconds).
//
//   calibration_validation [--runs N] [--direction-sigma S] [--write-sample DIR]
//   calibration_validation --variance-components [--runs N] [--cases TEXT] [--seed-offset K]
//
// --variance-components runs only the study of the estimated noise levels (section 9): the
// whole `usbl calibrate` calibration (run_calibration with the command's defaults) on the
// paper scenario with the navigation noise at 0.5x, 1x and 2x the assumed values; --cases runs
// only the cases whose name contains TEXT (e.g. "20 Hz": the navigation records of a receiver);
// --seed-offset adds K to every case's seeds (other samples of the same cases; K < 900 keeps
// the cases' seeds apart).
//
// --direction-sigma sets sigma(cos) of the main scenario (default 2e-4, the Cramer-Rao level
// at 44 dB); section 8 always repeats the Monte Carlo at 1e-3 (the front end at 30 dB).
//
// --write-sample writes system.yaml, nav.csv and fixes.csv of run 1 so that
// `usbl calibrate` can be run on the same data.
#include <usbl/calibration/calibration_run.hpp>
#include <usbl/calibration/evaluation.hpp>
#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/paper_method.hpp>
#include <usbl/calibration/synthetic.hpp>
#include <usbl/calibration/wahba.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/positioning/fix_geometry.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

using namespace usbl;
using calibration::CalibrationStatus;
using positioning::InstallationAngles;
using usbl::core::deg_to_rad;
using usbl::core::rad_to_deg;

namespace {

// Direction noise: the Cramer-Rao level of the front end for the paper's 0.3 m cross at
// 25 kHz. Phase of one element: sigma_phi = 1/sqrt(2 E/N0); E/N0 = per-sample SNR 25 dB in a
// 20 kHz band times the 4 ms reply (BT = 80, +19 dB) = 44 dB -> sigma_phi = 4.5e-3 rad; the
// pair difference sqrt(2) larger, 6.3e-3 rad; cos = lambda phi_13 / (2 pi d) with lambda = 0.06 m
// and d = 0.3 m gives sigma(cos) = 2.0e-4.
constexpr double kDirectionCosineSigma = 2e-4;
constexpr double kSlantRangeSigmaM = 0.005;

calibration::SyntheticScenarioConfig section_v_scenario(double direction_cosine_sigma) {
  calibration::SyntheticScenarioConfig c;  // defaults are Section V (synthetic.hpp)
  c.direction_cosine_sigma = direction_cosine_sigma;
  c.slant_range_sigma_m = kSlantRangeSigmaM;
  return c;
}

calibration::NoiseModel matching_noise(const calibration::SyntheticScenarioConfig& c) {
  calibration::NoiseModel n;
  n.direction_cosine_sigma = c.direction_cosine_sigma;
  n.slant_range_sigma_m = c.slant_range_sigma_m;
  // The RTK sigma at the typical baseline: 10 mm + 1 ppm of ~1.05 km.
  const double ppm_m = c.rtk_ppm * (c.rtk_base_distance_m + 0.5 * (c.track_min_radius_m + c.track_max_radius_m));
  n.horizontal_position_sigma_m = c.rtk_horizontal_sigma_m + ppm_m;
  n.vertical_position_sigma_m = c.rtk_vertical_sigma_m + ppm_m;
  return n;
}

calibration::ObservationSet observe(const calibration::SyntheticData& data) {
  const positioning::Navigation navigation(data.navigation);
  auto built = calibration::build_observations(data.config, navigation, data.fixes);
  if (built.status != calibration::ObservationStatus::ok) {
    std::fprintf(stderr, "observations: %s\n", built.message.c_str());
    std::exit(1);
  }
  return built.set;
}

std::array<double, 3> errors_deg(const InstallationAngles& estimate, const InstallationAngles& truth) {
  return {rad_to_deg(estimate.heading_rad - truth.heading_rad), rad_to_deg(estimate.pitch_rad - truth.pitch_rad),
          rad_to_deg(estimate.roll_rad - truth.roll_rad)};
}

std::array<double, 3> as_deg(const InstallationAngles& a) {
  return {rad_to_deg(a.heading_rad), rad_to_deg(a.pitch_rad), rad_to_deg(a.roll_rad)};
}

struct Stats {
  std::vector<double> values;
  void add(double v) { values.push_back(v); }
  [[nodiscard]] double rms() const {
    double s = 0.0;
    for (const double v : values) s += v * v;
    return values.empty() ? 0.0 : std::sqrt(s / static_cast<double>(values.size()));
  }
  [[nodiscard]] double max_abs() const {
    double m = 0.0;
    for (const double v : values) m = std::max(m, std::abs(v));
    return m;
  }
  [[nodiscard]] double mean() const {
    double s = 0.0;
    for (const double v : values) s += v;
    return values.empty() ? 0.0 : s / static_cast<double>(values.size());
  }
  // Standard error of the mean: the scatter of the values / sqrt(n).
  [[nodiscard]] double standard_error() const {
    if (values.size() < 2) return 0.0;
    const double m = mean();
    double s = 0.0;
    for (const double v : values) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(values.size() - 1) / static_cast<double>(values.size()));
  }
};

calibration::PaperMethodResult run_paper(const calibration::ObservationSet& set) {
  return calibration::PaperMethod(calibration::PaperMethodConfig{}).estimate(set);
}
calibration::WahbaResult run_wahba(const calibration::ObservationSet& set) {
  return calibration::WahbaEstimator(calibration::WahbaConfig{}).estimate(set);
}
calibration::LeastSquaresResult run_lsq(const calibration::ObservationSet& set, const calibration::NoiseModel& noise,
                                        bool estimate_positions = false) {
  calibration::LeastSquaresConfig config;
  config.noise = noise;
  config.estimate_transponder_positions = estimate_positions;
  // Sections 1-8 take the noise model as given (their figures in docs/calibration.md were
  // measured so); section 9 measures the default, the noise estimated from the residuals.
  config.variance_components.enabled = false;
  return calibration::LeastSquaresEstimator(config).estimate(set);
}

const char* axis_name(int a) { return a == 0 ? "heading" : (a == 1 ? "pitch" : "roll"); }

// ---- 1. One Section V run, all methods side by side, Table 5 ----
void single_run(const calibration::SyntheticScenarioConfig& scenario) {
  const auto data = calibration::SyntheticScenario(scenario).generate(1);
  const auto set = observe(data);
  const auto noise = matching_noise(scenario);
  const auto t0 = std::chrono::steady_clock::now();
  const auto paper = run_paper(set);
  const auto t1 = std::chrono::steady_clock::now();
  const auto wahba = run_wahba(set);
  const auto t2 = std::chrono::steady_clock::now();
  const auto lsq = run_lsq(set, noise);
  const auto t3 = std::chrono::steady_clock::now();
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const positioning::Installation truth{scenario.true_angles, scenario.lever_arm_vessel_m};
  const double before = calibration::rms(calibration::horizontal_errors_m(set, set.installation));
  const double with_truth = calibration::rms(calibration::horizontal_errors_m(set, truth));

  std::printf("## 1. Section V scenario, run 1 (%zu observations, %zu pings x 2 transponders)\n\n",
              set.observations.size(), scenario.pings);
  std::printf("| method | heading (deg) | pitch (deg) | roll (deg) | error h / p / r (deg) | 1-sigma h / p / r (deg) | "
              "horizontal rms after (m) | time (ms) |\n|---|---|---|---|---|---|---|---|\n");
  const auto row = [&](const char* name, const InstallationAngles& a, const std::optional<InstallationAngles>& sigma,
                       double time_ms) {
    const auto v = as_deg(a);
    const auto e = errors_deg(a, scenario.true_angles);
    const positioning::Installation est{a, scenario.lever_arm_vessel_m};
    const double after = calibration::rms(calibration::horizontal_errors_m(set, est));
    std::printf("| %s | %.6f | %.6f | %.6f | %+.5f / %+.5f / %+.5f | ", name, v[0], v[1], v[2], e[0], e[1], e[2]);
    if (sigma) {
      std::printf("%.5f / %.5f / %.5f", rad_to_deg(sigma->heading_rad), rad_to_deg(sigma->pitch_rad),
                  rad_to_deg(sigma->roll_rad));
    }
    std::printf(" | %.4f | %.1f |\n", after, time_ms);
  };
  row("paper (Fig. 20)", paper.angles, calibration::angle_sigmas_at(set, paper.angles, noise), ms(t0, t1));
  row("closed form (Wahba)", wahba.angles, calibration::angle_sigmas_at(set, wahba.angles, noise), ms(t1, t2));
  row("least squares", lsq.angles, lsq.angle_sigmas, ms(t2, t3));
  std::printf("| paper's printed result | 1.993848 | 1.983672 | 2.009211 | -0.00615 / -0.01633 / +0.00921 | | | |\n\n");
  std::printf("Horizontal error of T1/T2 against the survey: before %.3f m rms (configured angles 0), with the true "
              "angles %.4f m rms (the noise floor).\n\n",
              before, with_truth);
  std::printf("Paper method status: %s %s; least squares: %s, %d iterations, s0^2 = %.3f, %zu used, %zu rejected.\n\n",
              std::string(calibration::to_string(paper.status)).c_str(), paper.message.c_str(),
              std::string(calibration::to_string(lsq.status)).c_str(), lsq.iterations, lsq.posterior_variance_factor,
              lsq.fixes_used, lsq.fixes_rejected);

  std::printf("### Table 5 redone: increments per iteration (deg)\n\n| iteration | d roll | d pitch | d heading |\n"
              "|---|---|---|---|\n");
  for (std::size_t k = 0; k < paper.iterations.size(); ++k) {
    const auto& it = paper.iterations[k];
    std::printf("| %zu | %.10f | %.10f | %.10f |\n", k + 1, rad_to_deg(it.roll_increment_rad),
                rad_to_deg(it.pitch_increment_rad), rad_to_deg(it.heading_increment_rad));
  }
  double sums[3] = {0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < std::min<std::size_t>(3, paper.iterations.size()); ++k) {
    sums[0] += paper.iterations[k].heading_increment_rad;
    sums[1] += paper.iterations[k].pitch_increment_rad;
    sums[2] += paper.iterations[k].roll_increment_rad;
  }
  std::printf("\nFirst 3 iterations carry %.5f %% (heading), %.5f %% (pitch), %.5f %% (roll) of the final angle.\n\n",
              100.0 * sums[0] / paper.angles.heading_rad, 100.0 * sums[1] / paper.angles.pitch_rad,
              100.0 * sums[2] / paper.angles.roll_rad);
}

// ---- 2. Monte Carlo: accuracy, sigma honesty, horizontal error, all methods ----
struct MonteCarloOutcome {
  Stats lsq_error[3], paper_error[3], wahba_error[3], lsq_sigma[3];
  int within_2_sigma[3] = {0, 0, 0};
  int runs_all_below_3mdeg = 0;
  Stats after_ratio;  // lsq horizontal rms after / with true angles
  Stats paper_converged_3_iter;  // min over axes of the fraction in 3 iterations
};

MonteCarloOutcome monte_carlo(const calibration::SyntheticScenarioConfig& scenario, int runs, std::uint64_t seed0,
                              bool estimate_positions,
                              const std::optional<calibration::NoiseModel>& assumed = std::nullopt) {
  MonteCarloOutcome out;
  const auto noise = assumed ? *assumed : matching_noise(scenario);
  const positioning::Installation truth{scenario.true_angles, scenario.lever_arm_vessel_m};
  for (int r = 0; r < runs; ++r) {
    const auto data = calibration::SyntheticScenario(scenario).generate(seed0 + static_cast<std::uint64_t>(r));
    const auto set = observe(data);
    const auto lsq = run_lsq(set, noise, estimate_positions);
    if (lsq.status != CalibrationStatus::ok) {
      std::fprintf(stderr, "run %d: lsq %s: %s\n", r, std::string(calibration::to_string(lsq.status)).c_str(),
                   lsq.message.c_str());
    }
    const auto e = errors_deg(lsq.angles, scenario.true_angles);
    const auto s = as_deg(lsq.angle_sigmas);
    bool all_below = true;
    for (int a = 0; a < 3; ++a) {
      out.lsq_error[a].add(e[a]);
      out.lsq_sigma[a].add(s[a]);
      out.within_2_sigma[a] += std::abs(e[a]) <= 2.0 * s[a] ? 1 : 0;
      all_below = all_below && std::abs(e[a]) < 0.003;
    }
    out.runs_all_below_3mdeg += all_below ? 1 : 0;
    if (scenario.surveyed) {
      const positioning::Installation est{lsq.angles, lsq.lever_arm_vessel_m};
      out.after_ratio.add(calibration::rms(calibration::horizontal_errors_m(set, est)) /
                          calibration::rms(calibration::horizontal_errors_m(set, truth)));
      const auto paper = run_paper(set);
      const auto wahba = run_wahba(set);
      const auto ep = errors_deg(paper.angles, scenario.true_angles);
      const auto ew = errors_deg(wahba.angles, scenario.true_angles);
      double sums[3] = {0.0, 0.0, 0.0};
      for (std::size_t k = 0; k < std::min<std::size_t>(3, paper.iterations.size()); ++k) {
        sums[0] += paper.iterations[k].heading_increment_rad;
        sums[1] += paper.iterations[k].pitch_increment_rad;
        sums[2] += paper.iterations[k].roll_increment_rad;
      }
      out.paper_converged_3_iter.add(std::min({sums[0] / paper.angles.heading_rad, sums[1] / paper.angles.pitch_rad,
                                               sums[2] / paper.angles.roll_rad}));
      for (int a = 0; a < 3; ++a) {
        out.paper_error[a].add(ep[a]);
        out.wahba_error[a].add(ew[a]);
      }
    }
  }
  return out;
}

void print_monte_carlo(const MonteCarloOutcome& mc, int runs, bool with_methods) {
  std::printf("| axis | lsq rms error (deg) | lsq max abs error (deg) | lsq mean error +- its standard error (deg) | "
              "mean lsq 1-sigma (deg) | |error| <= 2 sigma |");
  if (with_methods) std::printf(" paper rms / max (deg) | Wahba rms / max (deg) |");
  std::printf("\n|---|---|---|---|---|---|%s\n", with_methods ? "---|---|" : "");
  for (int a = 0; a < 3; ++a) {
    std::printf("| %s | %.5f | %.5f | %+.5f +- %.5f | %.5f | %d / %d (%.0f %%) |", axis_name(a), mc.lsq_error[a].rms(),
                mc.lsq_error[a].max_abs(), mc.lsq_error[a].mean(), mc.lsq_error[a].standard_error(),
                mc.lsq_sigma[a].mean(), mc.within_2_sigma[a], runs, 100.0 * mc.within_2_sigma[a] / runs);
    if (with_methods) {
      std::printf(" %.5f / %.5f | %.5f / %.5f |", mc.paper_error[a].rms(), mc.paper_error[a].max_abs(),
                  mc.wahba_error[a].rms(), mc.wahba_error[a].max_abs());
    }
    std::printf("\n");
  }
  const int pooled = mc.within_2_sigma[0] + mc.within_2_sigma[1] + mc.within_2_sigma[2];
  std::printf("\nPooled over the three axes: %d / %d (%.1f %%) of the errors within 2 sigma. Runs with every lsq "
              "angle within 0.003 deg: %d / %d.\n",
              pooled, 3 * runs, 100.0 * pooled / (3.0 * runs), mc.runs_all_below_3mdeg, runs);
  if (with_methods) {
    std::printf("Horizontal rms after lsq calibration / with the true angles: mean %.4f, max %.4f. Paper method, "
                "smallest fraction of an angle reached in 3 iterations over all runs and axes: %.6f %%.\n",
                mc.after_ratio.mean(), *std::max_element(mc.after_ratio.values.begin(), mc.after_ratio.values.end()),
                100.0 * *std::min_element(mc.paper_converged_3_iter.values.begin(),
                                          mc.paper_converged_3_iter.values.end()));
  }
  std::printf("\n");
}

// ---- 3. Table 4: pitch from the measured depth against Eq. 63 ----
void table_4_study() {
  // The paper: vessel stationary on the surface, transponder at 100 m, pitch installation
  // error 2.5 deg (conventions.md), depth measured with an error of 0.01..5 m. We put the
  // vessel straight above (Eq. 60-61 have no L), 1000 pings, the same direction noise.
  const double h_m = 100.0;
  const double beta_rad = deg_to_rad(2.5);
  const int pings = 1000;
  std::mt19937_64 rng(44);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double sum_y = 0.0, sum_z = 0.0;
  for (int k = 0; k < pings; ++k) {
    // P^U = C_B^U(beta) (0, 0, -h) = (0, -h sin b, -h cos b) (Eq. 42 with L = 0).
    const Eigen::Vector3d p_true(0.0, -h_m * std::sin(beta_rad), -h_m * std::cos(beta_rad));
    const double range_m = p_true.norm() + kSlantRangeSigmaM * gauss(rng);
    const Eigen::Vector3d u = p_true / p_true.norm();
    const auto p = positioning::position_array_m(range_m, u.x() + kDirectionCosineSigma * gauss(rng),
                                                 u.y() + kDirectionCosineSigma * gauss(rng));
    sum_y += p->y();
    sum_z += p->z();
  }
  const double y = sum_y / pings, z = sum_z / pings;
  const double depth_error_m[] = {0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0};
  const double printed_deg[] = {0.8103, 1.8115, 2.5613, 3.6207, 5.7177, 8.0693, 9.8625, 11.3649};
  std::printf("## 3. Table 4 redone: pitch 2.5 deg, depth 100 m, %d pings from straight above\n\n", pings);
  std::printf("| depth error (m) | Eq. 61 acos(-z/h_meas) (deg) | error | Eq. 60 asin(-y/h_meas) (deg) | error | "
              "Eq. 63 atan(y/z) (deg) | error | paper printed (deg) | acos(h/(h+dh)) (deg) |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  for (int k = 0; k < 8; ++k) {
    const double h_meas = h_m + depth_error_m[k];
    const double from_z = rad_to_deg(std::acos(std::clamp(-z / h_meas, -1.0, 1.0)));
    const double from_y = rad_to_deg(std::asin(std::clamp(-y / h_meas, -1.0, 1.0)));
    const double eq63 = rad_to_deg(std::atan(y / z));
    const double zero_truth = rad_to_deg(std::acos(h_m / h_meas));
    std::printf("| %.2f | %.4f | %+.4f | %.4f | %+.4f | %.4f | %+.4f | %.4f | %.4f |\n", depth_error_m[k], from_z,
                from_z - 2.5, from_y, from_y - 2.5, eq63, eq63 - 2.5, printed_deg[k], zero_truth);
  }
  std::printf("\n");
}

// ---- 5. Outliers ----
void outlier_study(const calibration::SyntheticScenarioConfig& clean, int runs) {
  auto dirty = clean;
  dirty.outlier_fraction = 0.3;
  const auto noise = matching_noise(clean);
  Stats clean_err[3], dirty_err[3], paper_dirty[3];
  Stats detected, false_rejections;
  for (int r = 0; r < runs; ++r) {
    const auto seed = 5000 + static_cast<std::uint64_t>(r);
    const auto set_clean = observe(calibration::SyntheticScenario(clean).generate(seed));
    const auto data_dirty = calibration::SyntheticScenario(dirty).generate(seed);
    const auto set_dirty = observe(data_dirty);
    const auto a = run_lsq(set_clean, noise);
    const auto b = run_lsq(set_dirty, noise);
    const auto p = run_paper(set_dirty);
    const auto ea = errors_deg(a.angles, clean.true_angles);
    const auto eb = errors_deg(b.angles, clean.true_angles);
    const auto ep = errors_deg(p.angles, clean.true_angles);
    for (int k = 0; k < 3; ++k) {
      clean_err[k].add(ea[k]);
      dirty_err[k].add(eb[k]);
      paper_dirty[k].add(ep[k]);
    }
    // Observations follow the ok fixes in order; map back to the outlier flags.
    std::vector<bool> outlier;
    for (std::size_t i = 0; i < data_dirty.fixes.size(); ++i) {
      if (data_dirty.fixes[i].status == positioning::FixStatus::ok) outlier.push_back(data_dirty.outlier[i]);
    }
    std::size_t n_out = 0, caught = 0, good = 0, dropped = 0;
    for (std::size_t i = 0; i < outlier.size(); ++i) {
      if (outlier[i]) {
        ++n_out;
        caught += b.inlier[i] ? 0U : 1U;
      } else {
        ++good;
        dropped += b.inlier[i] ? 0U : 1U;
      }
    }
    detected.add(static_cast<double>(caught) / static_cast<double>(n_out));
    false_rejections.add(static_cast<double>(dropped) / static_cast<double>(good));
  }
  std::printf("## 5. 30 %% outliers (half wrong phase cycle: one cosine off by lambda/d = 0.2; half multipath: "
              "range +0.5..10.5 m, cosines +-0.02), %d runs, same seeds clean and dirty\n\n",
              runs);
  std::printf("| axis | clean lsq rms (deg) | 30 %% outliers robust lsq rms (deg) | ratio | paper method on the "
              "dirty data, rms (deg) |\n|---|---|---|---|---|\n");
  for (int k = 0; k < 3; ++k) {
    std::printf("| %s | %.5f | %.5f | %.2f | %.4f |\n", axis_name(k), clean_err[k].rms(), dirty_err[k].rms(),
                dirty_err[k].rms() / clean_err[k].rms(), paper_dirty[k].rms());
  }
  std::printf("\nOutliers rejected: %.2f %% on average; good fixes rejected: %.3f %%.\n\n", 100.0 * detected.mean(),
              100.0 * false_rejections.mean());
}

// ---- 9. Variance components: the noise levels estimated, the sigma honest without tuning ----
struct NoiseStudyCase {
  const char* name;
  double rtk_horizontal_sigma_m;
  double rtk_vertical_sigma_m;
  bool estimate_noise;
  const char* direction_noise = "snr";  // fixed: --direction-sigma 2e-4, the simulated value
  double navigation_record_interval_s = 0.0;  // > 0: a receiver's records, shared by a ping's fixes
};

struct NoiseStudyOutcome {
  int within_2_sigma[3] = {0, 0, 0};
  Stats ratio[3];                              // error / sigma per axis
  Stats estimated[calibration::kNoiseGroups];  // estimated sigma / simulated sigma
  Stats redundancy[calibration::kNoiseGroups];
  Stats reported_sd[calibration::kNoiseGroups];               // the report's sd of the sigma, relative
  double expected_within_20[calibration::kNoiseGroups] = {};  // sum of P(|N(0, sd)| <= 0.2)
  int within_20[calibration::kNoiseGroups] = {};
  int runs_all_within_20 = 0;
  int failures = 0;
};

NoiseStudyOutcome noise_study_case(const calibration::SyntheticScenarioConfig& base, const NoiseStudyCase& c, int runs,
                                   std::uint64_t seed0) {
  auto scenario = base;
  scenario.rtk_horizontal_sigma_m = c.rtk_horizontal_sigma_m;
  scenario.rtk_vertical_sigma_m = c.rtk_vertical_sigma_m;
  scenario.rtk_ppm = 0.0;  // the simulated sigma is then exactly the one given
  scenario.navigation_record_interval_s = c.navigation_record_interval_s;
  const double simulated[calibration::kNoiseGroups] = {scenario.direction_cosine_sigma, scenario.slant_range_sigma_m,
                                                       scenario.rtk_horizontal_sigma_m, scenario.rtk_vertical_sigma_m};
  calibration::CalibrationOptionValues options;  // `usbl calibrate` without noise options
  options.estimate_noise = c.estimate_noise;
  options.direction_noise = c.direction_noise;
  const auto request = calibration::request_from_options(options);
  NoiseStudyOutcome out;
  for (int r = 0; r < runs; ++r) {
    const auto data = calibration::SyntheticScenario(scenario).generate(seed0 + static_cast<std::uint64_t>(r));
    const positioning::Navigation navigation(data.navigation);
    const auto run = calibration::run_calibration(data.config, navigation, data.fixes, request);
    if (run.status != calibration::CalibrationRunStatus::ok) {
      std::fprintf(stderr, "run %d: %s\n", r, run.message.c_str());
      ++out.failures;
      continue;
    }
    const auto e = errors_deg(run.lsq.angles, scenario.true_angles);
    const auto sd = as_deg(run.lsq.angle_sigmas);
    for (int a = 0; a < 3; ++a) {
      out.within_2_sigma[a] += std::abs(e[a]) <= 2.0 * sd[a] ? 1 : 0;
      out.ratio[a].add(e[a] / sd[a]);
    }
    bool all_within = !run.lsq.noise_groups.empty();
    for (const auto& g : run.lsq.noise_groups) {
      const auto k = static_cast<std::size_t>(g.group);
      out.estimated[k].add(g.estimated_sigma / simulated[k]);
      out.redundancy[k].add(g.redundancy);
      const double relative_sd = g.estimated_sigma_sd / g.estimated_sigma;
      out.reported_sd[k].add(relative_sd);
      out.expected_within_20[k] += relative_sd > 0.0 ? std::erf(0.2 / (relative_sd * std::sqrt(2.0))) : 1.0;
      out.within_20[k] += std::abs(g.estimated_sigma / simulated[k] - 1.0) <= 0.2 ? 1 : 0;
      all_within = all_within && std::abs(g.estimated_sigma / simulated[k] - 1.0) <= 0.2;
    }
    out.runs_all_within_20 += all_within ? 1 : 0;
  }
  return out;
}

void variance_component_study(int runs, const std::string& case_filter, std::uint64_t seed_offset) {
  const auto scenario = section_v_scenario(kDirectionCosineSigma);
  std::printf("## 9. Noise levels estimated (variance components), %d runs per case\n\n", runs);
  std::printf(
      "`usbl calibrate`'s calibration (run_calibration) with no noise options: priors cos from each fix's SNR "
      "(the generator's 25 dB gives 2.0e-3, ten times the simulated 2e-4), range 0.01 m, RTK 0.01 / 0.02 m. "
      "Simulated: cos 2e-4, range %.3f m, RTK as in the first column (no ppm term), per fix.\n\n",
      scenario.slant_range_sigma_m);
  std::printf(
      "| simulated RTK h / v (m) | noise estimated | within 2 sigma h / p / r | pooled | error/sigma rms h / p / r "
      "| estimated / simulated sigma: cos, range, RTK h, RTK v (mean, [min, max]) | runs with every group within "
      "20 %% | mean redundancy cos / range / RTK h / RTK v |\n|---|---|---|---|---|---|---|---|\n");
  // The last two: the direction prior right (--direction-noise fixed, 2e-4), only the RTK
  // defaults 2x the simulated 5 / 10 mm, as on the independent fixes of the issue.
  const NoiseStudyCase cases[] = {{"0.5x", 0.005, 0.010, true},
                                  {"1x", 0.010, 0.020, true},
                                  {"2x", 0.020, 0.040, true},
                                  {"0.5x", 0.005, 0.010, false},
                                  {"1x", 0.010, 0.020, false},
                                  {"2x", 0.020, 0.040, false},
                                  {"0.5x, cos fixed 2e-4", 0.005, 0.010, false, "fixed"},
                                  {"0.5x, cos fixed 2e-4", 0.005, 0.010, true, "fixed"},
                                  {"0.5x, 20 Hz records", 0.005, 0.010, true, "snr", 0.05},
                                  {"1x, 20 Hz records", 0.010, 0.020, true, "snr", 0.05},
                                  {"2x, 20 Hz records", 0.020, 0.040, true, "snr", 0.05}};
  struct Accuracy {
    const char* name;
    NoiseStudyOutcome outcome;
  };
  std::vector<Accuracy> accuracy;
  std::uint64_t seed = 20000;
  for (const auto& c : cases) {
    const std::uint64_t case_seed = seed + seed_offset;
    seed += 1000;  // each case its seeds, whichever cases run
    if (std::string(c.name).find(case_filter) == std::string::npos) continue;
    const auto out = noise_study_case(scenario, c, runs, case_seed);
    const int pooled = out.within_2_sigma[0] + out.within_2_sigma[1] + out.within_2_sigma[2];
    const int done = runs - out.failures;
    std::printf("| %.3f / %.3f (%s) | %s | %d / %d / %d of %d | %d / %d = %.1f %% | %.2f / %.2f / %.2f | ",
                c.rtk_horizontal_sigma_m, c.rtk_vertical_sigma_m, c.name,
                c.estimate_noise ? "yes" : "no (priors taken as the noise)", out.within_2_sigma[0],
                out.within_2_sigma[1], out.within_2_sigma[2], done, pooled, 3 * done, 100.0 * pooled / (3.0 * done),
                out.ratio[0].rms(), out.ratio[1].rms(), out.ratio[2].rms());
    if (c.estimate_noise) {
      for (std::size_t k = 0; k < calibration::kNoiseGroups; ++k) {
        const auto& v = out.estimated[k].values;
        std::printf("%s%.3f [%.3f, %.3f]", k == 0 ? "" : ", ", out.estimated[k].mean(),
                    *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
      }
      std::printf(" | %d / %d | %.0f / %.0f / %.0f / %.0f |\n", out.runs_all_within_20, done, out.redundancy[0].mean(),
                  out.redundancy[1].mean(), out.redundancy[2].mean(), out.redundancy[3].mean());
      accuracy.push_back({c.name, out});
    } else {
      std::printf("- | - | - |\n");
    }
    std::fflush(stdout);
  }
  // The estimate's scatter over the runs against the sd the report gives (2 H^-1, the
  // Cramer-Rao bound of the variance components at the estimate): when they agree, the runs
  // within 20 % are what the information in the fixes allows, which the expected count says.
  std::printf(
      "\nScatter of the estimate against its reported sd (the Cramer-Rao bound of the variance components), per "
      "group: sd over the runs of estimated / simulated sigma; mean reported relative sd; runs within 20 %% "
      "measured / expected from the reported sd.\n\n| case | direction | range | RTK h | RTK v "
      "|\n|---|---|---|---|---|\n");
  for (const auto& a : accuracy) {
    std::printf("| %s |", a.name);
    const int done = static_cast<int>(a.outcome.estimated[0].values.size());
    for (std::size_t k = 0; k < calibration::kNoiseGroups; ++k) {
      const auto& v = a.outcome.estimated[k];
      double ss = 0.0;
      for (const double x : v.values) ss += (x - v.mean()) * (x - v.mean());
      const double sd = v.values.size() > 1 ? std::sqrt(ss / static_cast<double>(v.values.size() - 1)) : 0.0;
      std::printf(" %.3f / %.3f; %d / %.1f of %d |", sd, a.outcome.reported_sd[k].mean(), a.outcome.within_20[k],
                  a.outcome.expected_within_20[k], done);
    }
    std::printf("\n");
  }
  std::printf("\n");
}

struct Options {
  int runs = 100;
  double direction_cosine_sigma = kDirectionCosineSigma;
  std::string sample_dir;
  bool only_variance_components = false;
  std::string case_filter;
  std::uint64_t seed_offset = 0;
};

// The options, or empty after a message for a wrong one.
std::optional<Options> parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--variance-components") {
      o.only_variance_components = true;
    } else if (arg == "--seed-offset" && i + 1 < argc) {
      o.seed_offset = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--cases" && i + 1 < argc) {
      o.case_filter = argv[++i];
    } else if (arg == "--runs" && i + 1 < argc) {
      o.runs = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--direction-sigma" && i + 1 < argc) {
      char* end = nullptr;
      o.direction_cosine_sigma = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(o.direction_cosine_sigma > 0.0) || !(o.direction_cosine_sigma < 0.1)) {
        std::fprintf(stderr, "calibration_validation: --direction-sigma must be a number in (0, 0.1), got '%s'\n",
                     argv[i]);
        return std::nullopt;
      }
    } else if (arg == "--write-sample" && i + 1 < argc) {
      o.sample_dir = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: calibration_validation [--runs N] [--direction-sigma S] [--write-sample DIR] "
                   "[--variance-components [--cases TEXT] [--seed-offset K]]\n");
      return std::nullopt;
    }
  }
  return o;
}

void print_scenario(const calibration::SyntheticScenarioConfig& scenario) {
  std::printf("# Calibration validation\n\nScenario: true angles 2/2/2 deg, lever arm (0.4, 1.2, -1.5) m, transponders "
              "at (0.02, 0.08, -10) and (0.02, 0.08, -11) m ENU, %zu pings at 1 s, meander %.0f..%.0f m from the "
              "transponders, vessel roll +-%.1f deg, pitch +-%.1f deg; sigma(cos) = %.1e, sigma(range) = %.3f m, RTK "
              "%.0f mm + 1 ppm D horizontal, %.0f mm + 1 ppm D vertical (D = %.0f m + distance from the origin).\n\n",
              scenario.pings, scenario.track_min_radius_m, scenario.track_max_radius_m, scenario.roll_motion_deg,
              scenario.pitch_motion_deg, scenario.direction_cosine_sigma, scenario.slant_range_sigma_m,
              1000.0 * scenario.rtk_horizontal_sigma_m, 1000.0 * scenario.rtk_vertical_sigma_m,
              scenario.rtk_base_distance_m);
}

// Run 1's system.yaml, nav.csv and fixes.csv, for `usbl calibrate` on the same data.
void write_sample(const calibration::SyntheticScenarioConfig& scenario, const std::string& sample_dir) {
  const auto data = calibration::SyntheticScenario(scenario).generate(1);
  std::filesystem::create_directories(sample_dir);
  usbl::io::write_system_config(std::filesystem::path(sample_dir) / "system.yaml", data.config);
  usbl::io::write_navigation_csv(std::filesystem::path(sample_dir) / "nav.csv", data.navigation);
  usbl::io::write_fixes_csv(std::filesystem::path(sample_dir) / "fixes.csv", data.fixes);
  std::printf("Wrote %s/{system.yaml,nav.csv,fixes.csv} (run 1).\n\n", sample_dir.c_str());
}

// Section 4: the transponder positions estimated with the angles.
void unknown_positions_study(const calibration::SyntheticScenarioConfig& scenario, int runs) {
  auto unsurveyed = scenario;
  unsurveyed.surveyed = false;
  const int unsurveyed_runs = std::max(50, runs / 2);
  std::printf("## 4. Transponder positions unknown (estimated with the angles), %d runs\n\n", unsurveyed_runs);
  const auto mc_unknown = monte_carlo(unsurveyed, unsurveyed_runs, 3000, true);
  print_monte_carlo(mc_unknown, unsurveyed_runs, false);
  const auto data = calibration::SyntheticScenario(unsurveyed).generate(3000);
  const auto set = observe(data);
  const auto lsq = run_lsq(set, matching_noise(unsurveyed), true);
  std::printf("Run 1: status %s; ", std::string(calibration::to_string(lsq.status)).c_str());
  for (std::size_t t = 0; t < set.transponder_ids.size(); ++t) {
    const auto& p = *lsq.transponder_positions_local_m[t];
    const auto& s = *lsq.transponder_position_sigmas_m[t];
    const Eigen::Vector3d e = p - unsurveyed.transponders_local_m[t];
    std::printf("%s at (%.4f, %.4f, %.4f) m, error (%+.4f, %+.4f, %+.4f) m, 1-sigma (%.4f, %.4f, %.4f) m; ",
                set.transponder_ids[t].c_str(), p.x(), p.y(), p.z(), e.x(), e.y(), e.z(), s.x(), s.y(), s.z());
  }
  std::printf("notes: %s\n\n", lsq.message.empty() ? "none" : lsq.message.c_str());
}

// Section 7: range scale and horizontal lever arm estimated too.
void range_scale_and_lever_arm_study(const calibration::SyntheticScenarioConfig& scenario, int runs) {
  const int n = std::max(50, runs / 2);
  auto extra = scenario;
  extra.range_scale = 1.002;  // a sound speed 0.2 % off in range
  const Eigen::Vector3d lever_offset_m(0.3, -0.2, 0.0);  // configured lever arm wrong by this
  calibration::LeastSquaresConfig config;
  config.noise = matching_noise(extra);
  config.estimate_range_scale = true;
  config.estimate_horizontal_lever_arm = true;
  config.variance_components.enabled = false;
  const calibration::LeastSquaresEstimator estimator(config);
  Stats err[6], sig[6];
  int within[6] = {0, 0, 0, 0, 0, 0};
  for (int r = 0; r < n; ++r) {
    auto set = observe(calibration::SyntheticScenario(extra).generate(9000 + static_cast<std::uint64_t>(r)));
    // The prediction moves with the configured lever arm: P^B = ... - l^B.
    for (auto& o : set.observations) o.p_vessel_m -= lever_offset_m;
    set.installation.lever_arm_vessel_m += lever_offset_m;
    const auto lsq = estimator.estimate(set);
    const auto e = errors_deg(lsq.angles, extra.true_angles);
    const auto sd = as_deg(lsq.angle_sigmas);
    const double values[6] = {e[0], e[1], e[2], lsq.range_scale - extra.range_scale,
                              lsq.lever_arm_vessel_m.x() - extra.lever_arm_vessel_m.x(),
                              lsq.lever_arm_vessel_m.y() - extra.lever_arm_vessel_m.y()};
    const double sigmas[6] = {sd[0], sd[1], sd[2], lsq.range_scale_sigma, lsq.lever_arm_sigma_m.x(),
                              lsq.lever_arm_sigma_m.y()};
    for (int k = 0; k < 6; ++k) {
      err[k].add(values[k]);
      sig[k].add(sigmas[k]);
      within[k] += std::abs(values[k]) <= 2.0 * sigmas[k] ? 1 : 0;
    }
  }
  std::printf("## 7. Range scale (true 1.002) and horizontal lever arm (configured 0.3 / -0.2 m off) estimated with "
              "the angles, %d runs\n\n| parameter | rms error | max abs error | mean 1-sigma | within 2 sigma |\n"
              "|---|---|---|---|---|\n",
              n);
  const char* names[6] = {"heading (deg)", "pitch (deg)", "roll (deg)", "range scale", "lever arm x (m)",
                          "lever arm y (m)"};
  for (int k = 0; k < 6; ++k) {
    std::printf("| %s | %.3g | %.3g | %.3g | %d / %d |\n", names[k], err[k].rms(), err[k].max_abs(), sig[k].mean(),
                within[k], n);
  }
  std::printf("\n");
}

// Section 8: the direction noise of the sample recording's front end (30 dB post-matched-filter SNR).
void front_end_noise_study(const calibration::SyntheticScenarioConfig& scenario, int runs) {
  const int n = std::max(50, runs / 2);
  auto noisy = scenario;
  // sigma_phi = 1/sqrt(2 * 1000) per element at 30 dB, pair 0.032 rad -> sigma(cos) = 1.0e-3;
  // `usbl process` on samples/sample gives 0.94e-3..0.98e-3 against the simulator's truth.
  noisy.direction_cosine_sigma = 1e-3;
  std::printf("## 8. Direction noise 1e-3 (the front end at 30 dB post-matched-filter SNR), %d runs\n\n", n);
  print_monte_carlo(monte_carlo(noisy, n, 11000, false), n, true);
}

// Section 6: sigma honesty when the assumed noise is wrong.
void wrong_noise_model_study(const calibration::SyntheticScenarioConfig& scenario, int runs) {
  const int n = std::max(50, runs / 2);
  std::printf("## 6. Sigma honesty with a wrong noise model (%d runs each; s0^2 rescales the covariance)\n\n", n);
  std::printf("| assumed noise model | heading within 2 sigma | pitch | roll | pooled | s0^2 of run 1 |\n|---|---|---|---|---|---|\n");
  struct Case {
    const char* name;
    calibration::NoiseModel noise;
  };
  calibration::NoiseModel cli_default;  // the command's defaults
  auto half = matching_noise(scenario);
  half.direction_cosine_sigma *= 0.5;
  auto twice = matching_noise(scenario);
  twice.direction_cosine_sigma *= 2.0;
  auto no_rtk = matching_noise(scenario);
  no_rtk.horizontal_position_sigma_m = 0.0;
  no_rtk.vertical_position_sigma_m = 0.0;
  for (const auto& c : {Case{"usbl calibrate defaults (cos 2e-4, range 0.01 m, RTK 0.01/0.02 m)", cli_default},
                        Case{"direction sigma half the truth", half}, Case{"direction sigma twice the truth", twice},
                        Case{"RTK error ignored", no_rtk}}) {
    const auto mc = monte_carlo(scenario, n, 7000, false, c.noise);
    const int pooled = mc.within_2_sigma[0] + mc.within_2_sigma[1] + mc.within_2_sigma[2];
    // s0^2 is not kept per run; recompute it for one run as an indication.
    const auto set = observe(calibration::SyntheticScenario(scenario).generate(7000));
    const auto lsq = run_lsq(set, c.noise);
    std::printf("| %s | %d / %d | %d / %d | %d / %d | %.1f %% | %.2f |\n", c.name, mc.within_2_sigma[0], n,
                mc.within_2_sigma[1], n, mc.within_2_sigma[2], n, 100.0 * pooled / (3.0 * n),
                lsq.posterior_variance_factor);
  }
  std::printf("\n");
}

void print_total_time(std::chrono::steady_clock::time_point t_start) {
  std::printf("Total time %.1f s.\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
}

}  // namespace

int main(int argc, char** argv) {
  const auto options = parse_options(argc, argv);
  if (!options) return 2;
  const int runs = options->runs;
  const auto t_start = std::chrono::steady_clock::now();
  if (options->only_variance_components) {
    variance_component_study(runs, options->case_filter, options->seed_offset);
    print_total_time(t_start);
    return 0;
  }
  const auto scenario = section_v_scenario(options->direction_cosine_sigma);
  print_scenario(scenario);
  if (!options->sample_dir.empty()) write_sample(scenario, options->sample_dir);
  single_run(scenario);

  std::printf("## 2. Monte Carlo, %d runs of the Section V scenario (surveyed transponders)\n\n", runs);
  print_monte_carlo(monte_carlo(scenario, runs, 1000, false), runs, true);
  table_4_study();
  unknown_positions_study(scenario, runs);
  outlier_study(scenario, std::max(20, runs / 5));
  range_scale_and_lever_arm_study(scenario, runs);
  front_end_noise_study(scenario, runs);
  wrong_noise_model_study(scenario, runs);
  variance_component_study(runs, "", 0);
  print_total_time(t_start);
  return 0;
}
