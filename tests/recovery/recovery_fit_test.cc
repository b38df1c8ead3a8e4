#include "core/recovery/recovery_fit.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/delay/rightmost_roots.h"
#include "core/recovery/pendulum_model.h"
#include "synthetic_recovery.h"

namespace balance::recovery {
namespace {

using testing::kDegree;
using testing::MakeSyntheticRecovery;
using testing::SubjectA;
using testing::SyntheticTrial;

struct TrialCase {
  double tau, p, d, mass, height;
};

// Fit acceptance cases: tau in {0.10, 0.15, 0.20} s, (p, d) around the
// paper's means (Table 1: 5.37, 3.55), a of subjects of Table 3, 120 Hz,
// the paper's grid procedure: tau within +-5 ms, p and d within 5%.
// KNOWN GAP (docs/recovery.md): with 0.02 deg white tilt noise the eq. (11)
// fit does NOT meet this (tau errors up to ~100 ms: the (p, d, tau) valley
// of eq. (11) is nearly flat and theta'' noise dominates). Here the cases
// run noise-free (the residual is then the differentiator error only) and
// with a posture offset that the calibration must remove.
class AcceptanceFit : public ::testing::TestWithParam<TrialCase> {};

TEST_P(AcceptanceFit, RecoversDelayAndGainsNoiseFree) {
  const TrialCase c = GetParam();
  SyntheticTrial trial;
  trial.a = SubjectA(c.mass, c.height);
  trial.tau = c.tau;
  trial.p = c.p;
  trial.d = c.d;
  trial.noise_sd_rad = 0.0;
  trial.posture_offset_rad = 0.8 * kDegree;
  trial.duration_s = 20.0;  // 15 s of quiet standing after t2, as in Zelei et al. 2021
  const RecoveryFit fit = FitRecovery(MakeSyntheticRecovery(trial), trial.a);
  EXPECT_NEAR(fit.tau_s, c.tau, 0.005) << fit.BriefReport();
  EXPECT_NEAR(fit.p, c.p, 0.05 * c.p) << fit.BriefReport();
  EXPECT_NEAR(fit.d, c.d, 0.05 * c.d) << fit.BriefReport();
  EXPECT_FALSE(fit.outside_stable_region);
  EXPECT_LT(fit.gamma1, 0.0);
  EXPECT_GT(fit.r_squared, 0.99);
  EXPECT_EQ(fit.coarse_sweep.size(), 17u);  // [0, 0.4] step 0.025
  EXPECT_FALSE(fit.refined);
}

// Noise compensation (fixed_delay_fit.h) removes the systematic pull of
// correlated differentiator noise towards small tau: over 4 seeds at
// 0.02 deg the mean delay error with compensation is smaller than without
// (without: ~-130 ms at tau = 0.2 s, measured).
TEST(RecoveryFitTest, NoiseCompensationReducesDelayBias) {
  double compensated = 0.0, plain = 0.0;
  for (std::uint64_t seed : {21u, 22u, 23u, 24u}) {
    SyntheticTrial trial;
    trial.tau = 0.2;
    trial.seed = seed;
    trial.duration_s = 20.0;
    const RecoveryRecording r = MakeSyntheticRecovery(trial);
    // The eq. (11) sweep alone (no refinement): compensation acts there.
    RecoveryFitOptions on;
    on.refinement_method = RecoveryRefinement::kNone;
    RecoveryFitOptions off = on;
    off.compensate_noise = false;
    compensated += FitRecovery(r, trial.a, on).tau_s - trial.tau;
    plain += FitRecovery(r, trial.a, off).tau_s - trial.tau;
  }
  EXPECT_LT(std::abs(compensated), std::abs(plain));
  EXPECT_LT(plain / 4.0, -0.05);  // the bias being compensated is real
}

INSTANTIATE_TEST_SUITE_P(
    PaperMeans, AcceptanceFit,
    ::testing::Values(TrialCase{0.10, 5.4, 3.6, 95, 1.92}, TrialCase{0.15, 5.4, 3.6, 77, 1.76},
                      TrialCase{0.20, 5.4, 3.6, 50, 1.61}, TrialCase{0.10, 4.8, 3.2, 62, 1.84},
                      TrialCase{0.15, 6.0, 3.9, 83, 1.78}, TrialCase{0.20, 5.0, 3.4, 70, 1.73}));

// An off-grid delay: the grid sweep is limited to its 5 ms step; the Ceres
// refinement moves tau off the grid and lowers eq. (11). Noise-free, so the
// only error left is the differentiator's: tau within 1 ms, gains within 1%.
TEST(RecoveryFitTest, ContinuousRefinementResolvesOffGridDelay) {
  SyntheticTrial trial;
  trial.tau = 0.1237;
  trial.noise_sd_rad = 0.0;
  trial.duration_s = 20.0;
  const RecoveryRecording r = MakeSyntheticRecovery(trial);
  RecoveryFitOptions grid_options;
  grid_options.refinement_method = RecoveryRefinement::kNone;
  const RecoveryFit grid = FitRecovery(r, trial.a, grid_options);
  RecoveryFitOptions options;
  options.refine_continuously = true;
  const RecoveryFit refined = FitRecovery(r, trial.a, options);
  EXPECT_TRUE(refined.refined);
  EXPECT_LE(refined.residual, grid.residual);
  EXPECT_NEAR(refined.tau_s, trial.tau, 0.001) << refined.refinement.ceres_report;
  EXPECT_NEAR(refined.p, trial.p, 0.01 * trial.p);
  EXPECT_NEAR(refined.d, trial.d, 0.01 * trial.d);
  EXPECT_LT(std::abs(refined.tau_s - trial.tau), std::abs(grid.tau_s - trial.tau) + 1e-4);
}

// A robust loss resists spikes (marker dropouts) better than plain least
// squares: 12 spikes of 1 deg. (Only the gain error is compared: with spikes
// the Cauchy refinement may still settle in another point of the flat
// (p, d, tau) valley, docs/recovery.md.)
TEST(RecoveryFitTest, RobustLossResistsSpikes) {
  SyntheticTrial trial;
  trial.noise_sd_rad = 0.0;
  trial.duration_s = 20.0;
  RecoveryRecording r = MakeSyntheticRecovery(trial);
  for (int k = 0; k < 12; ++k) r.theta_rad(300 + 97 * k) += 1.0 * kDegree;
  RecoveryFitOptions options;
  options.refine_continuously = true;
  options.refinement.loss = RobustLoss::kCauchy;
  options.compensate_noise = false;
  const RecoveryFit robust = FitRecovery(r, trial.a, options);
  RecoveryFitOptions plain_options;
  plain_options.compensate_noise = false;
  plain_options.refinement_method = RecoveryRefinement::kNone;
  const RecoveryFit plain = FitRecovery(r, trial.a, plain_options);
  const double robust_error = std::abs(robust.p - trial.p) / trial.p +
                              std::abs(robust.d - trial.d) / trial.d;
  const double plain_error =
      std::abs(plain.p - trial.p) / trial.p + std::abs(plain.d - trial.d) / trial.d;
  EXPECT_LT(robust_error, plain_error);
}

// Outside the D-shaped region: a recording generated with gains that are
// too small diverges slowly; the fit must flag it (gamma1 >= 0).
TEST(RecoveryFitTest, FlagsFitOutsideStableRegion) {
  SyntheticTrial trial;
  trial.p = 0.6;  // p < a: unstable (Fig. 1b, the line p = a)
  trial.d = 1.0;
  trial.noise_sd_rad = 0.0;
  trial.duration_s = 6.0;
  const RecoveryRecording r = MakeSyntheticRecovery(trial);
  RecoveryFitOptions options;
  options.window.max_excursion_time_s = 0.8;
  options.window.fit_duration_s = 4.0;
  options.window.calibrate = false;
  options.window.calibration_start_s = 0.0;
  const RecoveryFit fit = FitRecovery(r, trial.a, options);
  EXPECT_TRUE(fit.outside_stable_region) << fit.BriefReport();
  EXPECT_GE(fit.gamma1, 0.0);
}

TEST(RecoveryFitTest, InvalidInputsNameTheField) {
  const SyntheticTrial trial;
  const RecoveryRecording r = MakeSyntheticRecovery(trial);
  auto message = [&](const RecoveryRecording& rec, const RecoveryFitOptions& o) {
    try {
      FitRecovery(rec, trial.a, o);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  RecoveryFitOptions o;
  // Too little data before t1 for tau_max = 0.4 s.
  RecoveryRecording late;
  const Eigen::Index skip = 170;  // starts at ~0.42 s, t1 ~ 0.6 s
  late.time_s = r.time_s.tail(r.time_s.size() - skip);
  late.theta_rad = r.theta_rad.tail(r.time_s.size() - skip);
  EXPECT_NE(message(late, o).find("tau_max_s"), std::string::npos);
  RecoveryFitOptions beyond;
  beyond.window.fit_duration_s = 20.0;
  EXPECT_NE(message(r, beyond).find("fit_duration_s"), std::string::npos);
  RecoveryRecording nan = r;
  nan.time_s(5) = NAN;
  EXPECT_NE(message(nan, o).find("recording.time_s"), std::string::npos);
  RecoveryFitOptions bad_grid;
  bad_grid.fine_step_s = 0.05;
  EXPECT_NE(message(r, bad_grid).find("fine_step_s"), std::string::npos);
  RecoveryFitOptions bad_sg;
  bad_sg.differentiator.window_s = -1.0;
  EXPECT_NE(message(r, bad_sg).find("differentiator.window_s"), std::string::npos);
  EXPECT_THROW(FitRecovery(r, -1.0), InvalidInput);
  EXPECT_THROW(FitRecovery(r, NAN), InvalidInput);
}

TEST(RecoveryFitTest, DecayRateAtZeroDelayIsOdeRoot) {
  // lambda^2 + 3 lambda + (5 - 1) = 0 -> lambda = -1.5 +- i sqrt(7)/2.
  EXPECT_NEAR(DecayRate(1.0, 0.0, 5.0, 3.0), -1.5, 1e-15);
  // lambda^2 + 5 lambda + 4 = 0 -> -1, -4.
  EXPECT_NEAR(DecayRate(1.0, 0.0, 5.0, 5.0), -1.0, 1e-15);
  // tau > 0 delegates to the root finder (the reference root).
  EXPECT_NEAR(DecayRate(0.7, 0.2, 3.0, 2.0), -1.06068323, 1e-8);
}

}  // namespace
}  // namespace balance::recovery
