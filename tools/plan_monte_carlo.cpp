// Monte Carlo check of `usbl plan`: for every pattern of a plan file, the predicted sigma of
// each installation angle against the scatter of the least-squares estimates over noisy
// fix-level realisations of the same noise model (direction cosines, slant range, one RTK
// error per ping shared by its transponders).
//
// Usage: plan_monte_carlo system.yaml plan.yaml [runs=100] [seed=1]
// (run it nice'd: nice -n 10 build/calibration/plan_monte_carlo ...; figures in docs/calibration.md)
#include <usbl/calibration/planner.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/plan_file.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <random>
#include <string>

using namespace usbl;

namespace {

struct Scatter {
  double sum[3] = {0, 0, 0};
  double sum_sq[3] = {0, 0, 0};
  int within_2_sigma[3] = {0, 0, 0};
  int runs = 0;
  int failed = 0;
};

void run_pattern(const io::SystemConfig& config, const io::PlanFile& plan, const io::PlanPattern& pattern, int runs,
                 std::uint64_t seed) {
  const calibration::SurveyPlanner planner(config, plan);
  const auto predicted = planner.predict(pattern);
  const double sigma[3] = {predicted.angle_sigmas.heading_rad, predicted.angle_sigmas.pitch_rad,
                           predicted.angle_sigmas.roll_rad};
  const auto track = calibration::pattern_track(pattern, plan);
  const calibration::LeastSquaresEstimator estimator(calibration::planner_estimator_config(plan));
  const auto& truth = config.installation.angles;
  Scatter s;
  for (int r = 0; r < runs; ++r) {
    std::mt19937_64 rng(seed + 7919ULL * static_cast<std::uint64_t>(r));
    const auto set = calibration::pattern_observations(config, plan, pattern, track, &rng);
    const auto result = estimator.estimate(set);
    if (result.status != calibration::CalibrationStatus::ok) {
      ++s.failed;
      continue;
    }
    const double error[3] = {result.angles.heading_rad - truth.heading_rad, result.angles.pitch_rad - truth.pitch_rad,
                             result.angles.roll_rad - truth.roll_rad};
    const double reported[3] = {result.angle_sigmas.heading_rad, result.angle_sigmas.pitch_rad,
                                result.angle_sigmas.roll_rad};
    for (int a = 0; a < 3; ++a) {
      s.sum[a] += error[a];
      s.sum_sq[a] += error[a] * error[a];
      s.within_2_sigma[a] += std::abs(error[a]) <= 2.0 * reported[a] ? 1 : 0;
    }
    ++s.runs;
  }
  static const char* names[3] = {"heading", "pitch", "roll"};
  for (int a = 0; a < 3; ++a) {
    const double n = s.runs;
    const double mean = s.sum[a] / n;
    const double scatter = std::sqrt(std::max(0.0, (s.sum_sq[a] - n * mean * mean) / (n - 1.0)));
    std::printf("| %-8s | %-7s | %10.6f | %10.6f | %6.3f | %10.6f | %4.0f %% | %d/%d |\n", pattern.name.c_str(),
                names[a], core::rad_to_deg(sigma[a]), core::rad_to_deg(scatter),
                sigma[a] > 0.0 ? scatter / sigma[a] : 0.0, core::rad_to_deg(mean), 100.0 * s.within_2_sigma[a] / n,
                s.runs, runs);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: plan_monte_carlo system.yaml plan.yaml [runs=100] [seed=1]\n");
    return 2;
  }
  try {
    const auto config = io::load_system_config(argv[1]);
    const auto plan = io::read_plan_file(argv[2]);
    const int runs = argc > 3 ? std::atoi(argv[3]) : 100;
    const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
    if (runs < 2) throw std::invalid_argument("runs must be >= 2");
    std::printf(
        "| pattern  | angle   | predicted sigma (deg) | MC scatter (deg) | scatter / predicted | MC mean error (deg) "
        "| within 2 reported sigma | runs ok |\n|---|---|---|---|---|---|---|---|\n");
    // Each pattern its own noise streams: the patterns' scatters are independent checks.
    for (std::size_t i = 0; i < plan.patterns.size(); ++i) {
      run_pattern(config, plan, plan.patterns[i], runs, seed + 1000003ULL * i);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_monte_carlo: %s\n", e.what());
    return 1;
  }
  return 0;
}
