#include "core/control/lqr.h"

#include <cmath>
#include <complex>
#include <limits>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/control/lyapunov.h"

namespace balance::control {
namespace {

using Eigen::MatrixXd;
using Eigen::MatrixXcd;
using Eigen::VectorXcd;

// Relative tolerance for the symmetry / definiteness / rank tests on the
// inputs: well above round-off of O(1e-16 * ||.||), well below any
// physically meaningful asymmetry.
constexpr double kStructureTolerance = 1e-10;

struct ValidatedProblem {
  MatrixXd A, B, Q, R;
  Eigen::LLT<MatrixXd> r_llt;
  MatrixXd G;  // B R^{-1} B^T
};

bool IsSymmetric(const MatrixXd& M) {
  return (M - M.transpose()).norm() <=
         kStructureTolerance * std::max(1.0, M.norm());
}

// Smallest singular value of [A - lambda I, X] (stacked horizontally when
// horizontal, else vertically); real arithmetic for real lambda (cheaper).
double PbhSmallestSingularValue(const MatrixXd& A, const MatrixXd& X,
                                std::complex<double> lambda, bool horizontal) {
  const auto n = A.rows();
  if (lambda.imag() == 0.0) {
    MatrixXd shifted = A;
    shifted.diagonal().array() -= lambda.real();
    MatrixXd pencil = horizontal ? MatrixXd(n, n + X.cols()) : MatrixXd(n + X.rows(), n);
    pencil << shifted, X;  // the comma initializer places X right of or below
    return Eigen::JacobiSVD<MatrixXd>(pencil).singularValues()(n - 1);
  }
  MatrixXcd shifted = A.cast<std::complex<double>>();
  shifted.diagonal().array() -= lambda;
  MatrixXcd pencil = horizontal ? MatrixXcd(n, n + X.cols()) : MatrixXcd(n + X.rows(), n);
  pencil << shifted, X.cast<std::complex<double>>();
  return Eigen::JacobiSVD<MatrixXcd>(pencil).singularValues()(n - 1);
}

// PBH test: rank [A - lambda I, B] = n for every eigenvalue lambda of A in
// the closed unstable region.
bool IsStabilizable(const MatrixXd& A, const VectorXcd& eigenvalues, const MatrixXd& B,
                    bool discrete) {
  const double scale = std::max(1.0, std::max(A.norm(), B.norm()));
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    const std::complex<double> lambda = eigenvalues(i);
    const bool unstable = discrete ? std::abs(lambda) >= 1.0 - 1e-12
                                   : lambda.real() >= -1e-12 * scale;
    if (unstable && PbhSmallestSingularValue(A, B, lambda, true) <= kStructureTolerance * scale) {
      return false;
    }
  }
  return true;
}

// PBH test for observability of (Q, A) at eigenvalues of A on the
// imaginary axis (continuous) or the unit circle (discrete).
bool HasNoUnobservableMarginalMode(const MatrixXd& A, const VectorXcd& eigenvalues,
                                   const MatrixXd& Q, bool discrete) {
  const double scale = std::max(1.0, std::max(A.norm(), Q.norm()));
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    const std::complex<double> lambda = eigenvalues(i);
    const bool marginal = discrete ? std::abs(std::abs(lambda) - 1.0) <= 1e-9
                                   : std::abs(lambda.real()) <= 1e-9 * scale;
    if (marginal && PbhSmallestSingularValue(A, Q, lambda, false) <= kStructureTolerance * scale) {
      return false;
    }
  }
  return true;
}

