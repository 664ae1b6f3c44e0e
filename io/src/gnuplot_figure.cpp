#include <usbl/io/gnuplot_figure.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace usbl::io {
namespace {

// Colour-blind-safe, all dark enough on white (no yellow); black is kept for markers.
constexpr std::array<const char*, 7> kPalette{"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                              "#56b4e9", "#e69f00", "#7f7f7f"};
// Width / height of the plot area (key below): one panel on 900 x 640, or each of two on 1400 x 640.
constexpr double kPlotAspect = 1.55, kPanelAspect = 1.15;
constexpr std::size_t kTitleLine = 95;  // longer titles are broken at a space

std::string quoted(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += (c == '\'') ? std::string("''") : std::string(1, c);
  return out + "'";
}
std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// A double-quoted gnuplot string, broken into lines of at most kTitleLine characters.
std::string title_text(const std::string& text) {
  std::string out = "\"";
  std::size_t line = 0;
  std::istringstream words(text);
  std::string word;
  while (words >> word) {
    if (line > 0 && line + 1 + word.size() > kTitleLine) {
      out += "\\n";
      line = 0;
    } else if (line > 0) {
      out += ' ';
      ++line;
    }
    for (const char c : word) out += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    line += word.size();
  }
  return out + "\"";
}

std::string style_text(const PlotSpec& spec, const PlotSeries& s, int colour) {
  const std::string lc = std::string(" lc rgb '") + kPalette[static_cast<std::size_t>(colour) % kPalette.size()] + "'";
  switch (s.style) {
    case SeriesStyle::line:
      return "lines lw 2" + lc;
    case SeriesStyle::dashed_points:
      return "linespoints dt 2 lw 1.5 pt 7 ps 0.8" + lc;
    case SeriesStyle::points:
      return "points pt 7 ps 0.4" + lc;
    case SeriesStyle::marker:
      return "points pt 3 ps 3.5 lw 3 lc rgb '#000000'";
    case SeriesStyle::automatic:
      break;
  }
  return (spec.points ? "points pt 7 ps 0.4" : "linespoints pt 7 ps 0.6") + lc;
}

/// Equal scales that fill the plot area: the shorter span is widened about its centre.
void equal_ranges(std::ostream& gp, const PlotSpec& spec, bool zoom, double aspect) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : spec.series) {
    if (zoom && !s.in_zoom) continue;
    for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      x0 = std::min(x0, s.x[k]), x1 = std::max(x1, s.x[k]);
      y0 = std::min(y0, s.y[k]), y1 = std::max(y1, s.y[k]);
    }
  }
  if (!(x1 >= x0) || !(y1 >= y0)) return;
  double w = std::max(x1 - x0, 1e-9) * 1.08, h = std::max(y1 - y0, 1e-9) * 1.08;
  if (w / h < aspect)
    w = h * aspect;
  else
    h = w / aspect;
  const double xc = 0.5 * (x0 + x1), yc = 0.5 * (y0 + y1);
  gp << "set xrange [" << xc - w / 2 << ":" << xc + w / 2 << "]\nset yrange [" << yc - h / 2 << ":" << yc + h / 2
     << "]\nset size ratio -1\n";
}

void plot_command(std::ostream& gp, const PlotSpec& spec, const std::string& data_file, bool zoom) {
  gp << "plot ";
  int next_colour = 0;
  bool first = true;
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const auto& s = spec.series[k];
    const int colour = s.colour >= 0 ? s.colour : next_colour;
    if (s.style != SeriesStyle::marker && s.colour < 0) ++next_colour;
    if (zoom && !s.in_zoom) continue;
    gp << (first ? "" : ", \\\n     ") << quoted(data_file) << " index " << k << " using 1:2 with "
       << style_text(spec, s, colour) << " title " << quoted(s.title);
    first = false;
  }
  gp << "\n";
}

void write_script(std::ostream& gp, const PlotSpec& spec, const std::string& png_file, const std::string& data_file) {
  const bool zoom = !spec.zoom_title.empty();
  gp << "set terminal pngcairo size " << (zoom ? 1400 : 900) << ",640 enhanced font 'sans,11'\n";
  gp << "set output " << quoted(png_file) << "\n";
  gp << "set xlabel " << quoted(spec.x_label) << "\nset ylabel " << quoted(spec.y_label) << "\n";
  // Equal-scale scatter plots keep the whole width for the data: the key goes below.
  gp << "set grid\n" << (spec.equal_axes ? "set key below horizontal\n" : "set key outside right top\n");
  // A few integer x values (iterations) get one tick each, never 1.5 and 2.5.
  bool integer_x = true;
  double x_min = 0.0, x_max = 0.0;
  for (const auto& s : spec.series) {
    for (const double x : s.x) {
      integer_x = integer_x && x == std::round(x);
      x_min = std::min(x_min, x), x_max = std::max(x_max, x);
    }
  }
  if (integer_x && x_max - x_min <= 20.0) gp << "set xtics 1\nset format x '%.0f'\n";
  if (spec.log_y) gp << "set logscale y\nset format y '10^{%L}'\n";  // one format for every decade
  if (zoom) gp << "set multiplot layout 1,2\n";
  gp << "set title " << title_text(spec.title) << "\n";
  if (spec.equal_axes) equal_ranges(gp, spec, false, zoom ? kPanelAspect : kPlotAspect);
  plot_command(gp, spec, data_file, false);
  if (!zoom) return;
  gp << "set title " << title_text(spec.zoom_title) << "\n";
  if (spec.equal_axes) equal_ranges(gp, spec, true, kPanelAspect);
  plot_command(gp, spec, data_file, true);
  gp << "unset multiplot\n";
}

}  // namespace

std::optional<std::string> render_png(const PlotSpec& spec, const std::filesystem::path& png_path) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    return "gnuplot is not installed (apt-get install gnuplot-nox)";
  }
  auto data_path = png_path;
  data_path.replace_extension(".dat");
  auto script_path = png_path;
  script_path.replace_extension(".gp");
  {
    std::ofstream data(data_path);
    data.precision(10);
    for (const auto& s : spec.series) {
      data << "# " << s.title << "\n";
      for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) data << s.x[k] << ' ' << s.y[k] << '\n';
      data << "\n\n";  // gnuplot index separator
    }
    if (!data) return "cannot write " + data_path.string();
  }
  {
    std::ofstream gp(script_path);
    write_script(gp, spec, png_path.filename().string(), data_path.filename().string());
    if (!gp) return "cannot write " + script_path.string();
  }
  auto log_path = png_path;
  log_path.replace_extension(".log");
  const std::string command =
      "cd " + shell_quoted(png_path.parent_path().empty() ? "." : png_path.parent_path().string()) + " && gnuplot " +
      shell_quoted(script_path.filename().string()) + " >" + shell_quoted(log_path.filename().string()) + " 2>&1";
  if (std::system(command.c_str()) != 0)
    return "gnuplot failed on " + script_path.string() + " (see " + log_path.string() + ")";
  std::error_code ignored;
  std::filesystem::remove(log_path, ignored);  // gnuplot's messages matter only on failure
  return std::nullopt;
}

}  // namespace usbl::io
