// Angle units shared by the core, the service, the clients and the tests.
#pragma once

#include <numbers>

namespace balance {

/// One degree in radians: `5 * kDegree` is 5 degrees in radians and
/// `angle / kDegree` is an angle in degrees.
inline constexpr double kDegree = std::numbers::pi / 180.0;

}  // namespace balance
