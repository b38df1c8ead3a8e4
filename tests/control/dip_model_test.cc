#include "core/common/eigen_decompositions.h"
#include "core/control/dip_model.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "tests/control/test_dip_table1.h"

namespace balance::control {
namespace {

const DipParameters kP = DipParameters::Table1();

TEST(DipModelTest, Table1Values) {
  // Lee et al. 2021, Table 1.
  EXPECT_EQ(kP.m1, 25.89);
  EXPECT_EQ(kP.l1, 0.857);
  EXPECT_EQ(kP.c1, 0.582);
  EXPECT_EQ(kP.j1, 1.350);
  EXPECT_EQ(kP.m2, 42.20);
  EXPECT_EQ(kP.l2, 0.841);
  EXPECT_EQ(kP.c2, 0.328);
  EXPECT_EQ(kP.j2, 2.547);
  EXPECT_EQ(kP.g, 9.81);
  EXPECT_TRUE(kP.IsValid(nullptr));
}

// Independent check 1: central finite differences of the nonlinear forward
// dynamics at upright. Truncation O(h^2) ~ 1e-12 and round-off ~ eps/h ~
// 1e-10 relative to entries of order 10-100, so 1e-6 relative is safe.
TEST(DipModelTest, LinearizationMatchesFiniteDifferences) {
  const LinearModel lin = LinearizeDipUpright(kP);
  const double h = 1e-6;
  Eigen::MatrixXd A_fd(4, 4), B_fd(4, 2);
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector4d dx = Eigen::Vector4d::Zero();
    dx(j) = h;
    A_fd.col(j) = (DipStateDerivative(kP, dx, Eigen::Vector2d::Zero()) -
                   DipStateDerivative(kP, -dx, Eigen::Vector2d::Zero())) / (2 * h);
  }
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d du = Eigen::Vector2d::Zero();
    du(j) = h;
    B_fd.col(j) = (DipStateDerivative(kP, Eigen::Vector4d::Zero(), du) -
                   DipStateDerivative(kP, Eigen::Vector4d::Zero(), -du)) / (2 * h);
  }
  EXPECT_LE((lin.A - A_fd).norm(), 1e-6 * lin.A.norm());
  EXPECT_LE((lin.B - B_fd).norm(), 1e-6 * lin.B.norm());
  // Structure of App. 3.
  EXPECT_EQ(lin.A.topLeftCorner(2, 2), Eigen::MatrixXd::Zero(2, 2));
  EXPECT_EQ(lin.A.topRightCorner(2, 2), Eigen::MatrixXd::Identity(2, 2));
  EXPECT_EQ(lin.B.topRows(2), Eigen::MatrixXd::Zero(2, 2));
  // Independent check 2: the hand-written Table 1 linearisation.
  const auto hand = testing::Table1ByHand();
  EXPECT_LE((lin.A - hand.A).norm(), 1e-12 * hand.A.norm());
  EXPECT_LE((lin.B - hand.B).norm(), 1e-12 * hand.B.norm());
}

// C(q, qdot) qdot must equal the Christoffel-symbol form built from finite
// differences of M(q): c_i = sum_jk (dM_ij/dq_k - 0.5 dM_jk/dq_i) qd_j qd_k.
TEST(DipModelTest, CoriolisEqualsChristoffelSymbolsOfMassMatrix) {
  const double h = 1e-6;
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0.1, -0.3), Eigen::Vector2d(-0.4, 0.7)}) {
    const Eigen::Vector2d qd(0.8, -1.3);
    Eigen::Matrix2d dM[2];
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq(k) = h;
      dM[k] = (DipMassMatrix(kP, q + dq) - DipMassMatrix(kP, q - dq)) / (2 * h);
    }
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 2; ++k) c(i) += (dM[k](i, j) - 0.5 * dM[i](j, k)) * qd(j) * qd(k);
    EXPECT_LE((DipCoriolis(kP, q, qd) - c).norm(), 1e-7 * (1.0 + c.norm()));
  }
}

// G(q) = dV/dq: finite differences of the potential energy.
TEST(DipModelTest, GravityIsGradientOfPotential) {
  const double h = 1e-6;
  const Eigen::Vector2d q(0.2, -0.5);
  Eigen::Vector2d grad;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector4d xp = Eigen::Vector4d::Zero(), xm = Eigen::Vector4d::Zero();
    xp.head<2>() = q;
    xm.head<2>() = q;
    xp(k) += h;
    xm(k) -= h;
    grad(k) = (DipEnergy(kP, xp) - DipEnergy(kP, xm)) / (2 * h);
  }
  EXPECT_LE((DipGravity(kP, q) - grad).norm(), 1e-6 * grad.norm());
}

// Unforced motion conserves energy: checks M, C and G are mutually
// consistent. RK4 with dt = 1e-4 over 0.5 s has relative energy drift
// O(dt^4) ~ 1e-11; 1e-8 leaves margin.
TEST(DipModelTest, UnforcedMotionConservesEnergy) {
  Eigen::Vector4d x(0.05, -0.1, 0.3, -0.2);
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  const double e0 = DipEnergy(kP, x);
  const double dt = 1e-4;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector4d k1 = DipStateDerivative(kP, x, zero);
    const Eigen::Vector4d k2 = DipStateDerivative(kP, x + 0.5 * dt * k1, zero);
    const Eigen::Vector4d k3 = DipStateDerivative(kP, x + 0.5 * dt * k2, zero);
    const Eigen::Vector4d k4 = DipStateDerivative(kP, x + dt * k3, zero);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_GT(x.head<2>().norm(), 0.1);  // it really moved (falling)
  EXPECT_NEAR(DipEnergy(kP, x), e0, 1e-8 * std::abs(e0));
}

