#include "core/plot/chart.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/plot/label_layout.h"

namespace balance::plot {
namespace {

constexpr double kTickFont = 11.0, kLabelFont = 12.5, kTitleFont = 14.0, kLegendFont = 12.0, kMarkFont = 11.5;
constexpr double kColorBarWidth = 12.0;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void Settle() {
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    if (hi - lo <= 1e-300 * std::max(1.0, std::fabs(lo))) {
      const double pad = lo == 0 ? 1.0 : 0.05 * std::fabs(lo);
      lo -= pad;
      hi += pad;
    }
  }
};

// Ticks whose labels fit: fewer intervals until the widest label plus a
// gap fits between neighbours.
Ticks FittingTicks(double lo, double hi, double length_px, bool horizontal) {
  int target = std::max(2, static_cast<int>(length_px / (horizontal ? 70.0 : 40.0)));
  for (;; --target) {
    Ticks t = NiceTicks(lo, hi, target);
    double need = kTickFont * 1.6;  // vertical: one line plus leading
    if (horizontal) {
      need = 0;
      for (double v : t.values) need = std::max(need, TextWidth(FormatTick(v, t.decimals), kTickFont));
      need += 12.0;
    }
    const double spacing = length_px * t.step / (t.values.back() - t.values.front());
    if (spacing >= need || target <= 2) return t;
  }
}

// Only the ticks inside [lo, hi].
void KeepInside(Ticks* t, double lo, double hi) {
  std::vector<double> kept;
  for (double v : t->values) {
    if (v >= lo - 1e-9 * t->step && v <= hi + 1e-9 * t->step) kept.push_back(v);
  }
  t->values = kept;
}

// Cell edges of centres c: midpoints, the ends extended by half a cell.
// Cells around the sampled nodes, the outer ones halved so the shading
// ends at the first and last node: nothing is drawn (and no axis extended)
// where the field was not sampled, e.g. below p = 0 for a grid from 0.
std::vector<double> CellEdges(const std::vector<double>& c) {
  std::vector<double> e;
  if (c.empty()) return e;
  if (c.size() == 1) return {c[0] - 0.5, c[0] + 0.5};
  e.push_back(c[0]);
  for (size_t i = 1; i < c.size(); ++i) e.push_back(0.5 * (c[i - 1] + c[i]));
  e.push_back(c.back());
  return e;
}

struct ShadeScale {
  double lo = 0, hi = 1;
};

ShadeScale ScaleOf(const Shading& s) {
  Range r;
  for (double v : s.values) {
    if (!s.blank_above || v <= *s.blank_above) r.Add(v);
  }
  r.Settle();
  return {s.value_min.value_or(r.lo), s.value_max.value_or(r.hi)};
}

std::string ShadeColor(const Shading& s, const ShadeScale& k, double v) {
  const double t = (v - k.lo) / (k.hi - k.lo);
  return ScaleColor(s.scale, s.low_is_dark ? 1.0 - t : t);
}

std::string Symbol(const Marker& m, double cx, double cy, const std::string& extra = "") {
  const double r = m.size;
  const std::string fill = "\" fill=\"" + m.color + "\" stroke=\"#fff\" stroke-width=\"0.9\"" + extra + "/>";
  switch (m.shape) {
    case Shape::kSquare:
      return "<rect x=\"" + Px(cx - r) + "\" y=\"" + Px(cy - r) + "\" width=\"" + Px(2 * r) + "\" height=\"" +
             Px(2 * r) + fill;
    case Shape::kDiamond:
      return "<polygon points=\"" + Px(cx) + "," + Px(cy - 1.3 * r) + " " + Px(cx + 1.3 * r) + "," + Px(cy) + " " +
             Px(cx) + "," + Px(cy + 1.3 * r) + " " + Px(cx - 1.3 * r) + "," + Px(cy) + fill;
    case Shape::kTriangle:
      return "<polygon points=\"" + Px(cx) + "," + Px(cy - 1.25 * r) + " " + Px(cx + 1.15 * r) + "," +
             Px(cy + 0.85 * r) + " " + Px(cx - 1.15 * r) + "," + Px(cy + 0.85 * r) + fill;
    case Shape::kCross:
      return "<path d=\"M" + Px(cx - r) + "," + Px(cy - r) + "L" + Px(cx + r) + "," + Px(cy + r) + "M" + Px(cx - r) +
             "," + Px(cy + r) + "L" + Px(cx + r) + "," + Px(cy - r) + "\" stroke=\"" + m.color +
             "\" stroke-width=\"2.2\" fill=\"none\"" + extra + "/>";
    case Shape::kCircle:
    default:
      return "<circle cx=\"" + Px(cx) + "\" cy=\"" + Px(cy) + "\" r=\"" + Px(r) + fill;
  }
}

// FNV-1a: clip-path ids derived from the content, so equal inputs give equal
// SVG text (cacheable) and charts of one page do not share an id.
uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

std::string RenderChartContent(const Chart& chart) {
  const double w = chart.width, h = chart.height;
  std::vector<std::string> colors;
  size_t next_color = 0;
  for (const Series& s : chart.series) colors.push_back(s.color.empty() ? PaletteColor(next_color++) : s.color);

  // Legend rows under the title, items wrapped to the width.
  enum class Kind { kSeries, kArea, kMarker };
  struct Item {
    Kind kind;
    size_t index;
    double x, y;
  };
  std::vector<Item> items;
  const double top_title = chart.title.empty() ? 4.0 : 24.0;
  double lx = 10.0, ly = top_title + 12.0;
  auto add_item = [&](Kind kind, size_t index, const std::string& label) {
    if (label.empty()) return;
    const double item_w = 22.0 + TextWidth(label, kLegendFont) + 16.0;
    if (lx + item_w > w - 10.0 && lx > 10.0) {
      lx = 10.0;
      ly += 18.0;
    }
    items.push_back({kind, index, lx, ly});
    lx += item_w;
  };
  for (size_t i = 0; i < chart.areas.size(); ++i) add_item(Kind::kArea, i, chart.areas[i].label);
  for (size_t i = 0; i < chart.series.size(); ++i) add_item(Kind::kSeries, i, chart.series[i].label);
  for (size_t i = 0; i < chart.markers.size(); ++i) add_item(Kind::kMarker, i, chart.markers[i].legend);
  const double legend_bottom = items.empty() ? top_title : ly + 10.0;

  Range xr, yr;
  for (const Series& s : chart.series) {
    for (double v : s.x) xr.Add(v);
    for (size_t i = 0; i < s.y.size(); ++i) {
      const double e = i < s.y_error.size() && std::isfinite(s.y_error[i]) ? std::fabs(s.y_error[i]) : 0.0;
      yr.Add(s.y[i] - e);
      yr.Add(s.y[i] + e);
    }
  }
  for (const Area& a : chart.areas) {
    for (double v : a.x) xr.Add(v);
    for (double v : a.y) yr.Add(v);
  }
  for (const Marker& m : chart.markers) xr.Add(m.x), yr.Add(m.y);
  const std::vector<double> x_edges = chart.shading ? CellEdges(chart.shading->x) : std::vector<double>{};
  const std::vector<double> y_edges = chart.shading ? CellEdges(chart.shading->y) : std::vector<double>{};
  if (!x_edges.empty() && !y_edges.empty()) {
    xr.Add(x_edges.front()), xr.Add(x_edges.back());
    yr.Add(y_edges.front()), yr.Add(y_edges.back());
  }
  for (double v : chart.x_cover) xr.Add(v);
  for (double v : chart.y_cover) yr.Add(v);
  xr.Settle();
  yr.Settle();
  if (chart.x_range) xr.lo = chart.x_range->lo, xr.hi = chart.x_range->hi;
  if (chart.y_range) yr.lo = chart.y_range->lo, yr.hi = chart.y_range->hi;

  // Colour bar on the right when shading is drawn.
  ShadeScale shade;
  Ticks bar_ticks;
  double bar_w = 0;
  if (chart.shading) {
    shade = ScaleOf(*chart.shading);
    bar_ticks = NiceTicks(shade.lo, shade.hi, 4);
    KeepInside(&bar_ticks, shade.lo, shade.hi);
    double widest = 0;
    for (double v : bar_ticks.values) widest = std::max(widest, TextWidth(FormatTick(v, bar_ticks.decimals), kTickFont));
    bar_w = 14.0 + kColorBarWidth + 7.0 + widest + 8.0 + (chart.shading->label.empty() ? 0.0 : kLabelFont + 4.0);
  }

  // Margins: the y tick labels' width decides the left margin.
  const double top = legend_bottom + 10.0;
  const double bottom = h - (kTickFont + 8.0 + (chart.x_label.empty() ? 0.0 : kLabelFont + 10.0)) - 6.0;
  Ticks yt = FittingTicks(yr.lo, yr.hi, bottom - top, false);
  if (chart.y_range) KeepInside(&yt, yr.lo, yr.hi);
  double ylabel_w = 0;
  for (double v : yt.values) ylabel_w = std::max(ylabel_w, TextWidth(FormatTick(v, yt.decimals), kTickFont));
  const double left = 8.0 + (chart.y_label.empty() ? 0.0 : kLabelFont + 8.0) + ylabel_w + 8.0;
  const double right = w - 14.0 - bar_w;
  Ticks xt = FittingTicks(xr.lo, xr.hi, right - left, true);
  if (chart.x_range) KeepInside(&xt, xr.lo, xr.hi);

  double x0 = chart.x_range ? xr.lo : xt.values.front(), x1 = chart.x_range ? xr.hi : xt.values.back();
  double y0 = chart.y_range ? yr.lo : yt.values.front(), y1 = chart.y_range ? yr.hi : yt.values.back();
  double pw = right - left, ph = bottom - top;
  if (chart.equal_scale) {
    // One scale for both axes: widen the tighter axis's domain about its centre.
    const double scale = std::max((x1 - x0) / pw, (y1 - y0) / ph);
    const double xc = 0.5 * (x0 + x1), yc = 0.5 * (y0 + y1);
    x0 = xc - 0.5 * scale * pw, x1 = xc + 0.5 * scale * pw;
    y0 = yc - 0.5 * scale * ph, y1 = yc + 0.5 * scale * ph;
    // One tick step on both axes too, when the x labels fit at it.
    yt = FittingTicks(y0, y1, ph, false);
    xt = NiceTicks(x0, x1, 2);
    double widest = 0;
    xt.step = yt.step;
    xt.decimals = yt.decimals;
    xt.values.clear();
    for (double v = std::ceil(x0 / xt.step - 1e-9) * xt.step; v <= x1 + 1e-9 * xt.step; v += xt.step) {
      xt.values.push_back(std::fabs(v) < 1e-9 * xt.step ? 0.0 : v);
      widest = std::max(widest, TextWidth(FormatTick(v, xt.decimals), kTickFont));
    }
    if (xt.step / scale < widest + 12.0) xt = FittingTicks(x0, x1, pw, true);
    KeepInside(&xt, x0, x1);
    KeepInside(&yt, y0, y1);
  }
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return bottom - (y - y0) / (y1 - y0) * ph; };

