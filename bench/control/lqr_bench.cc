// LQR 4-state solve time (target: <= 20 us) with two baselines
// measured in the same run: one 4x4 continuous Lyapunov solve (the inner
// step of the Newton refinement) and a plain dynamic-size 4x4 product.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "core/control/dip_model.h"
#include "core/control/discretization.h"
#include "core/control/lqr.h"
#include "core/control/lyapunov.h"

namespace balance::control {
namespace {

const LinearModel& Dip() {
  static const LinearModel lin = LinearizeDipUpright(DipParameters::Table1());
  return lin;
}

void BM_Baseline_MatrixProduct4x4(benchmark::State& state) {
  Eigen::MatrixXd A = Dip().A, X = Eigen::MatrixXd::Identity(4, 4);
  for (auto _ : state) {
    X = A * X;
    X *= 1e-3;
    benchmark::DoNotOptimize(X.data());
  }
}
BENCHMARK(BM_Baseline_MatrixProduct4x4);

void BM_Baseline_ContinuousLyapunov4x4(benchmark::State& state) {
  const LqrWeights w = LeePaperLqrWeights(1);
  const LqrSolution s = SolveContinuousLqr(Dip().A, Dip().B, w.Q, w.R);
  const Eigen::MatrixXd Acl = Dip().A - Dip().B * s.K;
  for (auto _ : state) {
    Eigen::MatrixXd X = SolveContinuousLyapunov(Acl, w.Q);
    benchmark::DoNotOptimize(X.data());
  }
}
BENCHMARK(BM_Baseline_ContinuousLyapunov4x4)->Unit(benchmark::kMicrosecond);

void BM_ContinuousLqr(benchmark::State& state) {
  const LqrWeights w = LeePaperLqrWeights(static_cast<int>(state.range(0)));
  LqrOptions options;
  options.care_initial_solver = state.range(1) == 0 ? CareInitialSolver::kHamiltonianEigenvectors
                                                    : CareInitialSolver::kMatrixSignFunction;
  for (auto _ : state) {
    LqrSolution s = SolveContinuousLqr(Dip().A, Dip().B, w.Q, w.R, options);
    benchmark::DoNotOptimize(s.K.data());
  }
  state.SetLabel(std::string("case ") + std::to_string(state.range(0)) + ", " +
                 ToString(options.care_initial_solver));
}
BENCHMARK(BM_ContinuousLqr)->Args({1, 0})->Args({2, 0})->Args({1, 1})->Args({2, 1})
    ->Unit(benchmark::kMicrosecond);

void BM_DiscreteLqr(benchmark::State& state) {
  const LqrWeights w = LeePaperLqrWeights(static_cast<int>(state.range(0)));
  const LinearModel d = ContinuousToDiscrete(Dip(), 0.01, DiscretizationMethod::kSemiImplicitEuler);
  for (auto _ : state) {
    LqrSolution s = SolveDiscreteLqr(d.A, d.B, w.Q, w.R);
    benchmark::DoNotOptimize(s.K.data());
  }
  state.SetLabel(std::string("case ") + std::to_string(state.range(0)));
}
BENCHMARK(BM_DiscreteLqr)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace balance::control
