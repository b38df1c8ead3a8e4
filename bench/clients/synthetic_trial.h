// A 4-channel AR(1) trial as CSV text, the shape of a sway recording
// (time column + 4 channels, 6 significant digits, like force-plate and
// IMU exports): the input of the parse benchmark and the cohort generator.
#pragma once

#include <cstdio>
#include <random>
#include <string>

namespace balance::clients::bench {

inline std::string SyntheticTrialCsv(size_t samples, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double x[4] = {0, 0, 0, 0};
  std::string text = "time[s],q1[rad],q2[rad],dq1[rad/s],dq2[rad/s]\n";
  text.reserve(samples * 48);
  char line[160];
  for (size_t t = 0; t < samples; ++t) {
    const double w[4] = {normal(rng), normal(rng), normal(rng), normal(rng)};
    x[0] = 0.95 * x[0] + 0.1 * x[1] + w[0];
    x[1] = -0.05 * x[0] + 0.9 * x[1] + w[1];
    x[2] = 0.8 * x[2] + 0.2 * x[3] + w[2];
    x[3] = -0.1 * x[2] + 0.85 * x[3] + w[3];
    const int n = std::snprintf(line, sizeof(line), "%.2f,%.6g,%.6g,%.6g,%.6g\n", 0.01 * static_cast<double>(t),
                                x[0] * 1e-2, x[1] * 1e-2, x[2] * 1e-1, x[3] * 1e-1);
    text.append(line, static_cast<size_t>(n));
  }
  return text;
}

}  // namespace balance::clients::bench
