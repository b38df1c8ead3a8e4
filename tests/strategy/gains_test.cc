// Gains K_r from the CARE, the decomposition of eq. (17) / Appendix B, and
// the qualitative findings of Fig. 7 and Sec. IV-E.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/control/lqr.h"
#include "core/strategy/gains.h"
#include "core/strategy/response.h"

namespace balance::strategy {
namespace {

// Acceptance: K_r(sigma) = [sigma K1, sqrt(sigma) K2] to 1e-9 relative for
// sigma in {0.5, 1, 2.4} and mu in {0.98, 0.99, 0.997}. K_r is one CARE
// solve at sigma, K1/K2 another at sigma = 1; nothing in the first solve
// knows about eq. (17), so this verifies the identity of Appendix B.
TEST(StrategyGains, DecompositionIdentityHoldsToOneInABillion) {
  const StrategySpace space = MakeStrategySpace();
  for (double mu : {0.98, 0.99, 0.997}) {
    const StrategyGains nominal = ComputeStrategyGains(space, mu, 1.0);
    for (double sigma : {0.5, 1.0, 2.4}) {
      const StrategyGains g = ComputeStrategyGains(space, mu, sigma);
      const Matrix24 composed = ComposeGains(nominal.K1, nominal.K2, sigma);
      const double rel = (g.K_r - composed).norm() / g.K_r.norm();
      EXPECT_LT(rel, 1e-9) << "mu=" << mu << " sigma=" << sigma;
      EXPECT_LT(g.decomposition_relative_error, 1e-9);
      EXPECT_LT(g.riccati_relative_residual, 1e-11);
    }
  }
}

// The CARE solution equals the closed form derived from (B.4)
// (AppendixBRiccatiSolution, matrix square roots only). The CARE is Newton
// refined to a 1e-12 relative residual and the 4x4 problem is well
// conditioned (cond(S) < 1e3 here), so 1e-9 relative is a safe bound.
TEST(StrategyGains, CareMatchesAppendixBClosedForm) {
  const StrategySpace space = MakeStrategySpace();
  GainOptions options;
  for (int r_case = 0; r_case < 2; ++r_case) {
    if (r_case == 1) options.R << 2.0, 0.3, 0.3, 0.5;  // user-given R (eq. 6)
    for (double mu : {0.0, 0.98, 0.997}) {
      for (double sigma : {0.5, 2.4}) {
        const StrategyGains g = ComputeStrategyGains(space, mu, sigma, options);
        const Eigen::Matrix2d q11 = sigma * sigma * NormalizedAngleWeight(mu);
        const Eigen::Matrix4d S = AppendixBRiccatiSolution(space.B_r2, q11, options.R);
        EXPECT_LT((g.S - S).norm() / S.norm(), 1e-9) << mu << " " << sigma;
        // And the closed form solves (B.2) itself (residual computed by the
        // control module's independent residual routine).
        const Eigen::MatrixXd res = control::ContinuousRiccatiResidual(
            space.A_r, space.B_r, StateWeight(mu, sigma), options.R, S);
        EXPECT_LT(res.norm() / S.norm(), 1e-12);
      }
    }
  }
}

// From the closed form, the loop decouples into modes s^2 + sqrt(2 t) s + t:
// every closed-loop pole has damping ratio 1/sqrt(2), i.e. lies on the rays
// at +-135 degrees. A property of the model the CARE does not impose.
TEST(StrategyGains, ClosedLoopPolesHaveDampingOneOverSqrtTwo) {
  const StrategySpace space = MakeStrategySpace();
  for (double mu : {0.5, 0.98, 0.997}) {
    const StrategyGains g = ComputeStrategyGains(space, mu, 1.7);
    const Eigen::Matrix4d closed_loop = space.A_r - space.B_r * g.K_r;
    const Eigen::Vector4cd poles = Eigen::EigenSolver<Eigen::Matrix4d>(closed_loop).eigenvalues();
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(-poles(i).real() / std::abs(poles(i)), 1.0 / std::sqrt(2.0), 1e-9);
    }
  }
}

// Fig. 7: for fixed theta0 and mu, |z''|max is proportional to sigma (eq.
// 20), and every gain element grows in magnitude with it.
TEST(StrategyGains, GainsGrowWithPeakComAcceleration) {
  const StrategySpace space = MakeStrategySpace();
  const Eigen::Vector2d theta0(5.0 * kDegree, 10.0 * kDegree);
  for (double mu : {0.98, 0.99, 0.997}) {
    Matrix24 previous = Matrix24::Zero();
    for (double zdd : {0.25, 0.5, 1.0, 2.0, 4.0}) {
      const double sigma = SigmaForPeakComAcceleration(space, mu, zdd, theta0);
      const StrategyGains g = ComputeStrategyGains(space, mu, sigma);
      EXPECT_NEAR(PeakComAcceleration(space, g, theta0, ObjectiveOptions{}.c_cm), zdd, 1e-12 * zdd);
      EXPECT_TRUE((g.K_r.cwiseAbs().array() > previous.cwiseAbs().array()).all())
          << "mu=" << mu << " zdd=" << zdd;
      previous = g.K_r;
    }
  }
}

// Sec. IV-E: "Large values of mu produce gains utilizing higher proportions
// of the hip strategy" and, for a given |z''|max, ankle-strategy movements
// need more control effort. Measured exactly (Lyapunov integral) as the share
// of hip effort int u_hip^2 / int |u|^2 and as ||K_r||_F.
TEST(StrategyGains, LargerMuShiftsTowardHipStrategyWithLessGain) {
  const StrategySpace space = MakeStrategySpace();
  for (const Eigen::Vector2d& theta0 :
       {Eigen::Vector2d(5.0 * kDegree, 10.0 * kDegree), Eigen::Vector2d(8.0 * kDegree, -4.0 * kDegree)}) {
    for (double zdd : {0.5, 2.0}) {
      double previous_share = -1.0, previous_norm = INFINITY;
      for (double mu : {0.98, 0.99, 0.997}) {
        const double sigma = SigmaForPeakComAcceleration(space, mu, zdd, theta0);
        const StrategyGains g = ComputeStrategyGains(space, mu, sigma);
        const double share = HipStrategyEffortShare(space, g.K_r, theta0);
        EXPECT_GT(share, previous_share) << "mu=" << mu;
        EXPECT_LT(g.K_r.norm(), previous_norm) << "mu=" << mu;
        previous_share = share;
        previous_norm = g.K_r.norm();
      }
    }
  }
}

TEST(StrategyGains, RejectsBadInputNamingTheField) {
  const StrategySpace space = MakeStrategySpace();
  EXPECT_THROW(ComputeStrategyGains(space, 1.0, 1.0), InvalidInput);
  EXPECT_THROW(ComputeStrategyGains(space, 0.99, -1.0), InvalidInput);
  EXPECT_THROW(ComputeStrategyGains(space, 0.99, std::nan("")), InvalidInput);
  GainOptions options;
  options.R << 1.0, 0.0, 0.0, -1.0;
  try {
    ComputeStrategyGains(space, 0.99, 1.0, options);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("options.R"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ComposeGains(Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity(), 0.0),
               InvalidInput);
}

}  // namespace
}  // namespace balance::strategy
