// A small SVG plot writer for figures that read like a paper's: axes with
// "nice number" ticks and units, polylines and scatter marks, a legend
// that sits above the plot area (so it never covers data or tick labels),
// and labels spaced so they never collide. Self-contained SVG text, no
// scripts or external assets: it embeds in an offline HTML page.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace balance::clients::svg {

/// Tick positions at 1, 2 or 5 x 10^k spacing ("nice numbers", Heckbert,
/// Graphics Gems 1990) covering [lo, hi] with about `target` intervals.
struct Ticks {
  std::vector<double> values;
  double step = 1.0;
  /// Decimals that print every tick exactly (0 for steps >= 1).
  int decimals = 0;
};
Ticks NiceTicks(double lo, double hi, int target);

/// A tick value with `decimals` decimals, "-0" printed as "0", U+2212 minus.
std::string FormatTick(double value, int decimals);

/// Text escaped for SVG/HTML character data and attribute values.
std::string Escape(std::string_view text);

enum class Mark { kLine, kPoints };

struct Series {
  std::string label;  ///< legend text; "" = not in the legend
  std::vector<double> x, y;
  Mark mark = Mark::kLine;
  std::string color;  ///< CSS colour; "" = the next palette colour
  bool dashed = false;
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
  /// Lines longer than this are thinned by an even stride (display only).
  size_t max_points = 4000;
  std::vector<Series> series;
};

/// The chart as one <svg> element.
std::string RenderChart(const Chart& chart);

/// The palette (Okabe & Ito's colour-blind-safe set), cycled.
const std::string& PaletteColor(size_t index);

}  // namespace balance::clients::svg
