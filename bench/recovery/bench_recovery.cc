// One subject of the force-release protocol of Zelei et al. 2021: 20 trials (10 PA + 10 AP) of 12 s at
// 120 Hz with 0.02 deg tilt noise, each fitted over t_p = 10 s (grid sweep
// 17 + 11 delays, noise- and offset-compensated, then the refinement: Arg 0
// none, 1 eq. (11) Ceres, 2 output-error = the default), then summarized
// (Table 1 statistics, (p*, d*), (p-hat, d-hat), H1-H3 and Welch tests).
// Arg 1 picks the perturbation and fit start: 0 smooth 0.3 s push, t1 =
// maximum excursion; 1 the same push, t1 = its end; 2 a brief 50 ms push,
// t1 = its end; 3 Zelei et al.'s force release, t1 = t0 (kForceRelease).
// Target: <= 200 ms. Baseline in the same run: a 256 x 256 dense
// matrix product (machine-speed reference for the ratio in docs).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include "core/recovery/recovery_fit.h"
#include "core/recovery/subject_summary.h"
#include "tests/recovery/synthetic_recovery.h"

namespace {

using namespace balance::recovery;

std::vector<RecoveryRecording> MakeSubject(long start) {
  std::vector<RecoveryRecording> trials;
  for (int i = 0; i < 20; ++i) {
    testing::SyntheticTrial t;
    t.tau = 0.12 + 0.005 * (i % 9);
    t.p = 5.0 + 0.1 * (i % 7);
    t.d = 3.4 + 0.05 * (i % 5);
    t.duration_s = 12.0;
    t.seed = 100 + i;
    t.push_direction = i < 10 ? 1.0 : -1.0;
    if (start == 2) t.push_duration_s = 0.05;
    trials.push_back(start == 3 ? testing::MakeSyntheticRelease(t) : testing::MakeSyntheticRecovery(t));
  }
  return trials;
}

void BM_FitAndSummarizeSubject(benchmark::State& state) {
  const long start = state.range(1);
  const std::vector<RecoveryRecording> trials = MakeSubject(start);
  const double a = 0.75;
  RecoveryFitOptions options;
  const RecoveryRefinement methods[] = {RecoveryRefinement::kNone,
                                        RecoveryRefinement::kEquationErrorCeres,
                                        RecoveryRefinement::kOutputError};
  options.refinement_method = methods[state.range(0)];
  const double given_t1[] = {0.0, 0.3, 0.05, 0.0};
  if (start != 0) options.window.max_excursion_time_s = given_t1[start];
  if (start == 3) options.start_model = FitStartModel::kForceRelease;
  for (auto _ : state) {
    std::vector<TrialEstimate> estimates;
    for (int i = 0; i < 20; ++i) {
      const RecoveryFit fit = FitRecovery(trials[i], a, options);
      estimates.push_back({i < 10 ? PerturbationDirection::kPosteroAnterior
                                  : PerturbationDirection::kAnteroPosterior,
                           fit.tau_s, fit.p, fit.d});
    }
    SubjectSummary summary = SummarizeSubject(a, estimates);
    benchmark::DoNotOptimize(summary);
  }
  const char* labels[] = {", t1 = max excursion", ", t1 = push end", ", brief push, t1 = its end",
                          ", force release, t1 = t0"};
  state.SetLabel(std::string(ToString(options.refinement_method)) + labels[start]);
}
BENCHMARK(BM_FitAndSummarizeSubject)
    ->ArgNames({"method", "start"})
    ->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({2, 1})->Args({2, 2})->Args({2, 3})
    ->Unit(benchmark::kMillisecond);

void BM_Baseline_MatMul256(benchmark::State& state) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(256, 256);
  const Eigen::MatrixXd y = Eigen::MatrixXd::Random(256, 256);
  Eigen::MatrixXd z(256, 256);
  for (auto _ : state) {
    z.noalias() = x * y;
    benchmark::DoNotOptimize(z.data());
  }
}
BENCHMARK(BM_Baseline_MatMul256)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
