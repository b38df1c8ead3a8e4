#include "core/common/eigen_decompositions.h"
#include "core/control/lqr.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "tests/control/test_dip_table1.h"

namespace balance::control {
namespace {

using testing::Case1R;
using testing::Case2R;
using testing::Table1ByHand;

// Residuals recomputed here from the defining equations (not via the
// library's residual helpers).
double CareRelativeResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                            const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                            const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd res =
      A.transpose() * P + P * A - P * B * R.inverse() * B.transpose() * P + Q;
  return res.norm() / P.norm();
}

double DareRelativeResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                            const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                            const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  const Eigen::MatrixXd res = A.transpose() * P * A - P -
                              A.transpose() * P * B * S.inverse() *
                                  B.transpose() * P * A +
                              Q;
  return res.norm() / P.norm();
}

double RelativeDifference(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  return (X - Y).norm() / Y.norm();
}

TEST(ContinuousLqrTest, ScalarClosedForm) {
  // a p + p a - p^2 b^2 / r + q = 0  =>  p = (a r + sqrt(a^2 r^2 + b^2 q r)) / b^2.
  const double a = 1.5, b = 2.0, q = 3.0, r = 0.5;
  const LqrSolution s = SolveContinuousLqr(Eigen::MatrixXd::Constant(1, 1, a),
                                           Eigen::MatrixXd::Constant(1, 1, b),
                                           Eigen::MatrixXd::Constant(1, 1, q),
                                           Eigen::MatrixXd::Constant(1, 1, r));
  const double p = (a * r + std::sqrt(a * a * r * r + b * b * q * r)) / (b * b);
  EXPECT_NEAR(s.P(0, 0), p, 1e-14 * p);
  EXPECT_NEAR(s.K(0, 0), b * p / r, 1e-14 * b * p / r);
  EXPECT_LT(s.closed_loop_eigenvalues(0).real(), 0.0);
}

TEST(ContinuousLqrTest, DoubleIntegratorClosedForm) {
  // A = [0 1; 0 0], B = [0; 1], Q = I, R = 1: P = [sqrt3 1; 1 sqrt3],
  // K = [1 sqrt3] (solve the three scalar Riccati equations by hand).
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const LqrSolution s = SolveContinuousLqr(A, B, Eigen::MatrixXd::Identity(2, 2),
                                           Eigen::MatrixXd::Identity(1, 1));
  const double r3 = std::sqrt(3.0);
  Eigen::MatrixXd P(2, 2);
  P << r3, 1, 1, r3;
  EXPECT_LE((s.P - P).norm(), 1e-13);
  EXPECT_NEAR(s.K(0, 0), 1.0, 1e-13);
  EXPECT_NEAR(s.K(0, 1), r3, 1e-13);
}

class PaperCaseTest : public ::testing::TestWithParam<int> {
 protected:
  Eigen::MatrixXd R() const { return GetParam() == 1 ? Case1R() : Case2R(); }
};

// Lee 2021 cases 1 and 2 on the Table 1 pendulum.
TEST_P(PaperCaseTest, RefinedSolutionHasTinyResidualAndStabilises) {
  const auto dip = Table1ByHand();
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(4, 4);
  const LqrSolution s = SolveContinuousLqr(dip.A, dip.B, Q, R());
  EXPECT_LE(CareRelativeResidual(dip.A, dip.B, Q, R(), s.P), 1e-12);
  EXPECT_LE(s.relative_residual, 1e-12);
  EXPECT_LE((s.K - R().inverse() * dip.B.transpose() * s.P).norm(), 1e-12 * s.K.norm());
  EXPECT_LE((s.P - s.P.transpose()).norm(), 1e-14 * s.P.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.P).eigenvalues().minCoeff(), 0.0);
  const Eigen::MatrixXd Acl = dip.A - dip.B * s.K;
  EXPECT_LT(Eigen::EigenSolver<Eigen::MatrixXd>(Acl).eigenvalues().real().maxCoeff(), 0.0);
}

// Independent routes: Hamiltonian eigenvectors and the matrix sign function
// start from different raw solutions; both Newton-refined answers must be
// the unique stabilising solution, so they agree to ~ the residual level.
TEST_P(PaperCaseTest, EigenvectorAndSignFunctionRoutesAgree) {
  const auto dip = Table1ByHand();
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(4, 4);
  LqrOptions sign, eig;
  sign.care_initial_solver = CareInitialSolver::kMatrixSignFunction;
  eig.care_initial_solver = CareInitialSolver::kHamiltonianEigenvectors;
  const LqrSolution by_eig = SolveContinuousLqr(dip.A, dip.B, Q, R(), eig);
  const LqrSolution by_sign = SolveContinuousLqr(dip.A, dip.B, Q, R(), sign);
  EXPECT_LE(RelativeDifference(by_eig.K, by_sign.K), 1e-10);
  EXPECT_LE(RelativeDifference(by_eig.P, by_sign.P), 1e-10);
  // Unrefined sign function is itself a good third estimate (tolerance:
  // it is only as accurate as the Hamiltonian's conditioning allows).
  LqrOptions raw_sign = sign;
  raw_sign.max_refinement_iterations = 0;
  raw_sign.max_accepted_residual = 1.0;
  const LqrSolution unrefined = SolveContinuousLqr(dip.A, dip.B, Q, R(), raw_sign);
  EXPECT_EQ(unrefined.refinement_iterations, 0);
  EXPECT_LE(RelativeDifference(unrefined.K, by_eig.K), 1e-4);
}

