// The delayed-PD stability chart reads like a paper figure: tick labels on
// both axes with the gains' units, gamma_1 shading and its colour bar exactly
// when a grid is given, a legend naming every mark, and mark labels whose
// boxes overlap neither each other nor any mark, for marks crowded within a
// few px of each other. The region is the closed-form D-curve
// p = (w^2 + a) cos(w tau), d = (w^2 + a) sin(w tau) / w (Zelei et al. 2021).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>

#include "core/plot/label_layout.h"
#include "core/plot/stability_chart.h"
#include "tests/plot/svg_text.h"

namespace balance::plot {
namespace {

constexpr double kA = 0.75, kTau = 0.2;

StabilityChartData Data(bool with_grid) {
  StabilityChartData c;
  c.a_per_s2 = kA;
  c.tau_s = kTau;
  // Hopf curve from w -> 0 to its return to p = a.
  for (double w = 1e-3;; w += 0.01) {
    const double p = (w * w + kA) * std::cos(w * kTau);
    if (w > 1 && p < kA) break;
    c.hopf_curve.p.push_back(p);
    c.hopf_curve.d.push_back((w * w + kA) * std::sin(w * kTau) / w);
  }
  c.static_segment = {{kA, kA}, {c.hopf_curve.d.front(), c.hopf_curve.d.back()}};
  c.separation_lower = {{kA, 5.4}, {kA * kTau, 3.6}};
  c.separation_upper = {{5.4, 20}, {3.6, 9}};
  // Crowded: the three named points and six trials within ~0.2 1/s^2.
  c.fastest = GainPoint{5.40, 3.60};
  c.closest = GainPoint{5.45, 3.62};
  c.measured = GainPoint{5.50, 3.58};
  for (int i = 0; i < 6; ++i) c.points.push_back({5.35 + 0.05 * i, 3.55 + 0.02 * (i % 3)});
  c.points_legend = "fitted trials";
  if (with_grid) {
    Gamma1Grid g;
    for (int i = 0; i < 40; ++i) g.p.push_back(30.0 * i / 39);
    for (int j = 0; j < 30; ++j) g.d.push_back(12.0 * j / 29);
    for (double d : g.d)
      for (double p : g.p) g.gamma1.push_back(std::hypot(p - 5.4, d - 3.6) / 3.0 - 3.0);  // any field
    c.gamma1 = g;
  }
  return c;
}

std::vector<Box> Matches(const std::string& svg, const std::regex& re, int kind) {
  std::vector<Box> boxes;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    if (kind == 0) {  // rect x y width height
      boxes.push_back({std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])});
    } else if (kind == 1) {  // circle cx cy r
      const double r = std::stod(m[3]);
      boxes.push_back({std::stod(m[1]) - r, std::stod(m[2]) - r, 2 * r, 2 * r});
    } else {  // polygon points
      const std::string pts = m[1];
      const std::regex num("(-?[0-9.]+),(-?[0-9.]+)");
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      for (auto p = std::sregex_iterator(pts.begin(), pts.end(), num); p != std::sregex_iterator(); ++p) {
        x0 = std::min(x0, std::stod((*p)[1])), x1 = std::max(x1, std::stod((*p)[1]));
        y0 = std::min(y0, std::stod((*p)[2])), y1 = std::max(y1, std::stod((*p)[2]));
      }
      boxes.push_back({x0, y0, x1 - x0, y1 - y0});
    }
  }
  return boxes;
}

TEST(StabilityChartTest, TicksWithUnitsAndShadingOnlyWithAGrid) {
  for (bool grid : {false, true}) {
    SCOPED_TRACE(grid);
    const std::string svg = RenderStabilityChart(Data(grid));
    EXPECT_GE(Count(svg, "class=\"x-tick\""), 4);
    EXPECT_GE(Count(svg, "class=\"y-tick\""), 4);
    EXPECT_NE(svg.find("p (1/s\u00b2)"), std::string::npos);
    EXPECT_NE(svg.find("d (1/s)"), std::string::npos);
    EXPECT_EQ(Count(svg, "class=\"area\""), 1);  // the D-shaped region
    // 40 x 30 cells, those with gamma_1 > 0 blank: the field is < 0 within
    // 9 1/s of (5.4, 3.6), so some but not all cells are shaded.
    const int cells = Count(svg, "<rect x=");  // cells plus ~53 frame, clip, bar and square-mark rects
    if (grid) {
      EXPECT_EQ(Count(svg, "class=\"shading\""), 1);
      EXPECT_EQ(Count(svg, "class=\"color-bar\""), 1);
      EXPECT_NE(svg.find("\u03b3\u2081 (1/s)"), std::string::npos);
      EXPECT_GT(cells, 200);
      EXPECT_LT(cells, 40 * 30 + 60);
    } else {
      EXPECT_EQ(svg.find("class=\"shading\""), std::string::npos);
      EXPECT_EQ(svg.find("class=\"color-bar\""), std::string::npos);
    }
    for (const char* legend : {"fastest decay (p*, d*)", "closest on the line (p\u0302, d\u0302)",
                               "measured mean (p\u0304, d\u0304)", "fitted trials", "stability boundary",
                               "node\u2013spiral line, lower", "node\u2013spiral line, upper"}) {
      EXPECT_NE(svg.find(std::string(">") + legend + "<"), std::string::npos) << legend;
    }
  }
}

