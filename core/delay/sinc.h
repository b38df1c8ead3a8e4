// sin(w)/w without cancellation near w = 0, for the small-w forms of the
// D-subdivision curves (stability boundary, node-spiral line).
#pragma once

#include <cmath>

namespace balance::delay::internal {

inline double Sinc(double w) {
  return std::fabs(w) < 1e-4 ? 1.0 - w * w / 6.0 : std::sin(w) / w;
}

}  // namespace balance::delay::internal
