// A multi-panel figure: charts, then heat maps, in a row-major grid of equal
// panels under an overall title, as one SVG document.
#pragma once

#include <string>
#include <vector>

#include "core/plot/chart.h"
#include "core/plot/heatmap.h"

namespace balance::plot {

struct Figure {
  std::string title;
  int columns = 2;
  /// Every panel's size in px (overrides the panels' own width and height).
  int panel_width = 360, panel_height = 280;
  std::vector<Chart> line_panels;      ///< drawn first
  std::vector<Heatmap> heatmap_panels;  ///< then these, continuing the grid
};

/// The figure as a standalone SVG document.
std::string RenderFigure(const Figure& figure);

}  // namespace balance::plot