  std::string s;
  if (!chart.title.empty()) s += "<title>" + Escape(chart.title) + "</title>\n";
  s += "<rect width=\"" + Px(w) + "\" height=\"" + Px(h) + "\" fill=\"white\"/>\n";
  s += "<defs><clipPath id=\"@CLIP@\"><rect x=\"" + Px(left) + "\" y=\"" + Px(top) + "\" width=\"" + Px(pw) +
       "\" height=\"" + Px(ph) + "\"/></clipPath></defs>\n";
  if (!chart.title.empty()) {
    s += "<text x=\"" + Px(left) + "\" y=\"17\" font-size=\"" + Px(kTitleFont) + "\" font-weight=\"bold\">" +
         Escape(chart.title) + "</text>\n";
  }
  // Areas and shading under the grid lines, clipped to the plot area.
  s += "<g clip-path=\"url(#@CLIP@)\">\n";
  for (const Area& a : chart.areas) {
    std::string points;
    for (size_t k = 0; k < std::min(a.x.size(), a.y.size()); ++k) {
      if (std::isfinite(a.x[k]) && std::isfinite(a.y[k])) points += Px(px(a.x[k])) + "," + Px(py(a.y[k])) + " ";
    }
    s += "<polygon class=\"area\" fill=\"" + a.fill + "\" fill-opacity=\"" + Px(a.opacity) +
         "\" stroke=\"none\" points=\"" + points + "\"/>\n";
  }
  if (chart.shading && !x_edges.empty() && !y_edges.empty()) {
    const Shading& sh = *chart.shading;
    const size_t nx = sh.x.size(), ny = sh.y.size();
    const size_t sx = std::max<size_t>(1, (nx + sh.max_cells_per_axis - 1) / sh.max_cells_per_axis);
    const size_t sy = std::max<size_t>(1, (ny + sh.max_cells_per_axis - 1) / sh.max_cells_per_axis);
    s += "<g class=\"shading\" shape-rendering=\"crispEdges\">\n";
    for (size_t j = 0; j < ny && sh.values.size() >= nx * ny; j += sy) {
      const double ya = py(y_edges[std::min(j + sy, ny)]), yb = py(y_edges[j]);
      for (size_t i = 0; i < nx; i += sx) {
        const double v = sh.values[j * nx + i];
        if (!std::isfinite(v) || (sh.blank_above && v > *sh.blank_above)) continue;
        const double xa = px(x_edges[i]), xb = px(x_edges[std::min(i + sx, nx)]);
        s += "<rect x=\"" + Px(xa) + "\" y=\"" + Px(ya) + "\" width=\"" + Px(xb - xa + 0.4) + "\" height=\"" +
             Px(yb - ya + 0.4) + "\" fill=\"" + ShadeColor(sh, shade, v) + "\"/>\n";
      }
    }
    s += "</g>\n";
  }
  s += "</g>\n";
  // Grid and ticks.
  s += "<g stroke=\"#e3e3e3\" stroke-width=\"1\"" + std::string(chart.shading ? " stroke-opacity=\"0.5\"" : "") + ">\n";
  for (double v : xt.values) s += "<line x1=\"" + Px(px(v)) + "\" y1=\"" + Px(top) + "\" x2=\"" + Px(px(v)) + "\" y2=\"" + Px(bottom) + "\"/>\n";
  for (double v : yt.values) s += "<line x1=\"" + Px(left) + "\" y1=\"" + Px(py(v)) + "\" x2=\"" + Px(right) + "\" y2=\"" + Px(py(v)) + "\"/>\n";
  s += "</g>\n";
  s += "<rect x=\"" + Px(left) + "\" y=\"" + Px(top) + "\" width=\"" + Px(pw) + "\" height=\"" + Px(ph) +
       "\" fill=\"none\" stroke=\"#333\" stroke-width=\"1\"/>\n";
  s += "<g class=\"ticks\" font-size=\"" + Px(kTickFont) + "\" fill=\"#222\">\n";
  for (double v : xt.values) {
    s += "<line x1=\"" + Px(px(v)) + "\" y1=\"" + Px(bottom) + "\" x2=\"" + Px(px(v)) + "\" y2=\"" + Px(bottom + 4) + "\" stroke=\"#333\"/>";
    s += "<text x=\"" + Px(px(v)) + "\" y=\"" + Px(bottom + 6 + kTickFont) + "\" class=\"x-tick\" text-anchor=\"middle\">" +
         FormatTick(v, xt.decimals) + "</text>\n";
  }
  for (double v : yt.values) {
    s += "<line x1=\"" + Px(left - 4) + "\" y1=\"" + Px(py(v)) + "\" x2=\"" + Px(left) + "\" y2=\"" + Px(py(v)) + "\" stroke=\"#333\"/>";
    s += "<text x=\"" + Px(left - 7) + "\" y=\"" + Px(py(v) + 0.35 * kTickFont) + "\" class=\"y-tick\" text-anchor=\"end\">" +
         FormatTick(v, yt.decimals) + "</text>\n";
  }
  s += "</g>\n";
  if (!chart.x_label.empty()) {
    s += "<text x=\"" + Px(left + pw / 2) + "\" y=\"" + Px(h - 8) + "\" font-size=\"" + Px(kLabelFont) +
         "\" text-anchor=\"middle\">" + Escape(chart.x_label) + "</text>\n";
  }
  if (!chart.y_label.empty()) {
    const double yx = 8.0 + kLabelFont * 0.8, yy = top + ph / 2;
    s += "<text transform=\"translate(" + Px(yx) + "," + Px(yy) + ") rotate(-90)\" font-size=\"" +
         Px(kLabelFont) + "\" text-anchor=\"middle\">" + Escape(chart.y_label) + "</text>\n";
  }
  // Data, clipped to the plot area.
  s += "<g clip-path=\"url(#@CLIP@)\">\n";
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const Series& se = chart.series[i];
    const size_t n = std::min(se.x.size(), se.y.size());
    for (size_t k = 0; k < n && k < se.y_error.size(); ++k) {
      const double e = se.y_error[k];
      if (!std::isfinite(se.x[k]) || !std::isfinite(se.y[k]) || !std::isfinite(e) || e <= 0) continue;
      const double x = px(se.x[k]), ya = py(se.y[k] - e), yb = py(se.y[k] + e);
      s += "<path class=\"error-bar\" d=\"M" + Px(x) + "," + Px(ya) + "V" + Px(yb) + "M" + Px(x - 2) + "," + Px(ya) +
           "h4M" + Px(x - 2) + "," + Px(yb) + "h4\" stroke=\"" + colors[i] + "\" stroke-width=\"0.8\" fill=\"none\"/>\n";
    }
    if (se.mark == Mark::kLine) {
      const size_t stride = std::max<size_t>(1, (n + chart.max_points - 1) / std::max<size_t>(1, chart.max_points));
      std::string points;
      points.reserve(n / stride * 14);
      for (size_t k = 0; k < n; k += stride) {
        if (!std::isfinite(se.x[k]) || !std::isfinite(se.y[k])) continue;
        points += Px(px(se.x[k])) + "," + Px(py(se.y[k])) + " ";
      }
      s += "<polyline fill=\"none\" stroke=\"" + colors[i] + "\" stroke-width=\"" + Px(se.width) +
           "\" stroke-linejoin=\"round\"" + (se.dashed ? std::string(" stroke-dasharray=\"5 3\"") : std::string()) +
           " points=\"" + points + "\"/>\n";
    } else {
      for (size_t k = 0; k < n; ++k) {
        if (!std::isfinite(se.x[k]) || !std::isfinite(se.y[k])) continue;
        s += "<circle cx=\"" + Px(px(se.x[k])) + "\" cy=\"" + Px(py(se.y[k])) + "\" r=\"3.5\" fill=\"" + colors[i] +
             "\" stroke=\"#fff\" stroke-width=\"0.8\"/>\n";
      }
    }
  }
  s += "</g>\n";
  // Marks, then their labels at the nearest free spots inside the plot area.
  std::vector<Box> marks;
  std::vector<LabelRequest> requests;
  std::vector<size_t> labelled;
  for (size_t i = 0; i < chart.markers.size(); ++i) {
    const Marker& m = chart.markers[i];
    if (!std::isfinite(m.x) || !std::isfinite(m.y)) continue;
    const double cx = px(m.x), cy = py(m.y), r = 1.3 * m.size + 1.0;
    s += Symbol(m, cx, cy, " class=\"marker\"") + "\n";
    marks.push_back({cx - r, cy - r, 2 * r, 2 * r});
    if (!m.label.empty()) {
      requests.push_back({cx, cy, TextWidth(m.label, kMarkFont) + 6.0, kMarkFont + 5.0});
      labelled.push_back(i);
    }
  }
  const std::vector<Box> boxes = PlaceLabels(requests, marks, {left, top, pw, ph});
  s += "<g font-size=\"" + Px(kMarkFont) + "\">\n";
  for (size_t k = 0; k < boxes.size(); ++k) {
    const Marker& m = chart.markers[labelled[k]];
    const Box& b = boxes[k];
    const double ax = requests[k].anchor_x, ay = requests[k].anchor_y;
    // A leader line when the label had to move away from its mark.
    const double nx = std::clamp(ax, b.x, b.x + b.width), ny = std::clamp(ay, b.y, b.y + b.height);
    if (std::hypot(nx - ax, ny - ay) > 1.6 * m.size + 8.0) {
      s += "<line x1=\"" + Px(ax) + "\" y1=\"" + Px(ay) + "\" x2=\"" + Px(nx) + "\" y2=\"" + Px(ny) +
           "\" stroke=\"#555\" stroke-width=\"0.7\"/>";
    }
    s += "<rect class=\"label-box\" x=\"" + Px(b.x) + "\" y=\"" + Px(b.y) + "\" width=\"" + Px(b.width) +
         "\" height=\"" + Px(b.height) + "\" rx=\"2\" fill=\"white\" fill-opacity=\"0.85\"/>";
    s += "<text x=\"" + Px(b.x + 3.0) + "\" y=\"" + Px(b.y + b.height - 4.5) + "\" fill=\"#111\">" + Escape(m.label) +
         "</text>\n";
  }
  s += "</g>\n";
  // Colour bar.
  if (chart.shading) {
    const Shading& sh = *chart.shading;
    const double bx = right + 14.0;
    const int steps = 48;
    s += "<g class=\"color-bar\" shape-rendering=\"crispEdges\">\n";
    for (int k = 0; k < steps; ++k) {
      const double v = shade.lo + (shade.hi - shade.lo) * (k + 0.5) / steps;
      const double ya = bottom - ph * (k + 1) / steps, yb = bottom - ph * k / steps;
      s += "<rect x=\"" + Px(bx) + "\" y=\"" + Px(ya) + "\" width=\"" + Px(kColorBarWidth) + "\" height=\"" +
           Px(yb - ya + 0.4) + "\" fill=\"" + ShadeColor(sh, shade, v) + "\"/>\n";
    }
    s += "</g>\n<rect x=\"" + Px(bx) + "\" y=\"" + Px(top) + "\" width=\"" + Px(kColorBarWidth) + "\" height=\"" +
         Px(ph) + "\" fill=\"none\" stroke=\"#333\"/>\n<g font-size=\"" + Px(kTickFont) + "\" fill=\"#222\">\n";
    double widest = 0;
    for (double v : bar_ticks.values) {
      const double y = bottom - (v - shade.lo) / (shade.hi - shade.lo) * ph;
      const std::string text = FormatTick(v, bar_ticks.decimals);
      widest = std::max(widest, TextWidth(text, kTickFont));
      s += "<line x1=\"" + Px(bx + kColorBarWidth) + "\" y1=\"" + Px(y) + "\" x2=\"" + Px(bx + kColorBarWidth + 4) +
           "\" y2=\"" + Px(y) + "\" stroke=\"#333\"/><text x=\"" + Px(bx + kColorBarWidth + 7) + "\" y=\"" +
           Px(y + 0.35 * kTickFont) + "\">" + text + "</text>\n";
    }
    s += "</g>\n";
    if (!sh.label.empty()) {
      const double lx2 = bx + kColorBarWidth + 7 + widest + 8 + 0.8 * kLabelFont;
      s += "<text transform=\"translate(" + Px(lx2) + "," + Px(top + ph / 2) + ") rotate(-90)\" font-size=\"" +
           Px(kLabelFont) + "\" text-anchor=\"middle\">" + Escape(sh.label) + "</text>\n";
    }
  }
  // Legend.
  s += "<g class=\"legend\" font-size=\"" + Px(kLegendFont) + "\" fill=\"#222\">\n";
  for (const Item& it : items) {
    std::string label;
    if (it.kind == Kind::kArea) {
      const Area& a = chart.areas[it.index];
      label = a.label;
      s += "<rect x=\"" + Px(it.x) + "\" y=\"" + Px(it.y - 10) + "\" width=\"18\" height=\"11\" fill=\"" + a.fill +
           "\" fill-opacity=\"" + Px(a.opacity) + "\" stroke=\"#999\" stroke-width=\"0.5\"/>";
    } else if (it.kind == Kind::kMarker) {
      const Marker& m = chart.markers[it.index];
      label = m.legend;
      s += Symbol(m, it.x + 9, it.y - 4);
    } else {
      const Series& se = chart.series[it.index];
      label = se.label;
      if (se.mark == Mark::kLine) {
        s += "<line x1=\"" + Px(it.x) + "\" y1=\"" + Px(it.y - 4) + "\" x2=\"" + Px(it.x + 18) + "\" y2=\"" +
             Px(it.y - 4) + "\" stroke=\"" + colors[it.index] + "\" stroke-width=\"2\"" +
             (se.dashed ? std::string(" stroke-dasharray=\"5 3\"") : std::string()) + "/>";
      } else {
        s += "<circle cx=\"" + Px(it.x + 9) + "\" cy=\"" + Px(it.y - 4) + "\" r=\"3.5\" fill=\"" + colors[it.index] + "\"/>";
      }
    }
    s += "<text x=\"" + Px(it.x + 22) + "\" y=\"" + Px(it.y) + "\">" + Escape(label) + "</text>\n";
  }
  s += "</g>\n";
  char id[24];
  std::snprintf(id, sizeof id, "clip%016llx", static_cast<unsigned long long>(Fnv1a(s)));
  for (size_t at = s.find("@CLIP@"); at != std::string::npos; at = s.find("@CLIP@", at)) s.replace(at, 6, id);
  return s;
}

std::string RenderChart(const Chart& chart) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Px(chart.width) + "\" height=\"" + Px(chart.height) +
         "\" viewBox=\"0 0 " + Px(chart.width) + " " + Px(chart.height) +
         "\" font-family=\"Helvetica, Arial, sans-serif\" role=\"img\">\n" + RenderChartContent(chart) + "</svg>\n";
}

}  // namespace balance::plot
