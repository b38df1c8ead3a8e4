#include "core/common/simd_isa.h"

#include <cstdlib>
#include <string_view>

namespace balance {
namespace {

constexpr SimdIsa kAll[] = {SimdIsa::kBaseline, SimdIsa::kAvx2,
                            SimdIsa::kAvx512};

SimdIsa BestSupported() {
  if (SimdIsaSupported(SimdIsa::kAvx512)) return SimdIsa::kAvx512;
  if (SimdIsaSupported(SimdIsa::kAvx2)) return SimdIsa::kAvx2;
  return SimdIsa::kBaseline;
}

SimdIsa ChooseIsa() {
  const char* forced = std::getenv("BALANCE_ID_ISA");
  if (forced != nullptr) {
    for (SimdIsa isa : kAll) {
      // A clone the CPU lacks would fault; the best supported one runs
      // instead and ActiveSimdIsa() says which.
      if (std::string_view(forced) == SimdIsaName(isa) &&
          SimdIsaSupported(isa))
        return isa;
    }
  }
  return BestSupported();
}

}  // namespace

const char* SimdIsaName(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::kBaseline: return "sse2";
    case SimdIsa::kAvx2: return "avx2";
    case SimdIsa::kAvx512: return "avx512";
  }
  return "unknown";
}

bool SimdIsaSupported(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::kBaseline: return true;
    case SimdIsa::kAvx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case SimdIsa::kAvx512: return __builtin_cpu_supports("avx512f");
  }
  return false;
}

std::vector<SimdIsa> SupportedSimdIsas() {
  std::vector<SimdIsa> isas;
  for (SimdIsa isa : kAll) {
    if (SimdIsaSupported(isa)) isas.push_back(isa);
  }
  return isas;
}

SimdIsa ActiveSimdIsa() {
  static const SimdIsa active = ChooseIsa();
  return active;
}

}  // namespace balance
