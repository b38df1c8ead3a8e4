// Multi-panel figures and annotated heat maps: one polyline per series, one
// cell and one printed number per value, the grid size from the panel count.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/plot/figure.h"
#include "tests/plot/svg_text.h"

namespace balance::plot {
namespace {

TEST(RenderFigureTest, LinePanelHasOnePolylinePerSeriesAndBalancedTags) {
  Figure fig;
  fig.title = "errors <a>";
  Chart p;
  p.title = "sigma_r = 1";
  Series a, b;
  a.label = "OLS";
  a.x = {-0.5, 0.0, 0.5};
  a.y = {0.1, 0.0, -0.1};
  a.y_error = {0.01, 0.01, 0.01};
  b.label = "CR(1)";
  b.x = a.x;
  b.y = {0.0, 0.05, 0.0};
  p.series = {a, b};
  fig.line_panels.push_back(p);
  const std::string svg = RenderFigure(fig);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>\n"), std::string::npos);
  EXPECT_EQ(Count(svg, "<polyline"), 2);
  EXPECT_EQ(Count(svg, "class=\"error-bar\""), 3);
  EXPECT_NE(svg.find("errors &lt;a&gt;"), std::string::npos);
  EXPECT_EQ(Count(svg, "<g "), Count(svg, "</g>"));
  EXPECT_EQ(Count(svg, "<text"), Count(svg, "</text>"));
}

TEST(RenderFigureTest, HeatmapDrawsOneCellAndOneNumberPerValue) {
  Figure fig;
  Heatmap h;
  h.title = "OLS e_A";
  h.row_labels = {"0.01", "0.02"};
  h.col_labels = {"0.001", "0.002", "0.003"};
  h.values = {{40.5, 60.25, 86.9}, {20.0, 30.0, 40.0}};
  fig.heatmap_panels.push_back(h);
  const std::string svg = RenderFigure(fig);
  EXPECT_EQ(Count(svg, "class=\"cell\""), 6);
  EXPECT_NE(svg.find(">40.5<"), std::string::npos);
  EXPECT_NE(svg.find(">60.2<"), std::string::npos);  // %.1f of 60.25 (binary 60.25 rounds half to even)
  EXPECT_NE(svg.find(">86.9<"), std::string::npos);
}

TEST(RenderFigureTest, GridSizeFollowsPanelCount) {
  Figure fig;
  fig.columns = 2;
  fig.panel_width = 100;
  fig.panel_height = 50;
  fig.line_panels.resize(3);
  const std::string svg = RenderFigure(fig);
  // 3 panels in 2 columns -> 2 rows; no title -> no title band.
  EXPECT_NE(svg.find("width=\"200\" height=\"100\""), std::string::npos);
  EXPECT_EQ(Count(svg, "<g transform=\"translate("), 3);
  EXPECT_NE(svg.find("translate(0,50)"), std::string::npos);
}

}  // namespace
}  // namespace balance::plot
