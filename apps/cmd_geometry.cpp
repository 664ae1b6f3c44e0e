// `usbl geometry`: array geometry and reply band tuning (docs/geometry.md).
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/core/atomic_file.hpp>
#include <usbl/design/study.hpp>
#include <usbl/design/study_report.hpp>
#include <usbl/io/gnuplot_figure.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

namespace usbl::app {
namespace {

struct GeometryOptions {
  std::string design_path;
  std::string out_dir;
  std::string format = "table";
  int trials = -1;
  bool no_monte_carlo = false;
  std::vector<double> cross_spacings_m;
  std::vector<double> mc_snr_db;
  double design_snr_db = std::nan("");
  double max_wrong_cycle = std::nan("");
  long long seed = -1;
};

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  core::AtomicOutputFile file(path);
  file.stream() << text;
  file.commit();
  if (console().verbose) std::cerr << "usbl geometry: wrote " << path.string() << "\n";
}

int run_geometry(const GeometryOptions& o) {
  design::DesignSpec spec = design::load_design(o.design_path);
  print_warnings("geometry", spec.warnings);
  // Command-line overrides.
  if (!o.cross_spacings_m.empty()) {
    spec.arrays.clear();
    for (const double d : o.cross_spacings_m) {
      std::ostringstream name;
      name << "cross_" << d << "m";
      spec.arrays.push_back({name.str(), array::ArrayGeometry::cross(d).elements_array_m()});
    }
  }
  if (o.trials > 0) spec.monte_carlo.trials = o.trials;
  if (o.no_monte_carlo) spec.monte_carlo.enabled = false;
  if (!o.mc_snr_db.empty()) spec.monte_carlo.snr_db = o.mc_snr_db;
  if (std::isfinite(o.design_snr_db)) spec.recommendation.design_snr_db = o.design_snr_db;
  if (std::isfinite(o.max_wrong_cycle)) spec.recommendation.max_wrong_cycle_probability = o.max_wrong_cycle;
  if (o.seed >= 0) spec.monte_carlo.seed = static_cast<std::uint64_t>(o.seed);
  try {
    design::validate(spec);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(o.design_path + " (with the command-line overrides): " + e.what());
  }

  const design::DesignStudy study(spec);
  const auto result = study.run([](std::size_t done, std::size_t total) {
    if (console().show_progress()) std::cerr << "usbl geometry: candidate " << done << "/" << total << " done\n";
  });
  const std::filesystem::path dir(o.out_dir);
  std::filesystem::create_directories(dir);
  write_text_file(dir / "summary.txt", design::summary_table(spec, result));
  write_text_file(dir / "summary.csv", design::summary_csv(spec, result));
  write_text_file(dir / "analytic.csv", design::analytic_csv(spec, result));
  if (spec.monte_carlo.enabled) write_text_file(dir / "monte_carlo.csv", design::monte_carlo_csv(spec, result));
  std::cout << (o.format == "csv" ? design::summary_csv(spec, result) : design::summary_table(spec, result));
  auto figures = design::study_figures(spec, result);
  for (const auto& figure : figures) {
    if (figure.not_drawn_reason && !console().quiet) {
      std::cerr << "usbl geometry: " << (dir / figure.file).string() << " not drawn: " << *figure.not_drawn_reason
                << "\n";
    }
  }
  std::erase_if(figures, [](const design::StudyFigure& figure) { return figure.not_drawn_reason.has_value(); });
  return render_figures("geometry", dir, figures, console().verbose);
}

}  // namespace

void register_geometry(CLI::App& app, Action& action) {
  auto options = std::make_shared<GeometryOptions>();
  auto* sub = app.add_subcommand("geometry",
                                 "Array geometry and reply band tuning: error budget (Eq. 31), "
                                 "Cramer-Rao bound, wrong-cycle probability and Monte Carlo through "
                                 "the real chain for candidate arrays and bands (docs/geometry.md)");
  sub->add_option("--design", options->design_path, "design study YAML (docs/geometry.md)")->required();
  sub->add_option("--out", options->out_dir, "folder for summary.txt/csv, analytic.csv, monte_carlo.csv and PNG plots")
      ->required();
  sub->add_option("--format", options->format, "what goes to standard output: table or csv")
      ->check(CLI::IsMember({"table", "csv"}))
      ->capture_default_str();
  sub->add_option("--trials", options->trials, "Monte Carlo pings per candidate and SNR (overrides monte_carlo.trials)")
      ->check(CLI::Range(1, 1000000));
  sub->add_flag("--no-monte-carlo", options->no_monte_carlo, "analytic figures only");
  sub->add_option("--cross-spacings", options->cross_spacings_m,
                  "replace the design's arrays by 4-element crosses of these spacings (m), comma separated")
      ->delimiter(',')
      ->check(number_at_least_zero(false));
  sub->add_option("--mc-snr", options->mc_snr_db, "Monte Carlo SNR points in dB, comma separated")->delimiter(',');
  sub->add_option("--design-snr", options->design_snr_db, "SNR (dB) at which the recommendation is made");
  sub->add_option("--max-wrong-cycle", options->max_wrong_cycle,
                  "largest acceptable wrong-cycle probability at the design SNR")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--seed", options->seed, "Monte Carlo seed")->check(CLI::NonNegativeNumber);
  add_console_flags(sub, true, false);
  sub->callback([options, &action] { action = [options] { return run_geometry(*options); }; });
}

}  // namespace usbl::app
