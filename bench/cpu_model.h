// The CPU's model name, printed beside every benchmark figure.
#pragma once

#include <fstream>
#include <string>

namespace balance::bench {

inline std::string CpuModel() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

}  // namespace balance::bench
