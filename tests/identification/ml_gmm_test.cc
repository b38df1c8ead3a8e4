// Maximum likelihood (EM) and two-step GMM estimators: statistical
// consistency, recovery of known noise levels, agreement with OLS without
// measurement noise, independence of the start, the non-convergence warning,
// and the acceptance on Lee, Zhang & Hogan (2021)'s DIP simulation at the
// noisiest cell of Figs. 4-5 (sigma_e = 0.01, sigma_v = 0.005).
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/control/controller_gain.h"
#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/identification/estimators.h"
#include "core/identification/gmm_estimator.h"
#include "core/identification/ml_estimator.h"
#include "tests/identification/simulate.h"

namespace balance::identification {
namespace {

Eigen::MatrixXd TwoByTwo(double a, double b, double c, double d) {
  Eigen::MatrixXd m(2, 2);
  m << a, b, c, d;
  return m;
}

// Written here, independently of the estimator: one trial of the
// semi-implicit-Euler model of ml_estimator.h with p = 1,
//   qdot+ = qdot + dt (F x + u),  q+ = q + dt qdot+,  z = x + v.
Eigen::MatrixXd SimulateSemiImplicit(const Eigen::RowVector2d& f,
                                     double sigma_u, double sigma_v, double dt,
                                     int length, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  double q = 0, v = 0;
  Eigen::MatrixXd z(length, 2);
  for (int t = -3000; t < length; ++t) {
    if (t >= 0) {
      z(t, 0) = q + sigma_v * normal(rng);
      z(t, 1) = v + sigma_v * normal(rng);
    }
    const double acc = f(0) * q + f(1) * v + sigma_u * normal(rng);
    v += dt * acc;
    q += dt * v;
  }
  return z;
}

MlOptions GeneralOptions() {
  MlOptions o;
  o.structure = MlStructure::kGeneral;
  o.compute_standard_errors = false;
  o.max_iterations = 5000;
  return o;
}

TEST(MlEstimator, ErrorFallsLikeOneOverSqrtN) {
  // Noise as large as the sway: sigma_v = sigma_w = 1.
  testing::LinearSystemSpec spec;
  spec.A = TwoByTwo(0.9, 0.1, -0.1, 0.8);
  spec.process_sd = 1.0;
  spec.measurement_sd = 1.0;
  auto rms_error = [&](int length) {
    double sum = 0;
    const int seeds = 4;
    for (int s = 0; s < seeds; ++s) {
      const TrialSet data = testing::SimulateTrials(spec, 4, length, 100 + s);
      sum += (EstimateMl(data, GeneralOptions()).A - spec.A).squaredNorm();
    }
    return std::sqrt(sum / seeds);
  };
  const double small = rms_error(1000);
  const double large = rms_error(16000);
  // 16x the data: 1/sqrt(16) = 0.25 expected. The RMS over 4 seeds x 4
  // entries has a relative SD of roughly 1/sqrt(2 * 16) ~ 18 % per side, so
  // [0.12, 0.5] holds by a wide margin unless the estimator is biased
  // (ratio -> 1) or broken.
  EXPECT_GT(large / small, 0.12);
  EXPECT_LT(large / small, 0.5);
  // And the error itself is small in absolute terms: the asymptotic SD of
  // an entry here is ~0.01 at 64000 samples, so 0.05 is > 3 SD for the norm.
  EXPECT_LT(large, 0.05);
}

TEST(MlEstimator, RecoversMeasurementAndProcessNoise) {
  const double dt = 0.01, sigma_u = 1.0, sigma_v = 0.004;
  const Eigen::RowVector2d f(-40.0, -8.0);  // q'' = -40 q - 8 q' + u
  std::mt19937_64 rng(7);
  TrialSet data;
  data.sample_period = dt;
  for (int i = 0; i < 8; ++i) {
    data.trials.push_back(SimulateSemiImplicit(f, sigma_u, sigma_v, dt, 6000, rng));
  }
  MlOptions options;
  options.compute_standard_errors = false;
  const MlEstimate ml = EstimateMl(data, options);
  ASSERT_TRUE(ml.summary.converged);
  // sd(q) ~ 0.004 here, so on the position channel the measurement noise is
  // as large as the sway. 48000 samples per channel: a variance seen
  // directly would be known to sqrt(2/48000) ~ 0.6 %; seen through the
  // smoother, a few times that: 3 % on sigma_v, 6 % on Sigma_u (~4 SDs).
  // The velocity sways ~6x more than its noise (sd 0.025), so its noise is
  // ~2.5 % of that channel's variance and known ~3x less well: 8 %.
  EXPECT_NEAR(ml.summary.measurement_noise_sd(0), sigma_v, 0.03 * sigma_v);
  EXPECT_NEAR(ml.summary.measurement_noise_sd(1), sigma_v, 0.08 * sigma_v);
  ASSERT_EQ(ml.summary.process_noise_covariance.rows(), 1);
  EXPECT_NEAR(ml.summary.process_noise_covariance(0, 0), sigma_u * sigma_u,
              0.06 * sigma_u * sigma_u);
  // F itself: the gains the method is for. 5 % of |F|.
  EXPECT_LT((ml.summary.acceleration_matrix - f).norm(), 0.05 * f.norm());
}

TEST(MlEstimator, JackknifeErrorsMatchTheMonteCarloSpread) {
  const double dt = 0.01;
  const Eigen::RowVector2d f(-40.0, -8.0);
  auto simulate = [&](std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    TrialSet data;
    data.sample_period = dt;
    for (int i = 0; i < 4; ++i) {
      data.trials.push_back(SimulateSemiImplicit(f, 1.0, 0.004, dt, 5000, rng));
    }
    return data;
  };
  MlOptions options;
  options.compute_standard_errors = false;
  const int seeds = 8;
  std::vector<Eigen::MatrixXd> estimates;
  Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(2, 2);
  for (int s = 0; s < seeds; ++s) {
    estimates.push_back(EstimateMl(simulate(500 + s), options).A);
    mean += estimates.back() / seeds;
  }
  Eigen::MatrixXd var = Eigen::MatrixXd::Zero(2, 2);
  for (const auto& a : estimates) {
    var += (a - mean).array().square().matrix() / (seeds - 1);
  }
  options.compute_standard_errors = true;
  const MlEstimate ml = EstimateMl(simulate(500), options);
  ASSERT_EQ(ml.jackknife_replicates.size(), 4u);
  EXPECT_FALSE(ml.diagnostics.HasWarning(IterativeWarningCode::kJackknifeNotConverged));
  // Same definition as the CR jackknife (a second implementation).
  EXPECT_LT((ml.standard_errors - JackknifeStandardErrors(ml.jackknife_replicates)).norm(),
            1e-15);
  // A jackknife over 4 trials has 3 degrees of freedom (~40 % relative SD
  // per entry) and an 8-seed SD ~25 %; over the 2 x 2 entries the norms
  // agree within [0.4, 2.5] unless the replicates are wrong (e.g. not re-fit).
  const double ratio = ml.standard_errors.norm() / var.cwiseSqrt().norm();
  EXPECT_GT(ratio, 0.4);
  EXPECT_LT(ratio, 2.5);
}

TEST(MlEstimator, AgreesWithOlsWithoutMeasurementNoise) {
  testing::LinearSystemSpec spec;
  spec.A = TwoByTwo(0.9, 0.1, -0.1, 0.8);
  spec.measurement_sd = 0.0;
  const TrialSet data = testing::SimulateTrials(spec, 5, 4000, 11);
  EstimatorOptions eo;
  const Estimate ols = EstimateOls(data, eo);
  const MlEstimate ml = EstimateMl(data, GeneralOptions());
  // With r -> 0 the EM M-step is the least-squares regression of x+ on x,
  // i.e. OLS (up to O(1/N) normalisation). The ML estimate of a variance
  // whose truth is 0 lies on the boundary in about half of the samples and
  // O(N^{-1/4}) inside it otherwise (here sd ~0.09 against sigma_w = 1, a
  // variance of 0.8 %), which moves A by a fraction of its SE: the
  // estimates agree within half of OLS's jackknife SE, while a real
  // disagreement (the eq. (17) bias at sigma_v = 1 is ~0.1, 20 SE) would not.
  for (Eigen::Index i = 0; i < 2; ++i) {
    for (Eigen::Index j = 0; j < 2; ++j) {
      EXPECT_NEAR(ml.A(i, j), ols.A(i, j), 0.5 * ols.standard_errors(i, j))
          << i << "," << j;
    }
  }
  EXPECT_LT(ml.summary.measurement_noise_sd.maxCoeff(), 0.15);
}

TEST(MlEstimator, WarnsWhenNotConverged) {
  testing::LinearSystemSpec spec;
  spec.A = TwoByTwo(0.9, 0.1, -0.1, 0.8);
  spec.measurement_sd = 1.0;
  const TrialSet data = testing::SimulateTrials(spec, 3, 2000, 5);
  MlOptions options = GeneralOptions();
  options.max_iterations = 2;
  const MlEstimate ml = EstimateMl(data, options);
  EXPECT_FALSE(ml.summary.converged);
  EXPECT_LE(ml.summary.iterations, 2);
  EXPECT_TRUE(ml.diagnostics.HasWarning(IterativeWarningCode::kNotConverged));
}

TEST(MlEstimator, AcceleratedEmReachesThePlainEmFixedPoint) {
  // Plain EM is the reference: each step raises the likelihood, and run to
  // a tight tolerance on a small problem it reaches the maximum. Anderson
  // and SQUAREM must land on the same point, Anderson with fewer E-steps.
  testing::LinearSystemSpec spec;
  spec.A = TwoByTwo(0.9, 0.1, -0.1, 0.8);
  spec.measurement_sd = 1.0;
  const TrialSet data = testing::SimulateTrials(spec, 3, 2000, 7);
  MlOptions options = GeneralOptions();
  options.tolerance = 1e-10;
  options.max_iterations = 20000;
  options.acceleration = MlAcceleration::kNone;
  const MlEstimate plain = EstimateMl(data, options);
  ASSERT_TRUE(plain.summary.converged);
  for (MlAcceleration kind :
       {MlAcceleration::kSquarem, MlAcceleration::kAnderson, MlAcceleration::kQuasiNewton}) {
    options.acceleration = kind;
    options.gain_tolerance = 1e-7;  // quasi-Newton: as tight as the step test
    const MlEstimate fast = EstimateMl(data, options);
    SCOPED_TRACE(static_cast<int>(kind));
    ASSERT_TRUE(fast.summary.converged);
    EXPECT_LT(fast.summary.iterations, plain.summary.iterations);
    if (kind == MlAcceleration::kQuasiNewton) {
      // The quasi-Newton ascent maximises the steady-state log-likelihood
      // itself, whose maximum sits ~1e-5 nats above EM's fixed point (EM's
      // steady-state smoother leaves out the filter's start-up): as high
      // or higher, and A within 1e-5 relative.
      EXPECT_GE(fast.summary.log_likelihood, plain.summary.log_likelihood - 1e-6);
      EXPECT_LT(fast.summary.log_likelihood, plain.summary.log_likelihood + 1e-4);
      EXPECT_LT((fast.A - plain.A).norm(), 1e-5 * plain.A.norm());
      continue;
    }
    // Tolerance 1e-10 per step; plain EM's remaining distance is that over
    // (1 - rate), rate <= 0.999 here: 1e-6 relative on A, and the
    // likelihood is flat to second order there.
    EXPECT_LT((fast.A - plain.A).norm(), 1e-6 * plain.A.norm());
    EXPECT_NEAR(fast.summary.log_likelihood, plain.summary.log_likelihood, 1e-6);
  }
  options.acceleration = MlAcceleration::kAnderson;
  const int anderson = EstimateMl(data, options).summary.iterations;
  options.acceleration = MlAcceleration::kSquarem;
  EXPECT_LT(anderson, EstimateMl(data, options).summary.iterations);
}

TEST(MlEstimator, RejectsBadOptionsAndOddChannelsForTheStructuredModel) {
  MlOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.max_iterations = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_iterations"), std::string::npos);
  options = MlOptions();
  options.tolerance = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  options = MlOptions();
  options.anderson_memory = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("anderson_memory"), std::string::npos);
  options = MlOptions();
  options.gain_tolerance = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("gain_tolerance"), std::string::npos);

