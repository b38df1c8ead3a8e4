#include "core/recovery/output_error_fit.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/recovery/pendulum_model.h"
#include "core/recovery/recovery_fit.h"
#include "synthetic_recovery.h"

namespace balance::recovery {
namespace {

using namespace testing;  // synthetic_recovery.h

struct Prepared {
  RecoveryFit sweep;
  PreparedRecovery prepared;
};

Prepared Prepare(const RecoveryRecording& r, double a) {
  RecoveryFitOptions o;
  o.refinement_method = RecoveryRefinement::kNone;
  Prepared out;
  out.sweep = FitRecovery(r, a, o);
  out.prepared = PrepareRecovery(r, out.sweep.window, o.differentiator);
  return out;
}

// The window simulation against an independent integrator: dde_simulator.h
// (RK4, 1 ms step, exact zero history) generated the noise-free recording;
// the output-error simulation restarts at t1 from the SG-smoothed history
// with a fitted initial state on a step of tau / ceil(240 tau). It models
// the calibrated theta (prepared.theta_raw), whose calibration over [t2, t3]
// removed a ~1e-5 rad tail of the decay: the fitted offset delta must undo
// exactly that. The SG smoothing bias of the history (degree 4, 0.25 s) and
// the two RK4 errors are ~1e-7 rad; 1e-6 rad = 0.3 % of the 0.02 deg noise.
TEST(OutputErrorFitTest, SimulationMatchesIndependentIntegrator) {
  SyntheticTrial trial;
  trial.noise_sd_rad = 0.0;
  trial.tau = 0.1237;
  const RecoveryRecording r = MakeSyntheticRecovery(trial);
  const Prepared s = Prepare(r, trial.a);
  OutputErrorFitSummary summary;
  const Eigen::VectorXd sim = SimulateOutputErrorWindow(
      s.prepared, trial.a, trial.p, trial.d, trial.tau, OutputErrorFitOptions{},
      &summary);
  const Eigen::Index n = sim.size();
  const Eigen::VectorXd truth = s.prepared.theta_raw.segment(s.prepared.fit_begin, n);
  EXPECT_LT((sim - truth).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(summary.rms_rad, 1e-6);
  EXPECT_GT(summary.r_squared, 1.0 - 1e-9);
  // The fitted initial state is the calibrated theta(t1), the offset the
  // calibration's.
  EXPECT_NEAR(summary.initial_theta_rad, truth(0), 1e-6);
  EXPECT_NEAR(summary.posture_offset_rad, -s.sweep.window.posture_offset_rad, 1e-6);
}

// Noise-free exactness: from the sweep start (or a start 30 % off) the
// output-error fit returns the generating (p, d, tau), off the 5 ms grid
// too. Only the ~1e-7 rad simulation/history errors remain: 0.2 ms, 0.5 %.
// At tau = 0.10 s only from the sweep start: the cost there is so flat
// (DelayInformationLimit) that from 30 % off the ~1e-6 rad model errors
// already let LM slide along the valley (measured: to tau = 5 ms).
TEST(OutputErrorFitTest, NoiseFreeRecoversParametersExactly) {
  for (double tau : {0.10, 0.1237, 0.15, 0.20}) {
    SyntheticTrial trial;
    trial.noise_sd_rad = 0.0;
    trial.tau = tau;
    trial.posture_offset_rad = 0.5 * kDegree;
    const RecoveryRecording r = MakeSyntheticRecovery(trial);
    const Prepared s = Prepare(r, trial.a);
    for (int start = 0; start < (tau == 0.10 ? 1 : 2); ++start) {
      const double p0 = start == 0 ? s.sweep.p : 1.3 * trial.p;
      const double d0 = start == 0 ? s.sweep.d : 0.7 * trial.d;
      const double tau0 = start == 0 ? s.sweep.tau_s : tau + 0.02;
      const OutputErrorFitSummary f = FitOutputError(s.prepared, trial.a, p0, d0, tau0);
      EXPECT_NEAR(f.tau_s, tau, 2e-4) << f.ceres_report;
      EXPECT_NEAR(f.p, trial.p, 0.005 * trial.p) << f.ceres_report;
      EXPECT_NEAR(f.d, trial.d, 0.005 * trial.d) << f.ceres_report;
      EXPECT_LT(f.rms_rad, 1e-6);
      EXPECT_LE(f.final_cost, f.initial_cost);
    }
    // Window from the end of the push (t1 given): eq. (3) holds from there,
    // the history is the smoothed push phase (SG bias ~1e-7 rad); the same
    // tolerances hold.
    RecoveryFitOptions from_push_end;
    from_push_end.window.max_excursion_time_s = 0.3;
    const RecoveryFit g = FitRecovery(r, trial.a, from_push_end);
    EXPECT_NEAR(g.tau_s, tau, 2e-4) << g.BriefReport();
    EXPECT_NEAR(g.p, trial.p, 0.005 * trial.p) << g.BriefReport();
    EXPECT_NEAR(g.d, trial.d, 0.005 * trial.d) << g.BriefReport();
    EXPECT_LT(g.output_error.rms_rad, 1e-6);
  }
}

// Fit acceptance: tau in {0.10, 0.15, 0.20} s, (p, d) near the paper's
// means (5.4, 3.6), a of Zelei et al. 2021 subjects, 120 Hz, 0.02 deg white tilt
// noise: tau within 5 ms, p and d within 5 %, on every seed. The issue lets
// the caller give t1 ("detect t1 (maximum excursion) unless given"):
// `window_start_s` empty detects it (the paper's protocol), kPushEnd gives
// the end of the synthetic push, from when eq. (3) holds again.
using NoisyCase = testing::AcceptanceCase;
constexpr double kPushEnd = 0.3;  // SyntheticTrial::push_duration_s, push at t = 0

SyntheticTrial PushTrial(const NoisyCase& c, std::uint64_t seed, double push_duration_s = kPushEnd) {
  SyntheticTrial trial = testing::TrialOf(c, seed);
  trial.push_duration_s = push_duration_s;
  return trial;
}

RecoveryFitOptions StartAt(std::optional<double> window_start_s) {
  RecoveryFitOptions o;
  o.window.max_excursion_time_s = window_start_s;
  return o;
}

void ExpectAcceptance(const NoisyCase& c, std::initializer_list<std::uint64_t> seeds,
                      std::optional<double> window_start_s = std::nullopt,
                      double push_duration_s = kPushEnd) {
  for (std::uint64_t seed : seeds) {
    const SyntheticTrial trial = PushTrial(c, seed, push_duration_s);
    const RecoveryFit fit =
        FitRecovery(MakeSyntheticRecovery(trial), trial.a, StartAt(window_start_s));
    ASSERT_EQ(fit.refinement_method, RecoveryRefinement::kOutputError);
    ASSERT_EQ(fit.window.t1_detected, !window_start_s.has_value());
    EXPECT_NEAR(fit.tau_s, c.tau, 0.005) << "seed " << seed << ": " << fit.BriefReport();
    EXPECT_NEAR(fit.p, c.p, 0.05 * c.p) << "seed " << seed << ": " << fit.BriefReport();
    EXPECT_NEAR(fit.d, c.d, 0.05 * c.d) << "seed " << seed << ": " << fit.BriefReport();
    // The residual is white noise of the generating SD (0.02 deg): RMS
    // within 10 % (1200 samples: SD of the RMS ~2 %).
    EXPECT_NEAR(fit.output_error.rms_rad, trial.noise_sd_rad, 0.1 * trial.noise_sd_rad);
    EXPECT_FALSE(fit.outside_stable_region);
  }
}


// t1 = maximum excursion (the paper's protocol): met at tau = 0.20 s.
TEST(OutputErrorAcceptance, Tau020) {
  ExpectAcceptance(kTau020, {1, 2, 3, 4, 5});
  ExpectAcceptance(kTau020Low, {1, 2, 3, 4, 5});
}

// t1 given at the end of the push: the acceptance as stated, met at 0.15
// and 0.20 s (measured over seeds 1-8, bench tool recovery_fit_start_study:
// worst tau error 1.96 ms, p 1.1 %, d 0.6 %; Cramer-Rao SD of tau <= 1.12 ms).
TEST(OutputErrorAcceptance, FromPushEndTau015) {
  ExpectAcceptance(kTau015, {1, 2, 3, 4, 5}, kPushEnd);
  ExpectAcceptance(kTau015High, {1, 2, 3, 4, 5}, kPushEnd);
}
TEST(OutputErrorAcceptance, FromPushEndTau020) {
  ExpectAcceptance(kTau020, {1, 2, 3, 4, 5}, kPushEnd);
  ExpectAcceptance(kTau020Low, {1, 2, 3, 4, 5}, kPushEnd);
}

// A brief push (50 ms, e.g. an impact) with its end given: the acceptance
// as stated at all three delays. The reaction to the push is then inside
// the window (Cramer-Rao SD of tau 1.2 / 1.6 ms at 0.10 s, 0.3-0.6 ms at
// 0.15 / 0.20 s, recovery_fit_start_study); measured over seeds 1-40 the
// worst tau errors are 3.1 / 3.6 / 1.2 / 1.1 / 0.9 / 1.0 ms, all 240 fits
// within the acceptance. After the smooth 0.3 s push the same fit misses at
// 0.10 s (bound 5.8 ms: DelayInformationLimit), from the maximum excursion
// at 0.10 s any push does (bound >= 400 ms).
constexpr double kBriefPush = 0.05;
TEST(OutputErrorAcceptance, BriefPushFromPushEndTau010) {
  ExpectAcceptance(kTau010, {1, 2, 3, 4, 5}, kBriefPush, kBriefPush);
  ExpectAcceptance(kTau010Low, {1, 2, 3, 4, 5}, kBriefPush, kBriefPush);
}
TEST(OutputErrorAcceptance, BriefPushFromPushEndTau015) {
  ExpectAcceptance(kTau015, {1, 2, 3, 4, 5}, kBriefPush, kBriefPush);
  ExpectAcceptance(kTau015High, {1, 2, 3, 4, 5}, kBriefPush, kBriefPush);
}
TEST(OutputErrorAcceptance, BriefPushFromPushEndTau020) {
  ExpectAcceptance(kTau020, {1, 2, 3, 4, 5}, kBriefPush, kBriefPush);
  ExpectAcceptance(kTau020Low, {1, 2, 3, 4, 5}, kBriefPush, kBriefPush);
}

// A given t1 between samples: the model starts at t1 itself, in both
// initial-state modes, so moving the sample grid by 3.7 ms under the same
// recovery leaves the noise-free fit where it was (measured: 0.02 ms free,
// 0.18 ms continued state; starting the continued state at the first sample
// instead moved tau by 2.0 ms).
TEST(OutputErrorFitTest, GivenStartBetweenSamplesKeepsTheFit) {
  for (bool free_state : {true, false}) {
    double tau_at[2];
    for (int i = 0; i < 2; ++i) {
      SyntheticTrial trial = PushTrial(kTau015, 1);
      trial.noise_sd_rad = 0.0;
      trial.sample_phase_s = i == 0 ? 0.0 : 0.0037;
      RecoveryFitOptions o = StartAt(kPushEnd);
      o.output_error.fit_initial_state = free_state;
      const RecoveryFit fit = FitRecovery(MakeSyntheticRecovery(trial), trial.a, o);
      EXPECT_NEAR(fit.window.model_start_s, kPushEnd, 1e-12);
      tau_at[i] = fit.tau_s;
    }
    EXPECT_NEAR(tau_at[1], tau_at[0], 3e-4) << (free_state ? "free" : "continued") << " state";
  }
}

// The reported eq. (11) residual and residual posture offset at the
// output-error point use theta = x + delta: c = (a - p) delta. A recording
// left uncalibrated with a 0.5 deg lean must report that lean and an eq. (11)
// residual as small as the calibrated fit's (the opposite sign of c doubles
// the offset term instead: R grows by (2 (p - a) delta)^2 t_p ~ 2e-2).
TEST(OutputErrorFitTest, ReportsTheResidualOffsetWithItsSign) {
  SyntheticTrial trial = PushTrial(kTau015, 1);
  trial.noise_sd_rad = 0.0;
  trial.posture_offset_rad = 0.5 * kDegree;
  RecoveryFitOptions o = StartAt(kPushEnd);
  o.window.calibrate = false;
  const RecoveryFit raw = FitRecovery(MakeSyntheticRecovery(trial), trial.a, o);
  EXPECT_NEAR(raw.residual_posture_offset_rad, trial.posture_offset_rad, 1e-3 * trial.posture_offset_rad);
  EXPECT_NEAR(raw.output_error.posture_offset_rad, trial.posture_offset_rad, 1e-3 * trial.posture_offset_rad);
  trial.posture_offset_rad = 0.0;
  const RecoveryFit calibrated = FitRecovery(MakeSyntheticRecovery(trial), trial.a, StartAt(kPushEnd));
  EXPECT_LT(raw.residual, 2.0 * calibrated.residual + 1e-6) << raw.residual << " vs " << calibrated.residual;
}

// What does pass at tau = 0.15 s from the maximum excursion: no bias (mean
// tau error within 5 ms over 5 seeds; measured -1.4 ms) and far smaller
// errors than the eq. (11) sweep it starts from (sweep: mean |error| ~20 ms,
// measured).
TEST(OutputErrorAcceptance, Tau015UnbiasedAndBetterThanSweep) {
  double mean_error = 0.0, oe_abs = 0.0, sweep_abs = 0.0;
  const std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 5};
  for (std::uint64_t seed : seeds) {
    const SyntheticTrial trial = PushTrial(kTau015, seed);
    const RecoveryFit fit = FitRecovery(MakeSyntheticRecovery(trial), trial.a);
    mean_error += (fit.tau_s - trial.tau) / static_cast<double>(seeds.size());
    oe_abs += std::abs(fit.tau_s - trial.tau);
    sweep_abs += std::abs(fit.sweep_tau_s - trial.tau);
  }
  EXPECT_LT(std::abs(mean_error), 0.005);
  EXPECT_LT(oe_abs, 0.5 * sweep_abs);
}

// The Cramer-Rao bound. With white noise of SD s the covariance of any
// unbiased estimate of (p, d, tau) is at least s^2 (J^T J)^-1, J the
// Jacobian of the projected simulation (x0, v0, delta eliminated) at the
// truth, here by central differences on a noise-free recording. The
// simulation step is 1 ms, not the fit's 1/120 s: 0.10, 0.15 and 0.20 s are
// multiples of 1/120 s, where the step count tau / step changes, and the
// O(1e-7 rad) jump of the discretization error over the 2e-5 s difference
// corrupts J (at 1/120 s the tau = 0.10 s push-end bound came out 1.5 ms
// instead of 5.8 ms; at 1 ms it is the same for tau steps 1e-5..1e-3 s).
double DelayCramerRaoSd(const NoisyCase& c, std::optional<double> window_start_s) {
  SyntheticTrial trial = PushTrial(c, 1);
  trial.noise_sd_rad = 0.0;
  const RecoveryRecording r = MakeSyntheticRecovery(trial);
  const RecoveryFitOptions fo = StartAt(window_start_s);
  const PreparedRecovery s =
      PrepareRecovery(r, DetectRecoveryWindow(r, fo.window), fo.differentiator);
  OutputErrorFitOptions o;
  o.max_step_s = 1e-3;
  return DelayCramerRaoSd(s, trial.a, trial.p, trial.d, trial.tau, 0.02 * kDegree, o);
}

// From the maximum excursion the window is a decaying oscillation dominated
// by the rightmost root pair (two numbers for three parameters): at
// tau = 0.10 s the bound is far above 5 ms (measured 402 ms), at 0.20 s
// below 1.5 ms (0.78). From the push end the fast modes are still in the
// data: 1.12 ms at 0.15 s, 0.45 ms at 0.20 s, below the 5 ms / 3 that "every
// seed" needs, but 5.8 ms at 0.10 s, so no per-trial estimator meets the
// acceptance there (measured window starts 3-12 samples later are worse).
TEST(OutputErrorFitTest, DelayInformationLimit) {
  EXPECT_GT(DelayCramerRaoSd(kTau010, std::nullopt), 0.1);
  EXPECT_LT(DelayCramerRaoSd(kTau020, std::nullopt), 0.0015);
  const double push_end_010 = DelayCramerRaoSd(kTau010, kPushEnd);
  EXPECT_GT(push_end_010, 0.005 / 3.0);
  EXPECT_LT(push_end_010, 0.02);
  EXPECT_LT(DelayCramerRaoSd(kTau015, kPushEnd), 0.005 / 3.0);
  EXPECT_LT(DelayCramerRaoSd(kTau020, kPushEnd), 0.005 / 3.0);
}

// At tau = 0.10 s from the push end the fit is efficient: the RMS tau error
// over seeds 1-8 is the Cramer-Rao SD (a chi distribution with 8 degrees of
// freedom: 95 % of RMS / SD ratios lie in [0.52, 1.41]; measured 0.90 and
// 0.86). Hence a subject's mean over 20 trials (SummarizeSubject's mean tau;
// for equally informative trials a joint fit with one shared tau has the
// same bound, SD / sqrt(20) = 1.3 / 2.0 ms) meets the +-5 ms: measured
// worst over 8 simulated subjects 3.0 / 4.3 ms.
TEST(OutputErrorAcceptance, FromPushEndTau010EfficientAndSubjectMeanWithin5ms) {
  for (const NoisyCase& c : {kTau010, kTau010Low}) {
    const double bound = DelayCramerRaoSd(c, kPushEnd);
    double mean_square = 0.0;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      const SyntheticTrial trial = PushTrial(c, seed);
      const RecoveryFit fit = FitRecovery(MakeSyntheticRecovery(trial), trial.a, StartAt(kPushEnd));
      mean_square += std::pow(fit.tau_s - c.tau, 2) / 8.0;
    }
    const double ratio = std::sqrt(mean_square) / bound;
    EXPECT_GT(ratio, 0.5) << "tau " << c.tau << " p " << c.p;
    EXPECT_LT(ratio, 1.5) << "tau " << c.tau << " p " << c.p;

    double tau = 0.0, p = 0.0, d = 0.0;
    constexpr int kTrials = 20;
    for (int k = 0; k < kTrials; ++k) {
      SyntheticTrial trial = PushTrial(c, 1000 + static_cast<std::uint64_t>(k));
      trial.push_direction = k % 2 == 0 ? 1.0 : -1.0;
      const RecoveryFit fit = FitRecovery(MakeSyntheticRecovery(trial), trial.a, StartAt(kPushEnd));
      tau += fit.tau_s / kTrials;
      p += fit.p / kTrials;
      d += fit.d / kTrials;
    }
    EXPECT_NEAR(tau, c.tau, 0.005) << "p " << c.p;
    EXPECT_NEAR(p, c.p, 0.05 * c.p);
    EXPECT_NEAR(d, c.d, 0.05 * c.d);
  }
}

TEST(OutputErrorFitTest, InvalidInputsNameTheField) {
  SyntheticTrial trial;
  const Prepared s = Prepare(MakeSyntheticRecovery(trial), trial.a);
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  OutputErrorFitOptions bad;
  bad.max_step_s = 0.0;
  EXPECT_NE(message([&] { FitOutputError(s.prepared, trial.a, 5, 3, 0.1, bad); })
                .find("max_step_s"),
            std::string::npos);
  bad = {};
  bad.tau_min_s = 0.5;
  EXPECT_NE(message([&] { FitOutputError(s.prepared, trial.a, 5, 3, 0.1, bad); })
                .find("tau"),
            std::string::npos);
  EXPECT_NE(message([&] { FitOutputError(s.prepared, trial.a, NAN, 3, 0.1); })
                .find("start"),
            std::string::npos);
  EXPECT_NE(message([&] {
              SimulateOutputErrorWindow(s.prepared, trial.a, 5, 3, 5.0, {});
            }).find("tau_s"),
            std::string::npos);
  PreparedRecovery broken = s.prepared;
  broken.theta_raw(3) = NAN;
  EXPECT_NE(message([&] { FitOutputError(broken, trial.a, 5, 3, 0.1); })
                .find("finite"),
            std::string::npos);
  RecoveryFitOptions o;
  o.output_error.relative_difference_step = 1.0;
  EXPECT_NE(message([&] { FitRecovery(MakeSyntheticRecovery(trial), trial.a, o); })
                .find("output_error.relative_difference_step"),
            std::string::npos);
}

}  // namespace
}  // namespace balance::recovery
