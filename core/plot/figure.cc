#include "core/plot/figure.h"

#include <algorithm>

namespace balance::plot {

std::string RenderFigure(const Figure& figure) {
  const int columns = std::max(1, figure.columns);
  const size_t panels = figure.line_panels.size() + figure.heatmap_panels.size();
  const size_t rows = (panels + columns - 1) / columns;
  const int top = figure.title.empty() ? 0 : 30;
  const int width = columns * figure.panel_width;
  const int height = top + static_cast<int>(rows) * figure.panel_height;
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) + "\" height=\"" +
                  std::to_string(height) + "\" viewBox=\"0 0 " + std::to_string(width) + " " + std::to_string(height) +
                  "\" font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"" + std::to_string(width) +
                  "\" height=\"" + std::to_string(height) + "\" fill=\"white\"/>\n";
  if (top > 0) {
    s += "<text x=\"" + Px(width / 2.0) + "\" y=\"20\" font-size=\"14\" font-weight=\"bold\" text-anchor=\"middle\">" +
         Escape(figure.title) + "</text>\n";
  }
  size_t index = 0;
  auto open = [&] {
    const size_t i = index++;
    return "<g transform=\"translate(" + std::to_string((i % columns) * figure.panel_width) + "," +
           std::to_string(top + (i / columns) * figure.panel_height) + ")\">\n";
  };
  for (Chart c : figure.line_panels) {
    c.width = figure.panel_width;
    c.height = figure.panel_height;
    s += open() + RenderChartContent(c) + "</g>\n";
  }
  for (Heatmap h : figure.heatmap_panels) {
    h.width = figure.panel_width;
    h.height = figure.panel_height;
    s += open() + RenderHeatmapContent(h) + "</g>\n";
  }
  return s + "</svg>\n";
}

}  // namespace balance::plot
