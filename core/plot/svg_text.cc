#include "core/plot/svg_text.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace balance::plot {
namespace {

double NiceNumber(double x, bool round) {
  const double exponent = std::floor(std::log10(x));
  const double fraction = x / std::pow(10.0, exponent);
  double nice;
  if (round) nice = fraction < 1.5 ? 1 : fraction < 3 ? 2 : fraction < 7 ? 5 : 10;
  else nice = fraction <= 1 ? 1 : fraction <= 2 ? 2 : fraction <= 5 ? 5 : 10;
  return nice * std::pow(10.0, exponent);
}

using Rgb = std::array<double, 3>;

std::string Interpolate(const Rgb* stops, size_t count, double t) {
  t = std::clamp(std::isfinite(t) ? t : 1.0, 0.0, 1.0);
  const double s = t * static_cast<double>(count - 1);
  const size_t i = std::min<size_t>(static_cast<size_t>(s), count - 2);
  const double f = s - static_cast<double>(i);
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x",
                static_cast<int>(std::lround(stops[i][0] + f * (stops[i + 1][0] - stops[i][0]))),
                static_cast<int>(std::lround(stops[i][1] + f * (stops[i + 1][1] - stops[i][1]))),
                static_cast<int>(std::lround(stops[i][2] + f * (stops[i + 1][2] - stops[i][2]))));
  return buffer;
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
  if (s.find_first_not_of("-0.") == std::string::npos) return s.size() > 1 && s[0] == '-' ? s.substr(1) : s;
  if (s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

std::string Escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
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

double TextWidth(std::string_view text, double font) {
  size_t glyphs = 0;
  for (unsigned char c : text) {
    // UTF-8 lead bytes, but not those of combining diacritics U+0300-U+036F
    // (0xCC, 0xCD: the hat of p-hat takes no width of its own).
    glyphs += (c & 0xC0) != 0x80 && c != 0xCC && c != 0xCD;
  }
  return 0.6 * font * static_cast<double>(glyphs);
}

std::string Px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

const std::string& PaletteColor(size_t index) {
  static const std::string kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};
  return kPalette[index % (sizeof kPalette / sizeof kPalette[0])];
}

std::string ScaleColor(ColorScale scale, double t) {
  static constexpr Rgb kViridis[] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  // ColorBrewer "Blues" (Harrower & Brewer 2003), light to dark.
  static constexpr Rgb kBlues[] = {{239, 243, 255}, {189, 215, 231}, {107, 174, 214}, {49, 130, 189}, {8, 81, 156}};
  return scale == ColorScale::kViridis ? Interpolate(kViridis, 5, t) : Interpolate(kBlues, 5, t);
}

}  // namespace balance::plot
