#include "clients/report/svg_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace balance::clients::svg {
namespace {

constexpr double kTickFont = 11.0, kLabelFont = 12.5, kTitleFont = 14.0, kLegendFont = 12.0;

// Text width estimate: sans-serif glyphs average ~0.56 em, digits 0.556 em
// (Helvetica metrics); 0.6 em errs on the wide side, so spacing computed
// from it never lets labels touch.
double TextWidth(std::string_view text, double font) {
  size_t glyphs = 0;
  for (unsigned char c : text) glyphs += (c & 0xC0) != 0x80;  // UTF-8 lead bytes
  return 0.6 * font * static_cast<double>(glyphs);
}

double NiceNumber(double x, bool round) {
  const double exponent = std::floor(std::log10(x));
  const double fraction = x / std::pow(10.0, exponent);
  double nice;
  if (round) nice = fraction < 1.5 ? 1 : fraction < 3 ? 2 : fraction < 7 ? 5 : 10;
  else nice = fraction <= 1 ? 1 : fraction <= 2 ? 2 : fraction <= 5 ? 5 : 10;
  return nice * std::pow(10.0, exponent);
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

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

}  // namespace

Ticks NiceTicks(double lo, double hi, int target) {
  Ticks t;
  if (!(hi > lo)) hi = lo + 1.0;
  const double range = NiceNumber(hi - lo, false);
  t.step = NiceNumber(range / std::max(1, target), true);
  const double first = std::floor(lo / t.step) * t.step;
  const double last = std::ceil(hi / t.step) * t.step;
  for (double v = first; v <= last + 0.5 * t.step; v += t.step) {
    t.values.push_back(std::fabs(v) < 1e-9 * t.step ? 0.0 : v);
  }
  t.decimals = std::max(0, -static_cast<int>(std::floor(std::log10(t.step) + 1e-9)));
  return t;
}

std::string FormatTick(double value, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos) return std::string(s.size() > 1 && s[0] == '-' ? s.substr(1) : s);
  if (s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

std::string Escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

const std::string& PaletteColor(size_t index) {
  static const std::string kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};
  return kPalette[index % (sizeof kPalette / sizeof kPalette[0])];
}

std::string RenderChart(const Chart& chart) {
  const double w = chart.width, h = chart.height;
  std::vector<std::string> colors;
  size_t next_color = 0;
  for (const Series& s : chart.series) colors.push_back(s.color.empty() ? PaletteColor(next_color++) : s.color);

  // Legend rows under the title, items wrapped to the width.
  struct Item { size_t series; double x, y; };
  std::vector<Item> items;
  const double top_title = chart.title.empty() ? 4.0 : 24.0;
  double lx = 10.0, ly = top_title + 12.0;
  bool any_legend = false;
  for (size_t i = 0; i < chart.series.size(); ++i) {
    if (chart.series[i].label.empty()) continue;
    const double item_w = 22.0 + TextWidth(chart.series[i].label, kLegendFont) + 16.0;
    if (lx + item_w > w - 10.0 && lx > 10.0) {
      lx = 10.0;
      ly += 18.0;
    }
    items.push_back({i, lx, ly});
    lx += item_w;
    any_legend = true;
  }
  const double legend_bottom = any_legend ? ly + 10.0 : top_title;

  Range xr, yr;
  for (const Series& s : chart.series) {
    for (double v : s.x) xr.Add(v);
    for (double v : s.y) yr.Add(v);
  }
  for (double v : chart.x_cover) xr.Add(v);
  for (double v : chart.y_cover) yr.Add(v);
  xr.Settle();
  yr.Settle();

  // Margins: the y tick labels' width decides the left margin.
  const double top = legend_bottom + 10.0;
  const double bottom = h - (kTickFont + 8.0 + (chart.x_label.empty() ? 0.0 : kLabelFont + 10.0)) - 6.0;
  Ticks yt = FittingTicks(yr.lo, yr.hi, bottom - top, false);
  double ylabel_w = 0;
  for (double v : yt.values) ylabel_w = std::max(ylabel_w, TextWidth(FormatTick(v, yt.decimals), kTickFont));
  const double left = 8.0 + (chart.y_label.empty() ? 0.0 : kLabelFont + 8.0) + ylabel_w + 8.0;
  const double right = w - 14.0;
  Ticks xt = FittingTicks(xr.lo, xr.hi, right - left, true);

  double x0 = xt.values.front(), x1 = xt.values.back(), y0 = yt.values.front(), y1 = yt.values.back();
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
    auto inside = [](Ticks* t, double lo, double hi) {
      std::vector<double> kept;
      for (double v : t->values) {
        if (v >= lo - 1e-9 * t->step && v <= hi + 1e-9 * t->step) kept.push_back(v);
      }
      t->values = kept;
    };
    inside(&xt, x0, x1);
    inside(&yt, y0, y1);
  }
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return bottom - (y - y0) / (y1 - y0) * ph; };

  static int chart_id = 0;
  const std::string clip = "clip" + std::to_string(++chart_id);
  std::string s;
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Num(w) + "\" height=\"" + Num(h) +
       "\" viewBox=\"0 0 " + Num(w) + " " + Num(h) +
       "\" font-family=\"Helvetica, Arial, sans-serif\" role=\"img\">\n";
  if (!chart.title.empty()) s += "<title>" + Escape(chart.title) + "</title>\n";
  s += "<defs><clipPath id=\"" + clip + "\"><rect x=\"" + Num(left) + "\" y=\"" + Num(top) + "\" width=\"" +
       Num(pw) + "\" height=\"" + Num(ph) + "\"/></clipPath></defs>\n";
  if (!chart.title.empty()) {
    s += "<text x=\"" + Num(left) + "\" y=\"17\" font-size=\"" + Num(kTitleFont) + "\" font-weight=\"bold\">" +
         Escape(chart.title) + "</text>\n";
  }
  // Grid and ticks.
  s += "<g stroke=\"#e3e3e3\" stroke-width=\"1\">\n";
  for (double v : xt.values) s += "<line x1=\"" + Num(px(v)) + "\" y1=\"" + Num(top) + "\" x2=\"" + Num(px(v)) + "\" y2=\"" + Num(bottom) + "\"/>\n";
  for (double v : yt.values) s += "<line x1=\"" + Num(left) + "\" y1=\"" + Num(py(v)) + "\" x2=\"" + Num(right) + "\" y2=\"" + Num(py(v)) + "\"/>\n";
  s += "</g>\n";
  s += "<rect x=\"" + Num(left) + "\" y=\"" + Num(top) + "\" width=\"" + Num(pw) + "\" height=\"" + Num(ph) +
       "\" fill=\"none\" stroke=\"#333\" stroke-width=\"1\"/>\n";
  s += "<g font-size=\"" + Num(kTickFont) + "\" fill=\"#222\">\n";
  for (double v : xt.values) {
    s += "<line x1=\"" + Num(px(v)) + "\" y1=\"" + Num(bottom) + "\" x2=\"" + Num(px(v)) + "\" y2=\"" + Num(bottom + 4) + "\" stroke=\"#333\"/>";
    s += "<text x=\"" + Num(px(v)) + "\" y=\"" + Num(bottom + 6 + kTickFont) + "\" text-anchor=\"middle\">" +
         FormatTick(v, xt.decimals) + "</text>\n";
  }
  for (double v : yt.values) {
    s += "<line x1=\"" + Num(left - 4) + "\" y1=\"" + Num(py(v)) + "\" x2=\"" + Num(left) + "\" y2=\"" + Num(py(v)) + "\" stroke=\"#333\"/>";
    s += "<text x=\"" + Num(left - 7) + "\" y=\"" + Num(py(v) + 0.35 * kTickFont) + "\" text-anchor=\"end\">" +
         FormatTick(v, yt.decimals) + "</text>\n";
  }
  s += "</g>\n";
  if (!chart.x_label.empty()) {
    s += "<text x=\"" + Num(left + pw / 2) + "\" y=\"" + Num(h - 8) + "\" font-size=\"" + Num(kLabelFont) +
         "\" text-anchor=\"middle\">" + Escape(chart.x_label) + "</text>\n";
  }
  if (!chart.y_label.empty()) {
    const double yx = 8.0 + kLabelFont * 0.8, yy = top + ph / 2;
    s += "<text transform=\"translate(" + Num(yx) + "," + Num(yy) + ") rotate(-90)\" font-size=\"" +
         Num(kLabelFont) + "\" text-anchor=\"middle\">" + Escape(chart.y_label) + "</text>\n";
  }
  // Data, clipped to the plot area.
  s += "<g clip-path=\"url(#" + clip + ")\">\n";
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const Series& se = chart.series[i];
    const size_t n = std::min(se.x.size(), se.y.size());
    if (se.mark == Mark::kLine) {
      const size_t stride = std::max<size_t>(1, (n + chart.max_points - 1) / std::max<size_t>(1, chart.max_points));
      std::string points;
      points.reserve(n / stride * 14);
      for (size_t k = 0; k < n; k += stride) {
        if (!std::isfinite(se.x[k]) || !std::isfinite(se.y[k])) continue;
        points += Num(px(se.x[k])) + "," + Num(py(se.y[k])) + " ";
      }
      s += "<polyline fill=\"none\" stroke=\"" + colors[i] + "\" stroke-width=\"1.3\" stroke-linejoin=\"round\"" +
           (se.dashed ? std::string(" stroke-dasharray=\"5 3\"") : std::string()) + " points=\"" + points + "\"/>\n";
    } else {
      for (size_t k = 0; k < n; ++k) {
        if (!std::isfinite(se.x[k]) || !std::isfinite(se.y[k])) continue;
        s += "<circle cx=\"" + Num(px(se.x[k])) + "\" cy=\"" + Num(py(se.y[k])) + "\" r=\"3.5\" fill=\"" + colors[i] +
             "\" stroke=\"#fff\" stroke-width=\"0.8\"/>\n";
      }
    }
  }
  s += "</g>\n";
  // Legend.
  s += "<g font-size=\"" + Num(kLegendFont) + "\" fill=\"#222\">\n";
  for (const Item& it : items) {
    const Series& se = chart.series[it.series];
    if (se.mark == Mark::kLine) {
      s += "<line x1=\"" + Num(it.x) + "\" y1=\"" + Num(it.y - 4) + "\" x2=\"" + Num(it.x + 18) + "\" y2=\"" +
           Num(it.y - 4) + "\" stroke=\"" + colors[it.series] + "\" stroke-width=\"2\"" +
           (se.dashed ? std::string(" stroke-dasharray=\"5 3\"") : std::string()) + "/>";
    } else {
      s += "<circle cx=\"" + Num(it.x + 9) + "\" cy=\"" + Num(it.y - 4) + "\" r=\"3.5\" fill=\"" + colors[it.series] + "\"/>";
    }
    s += "<text x=\"" + Num(it.x + 22) + "\" y=\"" + Num(it.y) + "\">" + Escape(se.label) + "</text>\n";
  }
  s += "</g>\n</svg>\n";
  return s;
}

}  // namespace balance::clients::svg
