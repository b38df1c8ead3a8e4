// Chebyshev collocation of the infinitesimal generator of eq. (3) in
// dimensionless time (Breda, Maset & Vermiglio, SIAM J. Sci. Comput. 2005),
// written for the scalar second-order equation so that the matrix has size
// N + 1 instead of 2 (N + 1).
#pragma once

#include <Eigen/Core>

namespace balance::delay::internal {

/// Small dense matrices without heap allocation (N <= 64).
using CollocationMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 65, 65>;

/// Chebyshev differentiation matrix on the nodes s_j = (cos(j pi/N) - 1)/2
/// of [-1, 0] (Trefethen, Spectral Methods in MATLAB, cheb.m, scaled by 2).
CollocationMatrix ChebyshevDifferentiation(int intervals);

/// Matrix M (size N+1) whose eigenvalues approximate the roots mu of
/// D~(mu) = mu^2 - a~ + (p~ + d~ mu) e^{-mu}. The eigenfunction phi(s) =
/// e^{mu s} is represented by its values at the nodes, phi' = D_N phi:
///  - rows j >= 1: phi'(s_j) = mu phi(s_j)            (generator: d/ds);
///  - row 0, eq. (3) at s = 0: mu phi'(0) = a~ phi(0) - p~ phi(-1)
///    - d~ phi'(-1), with phi'(0) = D_00 phi_0 + D_0R phi_R and
///    mu phi_R = D_R phi eliminated, so
///      mu phi_0 = [a~ e_0 - p~ e_N - d~ D_N - D_0R D_R] phi / D_00.
CollocationMatrix CollocationGeneratorMatrix(double a, double p, double d,
                                             int intervals);  // N in [4, 64]

/// An upper Hessenberg matrix similar to CollocationGeneratorMatrix (same
/// eigenvalues), H = Q^T M Q. Only row 0 of M depends on (a~, p~, d~), and
/// the Householder reduction of the constant rows fixes e_0 (Q e_0 = e_0),
/// so Q and Q^T M_rows>=1 Q are computed once per N and a call only forms
/// row 0 = r(a~, p~, d~)^T Q, r linear in the coefficients: O(N) work
/// instead of an O(N^3) reduction.
CollocationMatrix CollocationHessenbergMatrix(double a, double p, double d,
                                              int intervals);  // N in [4, 64]

}  // namespace balance::delay::internal
