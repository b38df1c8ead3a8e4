// Study of the fit-window start t1 (docs/recovery.md, "Window start"):
// for the six synthetic acceptance cases (tau in {0.10, 0.15,
// 0.20} s, (p, d) around (5.4, 3.6), 120 Hz, 0.02 deg tilt noise) it prints
//  1. the Cramer-Rao bound on the SD of tau, sigma^2 (J^T J)^-1 with J the
//     Jacobian of the projected output-error simulation at the truth
//     (central differences), for t1 = maximum excursion (the paper) and for
//     t1 given at the end of the push (+ 0, 3, 6, 12 samples), with the
//     initial state free (default) and continued from the history;
//  2. the default FitRecovery (output-error) over seeds 1..N with t1 at
//     the maximum excursion and at the end of the push: mean and worst tau
//     error, worst p and d error, and how many seeds meet the acceptance.
//  3. the same for a brief 50 ms push (t1 = its end) and for Zelei et al.'s
//     release of a held force (t1 = release instant, kForceRelease).
// Usage: recovery_fit_start_study [seeds=8]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "core/recovery/output_error_fit.h"
#include "core/recovery/recovery_fit.h"
#include "tests/recovery/synthetic_recovery.h"

namespace {

using namespace balance::recovery;
using testing::kDegree;
using testing::MakeSyntheticRecovery;
using testing::SyntheticTrial;

using Case = testing::AcceptanceCase;
const auto& kCases = testing::kAcceptanceCases;

// Perturbation of the synthetic trial and the matching fit start.
enum class Design { kSmoothPush, kBriefPush, kRelease };
constexpr double kBriefPushS = 0.05;

SyntheticTrial DesignTrial(const Case& c, Design design = Design::kSmoothPush) {
  SyntheticTrial t = testing::TrialOf(c);
  if (design == Design::kBriefPush) t.push_duration_s = kBriefPushS;
  return t;
}

// Per-case error statistics over seeds; "met" = the delayed-PD fit acceptance.
struct ErrorStats {
  double mean = 0.0, mean_square = 0.0, worst = 0.0, worst_p = 0.0, worst_d = 0.0;
  int met = 0, count = 0;
  void Add(const RecoveryFit& f, const Case& c) {
    const double e = f.tau_s - c.tau;
    const double ep = std::abs(f.p / c.p - 1.0), ed = std::abs(f.d / c.d - 1.0);
    ++count;
    mean += (e - mean) / count;
    mean_square += (e * e - mean_square) / count;
    worst = std::max(worst, std::abs(e));
    worst_p = std::max(worst_p, ep);
    worst_d = std::max(worst_d, ed);
    if (std::abs(e) <= 0.005 && ep <= 0.05 && ed <= 0.05 && !f.outside_stable_region) ++met;
  }
};

RecoveryFitOptions OptionsWithStart(std::optional<double> t1) {
  RecoveryFitOptions o;
  o.window.max_excursion_time_s = t1;
  return o;
}

double CramerRaoTauSd(const Case& c, std::optional<double> t1, bool free_state) {
  SyntheticTrial trial = DesignTrial(c);
  trial.noise_sd_rad = 0.0;
  const RecoveryRecording r = MakeSyntheticRecovery(trial);
  const RecoveryFitOptions fo = OptionsWithStart(t1);
  const RecoveryWindow w = DetectRecoveryWindow(r, fo.window);
  const PreparedRecovery s = PrepareRecovery(r, w, fo.differentiator);
  OutputErrorFitOptions o;
  o.fit_initial_state = free_state;
  // 1 ms, not the fit's default 1/120 s: tau = 0.10, 0.15, 0.20 s are
  // multiples of 1/120 s, where the step count tau / step changes, and the
  // O(1e-7 rad) jump of the discretization error over a 2e-5 s difference
  // corrupts J (measured: bound at tau = 0.10 s 1.5 ms instead of 5.8 ms).
  // At 1 ms the bound is independent of the difference step (1e-5..1e-3).
  o.max_step_s = 1e-3;
  return DelayCramerRaoSd(s, trial.a, trial.p, trial.d, trial.tau, 0.02 * kDegree, o);
}

double DetectedT1(const Case& c) {
  SyntheticTrial trial = DesignTrial(c);
  trial.noise_sd_rad = 0.0;
  return DetectRecoveryWindow(MakeSyntheticRecovery(trial)).t1_s;
}

void FitTable(std::optional<double> t1, int seeds, bool free_state) {
  std::printf("\nFits, t1 = %s, %s initial state, seeds 1..%d\n",
              t1 ? "given" : "max excursion", free_state ? "free" : "continued", seeds);
  std::printf("%-6s %-11s %10s %10s %10s %9s %9s %6s\n", "tau", "(p, d)", "mean dtau", "rms dtau",
              "worst dtau", "worst p", "worst d", "met");
  for (const Case& c : kCases) {
    ErrorStats st;
    for (int seed = 1; seed <= seeds; ++seed) {
      SyntheticTrial trial = DesignTrial(c);
      trial.seed = static_cast<std::uint64_t>(seed);
      RecoveryFitOptions o = OptionsWithStart(t1);
      o.output_error.fit_initial_state = free_state;
      st.Add(FitRecovery(MakeSyntheticRecovery(trial), trial.a, o), c);
    }
    std::printf("%-6.2f (%.1f, %.1f) %+8.2f ms %7.2f ms %8.2f ms %8.2f%% %8.2f%% %3d/%d\n", c.tau, c.p,
                c.d, 1e3 * st.mean, 1e3 * std::sqrt(st.mean_square), 1e3 * st.worst,
                100 * st.worst_p, 100 * st.worst_d, st.met, seeds);
  }
}

// Subject level: the mean of `trials` per-trial estimates (what
// SummarizeSubject reports as the mean tau, p, d), for `subjects` simulated
// subjects (seeds subject * 1000 + trial), t1 given at the push end. For
// equally informative trials a joint fit with one shared tau has the same
// Cramer-Rao bound, SD / sqrt(trials), as this mean of efficient estimates.
void SubjectMeanTable(double t1, int subjects, int trials) {
  std::printf("\nSubject means of %d trials, t1 = push end, free initial state, %d subjects\n",
              trials, subjects);
  std::printf("%-6s %-11s %10s %10s %9s %9s %6s\n", "tau", "(p, d)", "mean dtau", "worst dtau",
              "worst p", "worst d", "met");
  for (const Case& c : kCases) {
    double mean = 0.0, worst = 0.0, worst_p = 0.0, worst_d = 0.0;
    int met = 0;
    for (int subject = 1; subject <= subjects; ++subject) {
      double tau = 0.0, p = 0.0, d = 0.0;
      for (int k = 0; k < trials; ++k) {
        SyntheticTrial trial = DesignTrial(c);
        trial.seed = static_cast<std::uint64_t>(subject * 1000 + k);
        trial.push_direction = k % 2 == 0 ? 1.0 : -1.0;
        const RecoveryFit f = FitRecovery(MakeSyntheticRecovery(trial), trial.a, OptionsWithStart(t1));
        tau += f.tau_s / trials;
        p += f.p / trials;
        d += f.d / trials;
      }
      const double e = tau - c.tau, ep = std::abs(p / c.p - 1.0), ed = std::abs(d / c.d - 1.0);
      mean += e / subjects;
      worst = std::max(worst, std::abs(e));
      worst_p = std::max(worst_p, ep);
      worst_d = std::max(worst_d, ed);
      if (std::abs(e) <= 0.005 && ep <= 0.05 && ed <= 0.05) ++met;
    }
    std::printf("%-6.2f (%.1f, %.1f) %+8.2f ms %8.2f ms %8.2f%% %8.2f%% %3d/%d\n", c.tau, c.p, c.d,
                1e3 * mean, 1e3 * worst, 100 * worst_p, 100 * worst_d, met, subjects);
  }
}

RecoveryRecording Make(const SyntheticTrial& t, Design design) {
  return design == Design::kRelease ? testing::MakeSyntheticRelease(t) : MakeSyntheticRecovery(t);
}

RecoveryFitOptions OptionsFor(Design design) {
  RecoveryFitOptions o;
  o.window.max_excursion_time_s = design == Design::kBriefPush ? kBriefPushS
                                  : design == Design::kRelease  ? 0.0
                                                                : SyntheticTrial{}.push_duration_s;
  if (design == Design::kRelease) o.start_model = FitStartModel::kForceRelease;
  return o;
}

// Bound and fits for the brief push and the release (free initial state).
void DesignTable(Design design, int seeds) {
  std::printf("\n%s, seeds 1..%d: Cramer-Rao SD, mean / rms / worst tau error, worst p / d, met\n",
              design == Design::kRelease ? "Release of a held force, t1 = t0"
                                         : "Brief 50 ms push, t1 = push end",
              seeds);
  for (const Case& c : kCases) {
    SyntheticTrial clean = DesignTrial(c, design);
    clean.noise_sd_rad = 0.0;
    const RecoveryFitOptions fo = OptionsFor(design);
    const RecoveryRecording r = Make(clean, design);
    const PreparedRecovery s = PrepareRecovery(r, DetectRecoveryWindow(r, fo.window), fo.differentiator);
    OutputErrorFitOptions o;
    o.max_step_s = 1e-3;
    o.model_force_release = design == Design::kRelease;
    const double bound = DelayCramerRaoSd(s, clean.a, c.p, c.d, c.tau, 0.02 * kDegree, o);
    ErrorStats st;
    for (int seed = 1; seed <= seeds; ++seed) {
      SyntheticTrial trial = DesignTrial(c, design);
      trial.seed = static_cast<std::uint64_t>(seed);
      st.Add(FitRecovery(Make(trial, design), trial.a, fo), c);
    }
    std::printf("%-6.2f (%.1f, %.1f) bound %5.2f ms  %+6.2f / %5.2f / %5.2f ms  %5.2f%% / %5.2f%%  %d/%d\n",
                c.tau, c.p, c.d, 1e3 * bound, 1e3 * st.mean, 1e3 * std::sqrt(st.mean_square),
                1e3 * st.worst, 100 * st.worst_p, 100 * st.worst_d, st.met, seeds);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 8;
  const double push_end = SyntheticTrial{}.push_duration_s;
  std::printf("Cramer-Rao SD bound of tau [ms] at 0.02 deg (free / continued initial state)\n");
  std::printf("%-6s %-11s %-6s %15s %15s %15s %15s %15s\n", "tau", "(p, d)", "t1max", "t1 = max exc.",
              "push end", "+3 samples", "+6 samples", "+12 samples");
  for (const Case& c : kCases) {
    std::printf("%-6.2f (%.1f, %.1f) %-6.3f", c.tau, c.p, c.d, DetectedT1(c));
    const std::optional<double> starts[] = {std::nullopt, push_end, push_end + 3.0 / 120,
                                            push_end + 6.0 / 120, push_end + 12.0 / 120};
    for (const auto& t1 : starts) {
      std::printf(" %7.2f/%-7.2f", 1e3 * CramerRaoTauSd(c, t1, true),
                  1e3 * CramerRaoTauSd(c, t1, false));
    }
    std::printf("\n");
  }
  FitTable(std::nullopt, seeds, true);
  FitTable(push_end, seeds, true);
  FitTable(push_end, seeds, false);
  SubjectMeanTable(push_end, seeds, 20);
  DesignTable(Design::kBriefPush, seeds);
  DesignTable(Design::kRelease, seeds);
  return 0;
}
