// The "numpy-like" baseline of bench_identification: one matrix product per
// lag, z[k:].T @ z[:N-k] on the centred trial, as numpy/MATLAB code would
// write it, with Eigen's GEMM compiled for SSE2, AVX2+FMA or AVX-512 so that
// each lag-product clone is compared with a baseline vectorised for the same
// instruction set (gemm_per_lag.cc, built once per ISA).
#pragma once

namespace balance::identification::bench {

/// out (n x n(max_lag+1), column-major, [S(0) .. S(max_lag)]) gets
/// S(k) = sum_{t=k}^{N-1} c_t c_{t-k}^T of the centred trial c = z - mean;
/// z is column-major rows x n.
using GemmPerLagSums = void (*)(const double* z, long rows, long n, int max_lag,
                                double* out);

void GemmPerLagSumsSse2(const double* z, long rows, long n, int max_lag, double* out);
void GemmPerLagSumsAvx2(const double* z, long rows, long n, int max_lag, double* out);
void GemmPerLagSumsAvx512(const double* z, long rows, long n, int max_lag, double* out);

/// Eigen::SimdInstructionSetsInUse() of each compilation.
const char* GemmPerLagSimdSse2();
const char* GemmPerLagSimdAvx2();
const char* GemmPerLagSimdAvx512();

}  // namespace balance::identification::bench
