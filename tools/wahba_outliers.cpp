// Wahba's closed form with wrong-cycle and multipath outliers: the Section V scenario (3500
// pings, 2 deg each axis) with 15 % of the fixes replaced, solved by the closed form without
// rejection, with its own loop on the direction residual, on the least squares' inliers (what
// `usbl calibrate` reports as wahba), and by the robust least squares. Prints a Markdown
// table of the angle errors over the runs and how many outliers and good fixes each left out.
// Not run by ctest.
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
#include <map>
#include <string>
#include <utility>
#include <vector>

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

// The generator's outlier flag of each observation (its flags are per fix, and fixes without
// a position are not observations).
std::vector<bool> outlier_of_observations(const usbl::calibration::SyntheticData& data,
                                          const usbl::calibration::ObservationSet& set) {
  std::map<std::pair<int, std::string>, bool> by_fix;
  for (std::size_t i = 0; i < data.fixes.size() && i < data.outlier.size(); ++i) {
    by_fix[{data.fixes[i].ping, data.fixes[i].transponder}] = data.outlier[i];
  }
  std::vector<bool> out;
  for (const auto& o : set.observations) out.push_back(by_fix.at({o.ping, set.transponder_ids[o.transponder_index]}));
  return out;
}

// Fixes left out, split by whether the generator replaced them.
struct Dropped {
  std::size_t outliers = 0, outliers_out = 0, good = 0, good_out = 0;
  void add(const std::vector<bool>& inlier, const std::vector<bool>& outlier) {
    for (std::size_t i = 0; i < inlier.size() && i < outlier.size(); ++i) {
      (outlier[i] ? outliers : good) += 1;
      (outlier[i] ? outliers_out : good_out) += inlier[i] ? 0U : 1U;
    }
  }
};

double percent(std::size_t part, std::size_t all) {
  return all > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(all) : 0.0;
}

void row(const char* name, const Errors& e, int runs, const Dropped* d) {
  std::printf("| %s |", name);
  for (int k = 0; k < 3; ++k) {
    std::printf(" %.5f / %.5f |", std::sqrt(e.sum_sq[static_cast<std::size_t>(k)] / runs),
                e.max_abs[static_cast<std::size_t>(k)]);
  }
  if (d != nullptr) {
    std::printf(" %.1f %% | %.2f %% |\n", percent(d->outliers_out, d->outliers), percent(d->good_out, d->good));
  } else {
    std::printf(" 0 | 0 |\n");
  }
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
  const usbl::calibration::WahbaConfig wahba_config;
  const usbl::calibration::WahbaEstimator own_loop_wahba(wahba_config);
  usbl::calibration::LeastSquaresConfig lsq_config;
  lsq_config.noise.horizontal_position_sigma_m = 0.011;
  lsq_config.noise.vertical_position_sigma_m = 0.021;
  const usbl::calibration::LeastSquaresEstimator lsq(lsq_config);
  Errors e_plain, e_own, e_inliers, e_lsq;
  Dropped d_own, d_inliers, d_lsq;
  std::size_t near_plane = 0, observations = 0;
  for (int r = 0; r < runs; ++r) {
    const auto data = usbl::calibration::SyntheticScenario(scenario).generate(900 + static_cast<std::uint64_t>(r));
    const auto built =
        usbl::calibration::build_observations(data.config, usbl::positioning::Navigation(data.navigation), data.fixes);
    const auto& set = built.set;
    e_plain.add(plain_wahba.estimate(set).angles, scenario.true_angles);
    const auto own = own_loop_wahba.estimate(set);
    e_own.add(own.angles, scenario.true_angles);
    const auto replaced = outlier_of_observations(data, set);
    d_own.add(own.inlier, replaced);
    const auto lsq_result = lsq.estimate(set);
    e_lsq.add(lsq_result.angles, scenario.true_angles);
    near_plane += lsq_result.fixes_near_horizon;
    observations += set.observations.size();
    const auto on_inliers =
        usbl::calibration::wahba_on_least_squares_inliers(set, wahba_config, lsq_config, &lsq_result);
    e_inliers.add(on_inliers.angles, scenario.true_angles);
    d_inliers.add(on_inliers.inlier, replaced);
    d_lsq.add(lsq_result.inlier, replaced);
  }
  std::printf(
      "%d runs of the Section V scenario, %.0f %% of the fixes replaced (half wrong phase cycle, half multipath); "
      "the least squares' near-plane band left out %.2f %% of the fixes (counted as left out below)\n\n",
      runs, 100.0 * fraction, percent(near_plane, observations));
  std::printf(
      "| estimator | heading rms / max (deg) | pitch rms / max (deg) | roll rms / max (deg) | outliers left out | good "
      "fixes left out |\n|---|---|---|---|---|---|\n");
  row("Wahba, no rejection", e_plain, runs, nullptr);
  row("Wahba, own loop on the direction residual", e_own, runs, &d_own);
  row("Wahba on the least squares' inliers (`usbl calibrate`)", e_inliers, runs, &d_inliers);
  row("least squares (robust)", e_lsq, runs, &d_lsq);
  return 0;
}