ValidatedProblem Validate(const char* function,
                          const Eigen::Ref<const MatrixXd>& A,
                          const Eigen::Ref<const MatrixXd>& B,
                          const Eigen::Ref<const MatrixXd>& Q,
                          const Eigen::Ref<const MatrixXd>& R, bool discrete) {
  const auto n = A.rows();
  Require(n > 0 && A.cols() == n, function, Argument("A"),
          "must be square and non-empty");
  Require(B.rows() == n && B.cols() > 0, function, Argument("B"),
          "must have as many rows as A and at least one column");
  Require(Q.rows() == n && Q.cols() == n, function, Argument("Q"),
          "must be n_x x n_x (the size of A)");
  Require(R.rows() == B.cols() && R.cols() == B.cols(), function, Argument("R"),
          "must be n_u x n_u (n_u = columns of B)");
  Require(AllFinite(A), function, Argument("A"), "must be finite");
  Require(AllFinite(B), function, Argument("B"), "must be finite");
  Require(AllFinite(Q), function, Argument("Q"), "must be finite");
  Require(AllFinite(R), function, Argument("R"), "must be finite");
  ValidatedProblem p{A, B, Q, R, {}, {}};
  Require(IsSymmetric(p.Q), function, Argument("Q"), "must be symmetric");
  Require(IsSymmetric(p.R), function, Argument("R"), "must be symmetric");
  p.Q = 0.5 * (p.Q + p.Q.transpose());
  p.R = 0.5 * (p.R + p.R.transpose());
  // Pivoted LDL^T: Q >= 0 iff no pivot is (significantly) negative.
  const Eigen::LDLT<MatrixXd> q_ldlt(p.Q);
  Require(q_ldlt.info() == Eigen::Success &&
              q_ldlt.vectorD().minCoeff() >=
                  -kStructureTolerance * std::max(1.0, p.Q.norm()),
          function, Argument("Q"), "must be positive semi-definite");
  p.r_llt.compute(p.R);
  const Eigen::VectorXd r_diag = p.r_llt.matrixLLT().diagonal();
  Require(p.r_llt.info() == Eigen::Success && r_diag.minCoeff() > 0.0 &&
              r_diag.minCoeff() * r_diag.minCoeff() >
                  1e-14 * p.R.diagonal().maxCoeff(),
          function, Argument("R"), "must be positive definite");
  const Eigen::EigenSolver<MatrixXd> a_eig(p.A, /*computeEigenvectors=*/false);
  Require(a_eig.info() == Eigen::Success, function, Argument("A"),
          "has eigenvalues that could not be computed");
  // The pair conditions name the second matrix: B (or Q) is what must
  // reach (or see) the offending mode of A.
  Require(IsStabilizable(p.A, a_eig.eigenvalues(), p.B, discrete), function,
          Argument("B"),
          "must make (A, B) stabilizable (PBH rank test failed for a mode ",
          discrete ? "outside the unit circle)"
                   : "in the closed right half-plane)");
  Require(
      HasNoUnobservableMarginalMode(p.A, a_eig.eigenvalues(), p.Q, discrete),
      function, Argument("Q"), "must leave (Q, A) no unobservable mode on the ",
      discrete ? "unit circle" : "imaginary axis");
  p.G = p.B * p.r_llt.solve(p.B.transpose());
  p.G = 0.5 * (p.G + p.G.transpose());
  return p;
}

double RelativeNorm(const MatrixXd& residual, const MatrixXd& P) {
  const double p_norm = P.norm();
  return residual.norm() / (p_norm > 0.0 ? p_norm : 1.0);
}

MatrixXd CareResidual(const ValidatedProblem& p, const MatrixXd& P) {
  MatrixXd res = p.A.transpose() * P + P * p.A - P * p.G * P + p.Q;
  return 0.5 * (res + res.transpose());
}

MatrixXd DareGain(const ValidatedProblem& p, const MatrixXd& P) {
  const MatrixXd S = p.R + p.B.transpose() * P * p.B;
  return S.llt().solve(p.B.transpose() * P * p.A);
}

MatrixXd DareResidual(const ValidatedProblem& p, const MatrixXd& P) {
  const MatrixXd K = DareGain(p, P);
  MatrixXd res = p.A.transpose() * P * p.A - P -
                 (p.A.transpose() * P * p.B) * K + p.Q;
  return 0.5 * (res + res.transpose());
}

MatrixXd Hamiltonian(const ValidatedProblem& p) {
  const auto n = p.A.rows();
  MatrixXd H(2 * n, 2 * n);
  H << p.A, -p.G, -p.Q, -p.A.transpose();
  return H;
}

// Stable invariant subspace [U1; U2] of the Hamiltonian, P = U2 U1^{-1}.
MatrixXd CareByEigenvectors(const ValidatedProblem& p,
                            const Eigen::EigenSolver<MatrixXd>& es) {
  const int n = static_cast<int>(p.A.rows());
  MatrixXcd V(2 * n, n);
  int count = 0;
  for (int i = 0; i < 2 * n; ++i) {
    if (es.eigenvalues()(i).real() < 0.0 && count < n) {
      V.col(count++) = es.eigenvectors().col(i);
    }
  }
  if (count != n) {
    throw NumericalFailure("SolveContinuousLqr: Hamiltonian has no n-dimensional stable subspace");
  }
  const Eigen::PartialPivLU<MatrixXcd> lu(V.topRows(n).transpose());
  if (!(lu.rcond() > 1e-14)) {
    throw NumericalFailure("SolveContinuousLqr: stable subspace is not a graph (U1 singular)");
  }
  // P = U2 U1^{-1}  <=>  U1^T P^T = U2^T.
  const MatrixXcd Pc = lu.solve(V.bottomRows(n).transpose()).transpose();
  const MatrixXd P = Pc.real();
  return 0.5 * (P + P.transpose());
}

