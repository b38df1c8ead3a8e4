// Small text helpers the clients share.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <numbers>
#include <string>

namespace balance::clients {

/// Degrees in one radian, for tables and charts in degrees.
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

/// `s` in lower case (ASCII), for case-insensitive names and units.
inline std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// `v` with 17 significant digits: reads back as the same double.
inline std::string Exact(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

}  // namespace balance::clients