// Third route: the DARE of the Euler discretisation (I + A h, B h, Q h,
// R h) has P(h) = P_c + O(h); Richardson extrapolation 2 P(h/2) - P(h)
// removes the O(h) term, leaving O(h^2) ~ 1e-8 relative at h = 1e-4.
TEST_P(PaperCaseTest, DiscreteTimeLimitMatchesContinuous) {
  const auto dip = Table1ByHand();
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(4, 4);
  const LqrSolution cont = SolveContinuousLqr(dip.A, dip.B, Q, R());
  auto dare = [&](double h) {
    const Eigen::MatrixXd Ad = Eigen::MatrixXd::Identity(4, 4) + h * dip.A;
    return SolveDiscreteLqr(Ad, h * dip.B, h * Q, h * R()).P;
  };
  const double h = 1e-4;
  const Eigen::MatrixXd Pc = 2.0 * dare(h / 2) - dare(h);
  EXPECT_LE(RelativeDifference(Pc, cont.P), 1e-6);
  EXPECT_GT(RelativeDifference(dare(h), cont.P), 1e-9);  // O(h) really there
}

INSTANTIATE_TEST_SUITE_P(Cases, PaperCaseTest, ::testing::Values(1, 2));

TEST(ContinuousLqrTest, Case2IsBadlyScaledButRefinementFixesIt) {
  const auto dip = Table1ByHand();
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(4, 4);
  LqrOptions raw;
  raw.care_initial_solver = CareInitialSolver::kHamiltonianEigenvectors;
  raw.max_refinement_iterations = 0;
  raw.max_accepted_residual = 1.0;
  const LqrSolution unrefined = SolveContinuousLqr(dip.A, dip.B, Q, Case2R(), raw);
  const LqrSolution refined = SolveContinuousLqr(dip.A, dip.B, Q, Case2R());
  EXPECT_LE(refined.relative_residual, 1e-12);
  EXPECT_LE(refined.relative_residual, unrefined.relative_residual);
  std::cout << "case 2 unrefined relative residual " << unrefined.relative_residual
            << ", K rel. error " << RelativeDifference(unrefined.K, refined.K)
            << ", refined residual " << refined.relative_residual << " after "
            << refined.refinement_iterations << " Newton steps\n";
}

// Larger random systems take the generic (non-fixed-size) sign iteration
// and the Bartels-Stewart Lyapunov path (n > 6); both routes must agree.
TEST(ContinuousLqrTest, LargerRandomSystemsBothRoutesAgree) {
  for (int n : {3, 5, 8}) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n), B = Eigen::MatrixXd::Random(n, 2);
    A.diagonal().array() += 0.5;  // some unstable modes
    const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd R = Eigen::Vector2d(2.0, 0.5).asDiagonal();
    LqrOptions eig;
    eig.care_initial_solver = CareInitialSolver::kHamiltonianEigenvectors;
    const LqrSolution a = SolveContinuousLqr(A, B, Q, R);
    const LqrSolution b = SolveContinuousLqr(A, B, Q, R, eig);
    EXPECT_LE(CareRelativeResidual(A, B, Q, R, a.P), 1e-12) << n;
    EXPECT_LE(RelativeDifference(a.K, b.K), 1e-10) << n;
    EXPECT_LT(a.closed_loop_eigenvalues.real().maxCoeff(), 0.0) << n;
  }
}

TEST(DiscreteLqrTest, ScalarClosedForm) {
  // b^2 p^2 + (r - a^2 r - q b^2) p - q r = 0, positive root.
  const double a = 1.2, b = 0.7, q = 2.0, r = 0.3;
  const double beta = r - a * a * r - q * b * b;
  const double p = (-beta + std::sqrt(beta * beta + 4 * b * b * q * r)) / (2 * b * b);
  const LqrSolution s = SolveDiscreteLqr(Eigen::MatrixXd::Constant(1, 1, a),
                                         Eigen::MatrixXd::Constant(1, 1, b),
                                         Eigen::MatrixXd::Constant(1, 1, q),
                                         Eigen::MatrixXd::Constant(1, 1, r));
  EXPECT_NEAR(s.P(0, 0), p, 1e-13 * p);
  EXPECT_NEAR(s.K(0, 0), b * p * a / (r + b * b * p), 1e-13);
  EXPECT_LT(std::abs(s.closed_loop_eigenvalues(0)), 1.0);
}