// sign(H) by Newton's iteration with determinant scaling (Byers 1987);
// Matrix is MatrixXd or, for the 4-state pendulum, a fixed 8 x 8 type
// (no heap traffic, unrolled LU: about 2x faster).
template <typename Matrix>
MatrixXd SignFunction(const MatrixXd& H) {
  const int two_n = static_cast<int>(H.rows());
  Matrix Z = H;
  for (int iter = 0; iter < 100; ++iter) {
    const Eigen::PartialPivLU<Matrix> lu(Z);
    const double log_abs_det =
        lu.matrixLU().diagonal().cwiseAbs().array().log().sum();
    if (!std::isfinite(log_abs_det)) {
      throw NumericalFailure("SolveContinuousLqr: sign iteration hit a singular matrix");
    }
    const double c = std::exp(-log_abs_det / two_n);
    const Matrix Znext = 0.5 * (c * Z + lu.inverse() / c);
    const double change = (Znext - Z).template lpNorm<1>();
    Z = Znext;
    if (change <= 1e-13 * Z.template lpNorm<1>()) return Z;
  }
  throw NumericalFailure("SolveContinuousLqr: sign iteration did not converge");
}

// The stable subspace is ker(sign(H) + I) = range [I; P].
MatrixXd CareBySignFunction(const ValidatedProblem& p, const MatrixXd& H) {
  const int n = static_cast<int>(p.A.rows());
  const int two_n = 2 * n;
  const MatrixXd Z = n == 4 ? SignFunction<Eigen::Matrix<double, 8, 8>>(H)
                            : SignFunction<MatrixXd>(H);
  MatrixXd lhs(two_n, n), rhs(two_n, n);
  lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + MatrixXd::Identity(n, n);
  rhs << Z.topLeftCorner(n, n) + MatrixXd::Identity(n, n), Z.bottomLeftCorner(n, n);
  const MatrixXd P = lhs.colPivHouseholderQr().solve(-rhs);
  return 0.5 * (P + P.transpose());
}

// Structure-preserving doubling (Chu, Fan & Lin 2005): H_k -> P.
MatrixXd DareByDoubling(const ValidatedProblem& p) {
  const auto n = p.A.rows();
  MatrixXd Ak = p.A, Gk = p.G, Hk = p.Q;
  const MatrixXd I = MatrixXd::Identity(n, n);
  for (int iter = 0; iter < 100; ++iter) {
    const Eigen::PartialPivLU<MatrixXd> lu(I + Gk * Hk);
    const MatrixXd WinvA = lu.solve(Ak);
    const MatrixXd WinvG = lu.solve(Gk);
    const MatrixXd Hnext = Hk + Ak.transpose() * Hk * WinvA;
    const MatrixXd Gnext = Gk + Ak * WinvG * Ak.transpose();
    Ak = Ak * WinvA;
    const double change = (Hnext - Hk).norm();
    Hk = 0.5 * (Hnext + Hnext.transpose());
    Gk = 0.5 * (Gnext + Gnext.transpose());
    if (!AllFinite(Hk)) break;
    if (change <= 1e-15 * Hk.norm()) return Hk;
  }
  if (!AllFinite(Hk)) {
    throw NumericalFailure("SolveDiscreteLqr: doubling iteration diverged");
  }
  return Hk;  // Not fully converged; Hewer refinement decides.
}

LqrSolution Finish(const char* function, MatrixXd P, MatrixXd K, double rel,
                   int iterations, const MatrixXd& closed_loop,
                   const LqrOptions& options) {
  if (!(rel <= options.max_accepted_residual)) {
    throw NumericalFailure(std::string(function) +
                           ": Riccati residual above max_accepted_residual after refinement");
  }
  LqrSolution s;
  s.P = std::move(P);
  s.K = std::move(K);
  s.relative_residual = rel;
  s.refinement_iterations = iterations;
  s.closed_loop_eigenvalues = Eigen::EigenSolver<MatrixXd>(closed_loop, false).eigenvalues();
  return s;
}

