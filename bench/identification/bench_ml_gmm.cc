// ML (EM) and two-step GMM against CR(10), measured in the same run, on the
// paper's DIP data (Lee, Zhang & Hogan 2021, Figs. 4-5 setting): case 1,
// sigma_e = 0.01, sigma_v = 0.005, 5 trials x 9000 samples x 4 channels.
// Run on one core:
//   taskset -c 0 ./bench_ml_gmm --benchmark_repetitions=3
// Targets: GMM <= 20 ms, ML <= 100 ms (see docs/identification.md).
#include <benchmark/benchmark.h>

#include "bench/cpu_model.h"
#include "core/common/simd_isa.h"
#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/identification/estimators.h"
#include "core/identification/gmm_estimator.h"
#include "core/identification/ml_estimator.h"

namespace balance::identification {
namespace {

const TrialSet& Data() {
  static const TrialSet data = [] {
    const control::LeePaperCase c = control::MakeLeePaperCase(1);
    control::DipSimulationOptions o;
    o.sensory_noise_sd = 0.01;
    o.measurement_noise_sd = 0.005;
    o.seed = 1;
    TrialSet set;
    set.trials = control::SimulateDip(c.parameters, c.lqr.K, o);
    set.sample_period = c.dt;
    return set;
  }();
  return data;
}

void BM_Cr10Baseline(benchmark::State& state) {
  EstimatorOptions options;
  options.compute_standard_errors = state.range(0) != 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateCr(Data(), options).A.data());
  }
}
BENCHMARK(BM_Cr10Baseline)->ArgName("jackknife")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Gmm(benchmark::State& state) {
  GmmOptions options;
  options.compute_standard_errors = state.range(0) != 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateGmm(Data(), options).A.data());
  }
}
BENCHMARK(BM_Gmm)->ArgName("jackknife")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Converged (tolerance 1e-6) with each acceleration: 0 = Anderson, 1 =
// SQUAREM, 2 = quasi-Newton; em_steps = E-steps used, log_likelihood of
// the estimate (the accelerations reach the same maximum: compare).
void BM_Ml(benchmark::State& state) {
  MlOptions options;
  options.compute_standard_errors = false;
  const MlAcceleration kinds[] = {MlAcceleration::kAnderson, MlAcceleration::kSquarem,
                                  MlAcceleration::kQuasiNewton};
  options.acceleration = kinds[state.range(0)];
  int steps = 0;
  double log_likelihood = 0;
  for (auto _ : state) {
    const MlEstimate e = EstimateMl(Data(), options);
    steps = e.summary.iterations;
    log_likelihood = e.summary.log_likelihood;
    benchmark::DoNotOptimize(e.A.data());
  }
  state.counters["em_steps"] = steps;
  state.counters["log_likelihood"] = log_likelihood;
}
BENCHMARK(BM_Ml)->ArgName("acceleration")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// A fixed budget of plain EM steps: time per E-step (one filter + smoother
// pass over the 45000 samples, and an M-step) = this / em_steps.
void BM_MlFixedSteps(benchmark::State& state) {
  MlOptions options;
  options.compute_standard_errors = false;
  options.acceleration = MlAcceleration::kNone;
  options.max_iterations = static_cast<int>(state.range(0));
  options.tolerance = 1e-15;
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateMl(Data(), options).A.data());
  }
  state.counters["em_steps"] = static_cast<double>(state.range(0));
  state.counters["ns_per_sample_step"] = benchmark::Counter(
      static_cast<double>(state.range(0)) * TotalSamples(Data()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MlFixedSteps)->Arg(64)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace balance::identification

int main(int argc, char** argv) {
  benchmark::AddCustomContext("cpu_model", balance::bench::CpuModel());
  benchmark::AddCustomContext("simd_clone", balance::SimdIsaName(balance::ActiveSimdIsa()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