  TrialSet odd;
  odd.trials = {Eigen::MatrixXd::Random(100, 3)};
  try {
    EstimateMl(odd, MlOptions());
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.argument(), "options.structure");
  }
}

TEST(GmmEstimator, OptionsAreChecked) {
  GmmOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.lags = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("lags"), std::string::npos);
}

TEST(GmmEstimator, ConsistentAndNoWorseThanCrUnderMeasurementNoise) {
  testing::LinearSystemSpec spec;
  spec.A = TwoByTwo(0.9, 0.1, -0.1, 0.8);
  spec.measurement_sd = 1.0;
  double gmm_sq = 0, cr_sq = 0;
  for (int s = 0; s < 6; ++s) {
    const TrialSet data = testing::SimulateTrials(spec, 5, 6000, 300 + s);
    const GmmEstimate g = EstimateGmm(data, GmmOptions());
    ASSERT_EQ(g.jackknife_replicates.size(), 5u);
    EstimatorOptions eo;
    eo.compute_standard_errors = false;
    // Step one is CR(L) exactly (eq. (9) with m = L): a second algorithm.
    const Estimate cr = EstimateCr(data, eo);
    EXPECT_LT((g.first_step_A - cr.A).norm(), 1e-10);
    // Each entry within 4 jackknife SEs of the truth.
    EXPECT_TRUE(((g.A - spec.A).cwiseAbs().array() <=
                 4.0 * g.standard_errors.array() + 1e-12)
                    .all())
        << g.A;
    gmm_sq += (g.A - spec.A).squaredNorm();
    cr_sq += (cr.A - spec.A).squaredNorm();
  }
  // The efficient weight cannot be worse than the identity weight
  // asymptotically; 1.1 allows for the 6-seed sampling error of the ratio.
  EXPECT_LT(gmm_sq, 1.1 * cr_sq);
}