void CheckOptions(const char* function, const LqrOptions& options) {
  RequireValid(options, function);
}

}  // namespace

const char* ToString(CareInitialSolver solver) {
  switch (solver) {
    case CareInitialSolver::kHamiltonianEigenvectors:
      return "HAMILTONIAN_EIGENVECTORS";
    case CareInitialSolver::kMatrixSignFunction:
      return "MATRIX_SIGN_FUNCTION";
  }
  return "UNKNOWN";
}

bool LqrOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!(residual_tolerance > 0.0) || !std::isfinite(residual_tolerance)) {
    return fail("residual_tolerance must be finite and > 0");
  }
  if (max_refinement_iterations < 0 || max_refinement_iterations > 1000) {
    return fail("max_refinement_iterations must be in [0, 1000]");
  }
  if (!(max_accepted_residual >= residual_tolerance) ||
      !std::isfinite(max_accepted_residual)) {
    return fail("max_accepted_residual must be finite and >= residual_tolerance");
  }
  if (care_initial_solver != CareInitialSolver::kHamiltonianEigenvectors &&
      care_initial_solver != CareInitialSolver::kMatrixSignFunction) {
    return fail("care_initial_solver is not a known CareInitialSolver");
  }
  return true;
}

LqrSolution SolveContinuousLqr(const Eigen::Ref<const MatrixXd>& A,
                               const Eigen::Ref<const MatrixXd>& B,
                               const Eigen::Ref<const MatrixXd>& Q,
                               const Eigen::Ref<const MatrixXd>& R) {
  return SolveContinuousLqr(A, B, Q, R, LqrOptions{});
}

LqrSolution SolveContinuousLqr(const Eigen::Ref<const MatrixXd>& A,
                               const Eigen::Ref<const MatrixXd>& B,
                               const Eigen::Ref<const MatrixXd>& Q,
                               const Eigen::Ref<const MatrixXd>& R,
                               const LqrOptions& options) {
  constexpr const char* kFn = "SolveContinuousLqr";
  CheckOptions(kFn, options);
  const ValidatedProblem p = Validate(kFn, A, B, Q, R, /*discrete=*/false);
  const MatrixXd H = Hamiltonian(p);
  const bool use_sign =
      options.care_initial_solver == CareInitialSolver::kMatrixSignFunction;
  MatrixXd P;
  if (use_sign) {
    // No imaginary-axis Hamiltonian eigenvalue <=> no uncontrollable and no
    // unobservable imaginary-axis mode (Zhou, Doyle & Glover 1996, Robust and
    // Optimal Control, Lemma 13.9 / Thm 13.7); Validate() ran both PBH
    // tests, which avoids a second 2n x 2n eigen-decomposition.
    P = CareBySignFunction(p, H);
  } else {
    const Eigen::EigenSolver<MatrixXd> h_eig(H);
    Require(h_eig.info() == Eigen::Success &&
                h_eig.eigenvalues().real().cwiseAbs().minCoeff() >
                    1e-10 * std::max(1.0, H.norm()),
            kFn,
            "the Hamiltonian has an eigenvalue on the imaginary axis "
            "((A, B) not stabilizable or (Q, A) not detectable)");
    P = CareByEigenvectors(p, h_eig);
  }
  auto gain = [&p](const MatrixXd& X) -> MatrixXd {
    return p.r_llt.solve(p.B.transpose() * X);
  };
  MatrixXd K = gain(P);
  MatrixXd residual = CareResidual(p, P);
  double rel = RelativeNorm(residual, P);
  int iterations = 0;
  // Newton-Kleinman in correction form: (A - G P)^T D + D (A - G P) = -Res(P).
  // Kleinman 1968: from a stabilising gain every iterate stabilises. The
  // sign-function/eigenvector start is the stabilising solution up to
  // round-off; a start that is not would make the residual stop decreasing
  // (loop exit below) and fail the stability check on the result.
  while (iterations < options.max_refinement_iterations &&
         rel > options.residual_tolerance) {
    const MatrixXd Acl = p.A - p.B * K;
    // Inputs are finite and symmetric by construction: skip re-validation.
    const MatrixXd D = Acl.rows() <= 6 ? internal::ContinuousLyapunovKronecker(Acl, residual)
                                       : internal::ContinuousLyapunovBartelsStewart(Acl, residual);
    const MatrixXd Pnext = P + D;
    const MatrixXd res_next = CareResidual(p, Pnext);
    const double rel_next = RelativeNorm(res_next, Pnext);
    ++iterations;
    if (!(rel_next < rel)) break;  // round-off floor reached
    P = Pnext;
    residual = res_next;
    rel = rel_next;
    K = gain(P);
  }
  LqrSolution s = Finish(kFn, std::move(P), std::move(K), rel, iterations, p.A - p.B * K, options);
  if (!(s.closed_loop_eigenvalues.real().maxCoeff() < 0.0)) {
    throw NumericalFailure("SolveContinuousLqr: computed gain does not stabilise (A, B)");
  }
  return s;
}

