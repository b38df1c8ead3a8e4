// Delay margin (Sec. IV-E, V-B, Fig. 8c): exact crossing computation, the
// phase-margin estimate, a closed form from Appendix B and a spectral
// discretization of the delayed loop as independent checks.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/strategy/delay_margin.h"
#include "core/strategy/delay_spectrum.h"
#include "core/strategy/gains.h"
#include "core/strategy/response.h"

namespace balance::strategy {
namespace {

// Closed form from the Appendix B structure: in p = W^-1 theta the delayed
// loop splits into s^2 + (sqrt(2t) s + t) e^{-s tau} = 0 per eigenvalue t of
// T = (W Q11 W)^{1/2}; |L(i w)| = 1 at w^2 = (1 + sqrt 2) t and the phase
// margin is atan(sqrt(2 (1 + sqrt 2))) for every mode, so
// tau* = atan(sqrt(2 (1 + sqrt 2))) / sqrt((1 + sqrt 2) t_max).
double ClosedFormDelayMargin(const StrategySpace& space, double mu, double sigma,
                             const Eigen::Matrix2d& R) {
  const Eigen::Matrix2d Z = space.B_r2 * R.inverse() * space.B_r2.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> z_eig(Z);
  const Eigen::Matrix2d W = z_eig.operatorSqrt();
  const Eigen::Matrix2d q11 = sigma * sigma * NormalizedAngleWeight(mu);
  const Eigen::Matrix2d wqw_matrix = W * q11 * W;
  const Eigen::Vector2d wqw = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(wqw_matrix).eigenvalues();
  const double t_max = std::sqrt(wqw(1));
  const double r2 = std::sqrt(2.0);
  return std::atan(std::sqrt(2.0 * (1.0 + r2))) / std::sqrt((1.0 + r2) * t_max);
}

TEST(DelayMargin, ExactMatchesClosedFormAndPhaseMarginEstimate) {
  const StrategySpace space = MakeStrategySpace();
  GainOptions options;
  for (int r_case = 0; r_case < 2; ++r_case) {
    if (r_case == 1) options.R << 2.0, 0.3, 0.3, 0.5;
    for (double mu : {0.98, 0.99, 0.997}) {
      for (double sigma : {0.5, 1.0, 2.4}) {
        const StrategyGains g = ComputeStrategyGains(space, mu, sigma, options);
        const double expected = ClosedFormDelayMargin(space, mu, sigma, options.R);
        const DelayMarginResult exact = ExactDelayMargin(space.A_r, space.B_r, g.K_r);
        ASSERT_TRUE(exact.stable_without_delay);
        // Refinement stops at |Re s| <= 1e-13 |s|; the CARE gain is good to
        // ~1e-12, so 1e-9 relative covers both.
        EXPECT_NEAR(exact.delay_margin, expected, 1e-9 * expected) << mu << " " << sigma;
        // Both decoupled modes cross: two crossings, one per mode.
        EXPECT_EQ(exact.crossings.size(), 2u);
        const PhaseMarginEstimate pm = EstimateDelayFromPhaseMargin(space.A_r, space.B_r, g.K_r);
        EXPECT_TRUE(pm.valid);
        EXPECT_EQ(pm.crossover_count, 2);
        // Valid estimate: PM / w_c is the exact delay; the crossover is
        // bisected to 1e-15 in log w, so 1e-9 relative.
        EXPECT_NEAR(pm.delay, exact.delay_margin, 1e-9 * expected);
        EXPECT_NEAR(pm.phase_margin, std::atan(std::sqrt(2.0 * (1.0 + std::sqrt(2.0)))), 1e-9);
        EXPECT_NEAR(pm.crossover_frequency, exact.crossing_frequency, 1e-9 * exact.crossing_frequency);
      }
    }
  }
}

// Second route: the spectral abscissa of the delayed loop (Chebyshev
// collocation, 32 nodes) is negative just below the margin, positive just
// above it, and ~0 at it.
TEST(DelayMargin, SpectralDiscretizationConfirmsTheCrossing) {
  const StrategySpace space = MakeStrategySpace();
  for (double mu : {0.98, 0.997}) {
    const StrategyGains g = ComputeStrategyGains(space, mu, 1.3);
    const DelayMarginResult exact = ExactDelayMargin(space.A_r, space.B_r, g.K_r);
    const Eigen::MatrixXd A1 = -space.B_r * g.K_r;
    const double tau = exact.delay_margin;
    EXPECT_LT(DelayedSpectralAbscissa(space.A_r, A1, 0.98 * tau, 32), -1e-4);
    EXPECT_GT(DelayedSpectralAbscissa(space.A_r, A1, 1.02 * tau, 32), 1e-4);
    const Eigen::VectorXcd roots = DelayedCharacteristicRoots(space.A_r, A1, tau, 32);
    EXPECT_NEAR(roots(0).real(), 0.0, 1e-8);
    EXPECT_NEAR(std::abs(roots(0).imag()), exact.crossing_frequency, 1e-7 * exact.crossing_frequency);
  }
  // tau = 0 reduces to the undelayed closed loop.
  const StrategyGains g = ComputeStrategyGains(space, 0.99, 1.0);
  const Eigen::Matrix4d closed_loop = space.A_r - space.B_r * g.K_r;
  const double a0 =
      Eigen::EigenSolver<Eigen::Matrix4d>(closed_loop).eigenvalues().real().maxCoeff();
  EXPECT_NEAR(DelayedSpectralAbscissa(space.A_r, -space.B_r * g.K_r, 0.0), a0, 1e-12);
}

// Fig. 8c / Sec. V-B: the tolerable delay falls as 1/sqrt(|z''|max) (from
// the closed form, tau* ~ t_max^{-1/2} ~ sigma^{-1/2}) and, for a fixed
// |z''|max, the hip strategy (larger mu) tolerates the longer delay.
TEST(DelayMargin, FallsWithPeakAccelerationAndGrowsWithMu) {
  const StrategySpace space = MakeStrategySpace();
  const Eigen::Vector2d theta0(5.0 * kDegree, 10.0 * kDegree);
  for (double zdd : {0.25, 1.0, 4.0}) {
    double previous = 0.0;
    for (double mu : {0.98, 0.99, 0.997}) {
      const double sigma = SigmaForPeakComAcceleration(space, mu, zdd, theta0);
      const StrategyGains g = ComputeStrategyGains(space, mu, sigma);
      const double tau = ExactDelayMargin(space.A_r, space.B_r, g.K_r).delay_margin;
      EXPECT_GT(tau, previous) << "zdd=" << zdd << " mu=" << mu;
      previous = tau;
      const StrategyGains g4 = ComputeStrategyGains(space, mu, 4.0 * sigma);
      EXPECT_NEAR(ExactDelayMargin(space.A_r, space.B_r, g4.K_r).delay_margin, 0.5 * tau, 1e-9 * tau);
    }
  }
}

// A loop where the estimate is not valid: lightly damped plant
// x'' + 0.02 x' + x = -k x(t - tau), k = 0.5, whose single locus
// k / (s^2 + 0.02 s + 1) crosses |L| = 1 twice. Closed form: crossings at
// (1 - w^2)^2 + (0.02 w)^2 = k^2 with e^{-i w tau} = -(1 - w^2 + 0.02 i w)/k.
TEST(DelayMargin, ResonantLoopWithTwoCrossoversMatchesClosedForm) {
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -1.0, -0.02;
  const Eigen::Vector2d B(0.0, 1.0);
  Eigen::RowVector2d K(0.5, 0.0);
  const DelayMarginResult exact = ExactDelayMargin(A, B, K);
  ASSERT_TRUE(exact.stable_without_delay);
  // w^4 + (0.0004 - 2) w^2 + 1 - k^2 = 0.
  const double b = 0.0004 - 2.0, c = 1.0 - 0.25;
  double expected = INFINITY;
  for (double sign : {-1.0, 1.0}) {
    const double w = std::sqrt((-b + sign * std::sqrt(b * b - 4.0 * c)) / 2.0);
    const std::complex<double> z = -std::complex<double>(1.0 - w * w, 0.02 * w) / 0.5;
    double tau = std::fmod(-std::arg(z), 2.0 * std::numbers::pi);
    if (tau < 0.0) tau += 2.0 * std::numbers::pi;
    expected = std::min(expected, tau / w);
  }
  EXPECT_NEAR(exact.delay_margin, expected, 1e-9 * expected);
  EXPECT_EQ(exact.crossings.size(), 2u);
  const PhaseMarginEstimate pm = EstimateDelayFromPhaseMargin(A, B, K);
  EXPECT_FALSE(pm.valid);  // two cross-overs on one locus
  EXPECT_EQ(pm.crossover_count, 2);
  // Spectral check of the exact margin on this general (non-Kuo) loop.
  const Eigen::MatrixXd A1 = -B * K;
  EXPECT_LT(DelayedSpectralAbscissa(A, A1, 0.98 * exact.delay_margin, 48), 0.0);
  EXPECT_GT(DelayedSpectralAbscissa(A, A1, 1.02 * exact.delay_margin, 48), 0.0);
}

TEST(DelayMargin, HandlesUnstableAndDelayIndependentLoops) {
  // Unstable without delay: margin 0.
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  A(0, 1) = 1.0;
  const Eigen::Vector2d B(0.0, 1.0);
  const DelayMarginResult unstable = ExactDelayMargin(A, B, Eigen::RowVector2d(-1.0, 1.0));
  EXPECT_FALSE(unstable.stable_without_delay);
  EXPECT_EQ(unstable.delay_margin, 0.0);
  EXPECT_THROW(EstimateDelayFromPhaseMargin(A, B, Eigen::RowVector2d(-1.0, 1.0)), NumericalFailure);
  // x' = -2 x - x(t - tau) is stable for every delay: no crossing.
  const Eigen::Matrix<double, 1, 1> a(-2.0), bb(1.0), k(1.0);
  const DelayMarginResult independent = ExactDelayMargin(a, bb, k);
  EXPECT_TRUE(independent.stable_without_delay);
  EXPECT_TRUE(std::isinf(independent.delay_margin));
  EXPECT_TRUE(std::isinf(EstimateDelayFromPhaseMargin(a, bb, k).delay));
  // Scalar x' = -k x(t - tau): margin pi / (2 k) (Hayes).
  const Eigen::Matrix<double, 1, 1> zero(0.0), k2(2.0);
  EXPECT_NEAR(ExactDelayMargin(zero, bb, k2).delay_margin, std::numbers::pi / 4.0, 1e-12);
}

TEST(DelayMargin, RejectsBadInput) {
  const Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  EXPECT_THROW(ExactDelayMargin(A, Eigen::Vector3d::Ones(), Eigen::RowVector2d::Ones()), InvalidInput);
  EXPECT_THROW(ExactDelayMargin(A, Eigen::Vector2d::Ones(), Eigen::RowVector3d::Ones()), InvalidInput);
  Eigen::Matrix2d bad = A;
  bad(0, 0) = NAN;
  EXPECT_THROW(ExactDelayMargin(bad, Eigen::Vector2d::Ones(), Eigen::RowVector2d::Ones()), InvalidInput);
  DelayMarginOptions options;
  options.frequency_grid_points = 3;
  EXPECT_THROW(EstimateDelayFromPhaseMargin(A, Eigen::Vector2d::Ones(), Eigen::RowVector2d::Ones(), options),
               InvalidInput);
  EXPECT_THROW(DelayedCharacteristicRoots(A, A, -1.0), InvalidInput);
  EXPECT_THROW(DelayedCharacteristicRoots(A, A, 0.1, 2), InvalidInput);
}

}  // namespace
}  // namespace balance::strategy