TEST(GmmEstimator, FallsBackToCrWithAWarningWhenJIsImplausible) {
  testing::LinearSystemSpec spec;
  spec.A = TwoByTwo(0.9, 0.1, -0.1, 0.8);
  spec.measurement_sd = 1.0;
  const TrialSet data = testing::SimulateTrials(spec, 3, 3000, 21);
  GmmOptions options;
  const GmmEstimate normal = EstimateGmm(data, options);
  // Under the model J ~ chi^2(n_z^2 (L - 1) = 36): its 1e-6 tail is ~90.
  EXPECT_GT(normal.j_statistic, 0.0);
  EXPECT_LT(normal.j_statistic, 90.0);
  EXPECT_FALSE(normal.diagnostics.HasWarning(IterativeWarningCode::kWeightFallback));
  options.max_j_per_dof = 1e-9;  // any J is now implausible
  const GmmEstimate fallback = EstimateGmm(data, options);
  EXPECT_TRUE(fallback.diagnostics.HasWarning(IterativeWarningCode::kWeightFallback));
  EstimatorOptions eo;
  eo.compute_standard_errors = false;
  // Exactly CR(10), computed by the CR code path (rounding only).
  EXPECT_LT((fallback.A - EstimateCr(data, eo).A).norm(), 1e-10);
}

