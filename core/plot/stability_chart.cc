#include "core/plot/stability_chart.h"

#include <cstdio>

namespace balance::plot {
namespace {

Series Curve(const GainCurve& c, const std::string& label, const std::string& color, double width) {
  Series s;
  s.label = label;
  s.x = c.p;
  s.y = c.d;
  s.color = color;
  s.width = width;
  return s;
}

std::string G4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

Chart MakeStabilityChart(const StabilityChartData& data) {
  Chart c;
  c.title = "Delayed-PD stability chart (a = " + G4(data.a_per_s2) + " 1/s\u00b2, \u03c4 = " + G4(data.tau_s) + " s)";
  c.x_label = "proportional gain p (1/s\u00b2)";
  c.y_label = "derivative gain d (1/s)";
  c.width = data.width;
  c.height = data.height;
  // The D-shaped region: the Hopf curve closed along p = a.
  if (data.hopf_curve.p.size() > 2) {
    Area region;
    region.label = data.gamma1 ? "" : "stable (\u03b3\u2081 < 0)";
    region.x = data.hopf_curve.p;
    region.y = data.hopf_curve.d;
    region.fill = "#e3eef8";
    c.areas.push_back(region);
  }
  if (data.gamma1 && !data.gamma1->p.empty() && !data.gamma1->d.empty()) {
    Shading s;
    s.label = "\u03b3\u2081 (1/s), stable gains";
    s.x = data.gamma1->p;
    s.y = data.gamma1->d;
    s.values = data.gamma1->gamma1;
    s.blank_above = 0.0;  // unstable gains stay white
    s.value_max = 0.0;
    s.low_is_dark = true;  // faster decay darker
    c.shading = s;
  }
  std::string levels;
  for (const Gamma1Contour& k : data.contours) levels += (levels.empty() ? "" : ", ") + FormatTick(k.level, 2);
  for (const Gamma1Contour& k : data.contours) {
    for (const GainCurve& line : k.lines) {
      c.series.push_back(Curve(line, c.series.empty() ? "\u03b3\u2081 = " + levels + " 1/s" : "", "#444444", 0.8));
    }
  }
  c.series.push_back(Curve(data.hopf_curve, "stability boundary", "#1f4e9c", 2.0));
  c.series.push_back(Curve(data.static_segment, "", "#1f4e9c", 2.0));
  c.series.push_back(Curve(data.separation_lower, "node\u2013spiral line, lower", "#000000", 1.6));
  c.series.push_back(Curve(data.separation_upper, "node\u2013spiral line, upper", "#009E73", 1.6));
  for (size_t i = 0; i < data.points.size(); ++i) {
    Marker m;
    m.x = data.points[i].p;
    m.y = data.points[i].d;
    m.label = data.points.size() <= 20 ? std::to_string(i + 1) : "";
    m.legend = i == 0 ? data.points_legend : "";
    m.color = "#0072B2";
    m.size = 3.8;
    c.markers.push_back(m);
  }
  auto mark = [&](const std::optional<GainPoint>& at, const std::string& label, const std::string& legend,
                  const std::string& color, Shape shape) {
    if (!at) return;
    Marker m;
    m.x = at->p;
    m.y = at->d;
    m.label = label;
    m.legend = legend;
    m.color = color;
    m.shape = shape;
    c.markers.push_back(m);
  };
  mark(data.measured, "(p\u0304, d\u0304)", "measured mean (p\u0304, d\u0304)", "#555555", Shape::kTriangle);
  mark(data.fastest, "(p*, d*)", "fastest decay (p*, d*)", "#D55E00", Shape::kDiamond);
  mark(data.closest, "(p\u0302, d\u0302)", "closest on the line (p\u0302, d\u0302)", "#E69F00", Shape::kSquare);
  return c;
}

std::string RenderStabilityChart(const StabilityChartData& data) { return RenderChart(MakeStabilityChart(data)); }

}  // namespace balance::plot
