// CR(m) eq. (9), CR at lag k eq. (8), OLS eq. (21): closed forms, convergence
// to a known discrete A, the measurement matrix H, and the diagnostics.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/common/eigen_decompositions.h"
#include "core/identification/autocorrelation.h"
#include "core/common/check.h"
#include "core/identification/estimators.h"
#include "simulate.h"

namespace balance::identification {
namespace {

using testing::LinearSystemSpec;
using testing::SimulateTrials;

// Stable 4 x 4 with a lightly damped complex pair (0.95 +- 0.1i) like a
// sampled postural mode, plus real modes 0.8 and 0.5, in a non-orthogonal
// basis so that every entry of A is non-trivial.
Eigen::MatrixXd KnownA4() {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(4, 4);
  d << 0.95, 0.10, 0, 0,  //
      -0.10, 0.95, 0, 0,  //
      0, 0, 0.80, 0,      //
      0, 0, 0, 0.50;
  Eigen::MatrixXd v(4, 4);
  v << 1.0, 0.3, -0.2, 0.1,  //
      0.2, 1.0, 0.4, -0.3,   //
      -0.1, 0.5, 1.0, 0.2,   //
      0.3, -0.2, 0.1, 1.0;
  return v * d * v.inverse();
}

Eigen::MatrixXd MixingH() {
  Eigen::MatrixXd h(4, 4);
  h << 1.0, 0.5, 0.0, -0.3,  //
      0.2, 1.0, 0.7, 0.0,    //
      0.0, -0.4, 1.0, 0.6,   //
      0.5, 0.0, 0.2, 1.0;
  return h;
}

TEST(EstimatorClosedForms, ScalarCrAtLagAndCrmMatchHandFormulas) {
  std::mt19937_64 rng(11);
  TrialSet set;
  for (int i = 0; i < 3; ++i) {
    set.trials.push_back(testing::SimulateScalarTrial(0.7, 1.0, 0.5, 2000, rng));
  }
  const Autocorrelation r = ComputeAutocorrelation(set, 11, true);
  EstimatorOptions options;
  // eq. (8): R(k+1) / R(k).
  for (int k = 1; k <= 5; ++k) {
    EXPECT_NEAR(EstimateCrAtLag(set, k, options).A(0, 0),
                r.Lag(k + 1)(0, 0) / r.Lag(k)(0, 0), 1e-13);
  }
  // eq. (21): R(1) / R(0).
  EXPECT_NEAR(EstimateOls(set, options).A(0, 0),
              r.Lag(1)(0, 0) / r.Lag(0)(0, 0), 1e-13);
  // eq. (9) for n_z = 1: [R2..R11][R1..R10]^+ = sum R(k+1)R(k) / sum R(k)^2.
  double numerator = 0.0, denominator = 0.0;
  for (int k = 1; k <= 10; ++k) {
    numerator += r.Lag(k + 1)(0, 0) * r.Lag(k)(0, 0);
    denominator += r.Lag(k)(0, 0) * r.Lag(k)(0, 0);
  }
  EXPECT_NEAR(EstimateCr(set, options).A(0, 0), numerator / denominator,
              1e-13);
  // CR(1) and CR at lag 1 are the same estimator.
  options.m = 1;
  EXPECT_NEAR(EstimateCr(set, options).A(0, 0),
              EstimateCrAtLag(set, 1, options).A(0, 0), 1e-14);
}

TEST(EstimatorClosedForms, OlsEqualsAppendix1RegressionUpToNormalisation) {
  // Appendix 1: Phi = (W^T W)^{-1} W^T T on one trial, A = Phi^T. Eq. (21)
  // normalises R(0) by N (all samples) instead of summing z_1..z_{N-1}; the
  // two differ by O(1/N): |z_N z_N^T| / N relative to R(0).
  LinearSystemSpec spec{KnownA4(), {}, 1.0, 0.0};
  const TrialSet set = SimulateTrials(spec, 1, 20000, 12);
  const Eigen::MatrixXd& z = set.trials[0];
  const Eigen::Index n = z.rows();
  const Eigen::MatrixXd w = z.topRows(n - 1);
  const Eigen::MatrixXd t = z.bottomRows(n - 1);
  const Eigen::MatrixXd phi = (w.transpose() * w).ldlt().solve(w.transpose() * t);
  EstimatorOptions options;
  options.remove_mean = false;
  const Eigen::MatrixXd ols = EstimateOls(set, options).A;
  // ~20 stationary SDs of slack for |z_N|^2 / P, times 1/N.
  EXPECT_LE((ols - phi.transpose()).norm(), 20.0 / n * KnownA4().norm());
  EXPECT_GT((ols - phi.transpose()).norm(), 0.0);  // genuinely two routes
}

TEST(EstimatorConvergence, KnownDiscreteANoMeasurementNoise) {
  // sigma_v = 0: both CR(10) and OLS are consistent. Error budget: the
  // jackknife SE of each entry; ||A_hat - A||_F^2 has expectation sum SE^2,
  // so 3 sqrt(sum SE^2) is a ~3-sigma bound, and 0.03 is the absolute bound
  // this length (5 x 200 000) must reach.
  const Eigen::MatrixXd a = KnownA4();
  LinearSystemSpec spec{a, {}, 1.0, 0.0};
  const TrialSet set = SimulateTrials(spec, 5, 200000, 13);
  EstimatorOptions options;
  for (const Estimate& e : {EstimateCr(set, options), EstimateOls(set, options)}) {
    const double error = (e.A - a).norm();
    const double se = e.standard_errors.norm();
    EXPECT_LT(error, 3.0 * se) << ToString(e.diagnostics.method);
    EXPECT_LT(error, 0.03) << ToString(e.diagnostics.method);
    EXPECT_NEAR(e.diagnostics.spectral_radius, 0.955, 0.01);
    EXPECT_TRUE(e.diagnostics.warnings.empty())
        << e.diagnostics.BriefReport();
  }
  // Shorter data, larger error: consistency, not luck at one length.
  const TrialSet short_set = SimulateTrials(spec, 5, 4000, 14);
  EXPECT_GT((EstimateCr(short_set, options).A - a).norm(),
            (EstimateCr(set, options).A - a).norm());
}

TEST(EstimatorConvergence, MeasurementNoiseBiasesOlsNotCr) {
  // sigma_v comparable to the state SD: eq. (17)'s multivariate analogue.
  const Eigen::MatrixXd a = KnownA4();
  LinearSystemSpec spec{a, {}, 1.0, 2.0};
  const TrialSet set = SimulateTrials(spec, 5, 200000, 15);
  EstimatorOptions options;
  const Estimate cr = EstimateCr(set, options);
  const Estimate ols = EstimateOls(set, options);
  EXPECT_LT((cr.A - a).norm(), 3.0 * cr.standard_errors.norm());
  EXPECT_LT((cr.A - a).norm(), 0.1);
  // OLS error is bias, many SEs away.
  EXPECT_GT((ols.A - a).norm(), 10.0 * ols.standard_errors.norm());
  EXPECT_GT((ols.A - a).norm(), 0.2);
}

TEST(MeasurementMatrix, KnownHEqualsIdentityOnTransformedData) {
  // z = H x + v. Estimating with options.H = H must equal estimating with
  // H = I on the data H^{-1} z. For OLS and CR at one lag this is an exact
  // identity (rounding only); for CR(m > 1) the pseudo-inverse weights the
  // stacked lags differently in the two coordinate systems, so the two are
  // different consistent estimators and agree to statistical precision.
  const Eigen::MatrixXd a = KnownA4();
  const Eigen::MatrixXd h = MixingH();
  LinearSystemSpec spec{a, h, 1.0, 0.3};
  const TrialSet z = SimulateTrials(spec, 5, 100000, 16);
  TrialSet x_hat = z;
  for (auto& trial : x_hat.trials) {
    trial = h.partialPivLu().solve(trial.transpose()).transpose();
  }
  EstimatorOptions with_h;
  with_h.H = h;
  EstimatorOptions identity;
  EXPECT_LE((EstimateOls(z, with_h).A - EstimateOls(x_hat, identity).A)
                .cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LE((EstimateCrAtLag(z, 2, with_h).A -
             EstimateCrAtLag(x_hat, 2, identity).A).cwiseAbs().maxCoeff(),
            1e-9);
  const Estimate cr_h = EstimateCr(z, with_h);
  const Estimate cr_i = EstimateCr(x_hat, identity);
  EXPECT_LT((cr_h.A - a).norm(), 3.0 * cr_h.standard_errors.norm());
  EXPECT_LT((cr_i.A - a).norm(), 3.0 * cr_i.standard_errors.norm());
  // Ignoring H estimates H A H^{-1}, which is not A.
  const Estimate cr_ignoring_h = EstimateCr(z, identity);
  EXPECT_GT((cr_ignoring_h.A - a).norm(), 0.3);
  EXPECT_LT((cr_ignoring_h.A - h * a * h.inverse()).norm(),
            3.0 * cr_ignoring_h.standard_errors.norm());
  // Eigenvalues are invariant under the similarity.
  EXPECT_NEAR(cr_h.diagnostics.spectral_radius,
              cr_ignoring_h.diagnostics.spectral_radius, 1e-9);
}

TEST(Diagnostics, NearZeroDynamicsWarnsForCrOnly) {
  std::mt19937_64 rng(17);
  TrialSet set;
  for (int i = 0; i < 5; ++i) {
    set.trials.push_back(testing::SimulateScalarTrial(0.02, 1.0, 1.0, 3000, rng));
  }
  EstimatorOptions options;
  const Estimate cr = EstimateCr(set, options);
  EXPECT_TRUE(cr.diagnostics.HasWarning(WarningCode::kNearZeroDynamics))
      << cr.diagnostics.BriefReport();
  EXPECT_LT(cr.diagnostics.ols_spectral_radius, 0.1);
  EXPECT_FALSE(EstimateOls(set, options)
                   .diagnostics.HasWarning(WarningCode::kNearZeroDynamics));
  // A clearly non-zero system does not warn.
  TrialSet strong;
  for (int i = 0; i < 5; ++i) {
    strong.trials.push_back(testing::SimulateScalarTrial(0.6, 1.0, 1.0, 3000, rng));
  }
  EXPECT_FALSE(EstimateCr(strong, options)
                   .diagnostics.HasWarning(WarningCode::kNearZeroDynamics));
}

TEST(Diagnostics, UnstableEstimateWarns) {
  // Model mismatch: AR(2) data z_t = 0.2 z_{t-1} + 0.7 z_{t-2} + e_t has
  // R(1) = (2/3) R(0), R(2) = (5/6) R(0) (Yule-Walker), so the first-order
  // CR(1) = R(2)/R(1) -> 1.25: an unstable fit that must be flagged.
  // (An explosive AR(1) would not do: with the paper's 1/(N-k) normalisation
  // R(k+1)/R(k) of an exploding series tends to 1/a < 1; see docs.)
  std::mt19937_64 rng(18);
  std::normal_distribution<double> normal(0.0, 1.0);
  TrialSet set;
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd z(20000, 1);
    double z1 = 0.0, z2 = 0.0;
    for (int t = -500; t < 20000; ++t) {
      const double next = 0.2 * z1 + 0.7 * z2 + normal(rng);
      z2 = z1;
      z1 = next;
      if (t >= 0) z(t, 0) = next;
    }
    set.trials.push_back(z);
  }
  EstimatorOptions options;
  options.m = 1;
  const Estimate e = EstimateCr(set, options);
  EXPECT_NEAR(e.A(0, 0), 1.25, 0.1);
  EXPECT_GE(e.diagnostics.spectral_radius, 1.0);
  EXPECT_TRUE(e.diagnostics.HasWarning(WarningCode::kUnstableEstimate));
  EXPECT_FALSE(EstimateOls(set, options)
                   .diagnostics.HasWarning(WarningCode::kUnstableEstimate));
}

TEST(Diagnostics, FewSamplesRankAndConditioning) {
  LinearSystemSpec spec{KnownA4(), {}, 1.0, 0.1};
  // Marginal length: 300 samples < 10 * n_z * m = 400 (+ m + 1) products.
  const TrialSet short_set = SimulateTrials(spec, 3, 300, 19);
  EXPECT_TRUE(EstimateCr(short_set, {}).diagnostics.HasWarning(
      WarningCode::kFewSamplesForLags));
  const TrialSet long_set = SimulateTrials(spec, 3, 5000, 20);
  const Estimate fine = EstimateCr(long_set, {});
  EXPECT_FALSE(fine.diagnostics.HasWarning(WarningCode::kFewSamplesForLags));
  EXPECT_EQ(fine.diagnostics.rank, 4);
  EXPECT_EQ(fine.diagnostics.lags, 10);
  EXPECT_GT(fine.diagnostics.condition_number, 1.0);
  // A duplicated channel: [R(1)..R(m)] has rank 4 of 5.
  TrialSet duplicated = long_set;
  for (auto& trial : duplicated.trials) {
    Eigen::MatrixXd wider(trial.rows(), 5);
    wider << trial, trial.col(0);
    trial = wider;
  }
  const Estimate rank_deficient = EstimateCr(duplicated, {});
  EXPECT_EQ(rank_deficient.diagnostics.rank, 4);
  EXPECT_TRUE(
      rank_deficient.diagnostics.HasWarning(WarningCode::kRankDeficient));
  EXPECT_TRUE(rank_deficient.diagnostics.HasWarning(
      WarningCode::kIllConditionedLagStack));
  EXPECT_TRUE(rank_deficient.A.allFinite());
  // Nearly collinear (1e-6 apart): full rank but ill-conditioned.
  TrialSet collinear = long_set;
  std::mt19937_64 rng(21);
  std::normal_distribution<double> normal(0.0, 1e-6);
  for (auto& trial : collinear.trials) {
    for (Eigen::Index t = 0; t < trial.rows(); ++t) {
      trial(t, 1) = trial(t, 0) + normal(rng);
    }
  }
  const Estimate ill = EstimateOls(collinear, {});
  EXPECT_TRUE(ill.diagnostics.HasWarning(WarningCode::kIllConditionedLagStack))
      << ill.diagnostics.BriefReport();
}

// Nothing varies: constant trials (zero after mean removal) and trials of
// 1e-200 (products underflow to 0) leave every lag product zero. Both CR
// and OLS refuse them on the autocorrelation (the request's trials) rather
// than return A = 0 with an infinite condition number; one constant
// channel among varying ones is still an estimate, with the rank warning.
TEST(Diagnostics, NoVariationAtAllIsRefusedOneConstantChannelWarns) {
  LinearSystemSpec spec{KnownA4(), {}, 1.0, 0.1};
  const TrialSet varying = SimulateTrials(spec, 3, 2000, 23);
  for (double level : {0.25, 1e-200}) {
    SCOPED_TRACE(level);
    TrialSet flat = varying;
    for (auto& trial : flat.trials) {
      trial.setConstant(level);
      if (level < 1e-100) trial.col(0).setLinSpaced(level, 2 * level);  // varies, but underflows
    }
    for (bool ols : {false, true}) {
      try {
        ols ? EstimateOls(flat, {}) : EstimateCr(flat, {});
        ADD_FAILURE() << "expected InvalidInput";
      } catch (const InvalidInput& e) {
        EXPECT_EQ(e.argument(), "autocorrelation");
        EXPECT_NE(std::string(e.what()).find("zero at every lag"), std::string::npos) << e.what();
      }
    }
  }
  TrialSet one_flat = varying;
  for (auto& trial : one_flat.trials) trial.col(2).setConstant(0.25);
  const Estimate partial = EstimateCr(one_flat, {});
  EXPECT_TRUE(partial.diagnostics.HasWarning(WarningCode::kRankDeficient));
  EXPECT_TRUE(partial.A.allFinite());
}

TEST(Diagnostics, BriefReportNamesMethodAndWarnings) {
  std::mt19937_64 rng(22);
  TrialSet set;
  set.trials.push_back(testing::SimulateScalarTrial(0.02, 1.0, 1.0, 3000, rng));
  const std::string report = EstimateCr(set, {}).diagnostics.BriefReport();
  EXPECT_NE(report.find("CR lags=10"), std::string::npos) << report;
  EXPECT_NE(report.find("NEAR_ZERO_DYNAMICS"), std::string::npos) << report;
}

}  // namespace
}  // namespace balance::identification