// ---- The paper's DIP simulation (same setup as bench/reproduction). ----

struct DipErrors {
  double e_a = 0, e_k = 0;
};

DipErrors Evaluate(const control::LeePaperCase& c, const Eigen::MatrixXd& a) {
  const control::ContinuousGainEstimate g =
      control::EstimateContinuousGainFromDiscrete(c.continuous, a, c.dt);
  return {control::RelativeSpectralError(c.A_cl_continuous, g.A_cl),
          control::RelativeSpectralError(c.lqr.K, g.K)};
}

TrialSet SimulatePaperCell(const control::LeePaperCase& c, std::uint64_t seed) {
  control::DipSimulationOptions o;  // nonlinear, 5 x 9000, sigma_eta = 0.01
  o.sensory_noise_sd = 0.01;
  o.measurement_noise_sd = 0.005;
  o.seed = seed;
  TrialSet data;
  data.trials = control::SimulateDip(c.parameters, c.lqr.K, o);
  data.sample_period = c.dt;
  return data;
}

TEST(MlEstimator, SameEstimateFromEveryStart) {
  const control::LeePaperCase c = control::MakeLeePaperCase(2);
  const TrialSet data = SimulatePaperCell(c, 1);
  MlOptions options;
  options.compute_standard_errors = false;
  options.tolerance = 1e-8;
  options.gain_tolerance = 1e-5;
  std::vector<MlEstimate> fits;
  for (MlStart start : {MlStart::kOls, MlStart::kCr, MlStart::kGmm}) {
    options.start = start;
    fits.push_back(EstimateMl(data, options));
    ASSERT_TRUE(fits.back().summary.converged);
  }
  // One maximum: log-likelihoods within 0.01 nats (a 95 % likelihood
  // interval is ~2 nats wide) and gains within 0.1 % of each other, far
  // below the 2-7 % estimation error at this cell.
  const DipErrors ref = Evaluate(c, fits[0].A);
  for (std::size_t i = 1; i < fits.size(); ++i) {
    EXPECT_NEAR(fits[i].summary.log_likelihood, fits[0].summary.log_likelihood,
                0.01);
    const control::ContinuousGainEstimate gi =
        control::EstimateContinuousGainFromDiscrete(c.continuous, fits[i].A, c.dt);
    const control::ContinuousGainEstimate g0 =
        control::EstimateContinuousGainFromDiscrete(c.continuous, fits[0].A, c.dt);
    EXPECT_LT(control::RelativeSpectralError(g0.K, gi.K), 1e-3);
    EXPECT_GT(ref.e_k, 0.0);
  }
}

