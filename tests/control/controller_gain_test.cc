#include "core/common/eigen_decompositions.h"
#include "core/control/controller_gain.h"

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/control/discretization.h"
#include "core/control/lee_paper_case.h"
#include "core/control/lqr.h"
#include "tests/control/test_dip_table1.h"

namespace balance::control {
namespace {

using M = Eigen::MatrixXd;

struct Truth {
  M A, B, K;
};

Truth CaseTruth(int c) {
  const auto dip = testing::Table1ByHand();
  const M R = c == 1 ? testing::Case1R() : testing::Case2R();
  return Truth{dip.A, dip.B, SolveContinuousLqr(dip.A, dip.B, M::Identity(4, 4), R).K};
}

// Eq. (13) with the true closed loop returns K exactly (B_c has full column
// rank so B_c^+ B_c = I); the error is pure round-off, amplified by
// ||B^+|| ||A|| / ||K||: 1e-10 relative is ample.
TEST(ControllerGainTest, RecoversLqrGainFromTrueContinuousClosedLoop) {
  for (int c : {1, 2}) {
    const Truth t = CaseTruth(c);
    const M A_cl = t.A - t.B * t.K;
    const M K_hat = EstimateGainContinuous(t.A, t.B, A_cl);
    EXPECT_LE((K_hat - t.K).norm(), 1e-10 * t.K.norm()) << c;
    EXPECT_LE(RelativeSpectralError(t.K, K_hat), 1e-10);
  }
}

TEST(ControllerGainTest, RecoversGainFromTrueDiscreteClosedLoop) {
  const double dt = 0.01;
  for (int c : {1, 2}) {
    const Truth t = CaseTruth(c);
    const LinearModel d = ContinuousToDiscrete({t.A, t.B}, dt, DiscretizationMethod::kSemiImplicitEuler);
    const M A_cl_d = d.A - d.B * t.K;
    // Discrete form of eq. (13).
    EXPECT_LE((EstimateGainDiscrete(d.A, d.B, A_cl_d) - t.K).norm(), 1e-8 * t.K.norm()) << c;
    // Paper pipeline: d2c (App. 4), impose [0 I] rows, continuous eq. (13).
    const ContinuousGainEstimate est = EstimateContinuousGainFromDiscrete({t.A, t.B}, A_cl_d, dt);
    EXPECT_LE((est.K - t.K).norm(), 1e-8 * t.K.norm()) << c;
    EXPECT_LE((est.A_cl - (t.A - t.B * t.K)).norm(), 1e-8 * t.A.norm()) << c;
  }
}

// Only the kinematic rows are replaced; B_c's zero top rows make K_hat
// independent of them, while e_A (eq. 19) does change.
TEST(ControllerGainTest, KinematicRowsReplacedExactly) {
  const Truth t = CaseTruth(1);
  M noisy = t.A - t.B * t.K;
  noisy.topRows(2) += M::Constant(2, 4, 0.3);
  const M fixed = ImposeKinematicRows(noisy);
  EXPECT_EQ(fixed.topLeftCorner(2, 2), M::Zero(2, 2));
  EXPECT_EQ(fixed.topRightCorner(2, 2), M::Identity(2, 2));
  EXPECT_EQ(fixed.bottomRows(2), noisy.bottomRows(2));
  EXPECT_LE((EstimateGainContinuous(t.A, t.B, noisy) - t.K).norm(), 1e-10 * t.K.norm());
}

// A perturbation dA of the closed loop's dynamic rows maps to
// dK = -M dA_lower, since B_c^+ = [0, M] for B_c = [0; M^-1].
TEST(ControllerGainTest, PerturbationMapsThroughInertiaMatrix) {
  const Truth t = CaseTruth(1);
  const auto dip = testing::Table1ByHand();
  M dA = M::Zero(4, 4);
  dA(2, 1) = 0.5;
  dA(3, 3) = -0.2;
  const M K_hat = EstimateGainContinuous(t.A, t.B, t.A - t.B * t.K + dA);
  EXPECT_LE((K_hat - (t.K - dip.M * dA.bottomRows(2))).norm(), 1e-10 * t.K.norm());
}

TEST(ControllerGainTest, SpectralErrorClosedForm) {
  M truth = Eigen::Vector2d(2.0, 1.0).asDiagonal();
  M est = Eigen::Vector2d(2.0, 0.0).asDiagonal();
  EXPECT_DOUBLE_EQ(RelativeSpectralError(truth, est), 0.5);
  EXPECT_THROW(RelativeSpectralError(M::Zero(2, 2), est), InvalidInput);
  EXPECT_THROW(RelativeSpectralError(truth, M::Zero(3, 3)), InvalidInput);
}

TEST(ControllerGainTest, RejectsBadInput) {
  const Truth t = CaseTruth(1);
  EXPECT_THROW(EstimateGainContinuous(t.A, M::Zero(4, 2), t.A), InvalidInput);  // rank 0
  M rank1(4, 2);
  rank1 << 0, 0, 0, 0, 1, 2, 2, 4;
  EXPECT_THROW(EstimateGainContinuous(t.A, rank1, t.A), InvalidInput);
  EXPECT_THROW(EstimateGainContinuous(t.A, t.B, t.A.topRows(3)), InvalidInput);
  M nan = t.A;
  nan(3, 3) = std::nan("");
  EXPECT_THROW(EstimateGainDiscrete(t.A, t.B, nan), InvalidInput);
  EXPECT_THROW(ImposeKinematicRows(M::Identity(3, 3)), InvalidInput);
}

}  // namespace
}  // namespace balance::control

namespace balance::control {
namespace {

// The assembled paper case is consistent with the pieces computed by hand:
// Table 1 linearisation, the LQR of the case, and the App. 4 relation
// d2c(A_cl_discrete) = A_cl_continuous.
TEST(LeePaperCaseTest, AssemblesConsistentTruth) {
  const auto dip = testing::Table1ByHand();
  for (int c : {1, 2}) {
    const LeePaperCase pc = MakeLeePaperCase(c);
    EXPECT_LE((pc.continuous.A - dip.A).norm(), 1e-12 * dip.A.norm());
    EXPECT_LE((pc.lqr.K - CaseTruth(c).K).norm(), 1e-10 * pc.lqr.K.norm());
    EXPECT_LE((DiscreteToContinuousA(pc.A_cl_discrete, pc.dt, DiscretizationMethod::kSemiImplicitEuler) -
               pc.A_cl_continuous).norm(),
              1e-9 * pc.A_cl_continuous.norm());
    EXPECT_LT(Eigen::EigenSolver<M>(pc.A_cl_discrete).eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  }
  EXPECT_THROW(MakeLeePaperCase(3), InvalidInput);
  EXPECT_THROW(MakeLeePaperCase(1, 0.0), InvalidInput);
}

}  // namespace
}  // namespace balance::control
