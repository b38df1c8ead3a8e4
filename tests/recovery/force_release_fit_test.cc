// Fits from the release of a held force (the force-release protocol of Zelei et al. 2021, Methods
// "Procedure"; FitStartModel::kForceRelease, output_error_fit.h
// "Force-release model"). The recordings come from the independent
// simulator (dde_simulator.h, RK4 at 1 ms from the exact constant lean),
// the fit integrates its own window on the 1/120 s step from the
// SG-smoothed history.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/recovery/output_error_fit.h"
#include "core/recovery/recovery_fit.h"
#include "synthetic_recovery.h"

namespace balance::recovery {
namespace {

using namespace testing;  // synthetic_recovery.h

using Case = testing::AcceptanceCase;

RecoveryFitOptions FromRelease(double t0 = 0.0) {
  RecoveryFitOptions o;
  o.window.max_excursion_time_s = t0;
  o.start_model = FitStartModel::kForceRelease;
  return o;
}

// Noise-free: (p, d, tau) and the held lean recovered to the accuracy of the
// two integrators and the SG history (measured 0.04-0.09 ms, <= 0.04 %),
// also when the release falls between samples (phase 3.7 ms of the 8.3 ms
// frame: a model started at the first sample instead would be off by that).
TEST(ForceReleaseFitTest, NoiseFreeRecoversParametersAndLean) {
  for (const Case& c : {kTau010, kTau015High, kTau020Low}) {
    for (double phase : {0.0, 0.0037}) {
      SyntheticTrial trial = TrialOf(c, 1);
      trial.noise_sd_rad = 0.0;
      trial.sample_phase_s = phase;
      const RecoveryFit fit = FitRecovery(MakeSyntheticRelease(trial), trial.a, FromRelease());
      const std::string where = "tau " + std::to_string(c.tau) + " phase " + std::to_string(phase);
      EXPECT_EQ(fit.start_model, FitStartModel::kForceRelease);
      EXPECT_NEAR(fit.tau_s, c.tau, 2e-4) << where << ": " << fit.BriefReport();
      EXPECT_NEAR(fit.p, c.p, 1e-3 * c.p) << where;
      EXPECT_NEAR(fit.d, c.d, 1e-3 * c.d) << where;
      // theta_r relative to the calibrated normal posture.
      const double lean = SyntheticReleaseLean(trial) - fit.window.posture_offset_rad;
      EXPECT_NEAR(fit.held_reference_rad, lean, 1e-3 * std::abs(lean)) << where;
      EXPECT_NEAR(fit.output_error.held_reference_rad, fit.held_reference_rad, 1e-12);
      EXPECT_LT(fit.output_error.rms_rad, 2e-6) << where;  // 0.6 % of 0.02 deg

      // x_r as a free parameter (fit_held_reference) finds the same point;
      // x_r is then weakly determined (its column equals the response to a
      // history offset, which the free initial state nearly spans): 0.14 %
      // from the lean at tau = 0.20 s (measured), 0.3 % allowed.
      RecoveryFitOptions free_reference = FromRelease();
      free_reference.output_error.fit_held_reference = true;
      const RecoveryFit g = FitRecovery(MakeSyntheticRelease(trial), trial.a, free_reference);
      EXPECT_NEAR(g.tau_s, c.tau, 2e-4) << where << ": " << g.BriefReport();
      EXPECT_NEAR(g.held_reference_rad, lean, 3e-3 * std::abs(lean)) << where;
    }
  }
}

// The release without the held-reference term (a free response from t0) is
// the wrong model: its best fit leaves a residual far above the noise-free
// floor. Guards that the release column really enters the projection.
TEST(ForceReleaseFitTest, FreeResponseModelCannotExplainARelease) {
  SyntheticTrial trial = TrialOf(kTau015, 1);
  trial.noise_sd_rad = 0.0;
  RecoveryFitOptions free = FromRelease();
  free.start_model = FitStartModel::kFreeResponse;
  const RecoveryFit wrong = FitRecovery(MakeSyntheticRelease(trial), trial.a, free);
  EXPECT_GT(wrong.output_error.rms_rad, 50 * 2e-6) << wrong.BriefReport();
}

// Fit acceptance from the release instant (0.02 deg noise, 120 Hz):
// tau within 5 ms, p and d within 5 %. Measured over seeds 1-40
// (recovery_fit_start_study): 40/40 at 0.15 and 0.20 s (worst 2.8 / 2.3 /
// 1.8 / 2.0 ms).
void ExpectAcceptance(const Case& c) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const SyntheticTrial trial = TrialOf(c, seed);
    const RecoveryFit fit = FitRecovery(MakeSyntheticRelease(trial), trial.a, FromRelease());
    EXPECT_NEAR(fit.tau_s, c.tau, 0.005) << "seed " << seed << ": " << fit.BriefReport();
    EXPECT_NEAR(fit.p, c.p, 0.05 * c.p) << "seed " << seed;
    EXPECT_NEAR(fit.d, c.d, 0.05 * c.d) << "seed " << seed;
    EXPECT_NEAR(fit.output_error.rms_rad, trial.noise_sd_rad, 0.1 * trial.noise_sd_rad);
    EXPECT_FALSE(fit.outside_stable_region);
  }
}
TEST(ForceReleaseAcceptance, Tau015) {
  ExpectAcceptance(kTau015);
  ExpectAcceptance(kTau015High);
}
TEST(ForceReleaseAcceptance, Tau020) {
  ExpectAcceptance(kTau020);
  ExpectAcceptance(kTau020Low);
}