TEST(MlEstimator, BeatsCr10WhereMeasurementNoiseIsAsLargeAsTheSway) {
  // Acceptance: at sigma_e = 0.01, sigma_v = 0.005 (the cell where CR(10)
  // gives e_K ~ 30 % in case 1), mean over seeds of ML e_K <= 5 % and ML
  // better than CR(10) on both e_A and e_K, in both LQR cases. Two seeds
  // keep this under ~10 s; docs/identification.md has the 5-seed table
  // (bench/identification/ml_gmm_accuracy).
  for (int case_number : {1, 2}) {
    const control::LeePaperCase c = control::MakeLeePaperCase(case_number);
    DipErrors ml_mean, cr_mean;
    const int seeds = 2;
    for (int seed = 1; seed <= seeds; ++seed) {
      const TrialSet data = SimulatePaperCell(c, seed);
      EstimatorOptions eo;
      eo.compute_standard_errors = false;
      const DipErrors cr = Evaluate(c, EstimateCr(data, eo).A);
      MlOptions mo;
      mo.compute_standard_errors = false;
      const MlEstimate ml = EstimateMl(data, mo);
      EXPECT_TRUE(ml.summary.converged);
      const DipErrors e = Evaluate(c, ml.A);
      ml_mean.e_a += e.e_a / seeds;
      ml_mean.e_k += e.e_k / seeds;
      cr_mean.e_a += cr.e_a / seeds;
      cr_mean.e_k += cr.e_k / seeds;
      // The noise level the simulator used, recovered on the position
      // channels (measured directly, large sway): within 5 %.
      EXPECT_NEAR(ml.summary.measurement_noise_sd(0), 0.005, 0.00025);
      EXPECT_NEAR(ml.summary.measurement_noise_sd(1), 0.005, 0.00025);
    }
    SCOPED_TRACE(case_number);
    EXPECT_LE(ml_mean.e_k, 0.05);
    EXPECT_LT(ml_mean.e_k, cr_mean.e_k);
    EXPECT_LT(ml_mean.e_a, cr_mean.e_a);
  }
}

TEST(MlEstimator, QuasiNewtonReachesTheMaximumInFarFewerEStepsWhereEmCreeps) {
  // Case 1 at sigma_e = 0.01, sigma_v = 0.005: the fraction of missing
  // information is near 1, EM's map is nearly the identity along the
  // velocity channels' noise, and Anderson-accelerated EM needed 883
  // E-steps on this data (docs/identification.md). The quasi-Newton ascent
  // stops where a step predicted to gain at most 0.1 nats fails (its
  // gradient and the likelihood disagree at that level here), so it must
  // end within 0.1 nats of Anderson's (a 20th of a 95 % likelihood
  // interval's half-width) in a fraction of the E-steps, with the same
  // gains to 1 %, far below their ~3 % estimation error here.
  const control::LeePaperCase c = control::MakeLeePaperCase(1);
  const TrialSet data = SimulatePaperCell(c, 1);
  MlOptions options;
  options.compute_standard_errors = false;
  options.acceleration = MlAcceleration::kAnderson;
  const MlEstimate anderson = EstimateMl(data, options);
  options.acceleration = MlAcceleration::kQuasiNewton;
  const MlEstimate quasi_newton = EstimateMl(data, options);
  ASSERT_TRUE(anderson.summary.converged);
  ASSERT_TRUE(quasi_newton.summary.converged);
  EXPECT_GE(quasi_newton.summary.log_likelihood, anderson.summary.log_likelihood - 0.1)
      << quasi_newton.summary.log_likelihood - anderson.summary.log_likelihood << " nats, "
      << quasi_newton.summary.iterations << " E-steps";
  EXPECT_LT(quasi_newton.summary.iterations * 4, anderson.summary.iterations);
  const control::ContinuousGainEstimate ga =
      control::EstimateContinuousGainFromDiscrete(c.continuous, anderson.A, c.dt);
  const control::ContinuousGainEstimate gq =
      control::EstimateContinuousGainFromDiscrete(c.continuous, quasi_newton.A, c.dt);
  EXPECT_LT(control::RelativeSpectralError(ga.K, gq.K), 0.01);
}

}  // namespace
}  // namespace balance::identification
