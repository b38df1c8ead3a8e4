// Responses from x0 = [theta0, 0] (Figs. 5-6), peak COM acceleration
// (eq. 20) and settling time (Fig. 8b).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/common/check.h"
#include "core/strategy/gains.h"
#include "core/strategy/response.h"

namespace balance::strategy {
namespace {

const Eigen::Vector2d kCcm = ObjectiveOptions{}.c_cm;

Eigen::Vector4d Rk4Step(const Eigen::Matrix4d& A, const Eigen::Vector4d& x, double h) {
  const Eigen::Vector4d k1 = A * x, k2 = A * (x + 0.5 * h * k1), k3 = A * (x + 0.5 * h * k2),
                        k4 = A * (x + h * k3);
  return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// The expm propagation against an independent RK4 integration with 1/50 of
// the output step: RK4 global error ~ (h w)^4 with h w < 2e-3 is < 1e-10 of
// the initial state.
TEST(Response, MatchesIndependentRungeKuttaIntegration) {
  const StrategySpace space = MakeStrategySpace();
  const StrategyGains g = ComputeStrategyGains(space, 0.99, 1.5);
  const Eigen::Vector2d theta0(5.0 * kDegree, 10.0 * kDegree);
  ResponseOptions options;
  options.duration = 3.0;
  const Response r = SimulateResponse(space, g.K_r, theta0, kCcm, options);
  const Eigen::Matrix4d A_cl = space.A_r - space.B_r * g.K_r;
  Eigen::Vector4d x;
  x << theta0, 0.0, 0.0;
  const int sub = 50;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < r.time.size(); ++k) {
    worst = std::max(worst, (r.states.row(k).transpose() - x).norm());
    for (int i = 0; i < sub; ++i) x = Rk4Step(A_cl, x, options.time_step / sub);
  }
  EXPECT_LT(worst, 1e-10 * theta0.norm());
  EXPECT_EQ(r.time.size(), 601);
  EXPECT_DOUBLE_EQ(r.time(600), 3.0);
}

// Eq. (20) gives |z''(0)|; for this minimum-phase loop the paper states it
// is also the maximum over the response - checked on the simulated samples.
TEST(Response, PeakComAccelerationIsEquation20AtReleaseTime) {
  const StrategySpace space = MakeStrategySpace();
  for (double mu : {0.98, 0.99, 0.997}) {
    for (const Eigen::Vector2d& theta0 :
         {Eigen::Vector2d(5.0 * kDegree, 10.0 * kDegree), Eigen::Vector2d(3.0 * kDegree, 0.0)}) {
      const StrategyGains g = ComputeStrategyGains(space, mu, 2.4);
      const double peak = PeakComAcceleration(space, g, theta0, kCcm);
      const Response r = SimulateResponse(space, g.K_r, theta0, kCcm);
      EXPECT_NEAR(std::abs(r.com_acceleration(0)), peak, 1e-13 * peak);
      EXPECT_NEAR(r.sampled_peak_com_acceleration, peak, 1e-12 * peak) << mu;
      EXPECT_NEAR(SigmaForPeakComAcceleration(space, mu, peak, theta0), 2.4, 1e-12);
    }
  }
}

// Exact time scaling: with K_r = [sigma K1, sqrt(sigma) K2] the closed loop
// theta'' = -sigma M1 theta - sqrt(sigma) M2 theta' is the sigma = 1 loop in
// time sqrt(sigma) t, so t_s(sigma) = t_s(1) / sqrt(sigma) (bisection
// tolerance 1e-14 s; 1e-10 relative leaves room for expm rounding).
TEST(Response, SettlingTimeScalesAsOneOverSqrtSigma) {
  const StrategySpace space = MakeStrategySpace();
  const Eigen::Vector2d theta0(5.0 * kDegree, 10.0 * kDegree);
  for (double mu : {0.98, 0.997}) {
    const double t1 = SimulateResponse(space, ComputeStrategyGains(space, mu, 1.0).K_r, theta0, kCcm)
                          .settling_time;
    ASSERT_GT(t1, 0.1);
    for (double sigma : {0.5, 2.4}) {
      const double ts =
          SimulateResponse(space, ComputeStrategyGains(space, mu, sigma).K_r, theta0, kCcm)
              .settling_time;
      EXPECT_NEAR(ts, t1 / std::sqrt(sigma), 1e-10 * t1) << mu << " " << sigma;
    }
  }
}

// The settling time is where the signal last equals 10% of its initial
// value, for both signals.
TEST(Response, SettlingTimeIsTheLastThresholdCrossing) {
  const StrategySpace space = MakeStrategySpace();
  const StrategyGains g = ComputeStrategyGains(space, 0.99, 1.0);
  const Eigen::Vector2d theta0(5.0 * kDegree, 10.0 * kDegree);
  for (SettlingSignal signal : {SettlingSignal::kCenterOfMass, SettlingSignal::kJointAngles}) {
    ResponseOptions options;
    options.time_step = 0.001;
    options.settling_signal = signal;
    const Response r = SimulateResponse(space, g.K_r, theta0, kCcm, options);
    auto value = [&](Eigen::Index k) {
      const Eigen::Vector2d th = r.states.row(k).head<2>().transpose();
      return signal == SettlingSignal::kCenterOfMass ? std::abs(kCcm.dot(th)) : th.norm();
    };
    const double threshold = 0.1 * value(0);
    for (Eigen::Index k = 0; k < r.time.size(); ++k) {
      if (r.time(k) > r.settling_time + 1e-9) EXPECT_LE(value(k), threshold) << r.time(k);
    }
    const auto k_before = static_cast<Eigen::Index>(std::floor(r.settling_time / 0.001));
    EXPECT_GT(value(k_before), threshold) << ToString(signal);
  }
}

// Fig. 8b: "settling times ... are fairly invariant with mu". For fixed
// |z''|max the COM settling time changes with the disturbance as
// 1/sqrt(|z''|max) (exact, see above: a factor 2 over a 4x range), while
// across mu = 0.98..0.997 the measured spread is 6-7% (docs/strategy.md);
// we require < 15%, i.e. well under the factor 2 that the disturbance size
// produces. The joint-angle criterion also waits for the slow upright mode,
// which slows as mu -> 1: there the spread exceeds 2x (documented finding).
TEST(Response, SettlingTimeNearlyInvariantWithMuForFixedPeakAcceleration) {
  const StrategySpace space = MakeStrategySpace();
  for (const Eigen::Vector2d& theta0 :
       {Eigen::Vector2d(5.0 * kDegree, 10.0 * kDegree), Eigen::Vector2d(6.0 * kDegree, 2.0 * kDegree)}) {
    for (double zdd : {0.5, 2.0}) {
      double lo = INFINITY, hi = 0.0, lo_angles = INFINITY, hi_angles = 0.0;
      for (double mu : {0.98, 0.99, 0.997}) {
        const double sigma = SigmaForPeakComAcceleration(space, mu, zdd, theta0);
        const Matrix24 K = ComputeStrategyGains(space, mu, sigma).K_r;
        const double ts = SimulateResponse(space, K, theta0, kCcm).settling_time;
        ResponseOptions by_angles;
        by_angles.settling_signal = SettlingSignal::kJointAngles;
        const double ts_angles = SimulateResponse(space, K, theta0, kCcm, by_angles).settling_time;
        lo = std::min(lo, ts);
        hi = std::max(hi, ts);
        lo_angles = std::min(lo_angles, ts_angles);
        hi_angles = std::max(hi_angles, ts_angles);
      }
      EXPECT_LT(hi / lo, 1.15) << "zdd=" << zdd << " theta0=" << theta0.transpose();
      std::cout << "theta0=" << theta0.transpose() / kDegree << " zdd=" << zdd
                << " COM settling spread " << hi / lo << ", joint-angle spread "
                << hi_angles / lo_angles << "\n";
    }
  }
}

TEST(Response, RejectsBadInput) {
  const StrategySpace space = MakeStrategySpace();
  const StrategyGains g = ComputeStrategyGains(space, 0.99, 1.0);
  ResponseOptions options;
  options.time_step = 0.0;
  EXPECT_THROW(SimulateResponse(space, g.K_r, Eigen::Vector2d(0.1, 0.1), kCcm, options), InvalidInput);
  options = {};
  options.settling_fraction = 1.5;
  EXPECT_THROW(SimulateResponse(space, g.K_r, Eigen::Vector2d(0.1, 0.1), kCcm, options), InvalidInput);
  EXPECT_THROW(SimulateResponse(space, g.K_r, Eigen::Vector2d(NAN, 0.1), kCcm), InvalidInput);
  // An unstable loop (K = 0 leaves the double integrator) is a numerical
  // failure, not a crash.
  EXPECT_THROW(SimulateResponse(space, Matrix24::Zero(), Eigen::Vector2d(0.1, 0.1), kCcm),
               NumericalFailure);
  EXPECT_THROW(HipStrategyEffortShare(space, g.K_r, Eigen::Vector2d::Zero()), InvalidInput);
}

}  // namespace
}  // namespace balance::strategy
