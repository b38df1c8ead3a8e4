#include "core/control/lyapunov.h"

#include <complex>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::control {
namespace {

constexpr int kKroneckerMaxStates = 6;

void CheckLyapunovInputs(const char* function, const Eigen::MatrixXd& A,
                         const Eigen::MatrixXd& Q) {
  Require(A.rows() > 0 && A.rows() == A.cols(), function, Argument("A"),
          "must be square and non-empty");
  Require(Q.rows() == A.rows() && Q.cols() == A.rows(), function, Argument("Q"),
          "must have the same size as A");
  Require(AllFinite(A), function, Argument("A"), "must be finite");
  Require(AllFinite(Q), function, Argument("Q"), "must be finite");
  Require((Q - Q.transpose()).norm() <= 1e-10 * std::max(1.0, Q.norm()),
          function, Argument("Q"), "must be symmetric");
}

// Partial-pivoting LU exposes an exactly singular Kronecker operator as a
// (near-)zero pivot; rcond() alone misses the exact-zero case.
bool IsNumericallySingular(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu) {
  const Eigen::VectorXd pivots = lu.matrixLU().diagonal().cwiseAbs();
  const double largest = pivots.maxCoeff();
  return !(largest > 0.0) || !(pivots.minCoeff() > 1e-13 * largest) ||
         !(lu.rcond() > 1e-14);
}

Eigen::MatrixXd Symmetrized(const Eigen::MatrixXd& X) {
  return 0.5 * (X + X.transpose());
}

void CheckSolution(const char* function, const Eigen::MatrixXd& X) {
  if (!AllFinite(X)) {
    throw NumericalFailure(function, "A",
                           "gives a singular equation (its eigenvalues "
                           "violate the uniqueness condition)");
  }
}

// Solves M vec(X) = -vec(Q) for the Kronecker form of a Lyapunov equation and
// returns the symmetrized X; throws NumericalFailure(function, "A",
// singular_rule) when M is numerically singular.
Eigen::MatrixXd SolveVectorizedLyapunov(const Eigen::MatrixXd& M,
                                        const Eigen::MatrixXd& Q,
                                        const char* function,
                                        const char* singular_rule) {
  const Eigen::Index n = Q.rows();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  if (IsNumericallySingular(lu)) {
    throw NumericalFailure(function, "A", singular_rule);
  }
  const Eigen::VectorXd x =
      lu.solve(-Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n));
  return Symmetrized(Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n));
}

}  // namespace

namespace internal {

// vec(A^T X + X A) = (I (x) A^T + A^T (x) I) vec(X), column-major vec.
Eigen::MatrixXd ContinuousLyapunovKronecker(const Eigen::MatrixXd& A,
                                            const Eigen::MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n * n, n * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int row = i + j * n;
      for (int k = 0; k < n; ++k) {
        M(row, k + j * n) += A(k, i);  // (A^T X)(i,j) = sum_k A(k,i) X(k,j)
        M(row, i + k * n) += A(k, j);  // (X A)(i,j)   = sum_k X(i,k) A(k,j)
      }
    }
  }
  return SolveVectorizedLyapunov(
      M, Q, "SolveContinuousLyapunov",
      "gives a singular equation (lambda_i + lambda_j = 0 for some of its "
      "eigenvalues)");
}

// vec(A^T X A - X) = (A^T (x) A^T - I) vec(X).
Eigen::MatrixXd DiscreteLyapunovKronecker(const Eigen::MatrixXd& A,
                                          const Eigen::MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd M(n * n, n * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      for (int l = 0; l < n; ++l) {
        for (int k = 0; k < n; ++k) {
          M(i + j * n, k + l * n) = A(k, i) * A(l, j);
        }
      }
    }
  }
  M.diagonal().array() -= 1.0;
  return SolveVectorizedLyapunov(
      M, Q, "SolveDiscreteLyapunov",
      "gives a singular equation (lambda_i * lambda_j = 1 for some of its "
      "eigenvalues)");
}

