#pragma once
/// \file
/// \brief PNG plots rendered by gnuplot (Debian package gnuplot-nox). The data and the
/// gnuplot script are written beside the PNG, so every figure can be re-rendered by hand.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace usbl::io {

/// \brief How one series is drawn.
enum class SeriesStyle {
  automatic,      ///< the plot's default: lines with points, or points when PlotSpec::points
  line,           ///< a solid line (an analytic curve)
  dashed_points,  ///< points joined by a dashed line (a Monte Carlo estimate of a solid curve)
  points,         ///< dots (a cloud of fixes)
  marker,         ///< one large black symbol drawn over everything (a true position)
};

/// \brief One curve or point cloud.
struct PlotSeries {
  PlotSeries() = default;
  PlotSeries(std::string title_text, std::vector<double> x_values, std::vector<double> y_values,
             SeriesStyle series_style = SeriesStyle::automatic, int colour_index = -1)
      : title(std::move(title_text)),
        x(std::move(x_values)),
        y(std::move(y_values)),
        style(series_style),
        colour(colour_index) {}
  std::string title;
  std::vector<double> x;
  std::vector<double> y;
  SeriesStyle style = SeriesStyle::automatic;
  int colour = -1;      ///< index into the palette; < 0: the series' position among the coloured ones
  bool in_zoom = true;  ///< drawn in the zoom panel of PlotSpec::zoom_title
};

/// \brief A 2-D plot.
struct PlotSpec {
  PlotSpec() = default;
  PlotSpec(std::string title_text, std::string x_text, std::string y_text, std::vector<PlotSeries> all_series = {},
           bool as_points = false, bool equal_scales = false, bool logarithmic_y = false)
      : title(std::move(title_text)),
        x_label(std::move(x_text)),
        y_label(std::move(y_text)),
        series(std::move(all_series)),
        points(as_points),
        equal_axes(equal_scales),
        log_y(logarithmic_y) {}
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  bool points = false;      ///< dots instead of lines
  bool equal_axes = false;  ///< same scale on x and y (position scatter plots); the data fill the canvas
  bool log_y = false;
  /// \brief Non-empty: a second panel beside the first, on its own scale, with only the series
  /// marked `in_zoom` (a small cloud that the first panel's scale makes a blob).
  std::string zoom_title;
};

/// \brief Render `spec` to `png_path` (and .dat/.gp beside it). Returns an error text when
/// gnuplot is missing or fails; the caller reports which plot is missing.
[[nodiscard]] std::optional<std::string> render_png(const PlotSpec& spec, const std::filesystem::path& png_path);

}  // namespace usbl::io
