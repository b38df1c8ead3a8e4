// The chart writer: nice-number ticks checked against their definition
// (steps 1, 2, 5 x 10^k covering the data) by brute force, tick labels, and
// the layout rules of a rendered chart (legend above the plot, tick labels
// inside the canvas and apart from each other).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>

#include "core/plot/chart.h"

namespace balance::plot {
namespace {

// Is `step` 1, 2 or 5 times a power of ten? (relative 1e-9: float steps)
bool IsNiceStep(double step) {
  const double e = std::floor(std::log10(step));
  const double f = step / std::pow(10.0, e);
  for (double n : {1.0, 2.0, 5.0, 10.0}) {
    if (std::fabs(f - n) < 1e-9 * n) return true;
  }
  return false;
}

TEST(NiceTicksTest, CoverTheRangeWithNiceSteps) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> exponent(-4, 4), unit(-1, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const double scale = std::pow(10.0, exponent(rng));
    double lo = unit(rng) * scale, hi = unit(rng) * scale;
    if (lo > hi) std::swap(lo, hi);
    if (hi - lo < 1e-12 * scale) continue;
    for (int target : {2, 5, 8}) {
      const Ticks t = NiceTicks(lo, hi, target);
      ASSERT_TRUE(IsNiceStep(t.step)) << t.step;
      EXPECT_LE(t.values.front(), lo + 1e-9 * t.step);
      EXPECT_GE(t.values.back(), hi - 1e-9 * t.step);
      // At most one step of slack on either side, and about `target`
      // intervals: the 1-2-5 rounding changes the count by at most 2.5x.
      EXPECT_GT(t.values.front(), lo - t.step * (1 + 1e-9));
      EXPECT_LT(t.values.back(), hi + t.step * (1 + 1e-9));
      const double intervals = static_cast<double>(t.values.size() - 1);
      EXPECT_LE(intervals, 2.5 * target + 2);
      for (size_t i = 0; i < t.values.size(); ++i) {
        const double k = t.values[i] / t.step;
        EXPECT_NEAR(k, std::round(k), 1e-6) << "tick off the step grid";
      }
    }
  }
}

TEST(NiceTicksTest, LabelsPrintExactlyAndWithoutNegativeZero) {
  const Ticks t = NiceTicks(-0.3, 0.7, 5);  // range 1 -> step 0.2
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  EXPECT_EQ(t.decimals, 1);
  EXPECT_EQ(FormatTick(0.0, 1), "0.0");
  EXPECT_EQ(FormatTick(-1e-17, 1), "0.0");
  EXPECT_EQ(FormatTick(-0.4, 1), "\u22120.4");
  EXPECT_EQ(NiceTicks(0, 60, 6).decimals, 0);
  EXPECT_EQ(Escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
}

TEST(RenderChartTest, LegendAboveThePlotAndLabelsApart) {
  Chart c;
  c.title = "Trial 1";
  c.x_label = "time (s)";
  c.y_label = "COP (cm)";
  std::vector<double> t, a, b;
  for (int i = 0; i <= 600; ++i) {
    t.push_back(i * 0.1);
    a.push_back(std::sin(i * 0.05) * 1.234);
    b.push_back(std::cos(i * 0.03) * 0.5);
  }
  c.series.push_back({"anterior-posterior (AP)", t, a});
  c.series.push_back({"medio-lateral (ML)", t, b});
  const std::string s = RenderChart(c);
  // The plot frame's top edge.
  std::smatch frame;
  ASSERT_TRUE(std::regex_search(s, frame, std::regex("<rect x=\"([0-9.]+)\" y=\"([0-9.]+)\" width=\"([0-9.]+)\" height=\"([0-9.]+)\" fill=\"none\"")));
  const double top = std::stod(frame[2]), bottom = top + std::stod(frame[4]);
  // Every text lies on the canvas; legend texts above the frame.
  const std::regex text("<text x=\"([0-9.]+)\" y=\"([0-9.]+)\"[^>]*>([^<]*)</text>");
  std::vector<double> x_tick_positions;
  int legend = 0;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), text); it != std::sregex_iterator(); ++it) {
    const double x = std::stod((*it)[1]), y = std::stod((*it)[2]);
    EXPECT_GE(x, 0);
    EXPECT_LE(x, c.width);
    EXPECT_GT(y, 0);
    EXPECT_LE(y, c.height);
    const std::string label = (*it)[3];
    if (label.find("(AP)") != std::string::npos || label.find("(ML)") != std::string::npos) {
      ++legend;
      EXPECT_LT(y, top);
    }
    if (y > bottom + 8.0 && label != c.x_label) x_tick_positions.push_back(x);
  }
  EXPECT_EQ(legend, 2);
  // 0..60 s over ~540 px: ticks every 10 s; centred labels of <= 2 digits
  // (13.2 px at 0.6 em of 11 px) are at least 50 px apart.
  ASSERT_GE(x_tick_positions.size(), 4u);
  for (size_t i = 1; i < x_tick_positions.size(); ++i) {
    EXPECT_GT(x_tick_positions[i] - x_tick_positions[i - 1], 40.0);
  }
  EXPECT_NE(s.find("<polyline"), std::string::npos);
}

TEST(RenderChartTest, FixedRangeClipsAndErrorBarsAndNoNonFiniteText) {
  Chart c;
  c.x_label = "a";
  c.y_label = "error <x> & co";
  c.y_range = AxisRange{-1.0, 1.0};
  Series s;
  s.label = "CR & co";
  s.x = {-0.5, 0.0, 0.5};
  s.y = {0.1, NAN, 25.0};  // 25 lies outside the fixed range: clipped, not rescaled
  s.y_error = {0.05, 0.05, 0.05};
  c.series.push_back(s);
  const std::string svg = RenderChart(c);
  EXPECT_EQ(svg.find("nan"), std::string::npos) << "non-finite points are skipped";
  EXPECT_NE(svg.find("CR &amp; co"), std::string::npos);
  EXPECT_NE(svg.find("error &lt;x&gt; &amp; co"), std::string::npos);
  // Two finite points with error bars; the y ticks stay inside [-1, 1].
  size_t bars = 0;
  for (size_t at = svg.find("class=\"error-bar\""); at != std::string::npos; at = svg.find("class=\"error-bar\"", at + 1)) ++bars;
  EXPECT_EQ(bars, 2u);
  const std::regex ytick("class=\"y-tick\"[^>]*>([^<]*)</text>");
  int ticks = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), ytick); it != std::sregex_iterator(); ++it) {
    std::string label = (*it)[1];
    if (label.rfind("\u2212", 0) == 0) label = "-" + label.substr(3);
    EXPECT_LE(std::fabs(std::stod(label)), 1.0 + 1e-12) << label;
    ++ticks;
  }
  EXPECT_GE(ticks, 3);
  // Equal input, equal text (the server caches the chart).
  EXPECT_EQ(svg, RenderChart(c));
}

}  // namespace
}  // namespace balance::plot