TEST(DipModelTest, MassMatrixIsSymmetricPositiveDefinite) {
  for (double q2 : {-1.0, 0.0, 0.5, 3.0}) {
    const Eigen::Matrix2d M = DipMassMatrix(kP, Eigen::Vector2d(0.3, q2));
    EXPECT_EQ(M(0, 1), M(1, 0));
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(M).eigenvalues().minCoeff(), 0.0);
  }
}

// de Leva 1996 scaling. Table 1's masses are de Leva fractions (36.98% and
// 60.28%) of 70.0 kg, not of the quoted 73 kg; lengths and COMs are de
// Leva's scaled by 1.73 / 1.741. At 70 kg / 1.73 m every entry except j2
// agrees to Table 1's printed rounding (0.1%); j2 comes out 2.30 vs 2.547
// (-10%; the paper's arm/trunk inertia convention is not stated).
TEST(DipModelTest, DeLevaScalingReproducesTable1) {
  const DipParameters s = DipParameters::FromBodyMassAndHeight(70.0, 1.73);
  EXPECT_NEAR(s.m1, kP.m1, 1e-3 * kP.m1);
  EXPECT_NEAR(s.m2, kP.m2, 1e-3 * kP.m2);
  EXPECT_NEAR(s.l1, kP.l1, 1e-3 * kP.l1);
  EXPECT_NEAR(s.l2, kP.l2, 1e-3 * kP.l2);
  EXPECT_NEAR(s.c1, kP.c1, 1e-3 * kP.c1);
  EXPECT_NEAR(s.c2, kP.c2, 2e-3 * kP.c2);
  EXPECT_NEAR(s.j1, kP.j1, 2e-3 * kP.j1);
  EXPECT_NEAR(s.j2, kP.j2, 0.12 * kP.j2);
  EXPECT_TRUE(s.IsValid(nullptr));
  // For the paper's stated 73 kg body: masses and inertias scale by 73/70
  // (4.3% above Table 1), geometry is unchanged.
  const DipParameters p73 = DipParameters::FromBodyMassAndHeight(73.0, 1.73);
  EXPECT_NEAR(p73.m1 / s.m1, 73.0 / 70.0, 1e-12);
  EXPECT_NEAR(p73.j2 / s.j2, 73.0 / 70.0, 1e-12);
  EXPECT_EQ(p73.c1, s.c1);
  for (double ratio : {p73.m1 / kP.m1, p73.m2 / kP.m2, p73.l1 / kP.l1, p73.l2 / kP.l2,
                       p73.c1 / kP.c1, p73.c2 / kP.c2, p73.j1 / kP.j1}) {
    EXPECT_NEAR(ratio, 1.0, 0.05);
  }
  EXPECT_NEAR(p73.j2 / kP.j2, 1.0, 0.15);
  // Lengths scale linearly with height; inertias with mass * height^2.
  const DipParameters tall = DipParameters::FromBodyMassAndHeight(70.0, 1.90);
  EXPECT_NEAR(tall.l1 / s.l1, 1.90 / 1.73, 1e-12);
  EXPECT_NEAR(tall.j1 / s.j1, std::pow(1.90 / 1.73, 2), 1e-12);
}

TEST(DipModelTest, RejectsInvalidParameters) {
  DipParameters p;
  p.m1 = -1.0;
  std::string error;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("m1"), std::string::npos);
  EXPECT_THROW(LinearizeDipUpright(p), InvalidInput);
  p = DipParameters{};
  p.c2 = 1.0;  // beyond l2
  EXPECT_FALSE(p.IsValid(nullptr));
  p = DipParameters{};
  p.j2 = std::nan("");
  EXPECT_THROW(DipMassMatrix(p, Eigen::Vector2d::Zero()), InvalidInput);
  EXPECT_THROW(DipGravity(kP, Eigen::Vector2d(std::nan(""), 0.0)), InvalidInput);
  EXPECT_THROW(DipAcceleration(kP, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                               Eigen::Vector2d(INFINITY, 0.0)),
               InvalidInput);
  EXPECT_THROW(DipParameters::FromBodyMassAndHeight(-70.0, 1.73), InvalidInput);
  EXPECT_THROW(DipParameters::FromBodyMassAndHeight(70.0, 17.3), InvalidInput);
  EXPECT_THROW(DipParameters::FromBodyMassAndHeight(std::nan(""), 1.73), InvalidInput);
}

TEST(DipModelTest, PaperLqrWeights) {
  const LqrWeights w1 = LeePaperLqrWeights(1), w2 = LeePaperLqrWeights(2);
  EXPECT_EQ(w1.Q, Eigen::MatrixXd::Identity(4, 4));
  EXPECT_EQ(w1.R, testing::Case1R());
  EXPECT_EQ(w2.R, testing::Case2R());
  EXPECT_THROW(LeePaperLqrWeights(3), InvalidInput);
}

}  // namespace
}  // namespace balance::control
