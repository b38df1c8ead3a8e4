// Conversion of the units found in recording headers to SI.
#pragma once

#include <string>

namespace balance::clients {

/// Factor and SI unit for `unit` (case as written; "cm" -> 0.01 "m",
/// "deg" -> pi/180 "rad", ...). Units it does not know, and SI units, map
/// to themselves with factor 1.
struct SiConversion {
  double factor = 1.0;
  std::string unit;
};
SiConversion ToSi(const std::string& unit);

}  // namespace balance::clients
