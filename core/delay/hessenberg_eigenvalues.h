// Eigenvalues of a small real upper Hessenberg matrix by the Francis
// double-shift QR iteration (Golub & Van Loan, Matrix Computations, 4th ed.,
// Alg. 7.5.2, with the deflation and exceptional shifts of EISPACK hqr),
// eigenvalues only. Why not Eigen::EigenSolver: for the 9 x 9 collocation
// matrix of rightmost_roots.cc its generic block Householder updates took
// ~75 % of a certified root search; this loop on a matrix that is already
// Hessenberg (collocation.h precomputes the reduction) does the same
// arithmetic without the overhead (docs/delay.md, Benchmarks).
#pragma once

#include <complex>

#include "core/delay/collocation.h"

namespace balance::delay::internal {

/// Overwrites `h` (n x n, n <= 65, upper Hessenberg: entries below the first
/// subdiagonal are ignored and treated as zero) and writes its n eigenvalues
/// to `values` (complex pairs adjacent, negative imaginary part first).
/// Returns false if some eigenvalue did not converge within 30 iterations
/// per eigenvalue (callers then fall back to Eigen::EigenSolver).
bool HessenbergEigenvalues(CollocationMatrix* h, std::complex<double>* values);

}  // namespace balance::delay::internal
