// One subject of seed 002's protocol: 20 trials (10 PA + 10 AP) of 12 s at
// 120 Hz with 0.02 deg tilt noise, each fitted over t_p = 10 s (grid sweep
// 17 + 11 delays, noise- and offset-compensated, then the refinement: Arg 0
// none, 1 eq. (11) Ceres, 2 output-error = the default), then summarized
// (Table 1 statistics, (p*, d*), (p-hat, d-hat), H1-H3 and Welch tests).
// Target (issue 3): <= 200 ms. Baseline in the same run: a 256 x 256 dense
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

std::vector<RecoveryRecording> MakeSubject() {
  std::vector<RecoveryRecording> trials;
  for (int i = 0; i < 20; ++i) {
    testing::SyntheticTrial t;
    t.tau = 0.12 + 0.005 * (i % 9);
    t.p = 5.0 + 0.1 * (i % 7);
    t.d = 3.4 + 0.05 * (i % 5);
    t.duration_s = 12.0;
    t.seed = 100 + i;
    t.push_direction = i < 10 ? 1.0 : -1.0;
    trials.push_back(testing::MakeSyntheticRecovery(t));
  }
  return trials;
}

void BM_FitAndSummarizeSubject(benchmark::State& state) {
  const std::vector<RecoveryRecording> trials = MakeSubject();
  const double a = 0.75;
  RecoveryFitOptions options;
  const RecoveryRefinement methods[] = {RecoveryRefinement::kNone,
                                        RecoveryRefinement::kEquationErrorCeres,
                                        RecoveryRefinement::kOutputError};
  options.refinement_method = methods[state.range(0)];
  // Arg 3 = 1: t1 given at the end of the push (docs/recovery.md, "Window
  // start") instead of the detected maximum excursion.
  if (state.range(1) != 0) options.window.max_excursion_time_s = 0.3;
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
  state.SetLabel(std::string(ToString(options.refinement_method)) +
                 (state.range(1) != 0 ? ", t1 = push end" : ", t1 = max excursion"));
}
BENCHMARK(BM_FitAndSummarizeSubject)
    ->ArgNames({"method", "push_end"})
    ->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({2, 1})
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
