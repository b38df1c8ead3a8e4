// Checks of the e_A / e_K pipeline (eqs. 13, 19, 20 and App. 4) against values
// computed by hand here, independently of the Monte-Carlo runs.
#include <cmath>

#include <gtest/gtest.h>

#include "bench/reproduction/experiments.h"
#include "core/common/eigen_decompositions.h"

namespace balance::reproduction {
namespace {

// App. 4, forward direction, written out independently of the core:
// A_d = [I dt I; 0 I] + [0 dt^2 I; 0 dt I] A_c (semi-implicit Euler).
Eigen::MatrixXd SemiImplicitDiscrete(const Eigen::MatrixXd& a_c, double dt) {
  const int n = static_cast<int>(a_c.rows()) / 2;
  Eigen::MatrixXd left = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  left.topRightCorner(n, n) = dt * Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd right = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  right.topRightCorner(n, n) = dt * dt * Eigen::MatrixXd::Identity(n, n);
  right.bottomRightCorner(n, n) = dt * Eigen::MatrixXd::Identity(n, n);
  return left + right * a_c;
}

double Norm2(const Eigen::MatrixXd& x) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(x).singularValues()(0);
}

TEST(RelativeSpectralErrorTest, MatchesHandComputedSpectralNorms) {
  Eigen::MatrixXd truth(2, 2), estimate(2, 2);
  truth << 3, 0, 0, 4;     // ||truth||_2 = 4
  estimate << 3, 0, 0, 1;  // difference diag(0, 3): norm 3
  EXPECT_DOUBLE_EQ(RelativeSpectralError(truth, estimate), 0.75);
  // Rank-one difference u v^T has spectral norm |u||v|, not the Frobenius
  // sum of entries: [1 1; 1 1] -> 2.
  estimate = truth - Eigen::MatrixXd::Ones(2, 2);
  EXPECT_NEAR(RelativeSpectralError(truth, estimate), 2.0 / 4.0, 1e-14);
  EXPECT_THROW(RelativeSpectralError(truth, Eigen::MatrixXd::Zero(3, 3)), std::invalid_argument);
}

class DipMetricTest : public ::testing::TestWithParam<LqrCase> {};

TEST_P(DipMetricTest, TruthIsConsistentClosedLoop) {
  const DipTruth t = MakeDipTruth(GetParam());
  ASSERT_EQ(t.a_open.rows(), 4);
  ASSERT_EQ(t.b.cols(), 2);
  EXPECT_TRUE(t.b.topRows(2).isZero(0.0));  // torques act on accelerations only
  EXPECT_LT((t.a_closed - (t.a_open - t.b * t.k)).norm(), 1e-12 * t.a_closed.norm());
  // LQR closed loop is Hurwitz; the open-loop upright DIP is not.
  EXPECT_LT(Eigen::EigenSolver<Eigen::MatrixXd>(t.a_closed).eigenvalues().real().maxCoeff(), 0);
  EXPECT_GT(Eigen::EigenSolver<Eigen::MatrixXd>(t.a_open).eigenvalues().real().maxCoeff(), 0);
}

TEST_P(DipMetricTest, ExactDiscreteClosedLoopGivesZeroErrors) {
  const DipTruth t = MakeDipTruth(GetParam());
  const double dt = 0.01;
  const DipErrors e = EvaluateDipEstimate(SemiImplicitDiscrete(t.a_closed, dt), t, dt);
  // Only rounding in (A_d - I)/dt: ~1e-16 / dt relative.
  EXPECT_LT(e.e_a, 1e-10);
  EXPECT_LT(e.e_k, 1e-10);
}

TEST_P(DipMetricTest, ScaledGainGivesKnownErrors) {
  // If the data came from K' = 1.1 K, eq. (13) must recover K' exactly, so
  // e_K = 0.1 and e_A = ||0.1 B K||_2 / ||A_cl||_2.
  const DipTruth t = MakeDipTruth(GetParam());
  const double dt = 0.01;
  const Eigen::MatrixXd a_cl_wrong = t.a_open - 1.1 * t.b * t.k;
  const DipErrors e = EvaluateDipEstimate(SemiImplicitDiscrete(a_cl_wrong, dt), t, dt);
  EXPECT_NEAR(e.e_k, 0.1, 1e-9);
  EXPECT_NEAR(e.e_a, Norm2(0.1 * t.b * t.k) / Norm2(t.a_closed), 1e-9);
}

TEST_P(DipMetricTest, KinematicRowsOfTheEstimateAreIgnored) {
  // The paper replaces the first two rows of A_cl_hat by [0 I]; noise in the
  // kinematic rows of the discrete estimate must therefore not change e_A, e_K
  // beyond what it does to the dynamic rows. Perturb only entries that map to
  // the top rows after App. 4: A_c top = (A_d,top - dt A_d,bottom - [I 0]) / dt,
  // so adding D to A_d's top rows and nothing below changes only A_c's top.
  const DipTruth t = MakeDipTruth(GetParam());
  const double dt = 0.01;
  Eigen::MatrixXd a_d = SemiImplicitDiscrete(t.a_closed, dt);
  a_d.topRows(2) += 1e-3 * Eigen::MatrixXd::Ones(2, 4);
  const DipErrors e = EvaluateDipEstimate(a_d, t, dt);
  EXPECT_LT(e.e_a, 1e-10);
  EXPECT_LT(e.e_k, 1e-10);
}

INSTANTIATE_TEST_SUITE_P(BothCases, DipMetricTest,
                         ::testing::Values(LqrCase::kCase1, LqrCase::kCase2),
                         [](const auto& info) { return std::string(ToString(info.param)); });

}  // namespace
}  // namespace balance::reproduction
