// The x86-64 instruction sets that the core's hot kernels are compiled for,
// and which of them runs.
//
// Each SIMD kernel (lag-product sums, the ML E-step pass) is compiled once
// per set and the best one the CPU supports runs. The environment variable
// BALANCE_ID_ISA=sse2|avx2|avx512, read once at the first call, forces a
// clone (benchmarks of an older CPU's clone on a newer one); a clone the CPU
// lacks is never run, the best supported one runs instead and
// ActiveSimdIsa() reports which.
#pragma once

#include <vector>

namespace balance {

/// The instruction-set clones of the core's SIMD kernels.
enum class SimdIsa {
  kBaseline,  ///< SSE2, every x86-64 CPU: 2 doubles per vector, 16 registers.
  kAvx2,      ///< AVX2 + FMA: 4 doubles per vector, 16 registers.
  kAvx512,    ///< AVX-512F: 8 doubles per vector, 32 registers.
};

/// "sse2", "avx2" or "avx512" (the BALANCE_ID_ISA spelling).
const char* SimdIsaName(SimdIsa isa);

/// Whether this CPU can run the clone.
bool SimdIsaSupported(SimdIsa isa);

/// The clones this CPU can run, baseline first.
std::vector<SimdIsa> SupportedSimdIsas();

/// The clone the kernels run: BALANCE_ID_ISA if set to a supported clone,
/// else the best supported one. Fixed at the first call.
SimdIsa ActiveSimdIsa();

}  // namespace balance
