#include "core/plot/heatmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/plot/svg_text.h"

namespace balance::plot {
namespace {

std::string Text(double x, double y, const std::string& text, const char* anchor, double size,
                 const std::string& extra = "") {
  return "<text x=\"" + Px(x) + "\" y=\"" + Px(y) + "\" font-size=\"" + Px(size) + "\" text-anchor=\"" + anchor +
         "\"" + extra + ">" + Escape(text) + "</text>\n";
}

}  // namespace

std::string RenderHeatmapContent(const Heatmap& p) {
  const size_t rows = p.values.size();
  const size_t cols = rows > 0 ? p.values[0].size() : 0;
  std::string s = "<rect width=\"" + Px(p.width) + "\" height=\"" + Px(p.height) + "\" fill=\"white\"/>\n";
  s += Text(p.width / 2, 16, p.title, "middle", 12, " font-weight=\"bold\"");
  if (rows == 0 || cols == 0) return s;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& row : p.values) {
    for (double v : row) {
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  lo = p.value_min.value_or(std::isfinite(lo) ? lo : 0.0);
  hi = p.value_max.value_or(std::isfinite(hi) ? hi : 1.0);
  if (!(hi > lo)) hi = lo + 1;
  const double gx = 64, gy = 28, gw = p.width - 78, gh = p.height - 72;
  const double cw = gw / static_cast<double>(cols), ch = gh / static_cast<double>(rows);
  const int decimals = std::clamp(p.decimals, 0, 6);
  for (size_t r = 0; r < rows; ++r) {
    for (size_t k = 0; k < cols && k < p.values[r].size(); ++k) {
      const double v = p.values[r][k];
      const double t = (v - lo) / (hi - lo);
      s += "<rect class=\"cell\" x=\"" + Px(gx + k * cw) + "\" y=\"" + Px(gy + r * ch) + "\" width=\"" + Px(cw) +
           "\" height=\"" + Px(ch) + "\" fill=\"" + ScaleColor(ColorScale::kViridis, t) + "\" stroke=\"white\"/>\n";
      char text[32];
      std::snprintf(text, sizeof text, "%.*f", decimals, v);
      s += Text(gx + (k + 0.5) * cw, gy + (r + 0.5) * ch + 4, text, "middle", 11,
                std::string(" fill=\"") + (t > 0.6 ? "black" : "white") + "\"");
    }
    if (r < p.row_labels.size()) s += Text(gx - 4, gy + (r + 0.5) * ch + 4, p.row_labels[r], "end", 10);
  }
  for (size_t k = 0; k < cols && k < p.col_labels.size(); ++k) {
    s += Text(gx + (k + 0.5) * cw, gy + gh + 14, p.col_labels[k], "middle", 10);
  }
  s += Text(gx + gw / 2, gy + gh + 32, p.col_axis_label, "middle", 11);
  s += "<text transform=\"translate(" + Px(12) + "," + Px(gy + gh / 2) + ") rotate(-90)\" font-size=\"11\" "
       "text-anchor=\"middle\">" + Escape(p.row_axis_label) + "</text>\n";
  return s;
}

}  // namespace balance::plot
