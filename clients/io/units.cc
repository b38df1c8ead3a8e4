#include "clients/io/units.h"

#include <map>
#include <numbers>

namespace balance::clients {

SiConversion ToSi(const std::string& unit) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  static const std::map<std::string, SiConversion> kTable = {
      {"cm", {0.01, "m"}},         {"mm", {0.001, "m"}},
      {"deg", {kDeg, "rad"}},      {"°", {kDeg, "rad"}},
      {"deg/s", {kDeg, "rad/s"}},  {"°/s", {kDeg, "rad/s"}},
      {"g", {9.80665, "m/s^2"}},   {"ms", {0.001, "s"}},
      {"m/s²", {1.0, "m/s^2"}},    {"m/s2", {1.0, "m/s^2"}},
      {"mm/s", {0.001, "m/s"}},    {"cm/s", {0.01, "m/s"}},
  };
  const auto it = kTable.find(unit);
  if (it != kTable.end()) return it->second;
  return {1.0, unit};
}

}  // namespace balance::clients
