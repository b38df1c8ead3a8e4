// A chart that reads like a paper figure: axes with "nice number" ticks and
// units, lines (optionally with error bars) and scatter marks, filled areas,
// a shaded value grid with its colour bar, labelled marks whose labels never
// collide, and a legend above the plot area (so it never covers data or tick
// labels). Self-contained SVG text, no scripts or external assets: it embeds
// in an offline HTML page.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/plot/svg_text.h"

namespace balance::plot {

enum class Mark { kLine, kPoints };

struct Series {
  std::string label;  ///< legend text; "" = not in the legend
  std::vector<double> x, y;
  Mark mark = Mark::kLine;
  std::string color;  ///< CSS colour; "" = the next palette colour
  bool dashed = false;
  /// Symmetric error bars +-y_error[i] around y[i] (empty = none).
  std::vector<double> y_error;
  double width = 1.3;  ///< line width, px
};

/// A closed polygon filled under the data (e.g. a stable region).
struct Area {
  std::string label;  ///< legend text; "" = not in the legend
  std::vector<double> x, y;
  std::string fill = "#dbe9f6";
  double opacity = 1.0;
};

/// Values on a rectangular grid shown as shaded cells with a colour bar.
struct Shading {
  std::string label;       ///< colour bar title with the unit
  std::vector<double> x;   ///< cell centres along x, increasing
  std::vector<double> y;   ///< cell centres along y, increasing
  std::vector<double> values;  ///< row-major, values[j * x.size() + i] at (x[i], y[j])
  /// Colour scale limits (default: the finite values' range).
  std::optional<double> value_min, value_max;
  /// Cells with values above this are left blank (e.g. unstable gains).
  std::optional<double> blank_above;
  /// Low values dark (true) or light.
  bool low_is_dark = true;
  ColorScale scale = ColorScale::kBlues;
  /// Grids larger than this per axis are shown at an even stride (display only).
  size_t max_cells_per_axis = 120;
};

enum class Shape { kCircle, kSquare, kDiamond, kTriangle, kCross };

/// A single mark with an optional text label placed clear of every other
/// label and mark.
struct Marker {
  double x = 0, y = 0;
  std::string label;   ///< text beside the mark; "" = none
  std::string legend;  ///< legend text; "" = not in the legend
  std::string color = "#000000";
  Shape shape = Shape::kCircle;
  double size = 4.5;  ///< half-width of the symbol, px
};

struct AxisRange {
  double lo = 0, hi = 1;
};

struct Chart {
  std::string title;
  std::string x_label, y_label;  ///< with the unit, e.g. "time (s)"
  double width = 560.0, height = 340.0;  ///< px
  /// Same data units per pixel on both axes (stabilograms, the complex plane).
  bool equal_scale = false;
  /// Values each axis must cover besides the data (e.g. the extent of
  /// several trials, so their charts share one scale); empty = data only.
  std::vector<double> x_cover, y_cover;
  /// Fixed axis limits; data outside is clipped to the plot area.
  std::optional<AxisRange> x_range, y_range;
  /// Lines longer than this are thinned by an even stride (display only).
  size_t max_points = 4000;
  std::vector<Area> areas;             ///< drawn first
  std::optional<Shading> shading;      ///< then this
  std::vector<Series> series;          ///< then these
  std::vector<Marker> markers;         ///< on top, with their labels
};

/// The chart as one <svg> element.
std::string RenderChart(const Chart& chart);

/// The chart's elements without the enclosing <svg> (for multi-panel
/// figures); the caller places them in a width x height box.
std::string RenderChartContent(const Chart& chart);

}  // namespace balance::plot
