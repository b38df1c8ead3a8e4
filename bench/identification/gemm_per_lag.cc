// Compiled once per instruction set (CMake: -DBID_GEMM_NAME=... and the
// ISA's -m flags). Eigen's namespace is renamed per compilation so that its
// templates, instantiated here for a wider ISA, cannot be merged by the
// linker with the baseline-ISA instantiations of the rest of the binary
// (whose layout and alignment assumptions differ); only plain pointers
// cross this file's interface.
#define Eigen BID_GEMM_EIGEN_NAMESPACE
#include <Eigen/Core>

#include "bench/identification/gemm_per_lag.h"

namespace balance::identification::bench {

void BID_GEMM_NAME(const double* z, long rows, long n, int max_lag, double* out) {
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Map<const Matrix> trial(z, rows, n);
  const Matrix centered = trial.rowwise() - trial.colwise().mean();
  Eigen::Map<Matrix> sums(out, n, n * (max_lag + 1));
  for (int k = 0; k <= max_lag; ++k) {
    sums.middleCols(k * n, n).noalias() =
        centered.bottomRows(rows - k).transpose() * centered.topRows(rows - k);
  }
}

const char* BID_GEMM_SIMD_NAME() { return Eigen::SimdInstructionSetsInUse(); }

}  // namespace balance::identification::bench