TEST(DiscreteLqrTest, PendulumAtPaperSampleRate) {
  const auto dip = Table1ByHand();
  const double dt = 0.01;
  // Semi-implicit Euler (App. 4) discretisation written out by hand.
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(4, 4);
  U.topLeftCorner(2, 2) = dt * Eigen::Matrix2d::Identity();
  U.topRightCorner(2, 2) = dt * dt * Eigen::Matrix2d::Identity();
  U.bottomRightCorner(2, 2) = dt * Eigen::Matrix2d::Identity();
  const Eigen::MatrixXd Ad = Eigen::MatrixXd::Identity(4, 4) + U * dip.A;
  const Eigen::MatrixXd Bd = U * dip.B;
  for (const Eigen::MatrixXd& R : {Case1R(), Case2R()}) {
    const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(4, 4);
    const LqrSolution s = SolveDiscreteLqr(Ad, Bd, Q, R);
    EXPECT_LE(DareRelativeResidual(Ad, Bd, Q, R, s.P), 1e-12);
    EXPECT_LE(s.relative_residual, 1e-12);
    EXPECT_LT(s.closed_loop_eigenvalues.cwiseAbs().maxCoeff(), 1.0);
  }
}

TEST(DiscreteLqrTest, SingularStateMatrixIsFine) {
  // A singular (deadbeat-able): the symplectic-matrix route would need A^-1;
  // the doubling algorithm does not. P = Q + A^T P A - ... with A = 0 gives P = Q.
  const LqrSolution s = SolveDiscreteLqr(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Identity(2, 1),
                                         Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  EXPECT_LE((s.P - Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-14);
  EXPECT_LE(s.K.norm(), 1e-14);
}

TEST(LqrInputTest, RejectsMalformedProblems) {
  const auto dip = Table1ByHand();
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(4, 4);
  const Eigen::MatrixXd R = Case1R();
  EXPECT_THROW(SolveContinuousLqr(dip.A.leftCols(3), dip.B, Q, R), InvalidInput);
  EXPECT_THROW(SolveContinuousLqr(dip.A, dip.B.topRows(3), Q, R), InvalidInput);
  EXPECT_THROW(SolveContinuousLqr(dip.A, dip.B, Q.topLeftCorner(3, 3), R), InvalidInput);
  EXPECT_THROW(SolveContinuousLqr(dip.A, dip.B, Q, Eigen::MatrixXd::Identity(3, 3)), InvalidInput);
  Eigen::MatrixXd bad = dip.A;
  bad(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SolveContinuousLqr(bad, dip.B, Q, R), InvalidInput);
  Eigen::MatrixXd asym = Q;
  asym(0, 1) = 0.5;
  EXPECT_THROW(SolveContinuousLqr(dip.A, dip.B, asym, R), InvalidInput);
  EXPECT_THROW(SolveDiscreteLqr(dip.A, dip.B, asym, R), InvalidInput);
  EXPECT_THROW(SolveContinuousLqr(dip.A, dip.B, -Q, R), InvalidInput);
  Eigen::MatrixXd r_indef = R;
  r_indef(1, 1) = -1.0;
  EXPECT_THROW(SolveContinuousLqr(dip.A, dip.B, Q, r_indef), InvalidInput);
  EXPECT_THROW(SolveDiscreteLqr(dip.A, dip.B, Q, Eigen::MatrixXd::Zero(2, 2)), InvalidInput);
}

TEST(LqrInputTest, RejectsUnstabilizableAndUndetectable) {
  // Unstable mode 1 is not reachable from B.
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, -1;
  B << 0, 1;
  const Eigen::MatrixXd I2 = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(1, 1);
  EXPECT_THROW(SolveContinuousLqr(A, B, I2, R), InvalidInput);
  Eigen::MatrixXd Ad(2, 2);
  Ad << 1.5, 0, 0, 0.5;
  EXPECT_THROW(SolveDiscreteLqr(Ad, B, I2, R), InvalidInput);
  // Oscillator with Q = 0: Hamiltonian eigenvalues +-i on the axis; both
  // initial solvers must refuse it.
  Eigen::MatrixXd osc(2, 2);
  osc << 0, 1, -1, 0;
  EXPECT_THROW(SolveContinuousLqr(osc, B, Eigen::MatrixXd::Zero(2, 2), R), InvalidInput);
  LqrOptions eig;
  eig.care_initial_solver = CareInitialSolver::kHamiltonianEigenvectors;
  EXPECT_THROW(SolveContinuousLqr(osc, B, Eigen::MatrixXd::Zero(2, 2), R, eig), InvalidInput);
  // Rotation on the unit circle with Q = 0.
  Eigen::MatrixXd rot(2, 2);
  rot << 0, -1, 1, 0;
  EXPECT_THROW(SolveDiscreteLqr(rot, B, Eigen::MatrixXd::Zero(2, 2), R), InvalidInput);
}

TEST(LqrInputTest, OptionsValidation) {
  LqrOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.residual_tolerance = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("residual_tolerance"), std::string::npos);
  EXPECT_THROW(SolveContinuousLqr(Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Identity(1, 1),
                                  Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Identity(1, 1), o),
               InvalidInput);
  o = LqrOptions{};
  o.max_refinement_iterations = -3;
  EXPECT_FALSE(o.IsValid(nullptr));
  EXPECT_STREQ(ToString(CareInitialSolver::kMatrixSignFunction), "MATRIX_SIGN_FUNCTION");
}

}  // namespace
}  // namespace balance::control
