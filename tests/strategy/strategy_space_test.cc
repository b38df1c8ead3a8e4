// Strategy space (eqs. 4, 8) and objectives (Table I, eqs. 15-16).
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/strategy/objectives.h"
#include "core/strategy/strategy_space.h"

namespace balance::strategy {
namespace {

using ::testing::HasSubstr;

TEST(StrategySpace, MatchesPaperEquations4And8) {
  const StrategySpace space = MakeStrategySpace();
  // Published numbers of eq. (4) / B_r of eq. (8), typed from the paper.
  EXPECT_EQ(space.B_r(2, 0), 1.0);
  EXPECT_EQ(space.B_r(2, 1), -7.7);
  EXPECT_EQ(space.B_r(3, 0), 0.0);
  EXPECT_EQ(space.B_r(3, 1), 24.5);
  EXPECT_TRUE(space.B_r.topRows<2>().isZero(0.0));
  Eigen::Matrix4d A_expected = Eigen::Matrix4d::Zero();
  A_expected(0, 2) = A_expected(1, 3) = 1.0;  // eq. (8) double integrator
  EXPECT_EQ(space.A_r, A_expected);
  EXPECT_EQ(space.basis(1, 0), 0.0);
  EXPECT_EQ(space.basis(1, 1), 0.0);
}

TEST(StrategySpace, RejectsBadBasisNamingTheField) {
  StrategySpaceOptions options;
  options.basis(1, 1) = 0.3;  // knee would move
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("knee"));
  try {
    MakeStrategySpace(options);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("MakeStrategySpace: options.basis"));
  }
  options = {};
  options.basis.col(1) = 2.0 * options.basis.col(0);  // dependent strategies
  EXPECT_THROW(MakeStrategySpace(options), InvalidInput);
  options = {};
  options.basis(0, 0) = std::nan("");
  EXPECT_THROW(MakeStrategySpace(options), InvalidInput);
}

TEST(Objectives, TableOneWeights) {
  const Eigen::Vector2d c_cm(-0.98, -0.23);  // Sec. IV-C
  EXPECT_TRUE(ObjectiveAngleWeight(Objective::kCenterOfMass).isApprox(c_cm * c_cm.transpose(), 1e-15));
  EXPECT_EQ(ObjectiveAngleWeight(Objective::kUpright), Eigen::Matrix2d::Identity());
  EXPECT_EQ(ObjectiveAngleWeight(Objective::kHead), Eigen::Matrix2d::Ones());
  EXPECT_STREQ(ToString(Objective::kCenterOfMass), "cm");
  EXPECT_STREQ(ToString(Objective::kHead), "hd");
}

TEST(Objectives, NormalizedWeightHasUnitMaxSingularValueAndIsPositiveDefinite) {
  for (double mu : {0.0, 0.5, 0.98, 0.99, 0.997, 0.999999}) {
    const Eigen::Matrix2d q11 = NormalizedAngleWeight(mu);
    const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(q11).singularValues();
    EXPECT_NEAR(sv(0), 1.0, 1e-14) << mu;   // eq. (16) normalization
    EXPECT_GT(sv(1), 0.0) << mu;            // 0 <= mu < 1 => positive definite
    // Independent: eigenvalues of mu c c' + (1-mu) I are (1-mu) and
    // (1-mu) + mu |c|^2, so after normalization the small one is their ratio.
    const double c2 = 0.98 * 0.98 + 0.23 * 0.23;
    EXPECT_NEAR(sv(1), (1.0 - mu) / (1.0 - mu + mu * c2), 1e-13) << mu;
  }
  EXPECT_TRUE(NormalizedAngleWeight(0.0).isApprox(Eigen::Matrix2d::Identity()));
}

TEST(Objectives, StateWeightScalesWithSigmaSquaredAndLeavesVelocitiesFree) {
  const Eigen::Matrix4d q = StateWeight(0.99, 2.4);
  const Eigen::Matrix2d q11 = q.topLeftCorner(2, 2);
  EXPECT_TRUE(q11.isApprox(2.4 * 2.4 * NormalizedAngleWeight(0.99), 1e-15));
  EXPECT_TRUE(q.rightCols<2>().isZero(0.0));
  EXPECT_TRUE(q.bottomRows<2>().isZero(0.0));
}

TEST(Objectives, RotationPhiRotatesTheCenterOfMassDirection) {
  // [up] = I is rotation invariant, so rotating the combined weight by phi is
  // the same as rotating c_cm by phi (independent construction).
  const double phi = 0.3, mu = 0.99;
  ObjectiveOptions rotated;
  rotated.phi = phi;
  ObjectiveOptions moved;
  moved.c_cm = Eigen::Rotation2Dd(phi).toRotationMatrix() * moved.c_cm;
  EXPECT_TRUE(NormalizedAngleWeight(mu, rotated).isApprox(NormalizedAngleWeight(mu, moved), 1e-14));
  rotated.phi = 2.0 * std::numbers::pi;
  EXPECT_TRUE(NormalizedAngleWeight(mu, rotated).isApprox(NormalizedAngleWeight(mu), 1e-14));
}

TEST(Objectives, RejectsOutOfRangeParameters) {
  EXPECT_THROW(NormalizedAngleWeight(1.0), InvalidInput);
  EXPECT_THROW(NormalizedAngleWeight(-0.1), InvalidInput);
  EXPECT_THROW(NormalizedAngleWeight(std::nan("")), InvalidInput);
  EXPECT_THROW(StateWeight(0.99, 0.0), InvalidInput);
  EXPECT_THROW(StateWeight(0.99, INFINITY), InvalidInput);
  ObjectiveOptions bad;
  bad.c_cm.setZero();
  try {
    NormalizedAngleWeight(0.9, bad);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("options.c_cm"));
  }
}

}  // namespace
}  // namespace balance::strategy