// A gamma_1 grid sampled from p = 0 and d = 0 (as the report requests it)
// draws no cell, and so no axis, below 0: the first tick is 0 on both axes
// and the last covers the grid's end (30 and 12 here).
TEST(StabilityChartTest, AxesEndWhereTheGridWasSampled) {
  const std::string svg = RenderStabilityChart(Data(true));
  for (const char* axis : {"x-tick", "y-tick"}) {
    SCOPED_TRACE(axis);
    const std::regex tick(std::string("class=\"") + axis + "\"[^>]*>([^<]+)<");
    std::vector<double> values;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tick); it != std::sregex_iterator(); ++it) {
      std::string text = (*it)[1];
      if (text.rfind("\u2212", 0) == 0) text = "-" + text.substr(std::string("\u2212").size());
      values.push_back(std::stod(text));
    }
    ASSERT_GE(values.size(), 3u);
    EXPECT_EQ(*std::min_element(values.begin(), values.end()), 0.0);
    EXPECT_GE(*std::max_element(values.begin(), values.end()), std::string(axis) == "x-tick" ? 30.0 : 12.0);
  }
}

TEST(StabilityChartTest, CrowdedLabelsNeverCollide) {
  const std::string svg = RenderStabilityChart(Data(true));
  const std::vector<Box> labels = Matches(
      svg, std::regex("<rect class=\"label-box\" x=\"([0-9.-]+)\" y=\"([0-9.-]+)\" width=\"([0-9.]+)\" height=\"([0-9.]+)\""), 0);
  // Nine labels: (p*, d*), (p^, d^), (p_bar, d_bar) and the trials 1-6.
  ASSERT_EQ(labels.size(), 9u);
  std::vector<Box> marks = Matches(
      svg, std::regex("<circle cx=\"([0-9.-]+)\" cy=\"([0-9.-]+)\" r=\"([0-9.]+)\"[^>]*class=\"marker\""), 1);
  const std::vector<Box> polygons = Matches(svg, std::regex("<polygon points=\"([^\"]+)\"[^>]*class=\"marker\""), 2);
  const std::vector<Box> squares = Matches(
      svg, std::regex("<rect x=\"([0-9.-]+)\" y=\"([0-9.-]+)\" width=\"([0-9.]+)\" height=\"([0-9.]+)\"[^>]*class=\"marker\""), 0);
  marks.insert(marks.end(), polygons.begin(), polygons.end());
  marks.insert(marks.end(), squares.begin(), squares.end());
  ASSERT_EQ(marks.size(), 9u);  // 6 circles, diamond and triangle, square
  std::smatch frame;
  ASSERT_TRUE(std::regex_search(svg, frame, std::regex("<rect x=\"([0-9.]+)\" y=\"([0-9.]+)\" width=\"([0-9.]+)\" height=\"([0-9.]+)\" fill=\"none\"")));
  const Box plot{std::stod(frame[1]), std::stod(frame[2]), std::stod(frame[3]), std::stod(frame[4])};
  for (size_t i = 0; i < labels.size(); ++i) {
    // 0.1 px: the coordinates are printed with one decimal.
    const Box shrunk{labels[i].x + 0.1, labels[i].y + 0.1, labels[i].width - 0.2, labels[i].height - 0.2};
    EXPECT_TRUE(shrunk.Inside(plot)) << i;
    for (size_t j = 0; j < i; ++j) EXPECT_FALSE(shrunk.Overlaps(labels[j])) << i << " vs " << j;
    for (const Box& m : marks) EXPECT_FALSE(shrunk.Overlaps(m)) << i;
  }
}

}  // namespace
}  // namespace balance::plot