// Bartels-Stewart with the complex Schur form A = U T U^H: with
// Y = U^H X U the equation becomes T^H Y + Y T = -U^H Q U, solved column by
// column with lower-triangular systems (T^H + t_jj I) y_j = rhs_j.
Eigen::MatrixXd ContinuousLyapunovBartelsStewart(const Eigen::MatrixXd& A,
                                                 const Eigen::MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  const Eigen::ComplexSchur<Eigen::MatrixXd> schur(A);
  if (schur.info() != Eigen::Success) {
    throw NumericalFailure("SolveContinuousLyapunov: Schur decomposition failed");
  }
  const Eigen::MatrixXcd& U = schur.matrixU();
  const Eigen::MatrixXcd& T = schur.matrixT();
  const Eigen::MatrixXcd Qt = U.adjoint() * Q.cast<std::complex<double>>() * U;
  const Eigen::MatrixXcd Th = T.adjoint();
  Eigen::MatrixXcd Y = Eigen::MatrixXcd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = -Qt.col(j);
    for (int k = 0; k < j; ++k) rhs -= Y.col(k) * T(k, j);
    Eigen::MatrixXcd L = Th;
    L.diagonal().array() += T(j, j);
    for (int i = 0; i < n; ++i) {
      if (std::abs(L(i, i)) <= 1e-14 * (1.0 + A.norm())) {
        throw NumericalFailure(
            "SolveContinuousLyapunov", "A",
            "gives a singular equation (lambda_i + lambda_j = 0 for some of "
            "its eigenvalues)");
      }
    }
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  const Eigen::MatrixXd X = (U * Y * U.adjoint()).real();
  CheckSolution("SolveContinuousLyapunov", X);
  return Symmetrized(X);
}

// Same substitution: T^H Y T - Y = -U^H Q U, column j:
// (t_jj T^H - I) y_j = -q_j - T^H sum_{k<j} y_k t_kj.
Eigen::MatrixXd DiscreteLyapunovBartelsStewart(const Eigen::MatrixXd& A,
                                               const Eigen::MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  const Eigen::ComplexSchur<Eigen::MatrixXd> schur(A);
  if (schur.info() != Eigen::Success) {
    throw NumericalFailure("SolveDiscreteLyapunov: Schur decomposition failed");
  }
  const Eigen::MatrixXcd& U = schur.matrixU();
  const Eigen::MatrixXcd& T = schur.matrixT();
  const Eigen::MatrixXcd Qt = U.adjoint() * Q.cast<std::complex<double>>() * U;
  const Eigen::MatrixXcd Th = T.adjoint();
  Eigen::MatrixXcd Y = Eigen::MatrixXcd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(n);
    for (int k = 0; k < j; ++k) acc += Y.col(k) * T(k, j);
    const Eigen::VectorXcd rhs = -Qt.col(j) - Th * acc;
    Eigen::MatrixXcd L = T(j, j) * Th;
    L.diagonal().array() -= 1.0;
    for (int i = 0; i < n; ++i) {
      if (std::abs(L(i, i)) <= 1e-14) {
        throw NumericalFailure(
            "SolveDiscreteLyapunov", "A",
            "gives a singular equation (lambda_i * lambda_j = 1 for some of "
            "its eigenvalues)");
      }
    }
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  const Eigen::MatrixXd X = (U * Y * U.adjoint()).real();
  CheckSolution("SolveDiscreteLyapunov", X);
  return Symmetrized(X);
}

}  // namespace internal

Eigen::MatrixXd SolveContinuousLyapunov(
    const Eigen::Ref<const Eigen::MatrixXd>& A,
    const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  const Eigen::MatrixXd a = A;
  const Eigen::MatrixXd q = Q;
  CheckLyapunovInputs("SolveContinuousLyapunov", a, q);
  Eigen::MatrixXd X = a.rows() <= kKroneckerMaxStates
                          ? internal::ContinuousLyapunovKronecker(a, q)
                          : internal::ContinuousLyapunovBartelsStewart(a, q);
  CheckSolution("SolveContinuousLyapunov", X);
  return X;
}

Eigen::MatrixXd SolveDiscreteLyapunov(
    const Eigen::Ref<const Eigen::MatrixXd>& A,
    const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  const Eigen::MatrixXd a = A;
  const Eigen::MatrixXd q = Q;
  CheckLyapunovInputs("SolveDiscreteLyapunov", a, q);
  Eigen::MatrixXd X = a.rows() <= kKroneckerMaxStates
                          ? internal::DiscreteLyapunovKronecker(a, q)
                          : internal::DiscreteLyapunovBartelsStewart(a, q);
  CheckSolution("SolveDiscreteLyapunov", X);
  return X;
}

}  // namespace balance::control
