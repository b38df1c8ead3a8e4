// CR(10) on 5 trials x 9000 samples x 4 channels (the paper's DIP setting:
// 90 s at 100 Hz, state [q1 q2 dq1 dq2]) against straightforward baselines
// measured in the same run. Run on one core:
//   taskset -c 0 ./bench_identification --benchmark_repetitions=5
// Targets: BM_Cr10 at least 4x faster than BM_Cr10GemmPerLagBaseline and
// 10x faster than numpy (bench/identification/numpy_cr.py), on AVX2 and on
// AVX-512, the GEMM compiled for the clone's instruction set
// (BM_Cr10GemmPerLagBaseline/isa:N, one per ISA the CPU supports). The
// context lines name the CPU, the lag-product clone that ran and the
// instruction sets of the library's Eigen (SSE2) and of the GEMM baseline
// of that clone; BALANCE_ID_ISA=sse2|avx2 measures an older CPU's clone here.
#include <fstream>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "bench/cpu_model.h"
#include "bench/identification/gemm_per_lag.h"
#include "core/identification/autocorrelation.h"
#include "core/identification/estimators.h"
#include "core/identification/lag_products.h"
#include "core/identification/mvar.h"

namespace balance::identification {
namespace {

constexpr int kTrials = 5;
constexpr int kLength = 9000;
constexpr int kChannels = 4;
constexpr int kM = 10;

const TrialSet& Data() {
  static const TrialSet data = [] {
    std::mt19937_64 rng(2021);
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::Matrix4d a;
    a << 0.99, 0.01, 0.0, 0.0,  //
        -0.02, 0.98, 0.01, 0.0, //
        0.0, 0.0, 0.95, 0.05,   //
        0.01, 0.0, -0.05, 0.95;
    TrialSet set;
    for (int i = 0; i < kTrials; ++i) {
      Eigen::MatrixXd z(kLength, kChannels);
      Eigen::Vector4d x = Eigen::Vector4d::Zero();
      for (int t = -2000; t < kLength; ++t) {
        x = a * x + 0.01 * Eigen::Vector4d(normal(rng), normal(rng),
                                           normal(rng), normal(rng));
        if (t >= 0) {
          for (int c = 0; c < kChannels; ++c) z(t, c) = x(c) + 0.003 * normal(rng);
        }
      }
      set.trials.push_back(z);
    }
    return set;
  }();
  return data;
}

// Baseline 1: the definition as three nested loops per lag (what a direct
// transcription of R_hat(k) does), then the same SVD solve.
Autocorrelation NaiveAutocorrelation(const TrialSet& data, int max_lag) {
  Autocorrelation r;
  r.max_lag = max_lag;
  r.num_channels = kChannels;
  r.mean = Eigen::MatrixXd::Zero(kChannels, kChannels * (max_lag + 1));
  for (const auto& trial : data.trials) {
    const Eigen::MatrixXd centered = trial.rowwise() - trial.colwise().mean();
    Eigen::MatrixXd sums = LagProductSumsNaive(centered, max_lag);
    for (int k = 0; k <= max_lag; ++k) {
      LagBlock(sums, k) /= static_cast<double>(trial.rows() - k);
    }
    r.mean += sums;
    r.per_trial.push_back(sums);
    r.trial_lengths.push_back(trial.rows());
  }
  r.mean /= static_cast<double>(data.trials.size());
  return r;
}

// Baseline 2: "numpy-like" - one matrix product per lag,
// z[k:].T @ z[:N-k] / (N-k), as numpy/MATLAB code would write it (Eigen
// GEMM compiled for the instruction set `isa`, gemm_per_lag.h).
bench::GemmPerLagSums GemmFor(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::kAvx2: return bench::GemmPerLagSumsAvx2;
    case SimdIsa::kAvx512: return bench::GemmPerLagSumsAvx512;
    default: return bench::GemmPerLagSumsSse2;
  }
}

const char* GemmSimd(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::kAvx2: return bench::GemmPerLagSimdAvx2();
    case SimdIsa::kAvx512: return bench::GemmPerLagSimdAvx512();
    default: return bench::GemmPerLagSimdSse2();
  }
}

Autocorrelation GemmPerLagAutocorrelation(const TrialSet& data, int max_lag,
                                          SimdIsa isa) {
  const bench::GemmPerLagSums sums_of = GemmFor(isa);
  Autocorrelation r;
  r.max_lag = max_lag;
  r.num_channels = kChannels;
  r.mean = Eigen::MatrixXd::Zero(kChannels, kChannels * (max_lag + 1));
  for (const auto& trial : data.trials) {
    const Eigen::Index n = trial.rows();
    Eigen::MatrixXd sums(kChannels, kChannels * (max_lag + 1));
    sums_of(trial.data(), n, kChannels, max_lag, sums.data());
    for (int k = 0; k <= max_lag; ++k) {
      LagBlock(sums, k) /= static_cast<double>(n - k);
    }
    r.mean += sums;
    r.per_trial.push_back(sums);
    r.trial_lengths.push_back(n);
  }
  r.mean /= static_cast<double>(data.trials.size());
  return r;
}

// Registers one argument per instruction set this CPU supports.
void PerSupportedIsa(benchmark::internal::Benchmark* b) {
  b->ArgName("isa");
  for (SimdIsa isa : SupportedSimdIsas()) b->Arg(static_cast<int>(isa));
}

EstimatorOptions Options(bool jackknife) {
  EstimatorOptions options;
  options.m = kM;
  options.compute_standard_errors = jackknife;
  return options;
}

