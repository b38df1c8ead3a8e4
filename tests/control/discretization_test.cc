#include "core/control/discretization.h"

#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/control/lqr.h"
#include "tests/control/test_dip_table1.h"

namespace balance::control {
namespace {

using M = Eigen::MatrixXd;
constexpr auto kEuler = DiscretizationMethod::kSemiImplicitEuler;
constexpr auto kZoh = DiscretizationMethod::kZeroOrderHold;

LinearModel Table1ClosedLoopCase1() {
  const auto dip = testing::Table1ByHand();
  const LqrSolution lqr =
      SolveContinuousLqr(dip.A, dip.B, M::Identity(4, 4), testing::Case1R());
  return LinearModel{dip.A - dip.B * lqr.K, dip.B};
}

// App. 4, first form: A_d = [I dtI; 0 I] + [0 dt^2 I; 0 dt I] A_c, written
// out independently of the library's second form.
TEST(DiscretizationTest, SemiImplicitEulerIsPaperAppendix4) {
  const auto dip = testing::Table1ByHand();
  const double dt = 0.01;
  M S = M::Identity(4, 4);
  S.topRightCorner(2, 2) = dt * M::Identity(2, 2);
  M T = M::Zero(4, 4);
  T.topRightCorner(2, 2) = dt * dt * M::Identity(2, 2);
  T.bottomRightCorner(2, 2) = dt * M::Identity(2, 2);
  const LinearModel d = ContinuousToDiscrete(LinearModel{dip.A, dip.B}, dt, kEuler);
  EXPECT_LE((d.A - (S + T * dip.A)).norm(), 1e-15 * d.A.norm());
  EXPECT_LE((d.B - T * dip.B).norm(), 1e-15 * d.B.norm());
  // And its inverse is App. 4's A_c = (1/dt)[I -dtI; 0 I](A_d - I).
  M V = M::Identity(4, 4);
  V.topRightCorner(2, 2) = -dt * M::Identity(2, 2);
  EXPECT_LE((DiscreteToContinuousA(d.A, dt, kEuler) - V * (d.A - M::Identity(4, 4)) / dt).norm(),
            1e-12 * dip.A.norm());
}

// One step of semi-implicit Euler by hand for the double integrator
// (q'' = u): v+ = v + dt u, q+ = q + dt v+  =>  A_d = [1 dt; 0 1],
// B_d = [dt^2; dt]. ZOH closed form: B_d = [dt^2/2; dt].
TEST(DiscretizationTest, DoubleIntegratorClosedForms) {
  M A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const double dt = 0.1;
  const LinearModel e = ContinuousToDiscrete({A, B}, dt, kEuler);
  const LinearModel z = ContinuousToDiscrete({A, B}, dt, kZoh);
  M Ad(2, 2);
  Ad << 1, dt, 0, 1;
  EXPECT_LE((e.A - Ad).norm(), 1e-15);
  EXPECT_LE((z.A - Ad).norm(), 1e-15);
  EXPECT_NEAR(e.B(0, 0), dt * dt, 1e-16);
  EXPECT_NEAR(e.B(1, 0), dt, 1e-16);
  EXPECT_NEAR(z.B(0, 0), dt * dt / 2, 1e-16);
  EXPECT_NEAR(z.B(1, 0), dt, 1e-16);
}

// ZOH of a scalar: a_d = exp(a dt), b_d = b (exp(a dt) - 1) / a.
TEST(DiscretizationTest, ZeroOrderHoldScalarClosedForm) {
  const double a = -1.7, b = 0.6, dt = 0.05;
  const LinearModel z = ContinuousToDiscrete({M::Constant(1, 1, a), M::Constant(1, 1, b)}, dt, kZoh);
  EXPECT_NEAR(z.A(0, 0), std::exp(a * dt), 1e-15);
  EXPECT_NEAR(z.B(0, 0), b * std::expm1(a * dt) / a, 1e-15);
}

// c2d(d2c(.)) and d2c(c2d(.)) are identities (to 1e-12).
TEST(DiscretizationTest, RoundTripsAreIdentities) {
  const auto dip = testing::Table1ByHand();
  const LinearModel closed = Table1ClosedLoopCase1();
  for (DiscretizationMethod method : {kEuler, kZoh}) {
    for (const LinearModel& c : {LinearModel{dip.A, dip.B}, closed}) {
      for (double dt : {0.001, 0.01, 0.05}) {
        const LinearModel d = ContinuousToDiscrete(c, dt, method);
        const LinearModel c2 = DiscreteToContinuous(d, dt, method);
        const LinearModel d2 = ContinuousToDiscrete(c2, dt, method);
        EXPECT_LE((d2.A - d.A).norm(), 1e-12 * d.A.norm()) << ToString(method) << dt;
        EXPECT_LE((d2.B - d.B).norm(), 1e-12 * d.B.norm()) << ToString(method) << dt;
        // d2c(c2d) loses ~ cond * eps / dt in the continuous matrices.
        EXPECT_LE((c2.A - c.A).norm(), 1e-9 * c.A.norm()) << ToString(method) << dt;
        EXPECT_LE((c2.B - c.B).norm(), 1e-9 * c.B.norm()) << ToString(method) << dt;
      }
    }
  }
}

// The two discretisations agree to first order: ||A_d,Euler - A_d,ZOH|| =
// O(dt^2 ||A_c||^2).
TEST(DiscretizationTest, EulerAndZohAgreeToFirstOrder) {
  const LinearModel closed = Table1ClosedLoopCase1();
  for (double dt : {0.01, 0.001}) {
    const M diff = ContinuousToDiscreteA(closed.A, dt, kEuler) - ContinuousToDiscreteA(closed.A, dt, kZoh);
    EXPECT_LE(diff.norm(), 2.0 * dt * dt * closed.A.squaredNorm());
    EXPECT_GT(diff.norm(), 0.0);
  }
}

TEST(DiscretizationTest, RejectsBadInput) {
  const auto dip = testing::Table1ByHand();
  EXPECT_THROW(ContinuousToDiscrete({dip.A, dip.B}, 0.0, kEuler), InvalidInput);
  EXPECT_THROW(ContinuousToDiscrete({dip.A, dip.B}, -0.01, kZoh), InvalidInput);
  EXPECT_THROW(ContinuousToDiscrete({dip.A, dip.B}, std::nan(""), kZoh), InvalidInput);
  EXPECT_THROW(ContinuousToDiscrete({M::Identity(3, 3), M::Zero(3, 1)}, 0.01, kEuler), InvalidInput);
  EXPECT_THROW(ContinuousToDiscrete({dip.A, dip.B.topRows(3)}, 0.01, kZoh), InvalidInput);
  EXPECT_THROW(ContinuousToDiscrete({M(2, 3), M()}, 0.01, kZoh), InvalidInput);
  M bad = dip.A;
  bad(2, 0) = INFINITY;
  EXPECT_THROW(ContinuousToDiscreteA(bad, 0.01, kZoh), InvalidInput);
  // Negative real eigenvalue: no real ZOH model.
  M flip(2, 2);
  flip << -0.5, 0, 0, 0.9;
  EXPECT_THROW(DiscreteToContinuousA(flip, 0.01, kZoh), InvalidInput);
  EXPECT_NO_THROW(DiscreteToContinuousA(flip, 0.01, kEuler));
  EXPECT_STREQ(ToString(kZoh), "ZERO_ORDER_HOLD");
}

}  // namespace
}  // namespace balance::control
