// Nonlinear DIP simulator throughput (target: >= 5 M steps/s),
// reported as items_per_second = simulated steps per second, with
// baselines from the same run: drawing the 10 normals a step needs, and a
// fixed-size 4x4 linear recursion x <- A x + w of the same length.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "core/control/dip_simulator.h"
#include "core/control/discretization.h"
#include "core/control/lqr.h"
#include "core/control/normal_rng.h"

namespace balance::control {
namespace {

constexpr int kSamples = 9000;  // paper: 90 s at 100 Hz
constexpr int kTrials = 5;      // paper: n_T = 5

Eigen::MatrixXd Gain(int case_number) {
  const LinearModel lin = LinearizeDipUpright(DipParameters::Table1());
  const LqrWeights w = LeePaperLqrWeights(case_number);
  return SolveContinuousLqr(lin.A, lin.B, w.Q, w.R).K;
}

void BM_Baseline_TenNormalsPerStep(benchmark::State& state) {
  NormalRng rng(1);
  for (auto _ : state) {
    double acc = 0;
    for (int t = 0; t < kSamples * kTrials; ++t) {
      for (int k = 0; k < 10; ++k) acc += rng.Next();
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kSamples * kTrials);
}
BENCHMARK(BM_Baseline_TenNormalsPerStep)->Unit(benchmark::kMillisecond);

void BM_Baseline_Fixed4x4Recursion(benchmark::State& state) {
  const LinearModel d = ContinuousToDiscrete(LinearizeDipUpright(DipParameters::Table1()), 0.01,
                                             DiscretizationMethod::kSemiImplicitEuler);
  const Eigen::Matrix4d A = d.A - d.B * Gain(1);
  Eigen::Matrix<double, 4, Eigen::Dynamic> out(4, kSamples * kTrials);
  for (auto _ : state) {
    Eigen::Vector4d x(0.01, 0.0, 0.0, 0.0);
    for (int t = 0; t < kSamples * kTrials; ++t) {
      x = A * x + Eigen::Vector4d::Constant(1e-6);
      out.col(t) = x;
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kSamples * kTrials);
}
BENCHMARK(BM_Baseline_Fixed4x4Recursion)->Unit(benchmark::kMillisecond);

void BM_SimulateDip(benchmark::State& state) {
  const Eigen::MatrixXd K = Gain(1);
  DipSimulationOptions o;
  o.num_samples = kSamples;
  o.num_trials = kTrials;
  o.dynamics = state.range(0) == 0 ? DipDynamicsModel::kNonlinear : DipDynamicsModel::kLinearized;
  for (auto _ : state) {
    auto trials = SimulateDip(DipParameters::Table1(), K, o);
    benchmark::DoNotOptimize(trials.data());
  }
  state.SetItemsProcessed(state.iterations() * kSamples * kTrials);
  state.SetLabel(ToString(o.dynamics));
}
BENCHMARK(BM_SimulateDip)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_SimulateScalar(benchmark::State& state) {
  ScalarSimulationOptions o;
  o.a = 0.9;
  o.sigma_v = 1.0;
  for (auto _ : state) {
    auto trials = SimulateScalarSystem(o);
    benchmark::DoNotOptimize(trials.data());
  }
  state.SetItemsProcessed(state.iterations() * o.num_samples * o.num_trials);
}
BENCHMARK(BM_SimulateScalar)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace balance::control
