#include "core/strategy/gains.h"

#include <cmath>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/control/lqr.h"

namespace balance::strategy {

bool GainOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!AllFinite(R)) return fail("R must be finite");
  if ((R - R.transpose()).norm() > 1e-12 * R.norm()) {
    return fail("R must be symmetric");
  }
  Eigen::LLT<Eigen::Matrix2d> llt(R);
  if (llt.info() != Eigen::Success || R.determinant() <= 0.0) {
    return fail("R must be positive definite");
  }
  if (!objective.IsValid(error)) {
    if (error != nullptr) *error = "objective." + *error;
    return false;
  }
  return true;
}

Matrix24 ComposeGains(const Eigen::Matrix2d& K1, const Eigen::Matrix2d& K2,
                      double sigma) {
  Require(std::isfinite(sigma) && sigma > 0.0, "ComposeGains",
          Argument("sigma"), "must be finite and > 0");
  Matrix24 k;
  k << sigma * K1, std::sqrt(sigma) * K2;  // eq. (17)
  return k;
}

namespace {

struct CareGains {
  Matrix24 K;
  Eigen::Matrix4d S;
  double residual;
};

CareGains SolveCare(const StrategySpace& space, double mu, double sigma,
                    const GainOptions& options) {
  const Eigen::Matrix4d Q = StateWeight(mu, sigma, options.objective);
  const Eigen::MatrixXd A = space.A_r;
  const Eigen::MatrixXd B = space.B_r;
  const Eigen::MatrixXd Qd = Q;
  const Eigen::MatrixXd Rd = options.R;
  const control::LqrSolution lqr = control::SolveContinuousLqr(A, B, Qd, Rd);  // (B.1)-(B.2)
  if (lqr.K.rows() != 2 || lqr.K.cols() != 4 || !AllFinite(lqr.K)) {
    throw NumericalFailure("ComputeStrategyGains: CARE returned no finite gain");
  }
  return CareGains{lqr.K, lqr.P, lqr.relative_residual};
}

}  // namespace

StrategyGains ComputeStrategyGains(const StrategySpace& space, double mu,
                                   double sigma, const GainOptions& options) {
  RequireValid(options, "ComputeStrategyGains");
  Require(std::isfinite(mu) && mu >= 0.0 && mu < 1.0, "ComputeStrategyGains",
          Argument("mu"), "must satisfy 0 <= mu < 1 (eq. 16)");
  // Q scales as sigma^2 and K_r as sigma; sigma = 1e300 overflowed the
  // gains (and the delay margin and simulation built on them). 1e6 keeps
  // them far inside the double range.
  Require(std::isfinite(sigma) && sigma > 0.0 && sigma <= kMaxSigma, "ComputeStrategyGains",
          Argument("sigma"), "must be in (0, 1e6] (eq. 16)");
  Require(AllFinite(space.A_r), "ComputeStrategyGains", Argument("space.A_r"),
          "must be finite");
  Require(AllFinite(space.B_r), "ComputeStrategyGains", Argument("space.B_r"),
          "must be finite");

  const CareGains at_sigma = SolveCare(space, mu, sigma, options);
  const CareGains nominal =
      sigma == 1.0 ? at_sigma : SolveCare(space, mu, 1.0, options);

  StrategyGains gains;
  gains.mu = mu;
  gains.sigma = sigma;
  gains.K_r = at_sigma.K;
  gains.S = at_sigma.S;
  gains.K1 = nominal.K.leftCols<2>();   // eq. (17) at sigma = 1
  gains.K2 = nominal.K.rightCols<2>();
  gains.riccati_relative_residual = at_sigma.residual;
  gains.decomposition_relative_error =
      (gains.K_r - ComposeGains(gains.K1, gains.K2, sigma)).norm() /
      gains.K_r.norm();
  return gains;
}

namespace {

// Principal square root of a symmetric positive semi-definite matrix.
Eigen::Matrix2d SymmetricSqrt(const Eigen::Matrix2d& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m);
  return eig.eigenvectors() *
         eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
         eig.eigenvectors().transpose();
}

}  // namespace

Eigen::Matrix4d AppendixBRiccatiSolution(const Eigen::Matrix2d& B_r2,
                                         const Eigen::Matrix2d& Q11,
                                         const Eigen::Matrix2d& R) {
  const char* fn = "AppendixBRiccatiSolution";
  Require(AllFinite(B_r2), fn, Argument("B_r2"), "must be finite");
  Require(AllFinite(Q11), fn, Argument("Q11"), "must be finite");
  Require(AllFinite(R), fn, Argument("R"), "must be finite");
  Require(std::abs(B_r2.determinant()) > 1e-12 * B_r2.squaredNorm(), fn,
          Argument("B_r2"), "must be invertible");
  Eigen::LLT<Eigen::Matrix2d> r_llt(R);
  Require(r_llt.info() == Eigen::Success, fn, Argument("R"),
          "must be positive definite");
  const Eigen::Matrix2d Z = B_r2 * r_llt.solve(B_r2.transpose());  // App. B
  const Eigen::Matrix2d W = SymmetricSqrt(0.5 * (Z + Z.transpose()));
  const Eigen::Matrix2d W_inv = W.inverse();
  const Eigen::Matrix2d T = SymmetricSqrt(W * Q11 * W);  // (B.4) upper-left
  const Eigen::Matrix2d U = SymmetricSqrt(2.0 * T);      // (B.4) lower-right
  Eigen::Matrix4d S;
  S.topLeftCorner<2, 2>() = W_inv * T * U * W_inv;  // S11 = S21' Z S22
  S.bottomLeftCorner<2, 2>() = W_inv * T * W_inv;   // S21
  S.topRightCorner<2, 2>() = S.bottomLeftCorner<2, 2>().transpose();
  S.bottomRightCorner<2, 2>() = W_inv * U * W_inv;  // S22
  return S;
}

}  // namespace balance::strategy
