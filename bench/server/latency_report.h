// Round-trip timing shared by the server benchmarks: warm up, time n calls,
// print p50/p90/p99 and return the p50 (0 when a call failed).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <vector>

namespace balance::bench {

/// `call(i)` is the i-th timed call (negative i: warm-up); false = failed.
inline double ReportLatency(const char* name, int n, int warmup,
                            const std::function<bool(int)>& call) {
  using Clock = std::chrono::steady_clock;
  for (int i = 0; i < warmup; ++i) call(-1 - i);  // connections, caches
  std::vector<double> ms;
  ms.reserve(n);
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    if (!call(i)) {
      std::printf("%-52s FAILED\n", name);
      return 0;
    }
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  auto q = [&](double p) { return ms[std::min<size_t>(ms.size() - 1, p * ms.size())]; };
  std::printf("%-52s p50 %8.3f ms  p90 %8.3f ms  p99 %8.3f ms  (n=%d)\n", name, q(0.5), q(0.9),
              q(0.99), n);
  return q(0.5);
}

}  // namespace balance::bench
