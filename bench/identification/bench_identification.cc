// CR(10) on 5 trials x 9000 samples x 4 channels (the paper's DIP setting:
// 90 s at 100 Hz, state [q1 q2 dq1 dq2]) against straightforward baselines
// measured in the same run. Run on one core:
//   taskset -c 0 ./bench_identification --benchmark_repetitions=5
// Targets: BM_Cr10 at least 4x faster than BM_Cr10GemmPerLagBaseline and
// 10x faster than numpy (bench/identification/numpy_cr.py), on AVX2 and on
// AVX-512. The context lines name the CPU and the lag-product clone that
// ran; BALANCE_ID_ISA=sse2|avx2 measures an older CPU's clone here.
#include <fstream>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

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
// z[k:].T @ z[:N-k] / (N-k), as numpy/MATLAB code would write it (Eigen GEMM).
Autocorrelation GemmPerLagAutocorrelation(const TrialSet& data, int max_lag) {
  Autocorrelation r;
  r.max_lag = max_lag;
  r.num_channels = kChannels;
  r.mean = Eigen::MatrixXd::Zero(kChannels, kChannels * (max_lag + 1));
  for (const auto& trial : data.trials) {
    const Eigen::MatrixXd centered = trial.rowwise() - trial.colwise().mean();
    const Eigen::Index n = centered.rows();
    Eigen::MatrixXd sums(kChannels, kChannels * (max_lag + 1));
    for (int k = 0; k <= max_lag; ++k) {
      LagBlock(sums, k).noalias() =
          centered.bottomRows(n - k).transpose() * centered.topRows(n - k) /
          static_cast<double>(n - k);
    }
    r.mean += sums;
    r.per_trial.push_back(sums);
    r.trial_lengths.push_back(n);
  }
  r.mean /= static_cast<double>(data.trials.size());
  return r;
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

void BM_Cr10GemmPerLagBaseline(benchmark::State& state) {
  const EstimatorOptions options = Options(false);
  for (auto _ : state) {
    const Autocorrelation r = GemmPerLagAutocorrelation(Data(), kM + 1);
    benchmark::DoNotOptimize(
        EstimateFromAutocorrelation(r, EstimatorMethod::kCr, kM, options).A.data());
  }
}
BENCHMARK(BM_Cr10GemmPerLagBaseline)->Unit(benchmark::kMicrosecond);

void BM_LagProductSums(benchmark::State& state) {
  const Eigen::MatrixXd& z = Data().trials[0];
  for (auto _ : state) {
    benchmark::DoNotOptimize(LagProductSums(z, kM + 1).data());
  }
}
BENCHMARK(BM_LagProductSums)->Unit(benchmark::kMicrosecond);

// The kernel alone, per clone this CPU supports (argument: LagProductIsa).
void BM_LagProductSumsIsa(benchmark::State& state) {
  const auto isa = static_cast<LagProductIsa>(state.range(0));
  state.SetLabel(LagProductIsaName(isa));
  const Eigen::MatrixXd& z = Data().trials[0];
  for (auto _ : state) {
    benchmark::DoNotOptimize(LagProductSums(z, kM + 1, isa).data());
  }
}
BENCHMARK(BM_LagProductSumsIsa)->ArgName("isa")->Apply([](auto* b) {
  for (LagProductIsa isa : LagProductSupportedIsas())
    b->Arg(static_cast<int>(isa));
})->Unit(benchmark::kMicrosecond);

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

std::string CpuModel() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      return line.substr(line.find(':') + 2);
    }
  }
  return "unknown";
}

}  // namespace
}  // namespace balance::identification

int main(int argc, char** argv) {
  using namespace balance::identification;
  benchmark::AddCustomContext("cpu_model", CpuModel());
  benchmark::AddCustomContext("lag_product_isa",
                              LagProductIsaName(LagProductActiveIsa()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
