// Fit of (mu, sigma) to a recovery from a released posture (Sec. IV-E,
// Fig. 6), acceptance: recovery within 1% noise-free and 5% with 0.1 deg
// noise.
#include <cmath>
#include <numbers>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/common/check.h"
#include "core/strategy/fit.h"
#include "core/strategy/response.h"

namespace balance::strategy {
namespace {


struct Case {
  double mu, sigma;
  Eigen::Vector2d theta0;
};

// 100 Hz for 3 s: a typical motion-capture recording of one recovery.
Eigen::VectorXd RecordingTimes() { return Eigen::VectorXd::LinSpaced(300, 0.01, 3.0); }

TEST(FitObjective, RecoversKnownParametersFromNoiseFreeTrajectories) {
  const StrategySpace space = MakeStrategySpace();
  const Eigen::VectorXd t = RecordingTimes();
  for (const Case& c : {Case{0.98, 0.8, {4.0 * kDegree, 6.0 * kDegree}},
                        Case{0.997, 2.4, {8.0 * kDegree, 15.0 * kDegree}},
                        Case{0.99, 1.3, {6.0 * kDegree, -3.0 * kDegree}}}) {
    const Eigen::MatrixXd angles = SimulateAngles(space, c.mu, c.sigma, t, c.theta0);
    const FitSummary fit = FitObjectiveParameters(space, t, angles, c.theta0);
    EXPECT_NEAR(fit.mu, c.mu, 0.01 * c.mu) << fit.BriefReport();
    EXPECT_NEAR(fit.sigma, c.sigma, 0.01 * c.sigma) << fit.BriefReport();
    // Much tighter in practice; also 1 - mu, the sensitive coordinate.
    EXPECT_NEAR(1.0 - fit.mu, 1.0 - c.mu, 0.01 * (1.0 - c.mu)) << fit.BriefReport();
    EXPECT_LT(fit.residual_rms, 1e-6 * kDegree);  // exact data: ~machine precision
    EXPECT_TRUE(fit.converged) << fit.termination;
  }
}

// With white noise of SD 0.1 deg on both angles, the residual RMS must be
// the noise SD (2 fitted parameters among 600 residuals: E[rms^2] =
// sd^2 (1 - 2/600); the sample RMS has relative SD 1/sqrt(2 * 600) = 3%,
// so +-10% is > 3 SD), and mu, sigma within 5%.
TEST(FitObjective, RecoversParametersWithinFivePercentUnderNoise) {
  const StrategySpace space = MakeStrategySpace();
  const Eigen::VectorXd t = RecordingTimes();
  std::mt19937 rng(2024);
  std::normal_distribution<double> noise(0.0, 0.1 * kDegree);
  for (const Case& c : {Case{0.98, 0.8, {4.0 * kDegree, 6.0 * kDegree}},
                        Case{0.997, 2.4, {8.0 * kDegree, 15.0 * kDegree}}}) {
    Eigen::MatrixXd angles = SimulateAngles(space, c.mu, c.sigma, t, c.theta0);
    angles = angles.unaryExpr([&](double v) { return v + noise(rng); });
    const FitSummary fit = FitObjectiveParameters(space, t, angles, c.theta0);
    EXPECT_NEAR(fit.mu, c.mu, 0.05 * c.mu) << fit.BriefReport();
    EXPECT_NEAR(fit.sigma, c.sigma, 0.05 * c.sigma) << fit.BriefReport();
    EXPECT_NEAR(fit.residual_rms, 0.1 * kDegree, 0.01 * kDegree) << fit.BriefReport();
    std::cout << "noisy fit: " << fit.BriefReport() << "  1-mu rel err "
              << std::abs((1.0 - fit.mu) - (1.0 - c.mu)) / (1.0 - c.mu) << "\n";
  }
}

TEST(FitObjective, SimulatedAnglesAreTheResponseStates) {
  const StrategySpace space = MakeStrategySpace();
  const Eigen::Vector2d theta0(5.0 * kDegree, 10.0 * kDegree);
  const StrategyGains g = ComputeStrategyGains(space, 0.99, 1.5);
  ResponseOptions options;
  options.duration = 1.0;
  options.time_step = 0.01;
  const Response r = SimulateResponse(space, g.K_r, theta0, ObjectiveOptions{}.c_cm, options);
  const Eigen::MatrixXd angles = SimulateAngles(space, 0.99, 1.5, r.time, theta0);
  EXPECT_LT((angles - r.states.leftCols(2)).norm(), 1e-12);
}

TEST(FitObjective, RejectsBadInputNamingTheField) {
  const StrategySpace space = MakeStrategySpace();
  const Eigen::VectorXd t = RecordingTimes();
  const Eigen::Vector2d theta0(0.1, 0.1);
  Eigen::MatrixXd angles = SimulateAngles(space, 0.99, 1.0, t, theta0);
  auto expect_message = [&](const Eigen::VectorXd& time, const Eigen::MatrixXd& y,
                            const Eigen::Vector2d& th, const FitOptions& o, const char* field) {
    try {
      FitObjectiveParameters(space, time, y, th, o);
      ADD_FAILURE() << "expected InvalidInput for " << field;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_message(t.head(2), angles.topRows(2), theta0, {}, "time");
  expect_message(t, angles.leftCols(1), theta0, {}, "angles");
  Eigen::MatrixXd nan_angles = angles;
  nan_angles(5, 1) = NAN;
  expect_message(t, nan_angles, theta0, {}, "angles");
  Eigen::VectorXd unsorted = t;
  std::swap(unsorted(3), unsorted(4));
  expect_message(unsorted, angles, theta0, {}, "time");
  expect_message(t, angles, Eigen::Vector2d::Zero(), {}, "theta0");
  FitOptions bad;
  bad.initial_mu = 1.0;
  expect_message(t, angles, theta0, bad, "initial_mu");
}

}  // namespace
}  // namespace balance::strategy
