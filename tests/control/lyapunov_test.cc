#include "core/common/eigen_decompositions.h"
#include "core/control/lyapunov.h"

#include <random>

#include <gtest/gtest.h>

#include "core/common/check.h"

namespace balance::control {
namespace {

Eigen::MatrixXd RandomMatrix(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < M.size(); ++i) M.data()[i] = u(rng);
  return M;
}

Eigen::MatrixXd RandomHurwitz(int n, unsigned seed) {
  Eigen::MatrixXd A = RandomMatrix(n, seed);
  const double shift =
      Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
  A.diagonal().array() -= shift + 0.5;
  return A;
}

Eigen::MatrixXd RandomSymmetric(int n, unsigned seed) {
  const Eigen::MatrixXd M = RandomMatrix(n, seed);
  return M * M.transpose();
}

// The residual is computed here directly from the equation; 1e-12 relative
// is ~1e4 eps, generous for n <= 10 well-conditioned problems.
TEST(LyapunovTest, ContinuousBothAlgorithmsSolveTheEquationAndAgree) {
  for (int n : {1, 2, 4, 6, 9}) {
    const Eigen::MatrixXd A = RandomHurwitz(n, 10 + n);
    const Eigen::MatrixXd Q = RandomSymmetric(n, 20 + n);
    const Eigen::MatrixXd Xk = internal::ContinuousLyapunovKronecker(A, Q);
    const Eigen::MatrixXd Xb = internal::ContinuousLyapunovBartelsStewart(A, Q);
    const Eigen::MatrixXd X = SolveContinuousLyapunov(A, Q);
    EXPECT_LE((A.transpose() * Xk + Xk * A + Q).norm(), 1e-12 * Xk.norm()) << n;
    EXPECT_LE((A.transpose() * Xb + Xb * A + Q).norm(), 1e-12 * Xb.norm()) << n;
    EXPECT_LE((Xk - Xb).norm(), 1e-11 * Xk.norm()) << n;
    EXPECT_LE((X - Xk).norm(), 1e-11 * Xk.norm()) << n;
  }
}

TEST(LyapunovTest, DiscreteBothAlgorithmsSolveTheEquationAndAgree) {
  for (int n : {1, 3, 4, 7}) {
    Eigen::MatrixXd A = RandomMatrix(n, 30 + n);
    const double rho =
        Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
    A *= 0.9 / rho;
    const Eigen::MatrixXd Q = RandomSymmetric(n, 40 + n);
    const Eigen::MatrixXd Xk = internal::DiscreteLyapunovKronecker(A, Q);
    const Eigen::MatrixXd Xb = internal::DiscreteLyapunovBartelsStewart(A, Q);
    EXPECT_LE((A.transpose() * Xk * A - Xk + Q).norm(), 1e-12 * Xk.norm()) << n;
    EXPECT_LE((A.transpose() * Xb * A - Xb + Q).norm(), 1e-12 * Xb.norm()) << n;
    EXPECT_LE((Xk - Xb).norm(), 1e-11 * Xk.norm()) << n;
    // Independent value: X = sum_k (A^T)^k Q A^k (series converges, rho=0.9).
    Eigen::MatrixXd series = Eigen::MatrixXd::Zero(n, n), term = Q;
    for (int k = 0; k < 600; ++k) {
      series += term;
      term = A.transpose() * term * A;
    }
    EXPECT_LE((series - Xk).norm(), 1e-10 * Xk.norm()) << n;
  }
}

TEST(LyapunovTest, ScalarClosedForm) {
  Eigen::MatrixXd a(1, 1), q(1, 1);
  a << -2.0;
  q << 3.0;
  EXPECT_NEAR(SolveContinuousLyapunov(a, q)(0, 0), 0.75, 1e-15);  // q/(-2a)
  a << 0.5;
  EXPECT_NEAR(SolveDiscreteLyapunov(a, q)(0, 0), 4.0, 1e-14);  // q/(1-a^2)
}

TEST(LyapunovTest, RejectsBadInputAndSingularEquations) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(SolveContinuousLyapunov(Eigen::MatrixXd(2, 3), A), InvalidInput);
  EXPECT_THROW(SolveContinuousLyapunov(A, Eigen::MatrixXd::Identity(3, 3)), InvalidInput);
  Eigen::MatrixXd asym(2, 2);
  asym << 1, 2, 0, 1;
  EXPECT_THROW(SolveContinuousLyapunov(A, asym), InvalidInput);
  Eigen::MatrixXd nan = A;
  nan(0, 1) = std::nan("");
  EXPECT_THROW(SolveDiscreteLyapunov(nan, A), InvalidInput);
  EXPECT_THROW(SolveContinuousLyapunov(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 0)),
               InvalidInput);
  // lambda_i + lambda_j = 0 (eigenvalues +-1) and lambda_i lambda_j = 1.
  Eigen::MatrixXd saddle(2, 2);
  saddle << 1, 0, 0, -1;
  EXPECT_THROW(SolveContinuousLyapunov(saddle, A), NumericalFailure);
  EXPECT_THROW(SolveDiscreteLyapunov(A, A), NumericalFailure);
  EXPECT_THROW(internal::ContinuousLyapunovBartelsStewart(saddle, A), NumericalFailure);
  EXPECT_THROW(internal::DiscreteLyapunovBartelsStewart(A, A), NumericalFailure);
}

}  // namespace
}  // namespace balance::control
