// Speed of the rightmost-root search (targets: <= 10 us per point on
// one core, a 200 x 200 gamma_1 grid <= 0.5 s), reported with same-run
// baselines: one evaluation of D (a complex exponential) and the dense
// eigenproblem a 2(N+1) first-order collocation (DDE-BIFTOOL style) needs.
#include <benchmark/benchmark.h>

#include <complex>
#include <random>

#include "core/common/eigen_decompositions.h"
#include "core/delay/collocation.h"
#include "core/delay/delayed_pd.h"
#include "core/delay/hessenberg_eigenvalues.h"

namespace {

using balance::delay::DelayedPdPlant;

const DelayedPdPlant kPlant{0.7, 0.2};

// Points spread over the chart of Fig. 1b (inside and outside the D).
std::vector<std::pair<double, double>> ChartPoints(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> p(0.0, 14.0), d(0.0, 8.0);
  std::vector<std::pair<double, double>> points(n);
  for (auto& q : points) q = {p(rng), d(rng)};
  return points;
}

void BM_Baseline_EvaluateD(benchmark::State& state) {
  std::complex<double> z(-1.0, 1.5);
  for (auto _ : state) {
    z += balance::delay::EvaluateCharacteristicFunction(0.7, 0.2, 3.0, 2.0, z) * 1e-20;
    benchmark::DoNotOptimize(z);
  }
}
BENCHMARK(BM_Baseline_EvaluateD);

void BM_Baseline_Eigen26(benchmark::State& state) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  Eigen::MatrixXd m(26, 26);
  for (int i = 0; i < 26; ++i)
    for (int j = 0; j < 26; ++j) m(i, j) = g(rng);
  for (auto _ : state) {
    Eigen::EigenSolver<Eigen::MatrixXd> solver(m, false);
    benchmark::DoNotOptimize(solver.eigenvalues());
  }
}
BENCHMARK(BM_Baseline_Eigen26);

// The collocation eigenvalues of one chart point (N = 8, 9 x 9), the stage
// that dominated the root search: Eigen's EigenSolver on the generator
// matrix (the previous path) vs Francis QR on the precomputed Hessenberg
// form (hessenberg_eigenvalues.h, the current path).
void BM_CollocationEigenvalues(benchmark::State& state) {
  using namespace balance::delay::internal;
  const auto points = ChartPoints(256);
  const bool francis = state.range(0) != 0;
  const double t2 = kPlant.tau * kPlant.tau;
  size_t k = 0;
  for (auto _ : state) {
    const auto& q = points[k++ % points.size()];
    if (francis) {
      CollocationMatrix h = CollocationHessenbergMatrix(kPlant.a * t2, q.first * t2,
                                                        q.second * kPlant.tau, 8);
      std::complex<double> values[9];
      benchmark::DoNotOptimize(HessenbergEigenvalues(&h, values));
      benchmark::DoNotOptimize(values);
    } else {
      Eigen::EigenSolver<Eigen::Matrix<double, 9, 9>> solver(
          Eigen::Matrix<double, 9, 9>(CollocationGeneratorMatrix(
              kPlant.a * t2, q.first * t2, q.second * kPlant.tau, 8)),
          false);
      benchmark::DoNotOptimize(solver.eigenvalues());
    }
  }
  state.SetLabel(francis ? "Francis QR on precomputed Hessenberg" : "Eigen::EigenSolver 9x9");
}
BENCHMARK(BM_CollocationEigenvalues)->ArgName("francis")->Arg(0)->Arg(1);

void BM_RightmostRoot(benchmark::State& state) {
  const auto points = ChartPoints(256);
  balance::delay::RootOptions options;
  options.num_roots = static_cast<int>(state.range(0));
  options.certify = state.range(1) != 0;
  size_t k = 0;
  for (auto _ : state) {
    const auto& q = points[k++ % points.size()];
    benchmark::DoNotOptimize(
        balance::delay::ComputeRightmostRoots(kPlant, q.first, q.second, options));
  }
}
BENCHMARK(BM_RightmostRoot)->ArgNames({"roots", "certify"})
    ->Args({1, 1})->Args({4, 1})->Args({1, 0});

void BM_RightmostRootAtFastestPoint(benchmark::State& state) {
  const auto star = balance::delay::ComputeFastestDecayPoint(kPlant);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        balance::delay::ComputeRightmostRoots(kPlant, star.p, star.d));
}
BENCHMARK(BM_RightmostRootAtFastestPoint);

void BM_DecayRateGrid(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Eigen::VectorXd p = Eigen::VectorXd::LinSpaced(n, 0.0, 14.0);
  const Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(n, 0.0, 8.0);
  balance::delay::DecayRateGridOptions options;
  options.threads = static_cast<int>(state.range(1));
  int cold = 0, uncertified = 0;
  for (auto _ : state) {
    const auto grid = balance::delay::ComputeDecayRateGrid(kPlant, p, d, options);
    cold = grid.cold_starts;
    uncertified = grid.uncertified;
    benchmark::DoNotOptimize(grid.gamma1.data());
  }
  state.counters["cold_starts"] = cold;
  state.counters["uncertified"] = uncertified;
  state.counters["s_per_point"] = benchmark::Counter(
      static_cast<double>(n) * n, benchmark::Counter::kIsIterationInvariantRate |
                                      benchmark::Counter::kInvert);
}
BENCHMARK(BM_DecayRateGrid)->ArgNames({"n", "threads"})
    ->Args({200, 1})->Args({200, 2})->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_ClosestSeparationPoint(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(
        balance::delay::FindClosestSeparationPoint(kPlant, 5.4, 3.6));
}
BENCHMARK(BM_ClosestSeparationPoint)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
