// Lag-product sums S(k) = sum_{t=k}^{N-1} z_t z_{t-k}^T of one trial, the
// inner kernel of the autocorrelation estimate used by eqs. (8), (9), (21).
// This is the only O(N) work of an estimate, so it is written as a
// register-blocked SIMD kernel (see lag_products.cc); everything downstream
// is O(n_z^3 m).
//
// The kernel is compiled once per x86-64 instruction set, each with a tile
// shaped for that set's vector registers; core/common/simd_isa.h chooses
// which one runs.
#pragma once

#include <Eigen/Core>

#include "core/common/simd_isa.h"

namespace balance::identification {

/// Returns the n_z x n_z(max_lag+1) matrix [S(0), S(1), ..., S(max_lag)],
/// computed by ActiveSimdIsa()'s clone, with
/// S(k) = sum_{t=k}^{N-1} z_t z_{t-k}^T, where z_t^T is row t of `trial`
/// (N x n_z). No normalisation and no mean removal: callers do both.
/// Requires max_lag >= 0 and N > max_lag (checked, InvalidInput otherwise).
Eigen::MatrixXd LagProductSums(const Eigen::Ref<const Eigen::MatrixXd>& trial,
                               int max_lag);

/// The same sums computed by a given clone, so that tests can check every
/// clone the CPU supports. Requires the clone to be supported (InvalidInput
/// on argument "isa" otherwise).
Eigen::MatrixXd LagProductSums(const Eigen::Ref<const Eigen::MatrixXd>& trial,
                               int max_lag, SimdIsa isa);

/// Reference implementation of the same sums: one scalar triple loop per lag,
/// exactly the definition. Used by tests as the independent value and by the
/// benchmark as the baseline.
Eigen::MatrixXd LagProductSumsNaive(
    const Eigen::Ref<const Eigen::MatrixXd>& trial, int max_lag);

}  // namespace balance::identification
