// Lag-product sums S(k) = sum_{t=k}^{N-1} z_t z_{t-k}^T of one trial, the
// inner kernel of the autocorrelation estimate used by eqs. (8), (9), (21).
// This is the only O(N) work of an estimate, so it is written as a
// register-blocked SIMD kernel (see lag_products.cc); everything downstream
// is O(n_z^3 m).
//
// The kernel is compiled once per x86-64 instruction set, each with a tile
// shaped for that set's vector registers, and the best one the CPU supports
// runs. The environment variable BALANCE_ID_ISA=sse2|avx2|avx512, read once
// at the first call, forces a clone (benchmarks of an older CPU's clone on
// a newer one); a clone the CPU lacks is never run, the best supported one
// runs instead and LagProductActiveIsa() reports which.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace balance::identification {

/// The instruction-set clones of the lag-product kernel.
enum class LagProductIsa {
  kBaseline,  ///< SSE2, every x86-64 CPU: 2 doubles per vector, 16 registers.
  kAvx2,      ///< AVX2 + FMA: 4 doubles per vector, 16 registers.
  kAvx512,    ///< AVX-512F: 8 doubles per vector, 32 registers.
};

/// "sse2", "avx2" or "avx512" (the BALANCE_ID_ISA spelling).
const char* LagProductIsaName(LagProductIsa isa);

/// The clones this CPU can run, baseline first.
std::vector<LagProductIsa> LagProductSupportedIsas();

/// The clone LagProductSums(trial, max_lag) runs: BALANCE_ID_ISA if set to a
/// supported clone, else the best supported one. Fixed at the first call.
LagProductIsa LagProductActiveIsa();

/// Returns the n_z x n_z(max_lag+1) matrix [S(0), S(1), ..., S(max_lag)] with
/// S(k) = sum_{t=k}^{N-1} z_t z_{t-k}^T, where z_t^T is row t of `trial`
/// (N x n_z). No normalisation and no mean removal: callers do both.
/// Requires max_lag >= 0 and N > max_lag (checked, InvalidInput otherwise).
Eigen::MatrixXd LagProductSums(const Eigen::Ref<const Eigen::MatrixXd>& trial,
                               int max_lag);

/// The same sums computed by a given clone, so that tests can check every
/// clone the CPU supports. Requires the clone to be supported (InvalidInput
/// on argument "isa" otherwise).
Eigen::MatrixXd LagProductSums(const Eigen::Ref<const Eigen::MatrixXd>& trial,
                               int max_lag, LagProductIsa isa);

/// Reference implementation of the same sums: one scalar triple loop per lag,
/// exactly the definition. Used by tests as the independent value and by the
/// benchmark as the baseline.
Eigen::MatrixXd LagProductSumsNaive(
    const Eigen::Ref<const Eigen::MatrixXd>& trial, int max_lag);

}  // namespace balance::identification
