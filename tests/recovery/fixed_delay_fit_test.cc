#include "core/common/eigen_decompositions.h"
#include "core/recovery/fixed_delay_fit.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/recovery/delayed_signal.h"
#include "synthetic_recovery.h"

namespace balance::recovery {
namespace {

using testing::MakeSyntheticRecovery;
using testing::SyntheticTrial;

PreparedRecovery Prepare(const SyntheticTrial& trial) {
  const RecoveryRecording r = MakeSyntheticRecovery(trial);
  return PrepareRecovery(r, DetectRecoveryWindow(r));
}

// Second algorithm: Householder QR on the weighted design matrix
// W^{1/2} [theta(t - tau), theta'(t - tau)] against -W^{1/2}(theta'' - a theta),
// built here from the delayed interpolants independently of the normal
// equations. Both solve the same LS problem; agreement to 1e-9 relative is
// the conditioning (~1e3) times rounding.
TEST(FixedDelayFitTest, ClosedFormMatchesQrSolveAndGridSearch) {
  SyntheticTrial trial;
  const PreparedRecovery s = Prepare(trial);
  for (double tau : {0.1, 0.1437, 0.3}) {
    const FixedDelayFit fit = FitGainsAtFixedDelay(s, trial.a, tau);
    const Eigen::Index first = s.fit_begin;
    const Eigen::Index count = s.fit_end - s.fit_begin + 1;
    Eigen::VectorXd x, v;
    InterpolateDelayed(s.theta, s.theta_dot, s.sample_period_s, first, count, tau, &x);
    InterpolateDelayed(s.theta_dot, s.theta_ddot, s.sample_period_s, first, count, tau, &v);
    Eigen::VectorXd sw = Eigen::VectorXd::Constant(count, std::sqrt(s.sample_period_s));
    sw(0) = sw(count - 1) = std::sqrt(0.5 * s.sample_period_s);
    Eigen::MatrixXd design(count, 2);
    design.col(0) = sw.cwiseProduct(x);
    design.col(1) = sw.cwiseProduct(v);
    const Eigen::VectorXd rhs =
        -sw.cwiseProduct(s.theta_ddot.segment(first, count) - trial.a * s.theta.segment(first, count));
    const Eigen::Vector2d qr = design.householderQr().solve(rhs);
    EXPECT_NEAR(fit.p, qr(0), 1e-9 * std::abs(qr(0))) << tau;
    EXPECT_NEAR(fit.d, qr(1), 1e-9 * std::abs(qr(1))) << tau;
    EXPECT_NEAR(fit.residual, EvaluateResidualCost(s, trial.a, fit.p, fit.d, tau),
                1e-12 * fit.residual + 1e-300);
    // Brute force: no point of a 41 x 41 grid around the optimum (+-2%) has a
    // smaller eq. (11) cost.
    double best = INFINITY;
    for (int i = -20; i <= 20; ++i) {
      for (int j = -20; j <= 20; ++j) {
        best = std::min(best, EvaluateResidualCost(s, trial.a, fit.p * (1 + 0.001 * i),
                                                   fit.d * (1 + 0.001 * j), tau));
      }
    }
    EXPECT_GE(best, fit.residual * (1.0 - 1e-12));
    EXPECT_GT(fit.r_squared, 0.0);
    EXPECT_LE(fit.r_squared, 1.0);
  }
}

// Noise-free data at the true delay: the residual is only the differentiator
// error, so the fitted gains are the true ones to < 0.5% and R^2 ~ 1.
TEST(FixedDelayFitTest, NoiseFreeTrueDelayRecoversGains) {
  SyntheticTrial trial;
  trial.noise_sd_rad = 0.0;
  const PreparedRecovery s = Prepare(trial);
  const FixedDelayFit fit = FitGainsAtFixedDelay(s, trial.a, trial.tau);
  EXPECT_NEAR(fit.p, trial.p, 0.005 * trial.p);
  EXPECT_NEAR(fit.d, trial.d, 0.005 * trial.d);
  EXPECT_GT(fit.r_squared, 0.9999);
}

TEST(FixedDelayFitTest, RejectsBadDelayAndSingularData) {
  SyntheticTrial trial;
  PreparedRecovery s = Prepare(trial);
  EXPECT_THROW(FitGainsAtFixedDelay(s, trial.a, -0.1), InvalidInput);
  EXPECT_THROW(FitGainsAtFixedDelay(s, trial.a, NAN), InvalidInput);
  EXPECT_THROW(FitGainsAtFixedDelay(s, trial.a, 5.0), InvalidInput);  // before data
  PreparedRecovery zero = s;
  zero.theta.setZero();
  zero.theta_dot.setZero();
  zero.theta_ddot.setZero();
  EXPECT_THROW(FitGainsAtFixedDelay(zero, trial.a, 0.1), NumericalFailure);
  PreparedRecovery ragged = s;
  ragged.theta_dot.conservativeResize(10);
  EXPECT_THROW(FitGainsAtFixedDelay(ragged, trial.a, 0.1), InvalidInput);
}

}  // namespace
}  // namespace balance::recovery
