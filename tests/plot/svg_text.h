// Counting in SVG text, for the plot tests.
#pragma once

#include <string>

namespace balance::plot {

/// Non-overlapping occurrences of `needle` in `text`.
inline int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos;
       pos = text.find(needle, pos + needle.size())) {
    ++n;
  }
  return n;
}

}  // namespace balance::plot
