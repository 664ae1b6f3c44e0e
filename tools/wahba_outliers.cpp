// Wahba's closed form with wrong-cycle and multipath outliers: the Section V scenario (3500
// pings, 2 deg each axis) with 15 % of the fixes replaced, solved by the closed form without
// rejection, with its robust loop (the default), and by the robust least squares. Prints a
// Markdown table of the angle errors over the runs. Not run by ctest.
//   wahba_outliers [--runs N] [--outliers F]      (defaults 20 runs, F = 0.15)
#include <usbl/calibration/least_squares.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/synthetic.hpp>
#include <usbl/calibration/wahba.hpp>
#include <usbl/core/units.hpp>
#include <usbl/positioning/navigation.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

using usbl::core::rad_to_deg;
using usbl::positioning::InstallationAngles;

struct Errors {
  std::array<double, 3> sum_sq{};
  std::array<double, 3> max_abs{};
  void add(const InstallationAngles& estimate, const InstallationAngles& truth) {
    const std::array<double, 3> e{estimate.heading_rad - truth.heading_rad, estimate.pitch_rad - truth.pitch_rad,
                                  estimate.roll_rad - truth.roll_rad};
    for (int k = 0; k < 3; ++k) {
      const double d = rad_to_deg(e[static_cast<std::size_t>(k)]);
      sum_sq[static_cast<std::size_t>(k)] += d * d;
      max_abs[static_cast<std::size_t>(k)] = std::max(max_abs[static_cast<std::size_t>(k)], std::abs(d));
    }
  }
};

void row(const char* name, const Errors& e, int runs) {
  std::printf("| %s |", name);
  for (int k = 0; k < 3; ++k) {
    std::printf(" %.5f / %.5f |", std::sqrt(e.sum_sq[static_cast<std::size_t>(k)] / runs),
                e.max_abs[static_cast<std::size_t>(k)]);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 20;
  double fraction = 0.15;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--outliers" && i + 1 < argc) {
      fraction = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: wahba_outliers [--runs N] [--outliers F]\n");
      return 2;
    }
  }
  usbl::calibration::SyntheticScenarioConfig scenario;  // Section V
  scenario.outlier_fraction = fraction;
  usbl::calibration::WahbaConfig plain;
  plain.rejection_threshold = 0.0;
  const usbl::calibration::WahbaEstimator plain_wahba(plain);
  const usbl::calibration::WahbaEstimator robust_wahba(usbl::calibration::WahbaConfig{});
  usbl::calibration::LeastSquaresConfig lsq_config;
  lsq_config.noise.horizontal_position_sigma_m = 0.011;
  lsq_config.noise.vertical_position_sigma_m = 0.021;
  const usbl::calibration::LeastSquaresEstimator lsq(lsq_config);
  Errors e_plain, e_robust, e_lsq;
  double rejected = 0.0;
  for (int r = 0; r < runs; ++r) {
    const auto data = usbl::calibration::SyntheticScenario(scenario).generate(900 + static_cast<std::uint64_t>(r));
    const auto built =
        usbl::calibration::build_observations(data.config, usbl::positioning::Navigation(data.navigation), data.fixes);
    const auto& set = built.set;
    e_plain.add(plain_wahba.estimate(set).angles, scenario.true_angles);
    const auto robust = robust_wahba.estimate(set);
    e_robust.add(robust.angles, scenario.true_angles);
    rejected += static_cast<double>(robust.fixes_rejected) / static_cast<double>(set.observations.size());
    e_lsq.add(lsq.estimate(set).angles, scenario.true_angles);
  }
  std::printf(
      "%d runs of the Section V scenario, %.0f %% of the fixes replaced (half wrong phase cycle, half "
      "multipath); robust Wahba left out %.1f %% of the fixes on average\n\n",
      runs, 100.0 * fraction, 100.0 * rejected / runs);
  std::printf(
      "| estimator | heading rms / max (deg) | pitch rms / max (deg) | roll rms / max (deg) |\n|---|---|---|---|\n");
  row("Wahba, no rejection", e_plain, runs);
  row("Wahba, robust loop (default)", e_robust, runs);
  row("least squares (robust)", e_lsq, runs);
  return 0;
}