LqrSolution SolveDiscreteLqr(const Eigen::Ref<const MatrixXd>& A,
                             const Eigen::Ref<const MatrixXd>& B,
                             const Eigen::Ref<const MatrixXd>& Q,
                             const Eigen::Ref<const MatrixXd>& R) {
  return SolveDiscreteLqr(A, B, Q, R, LqrOptions{});
}

LqrSolution SolveDiscreteLqr(const Eigen::Ref<const MatrixXd>& A,
                             const Eigen::Ref<const MatrixXd>& B,
                             const Eigen::Ref<const MatrixXd>& Q,
                             const Eigen::Ref<const MatrixXd>& R,
                             const LqrOptions& options) {
  constexpr const char* kFn = "SolveDiscreteLqr";
  CheckOptions(kFn, options);
  const ValidatedProblem p = Validate(kFn, A, B, Q, R, /*discrete=*/true);
  MatrixXd P = DareByDoubling(p);
  MatrixXd K = DareGain(p, P);
  MatrixXd residual = DareResidual(p, P);
  double rel = RelativeNorm(residual, P);
  int iterations = 0;
  // Hewer's Newton step in correction form:
  // (A - B K)^T D (A - B K) - D = -Res(P).
  // Hewer 1971: iterates from a stabilising gain stay stabilising (the
  // doubling start is that gain up to round-off; the result is checked).
  while (iterations < options.max_refinement_iterations &&
         rel > options.residual_tolerance) {
    const MatrixXd Acl = p.A - p.B * K;
    const MatrixXd D = Acl.rows() <= 6 ? internal::DiscreteLyapunovKronecker(Acl, residual)
                                       : internal::DiscreteLyapunovBartelsStewart(Acl, residual);
    const MatrixXd Pnext = P + D;
    const MatrixXd res_next = DareResidual(p, Pnext);
    const double rel_next = RelativeNorm(res_next, Pnext);
    ++iterations;
    if (!(rel_next < rel)) break;
    P = Pnext;
    residual = res_next;
    rel = rel_next;
    K = DareGain(p, P);
  }
  LqrSolution s = Finish(kFn, std::move(P), std::move(K), rel, iterations, p.A - p.B * K, options);
  if (!(s.closed_loop_eigenvalues.cwiseAbs().maxCoeff() < 1.0)) {
    throw NumericalFailure("SolveDiscreteLqr: computed gain does not stabilise (A, B)");
  }
  return s;
}

MatrixXd ContinuousRiccatiResidual(const Eigen::Ref<const MatrixXd>& A,
                                   const Eigen::Ref<const MatrixXd>& B,
                                   const Eigen::Ref<const MatrixXd>& Q,
                                   const Eigen::Ref<const MatrixXd>& R,
                                   const Eigen::Ref<const MatrixXd>& P) {
  const ValidatedProblem p = Validate("ContinuousRiccatiResidual", A, B, Q, R, false);
  Require(P.rows() == A.rows() && P.cols() == A.rows() && AllFinite(P),
          "ContinuousRiccatiResidual", Argument("P"),
          "must be finite and the size of A");
  return CareResidual(p, P);
}

MatrixXd DiscreteRiccatiResidual(const Eigen::Ref<const MatrixXd>& A,
                                 const Eigen::Ref<const MatrixXd>& B,
                                 const Eigen::Ref<const MatrixXd>& Q,
                                 const Eigen::Ref<const MatrixXd>& R,
                                 const Eigen::Ref<const MatrixXd>& P) {
  const ValidatedProblem p = Validate("DiscreteRiccatiResidual", A, B, Q, R, true);
  Require(P.rows() == A.rows() && P.cols() == A.rows() && AllFinite(P),
          "DiscreteRiccatiResidual", Argument("P"),
          "must be finite and the size of A");
  return DareResidual(p, P);
}

}  // namespace balance::control