void BM_Cr10(benchmark::State& state) {
  const EstimatorOptions options = Options(state.range(0) != 0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateCr(Data(), options).A.data());
  }
}
BENCHMARK(BM_Cr10)->ArgName("jackknife")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_Cr10NaiveLoopsBaseline(benchmark::State& state) {
  const EstimatorOptions options = Options(false);
  for (auto _ : state) {
    const Autocorrelation r = NaiveAutocorrelation(Data(), kM + 1);
    benchmark::DoNotOptimize(
        EstimateFromAutocorrelation(r, EstimatorMethod::kCr, kM, options).A.data());
  }
}
BENCHMARK(BM_Cr10NaiveLoopsBaseline)->Unit(benchmark::kMicrosecond);

// Argument: the SimdIsa whose instruction set the GEMM is compiled for.
void BM_Cr10GemmPerLagBaseline(benchmark::State& state) {
  const auto isa = static_cast<SimdIsa>(state.range(0));
  state.SetLabel(GemmSimd(isa));
  const EstimatorOptions options = Options(false);
  for (auto _ : state) {
    const Autocorrelation r = GemmPerLagAutocorrelation(Data(), kM + 1, isa);
    benchmark::DoNotOptimize(
        EstimateFromAutocorrelation(r, EstimatorMethod::kCr, kM, options).A.data());
  }
}
BENCHMARK(BM_Cr10GemmPerLagBaseline)->Apply(PerSupportedIsa)->Unit(benchmark::kMicrosecond);

void BM_LagProductSums(benchmark::State& state) {
  const Eigen::MatrixXd& z = Data().trials[0];
  for (auto _ : state) {
    benchmark::DoNotOptimize(LagProductSums(z, kM + 1).data());
  }
}
BENCHMARK(BM_LagProductSums)->Unit(benchmark::kMicrosecond);

// The kernel alone, per clone this CPU supports (argument: SimdIsa).
void BM_LagProductSumsIsa(benchmark::State& state) {
  const auto isa = static_cast<SimdIsa>(state.range(0));
  state.SetLabel(SimdIsaName(isa));
  const Eigen::MatrixXd& z = Data().trials[0];
  for (auto _ : state) {
    benchmark::DoNotOptimize(LagProductSums(z, kM + 1, isa).data());
  }
}
BENCHMARK(BM_LagProductSumsIsa)->Apply(PerSupportedIsa)->Unit(benchmark::kMicrosecond);

void BM_LagProductSumsNaive(benchmark::State& state) {
  const Eigen::MatrixXd& z = Data().trials[0];
  for (auto _ : state) {
    benchmark::DoNotOptimize(LagProductSumsNaive(z, kM + 1).data());
  }
}
BENCHMARK(BM_LagProductSumsNaive)->Unit(benchmark::kMicrosecond);

void BM_SolveOnlyCr10(benchmark::State& state) {
  const Autocorrelation r = ComputeAutocorrelation(Data(), kM + 1, true);
  const EstimatorOptions options = Options(state.range(0) != 0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        EstimateFromAutocorrelation(r, EstimatorMethod::kCr, kM, options).A.data());
  }
}
BENCHMARK(BM_SolveOnlyCr10)->ArgName("jackknife")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_Ols(benchmark::State& state) {
  const EstimatorOptions options = Options(false);
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateOls(Data(), options).A.data());
  }
}
BENCHMARK(BM_Ols)->Unit(benchmark::kMicrosecond);

void BM_CrAutomaticM(benchmark::State& state) {
  EstimatorOptions options = Options(true);
  options.m = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateCr(Data(), options).A.data());
  }
}
BENCHMARK(BM_CrAutomaticM)->Unit(benchmark::kMicrosecond);

void BM_MvarAic10(benchmark::State& state) {
  const MvarOptions options;  // AIC over p = 1..10
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateMvar(Data(), options).order);
  }
}
BENCHMARK(BM_MvarAic10)->Unit(benchmark::kMicrosecond);

// The same AIC search over p = 1..10 from per-lag GEMM autocorrelations
// (GEMM compiled for the active clone's instruction set).
void BM_MvarAic10GemmPerLagBaseline(benchmark::State& state) {
  const MvarOptions options;
  for (auto _ : state) {
    const Autocorrelation r =
        GemmPerLagAutocorrelation(Data(), options.max_order, ActiveSimdIsa());
    benchmark::DoNotOptimize(EstimateMvarFromAutocorrelation(r, options).order);
  }
}
BENCHMARK(BM_MvarAic10GemmPerLagBaseline)->Unit(benchmark::kMicrosecond);

// The Yule-Walker solves and AIC alone (autocorrelations precomputed).
void BM_MvarAic10SolveOnly(benchmark::State& state) {
  const MvarOptions options;
  const Autocorrelation r = ComputeAutocorrelation(Data(), options.max_order, true);
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateMvarFromAutocorrelation(r, options).order);
  }
}
BENCHMARK(BM_MvarAic10SolveOnly)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace balance::identification

int main(int argc, char** argv) {
  using namespace balance::identification;
  using balance::ActiveSimdIsa;
  using balance::SimdIsaName;
  benchmark::AddCustomContext("eigen_simd_library", Eigen::SimdInstructionSetsInUse());
  benchmark::AddCustomContext("eigen_simd_gemm_baseline", GemmSimd(ActiveSimdIsa()));
  benchmark::AddCustomContext("cpu_model", balance::bench::CpuModel());
  benchmark::AddCustomContext("lag_product_isa",
                              SimdIsaName(ActiveSimdIsa()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