double CramerRaoSd(const Case& c) {
  SyntheticTrial trial = TrialOf(c, 1);
  trial.noise_sd_rad = 0.0;
  const RecoveryRecording r = MakeSyntheticRelease(trial);
  const RecoveryFitOptions fo = FromRelease();
  const PreparedRecovery s =
      PrepareRecovery(r, DetectRecoveryWindow(r, fo.window), fo.differentiator);
  OutputErrorFitOptions o;
  o.max_step_s = 1e-3;  // see output_error_fit_test.cc, DelayCramerRaoSd
  o.model_force_release = true;
  return DelayCramerRaoSd(s, trial.a, trial.p, trial.d, trial.tau, 0.02 * kDegree, o);
}

// tau = 0.10 s from the release: the bound is 2.5 / 3.0 ms (an SD of
// 1.7 ms is what "every seed within 5 ms" needs), 30-fold below the
// maximum-excursion fit's 400 ms, and the fit attains it (RMS over seeds
// 1-8 / bound in [0.5, 1.5]: the 95 % range of a chi_8 ratio is
// [0.52, 1.41]; measured over 40 seeds 1.00 / 0.97, 39 / 36 of 40 within
// 5 ms).
TEST(ForceReleaseAcceptance, Tau010EfficientFromRelease) {
  for (const Case& c : {kTau010, kTau010Low}) {
    const double bound = CramerRaoSd(c);
    EXPECT_GT(bound, 0.001);
    EXPECT_LT(bound, 0.004);
    double mean_square = 0.0;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      const SyntheticTrial trial = TrialOf(c, seed);
      const RecoveryFit fit = FitRecovery(MakeSyntheticRelease(trial), trial.a, FromRelease());
      mean_square += std::pow(fit.tau_s - c.tau, 2) / 8.0;
      EXPECT_NEAR(fit.p, c.p, 0.05 * c.p) << "seed " << seed;
      EXPECT_NEAR(fit.d, c.d, 0.05 * c.d) << "seed " << seed;
    }
    const double ratio = std::sqrt(mean_square) / bound;
    EXPECT_GT(ratio, 0.5) << "p " << c.p;
    EXPECT_LT(ratio, 1.5) << "p " << c.p;
  }
}

TEST(ForceReleaseFitTest, OptionsNameTheRule) {
  std::string error;
  RecoveryFitOptions o;
  o.start_model = FitStartModel::kForceRelease;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("window.max_excursion_time_s"), std::string::npos) << error;
  o = FromRelease();
  o.refine_continuously = true;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("kForceRelease"), std::string::npos) << error;
  o = FromRelease();  // the eq. (11) sweep alone is biased by +5 ms there
  o.refinement_method = RecoveryRefinement::kNone;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("kOutputError"), std::string::npos) << error;
  EXPECT_TRUE(FromRelease().IsValid(&error)) << error;
  EXPECT_STREQ(ToString(FitStartModel::kForceRelease), "force_release");
}

}  // namespace
}  // namespace balance::recovery
