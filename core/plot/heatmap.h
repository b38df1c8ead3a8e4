// An annotated heat map: a table of values as coloured cells with each value
// printed inside (the figure form of Lee, Zhang & Hogan 2021, Figs. 4-5).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace balance::plot {

struct Heatmap {
  std::string title;
  std::string row_axis_label, col_axis_label;
  std::vector<std::string> row_labels, col_labels;
  /// values[row][col]; rows drawn top to bottom in this order.
  std::vector<std::vector<double>> values;
  /// Colour scale limits (default: the finite values' range).
  std::optional<double> value_min, value_max;
  int decimals = 1;  ///< digits printed in each cell
  double width = 360.0, height = 280.0;  ///< px
};

/// The heat map's elements without the enclosing <svg>, in a width x height box.
std::string RenderHeatmapContent(const Heatmap& heatmap);

}  // namespace balance::plot
