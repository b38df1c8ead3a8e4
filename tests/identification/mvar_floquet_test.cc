// MVAR(p) Yule-Walker with AIC (Appendix 2) and the Floquet multiplier from
// Poincare-section data (Appendix 5).
#include <cmath>
#include <complex>
#include <random>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/identification/estimators.h"
#include "core/identification/floquet.h"
#include "core/identification/mvar.h"
#include "simulate.h"

namespace balance::identification {
namespace {

// z_t = A1 z_{t-1} + A2 z_{t-2} + e_t, n_z = 2, stable (checked below).
TrialSet SimulateVar2(const Eigen::Matrix2d& a1, const Eigen::Matrix2d& a2,
                      int trials, int length, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  TrialSet set;
  for (int i = 0; i < trials; ++i) {
    Eigen::MatrixXd z(length, 2);
    Eigen::Vector2d prev = Eigen::Vector2d::Zero(), prev2 = prev;
    for (int t = -1000; t < length; ++t) {
      const Eigen::Vector2d next =
          a1 * prev + a2 * prev2 + Eigen::Vector2d(normal(rng), normal(rng));
      prev2 = prev;
      prev = next;
      if (t >= 0) z.row(t) = next.transpose();
    }
    set.trials.push_back(z);
  }
  return set;
}

TEST(Mvar, OrderOneEqualsOls) {
  Eigen::MatrixXd a(3, 3);
  a << 0.7, 0.2, 0.0, -0.1, 0.8, 0.1, 0.05, 0.0, 0.6;
  const TrialSet set = testing::SimulateTrials({a, {}, 1.0, 0.5}, 4, 5000, 41);
  MvarOptions options;
  options.order = 1;
  const MvarEstimate mvar = EstimateMvar(set, options);
  const Estimate ols = EstimateOls(set, {});
  ASSERT_EQ(mvar.coefficients.size(), 1u);
  // Same R_hat(0), R_hat(1); only the solver differs (SVD of R(0) vs SVD of
  // the 1-block Toeplitz matrix, which is R(0)): rounding-level agreement.
  EXPECT_LE((mvar.coefficients[0] - ols.A).cwiseAbs().maxCoeff(), 1e-12);
  // With a known H as well.
  Eigen::MatrixXd h(3, 3);
  h << 1, 0.3, 0, 0, 1, -0.2, 0.4, 0, 1;
  options.H = h;
  EstimatorOptions ols_options;
  ols_options.H = h;
  EXPECT_LE((EstimateMvar(set, options).coefficients[0] -
             EstimateOls(set, ols_options).A).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Mvar, RecoversKnownVar2AndAicPicksTwo) {
  Eigen::Matrix2d a1, a2;
  a1 << 0.5, 0.2, -0.1, 0.4;
  a2 << 0.3, 0.0, 0.1, -0.3;
  const TrialSet set = SimulateVar2(a1, a2, 5, 40000, 42);
  MvarOptions options;  // order 0: AIC over 1..10
  const MvarEstimate e = EstimateMvar(set, options);
  EXPECT_EQ(e.order, 2) << "AIC(1..3) = " << e.aic[0] << " " << e.aic[1] << " "
                        << e.aic[2];
  ASSERT_EQ(e.aic.size(), 10u);
  EXPECT_EQ(std::min_element(e.aic.begin(), e.aic.end()) - e.aic.begin() + 1,
            e.order);
  // OLS-regression SD of each coefficient ~ 1/sqrt(2e5 * var ratio) < 0.005;
  // 0.02 is > 4 SD.
  EXPECT_LE((e.coefficients[0] - a1).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_LE((e.coefficients[1] - a2).cwiseAbs().maxCoeff(), 0.02);
  // Unit innovations.
  EXPECT_LE((e.noise_covariance - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(),
            0.02);
  // Companion spectrum matches the true one.
  Eigen::Matrix4d truth = Eigen::Matrix4d::Zero();
  truth.topLeftCorner<2, 2>() = a1;
  truth.topRightCorner<2, 2>() = a2;
  truth.bottomLeftCorner<2, 2>().setIdentity();
  const double true_radius = truth.eigenvalues().cwiseAbs().maxCoeff();
  EXPECT_LT(true_radius, 1.0);
  EXPECT_NEAR(e.diagnostics.spectral_radius, true_radius, 0.02);
  EXPECT_EQ(e.diagnostics.method, EstimatorMethod::kMvar);
  // A first-order CR/OLS fit cannot represent this process: the AIC of p = 1
  // is clearly worse than p = 2.
  EXPECT_GT(e.aic[0] - e.aic[1], 0.01);
}

TEST(Mvar, RejectsBadOptionsAndShortData) {
  Eigen::Matrix2d a1 = 0.5 * Eigen::Matrix2d::Identity();
  const TrialSet set = SimulateVar2(a1, Eigen::Matrix2d::Zero(), 2, 11, 43);
  MvarOptions options;
  options.order = -1;
  EXPECT_THROW(EstimateMvar(set, options), InvalidInput);
  options.order = 0;  // max_order 10 needs N >= 12
  EXPECT_THROW(EstimateMvar(set, options), InvalidInput);
  options.max_order = 3;
  EXPECT_NO_THROW(EstimateMvar(set, options));
  options.H = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_THROW(EstimateMvar(set, options), InvalidInput);
}

// A nonlinear 2-D Poincare map with fixed point x* = (1, -0.5) and Jacobian
// A_p (eigenvalues 0.7 e^{+-0.9 i}, modulus 0.7): the linearisation of App. 5.
Eigen::Vector2d PoincareMap(const Eigen::Vector2d& x, const Eigen::Matrix2d& ap) {
  const Eigen::Vector2d fixed(1.0, -0.5);
  const Eigen::Vector2d d = x - fixed;
  return fixed + ap * d + Eigen::Vector2d(0.3 * d(0) * d(0), -0.2 * d(0) * d(1));
}

TEST(Floquet, MaximumMultiplierOfNoisyPoincareSections) {
  const double modulus = 0.7, angle = 0.9;
  Eigen::Matrix2d rotation;
  rotation << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  Eigen::Matrix2d basis;
  basis << 1.0, 0.4, -0.2, 1.0;
  const Eigen::Matrix2d ap = basis * (modulus * rotation) * basis.inverse();
  std::mt19937_64 rng(44);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double sigma_w = 0.01, sigma_v = 0.01;  // measurement ~ cycle noise
  TrialSet sections;
  for (int i = 0; i < 5; ++i) {
    Eigen::MatrixXd z(20000, 2);  // strides per trial (long, for precision)
    Eigen::Vector2d x(1.0, -0.5);
    for (int t = 0; t < 20000; ++t) {
      z.row(t) = (x + sigma_v * Eigen::Vector2d(normal(rng), normal(rng))).transpose();
      x = PoincareMap(x, ap) + sigma_w * Eigen::Vector2d(normal(rng), normal(rng));
    }
    sections.trials.push_back(z);
  }
  const FloquetResult cr = EstimateFloquetMultiplier(sections, {});
  EXPECT_NEAR(cr.modulus, modulus, 4.0 * cr.modulus_standard_error + 0.005);
  EXPECT_NEAR(cr.modulus, modulus, 0.03);
  EXPECT_NEAR(std::abs(std::arg(cr.multiplier)), angle, 0.05);
  EXPECT_GT(cr.modulus_standard_error, 0.0);
  // OLS on the same sections is pulled toward 0 by the measurement noise.
  const Eigen::MatrixXd ols = EstimateOls(sections, {}).A;
  const double ols_modulus = ols.eigenvalues().cwiseAbs().maxCoeff();
  EXPECT_LT(ols_modulus, modulus - 0.05);
}

}  // namespace
}  // namespace balance::identification
