#include "core/strategy/delay_spectrum.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::strategy {

namespace {

// Chebyshev differentiation matrix on x_j = cos(pi j / N) (Trefethen,
// Spectral Methods in MATLAB, cheb.m).
Eigen::MatrixXd ChebyshevDifferentiation(int N) {
  Eigen::VectorXd x(N + 1), c(N + 1);
  for (int j = 0; j <= N; ++j) {
    x(j) = std::cos(std::numbers::pi * j / N);
    c(j) = ((j == 0 || j == N) ? 2.0 : 1.0) * ((j % 2 == 0) ? 1.0 : -1.0);
  }
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(N + 1, N + 1);
  for (int i = 0; i <= N; ++i) {
    for (int j = 0; j <= N; ++j) {
      if (i != j) D(i, j) = (c(i) / c(j)) / (x(i) - x(j));
    }
  }
  for (int i = 0; i <= N; ++i) D(i, i) = -D.row(i).sum();  // negative sum trick
  return D;
}

}  // namespace

Eigen::VectorXcd DelayedCharacteristicRoots(const Eigen::Ref<const Eigen::MatrixXd>& A0,
                                            const Eigen::Ref<const Eigen::MatrixXd>& A1,
                                            double tau, int nodes) {
  const char* fn = "DelayedCharacteristicRoots";
  Require(A0.rows() > 0 && A0.rows() == A0.cols(), fn, Argument("A0"),
          "must be square and non-empty");
  Require(A1.rows() == A0.rows() && A1.cols() == A0.cols(), fn, Argument("A1"),
          "must have the size of A0");
  Require(AllFinite(A0), fn, Argument("A0"), "must be finite");
  Require(AllFinite(A1), fn, Argument("A1"), "must be finite");
  Require(std::isfinite(tau) && tau >= 0.0, fn, Argument("tau"),
          "must be finite and >= 0");
  Require(nodes >= 4 && nodes <= 200, fn, Argument("nodes"),
          "must be in [4, 200]");
  const Eigen::Index n = A0.rows();
  Eigen::VectorXcd roots;
  if (tau == 0.0) {
    const Eigen::MatrixXd undelayed = A0 + A1;  // a plain matrix: the shared EigenSolver
    roots = Eigen::EigenSolver<Eigen::MatrixXd>(undelayed, false).eigenvalues();
  } else {
    const int N = nodes;
    // theta_j = tau (x_j - 1) / 2 maps [-1, 1] onto [-tau, 0]; theta_0 = 0.
    const Eigen::MatrixXd D = ChebyshevDifferentiation(N) * (2.0 / tau);
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n * (N + 1), n * (N + 1));
    G.block(0, 0, n, n) = A0;      // x'(0) = A0 x(0) + A1 x(-tau)
    G.block(0, n * N, n, n) = A1;
    for (int i = 1; i <= N; ++i) {
      for (int j = 0; j <= N; ++j) {
        G.block(n * i, n * j, n, n) = D(i, j) * Eigen::MatrixXd::Identity(n, n);
      }
    }
    roots = Eigen::EigenSolver<Eigen::MatrixXd>(G, false).eigenvalues();
  }
  std::vector<std::complex<double>> sorted(roots.data(), roots.data() + roots.size());
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.real() > b.real(); });
  return Eigen::Map<Eigen::VectorXcd>(sorted.data(), static_cast<Eigen::Index>(sorted.size()));
}

double DelayedSpectralAbscissa(const Eigen::Ref<const Eigen::MatrixXd>& A0,
                               const Eigen::Ref<const Eigen::MatrixXd>& A1,
                               double tau, int nodes) {
  return DelayedCharacteristicRoots(A0, A1, tau, nodes)(0).real();
}

}  // namespace balance::strategy
