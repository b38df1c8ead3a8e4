// Text helpers shared by every SVG writer of bid_plot: "nice number" ticks,
// tick labels, escaping, a text width estimate and the colour palettes.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace balance::plot {

/// Tick positions at 1, 2 or 5 x 10^k spacing ("nice numbers", Heckbert,
/// Graphics Gems 1990) covering [lo, hi] with about `target` intervals.
struct Ticks {
  std::vector<double> values;
  double step = 1.0;
  /// Decimals that print every tick exactly (0 for steps >= 1).
  int decimals = 0;
};
Ticks NiceTicks(double lo, double hi, int target);

/// A tick value with `decimals` decimals, "-0" printed as "0", U+2212 minus.
std::string FormatTick(double value, int decimals);

/// Text escaped for SVG/HTML character data and attribute values.
std::string Escape(std::string_view text);

/// Width in px of `text` at `font` px: 0.6 em per character (combining
/// diacritics take none), wider than Helvetica's ~0.56 em average, so
/// spacing computed from it never lets labels touch.
double TextWidth(std::string_view text, double font);

/// A coordinate with one decimal (SVG attribute values).
std::string Px(double v);

/// The categorical palette (Okabe & Ito's colour-blind-safe set), cycled.
const std::string& PaletteColor(size_t index);

/// Sequential colour scales, t in [0, 1] (clamped; NaN maps to 1).
enum class ColorScale {
  kViridis,  ///< dark purple -> yellow (heat maps with printed numbers)
  kBlues,    ///< light -> dark blue (shading under curves and marks)
};
std::string ScaleColor(ColorScale scale, double t);

}  // namespace balance::plot
