// Number formatting shared by the Markdown writers of the reproduction tool.
#pragma once

#include <cstdio>
#include <string>

namespace balance::reproduction {

inline std::string Fmt(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, v);
  return buffer;
}
/// A fraction in percent, one decimal ("0.405" -> "40.5").
inline std::string Pct(double fraction) { return Fmt("%.1f", 100.0 * fraction); }
inline std::string PctSd(double mean, double sd) { return Pct(mean) + " ± " + Pct(sd); }

}  // namespace balance::reproduction
