// `usbl influence`: positioning error caused by each installation angle alone (paper III.B).
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/core/atomic_file.hpp>
#include <usbl/io/gnuplot_figure.hpp>
#include <usbl/io/influence_figures.hpp>
#include <usbl/positioning/influence.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

namespace usbl::app {
namespace {

using positioning::InstallationAxis;

struct InfluenceOptions {
  double horizontal_distance_m = 1000.0;
  double depth_m = 100.0;
  std::vector<double> angles_deg{0.1, 0.14, 0.15, 0.2, 0.5, 1.0, 1.4, 2.0, 5.0};
  std::string axis = "all";
  std::string format = "table";
  std::string plot_dir;
  std::string out_path;
};

std::vector<InstallationAxis> parse_axes(const std::string& axis) {
  if (axis == "heading") return {InstallationAxis::heading};
  if (axis == "pitch") return {InstallationAxis::pitch};
  if (axis == "roll") return {InstallationAxis::roll};
  return {InstallationAxis::heading, InstallationAxis::pitch, InstallationAxis::roll};
}

int run_influence(const InfluenceOptions& o) {
  const auto axes = parse_axes(o.axis);
  const auto rows = positioning::influence_table(axes, o.angles_deg, o.horizontal_distance_m, o.depth_m);
  const std::string text = o.format == "csv"
                               ? positioning::influence_csv_text(rows)
                               : positioning::influence_table_text(rows, o.horizontal_distance_m, o.depth_m);
  if (o.out_path.empty()) {
    std::cout << text;
  } else {
    core::AtomicOutputFile file(o.out_path);
    file.stream() << text;
    file.commit();
    if (console().verbose) std::cerr << "usbl influence: wrote " << o.out_path << "\n";
  }
  if (o.plot_dir.empty()) return 0;
  return render_figures("influence", o.plot_dir, io::influence_figures(axes, o.angles_deg, o.depth_m),
                        console().verbose);
}

}  // namespace

void register_influence(CLI::App& app, Action& action) {
  auto options = std::make_shared<InfluenceOptions>();
  auto* sub = app.add_subcommand("influence", "Positioning error caused by a heading, pitch or roll installation "
                                              "error alone (paper Eq. 41-53, Tables 1-3, Fig. 13-18)");
  sub->add_option("--horizontal-distance", options->horizontal_distance_m, "horizontal distance L in metres")
      ->check(number_at_least_zero(false))
      ->capture_default_str();
  sub->add_option("--depth", options->depth_m, "transponder depth h below the array in metres")
      ->check(number_at_least_zero(true))
      ->capture_default_str();
  sub->add_option("--angles", options->angles_deg, "installation error angles in degrees, comma separated")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--axis", options->axis, "heading, pitch, roll or all")
      ->check(CLI::IsMember({"heading", "pitch", "roll", "all"}))
      ->capture_default_str();
  sub->add_option("--format", options->format, "table or csv")
      ->check(CLI::IsMember({"table", "csv"}))
      ->capture_default_str();
  sub->add_option("--out", options->out_path, "write the table to this file instead of standard output");
  sub->add_option("--plot", options->plot_dir, "draw the paper's Fig. 13-18 as PNG files into this folder");
  add_console_flags(sub, false, false);
  sub->callback([options, &action] { action = [options] { return run_influence(*options); }; });
}

}  // namespace usbl::app
