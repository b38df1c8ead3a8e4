// The delayed-PD stability chart in the (p, d) plane (Zelei, Milton, Stepan &
// Insperger 2021, Figs. 1b and 3): the D-shaped stable region bounded by
// p = a and the Hopf curve, the node-spiral separation line, gamma_1 shading
// and contours when a grid is given, (p*, d*), (p^, d^), the measured mean and any gain
// points (e.g. fitted trials), with ticks in 1/s^2 and 1/s and a legend.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/plot/chart.h"

namespace balance::plot {

struct GainPoint {
  double p = 0;  ///< 1/s^2
  double d = 0;  ///< 1/s
};

/// Vertices of a curve in the (p, d) plane.
struct GainCurve {
  std::vector<double> p, d;
};

/// gamma_1 (1/s) on a grid: row-major gamma1[j * p.size() + i] at (p[i], d[j]).
struct Gamma1Grid {
  std::vector<double> p, d, gamma1;
};

/// The level set gamma_1 = level (1/s), as one or more curves.
struct Gamma1Contour {
  double level = 0;
  std::vector<GainCurve> lines;
};

struct StabilityChartData {
  double a_per_s2 = 0, tau_s = 0;  ///< for the title
  GainCurve static_segment;        ///< p = a between the region's corners
  GainCurve hopf_curve;            ///< from (a, a tau) to the upper corner
  GainCurve separation_lower, separation_upper;
  std::optional<Gamma1Grid> gamma1;   ///< shading with a colour bar
  std::vector<Gamma1Contour> contours;  ///< thin grey lines, levels in the legend
  std::optional<GainPoint> fastest;   ///< (p*, d*)
  std::optional<GainPoint> closest;   ///< (p^, d^)
  std::optional<GainPoint> measured;  ///< (p_bar, d_bar)
  std::vector<GainPoint> points;      ///< drawn as numbered marks
  std::string points_legend = "gain points";
  double width = 680, height = 520;  ///< px
};

/// The chart specification (for callers that add to it).
Chart MakeStabilityChart(const StabilityChartData& data);

/// The chart as one <svg> element.
std::string RenderStabilityChart(const StabilityChartData& data);

}  // namespace balance::plot
