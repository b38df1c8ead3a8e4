#include "bench/reproduction/experiments.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "bench/reproduction/core_bridge.h"
#include "bench/reproduction/parallel.h"

namespace balance::reproduction {

void MeanAndSd(const std::vector<double>& values, double* mean, double* sd) {
  const size_t n = values.size();
  double sum = 0;
  for (double v : values) sum += v;
  *mean = n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
  double ss = 0;
  for (double v : values) ss += (v - *mean) * (v - *mean);
  *sd = n > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
}

std::vector<double> Figure1AValues() {
  std::vector<double> a;
  for (int i = -9; i <= 9; ++i) a.push_back(0.1 * i);
  return a;
}

namespace {

// One (a, sigma_r, n_T) cell: `iterations` independent data sets, every method
// applied to the same data set.
std::vector<ScalarCellResult> RunScalarCell(double a, double sigma_r, int n_trials, int samples,
                                            int iterations, const std::vector<ScalarMethod>& methods,
                                            uint64_t seed, uint64_t cell, int threads) {
  const size_t k = methods.size();
  std::vector<double> estimates(static_cast<size_t>(iterations) * k,
                                std::numeric_limits<double>::quiet_NaN());
  ParallelFor(iterations, threads, [&](int it) {
    const std::vector<Eigen::MatrixXd> trials =
        SimulateScalarTrials(a, /*sigma_w=*/1.0, /*sigma_v=*/sigma_r, n_trials, samples,
                             IterationSeed(seed, cell, it));
    for (size_t j = 0; j < k; ++j) {
      const ScalarMethod& method = methods[j];
      if (method.estimator == ClosedLoopEstimator::kCr) {
        estimates[it * k + j] = EstimateClosedLoop(trials, 1.0, method.m)(0, 0);
        continue;
      }
      try {
        estimates[it * k + j] =
            EstimateClosedLoopWith(method.estimator, trials, 1.0, method.m)(0, 0);
      } catch (const std::runtime_error&) {
        // left NaN: counted in `failures`
      }
    }
  });
  std::vector<ScalarCellResult> out;
  for (size_t j = 0; j < k; ++j) {
    std::vector<double> err, abs_err;
    int failures = 0;
    for (int it = 0; it < iterations; ++it) {
      if (std::isnan(estimates[it * k + j])) {
        ++failures;
        continue;
      }
      err.push_back(estimates[it * k + j] - a);
      abs_err.push_back(std::abs(err.back()));
    }
    ScalarCellResult r;
    r.a = a;
    r.sigma_r = sigma_r;
    r.n_trials = n_trials;
    r.method = methods[j].name;
    r.m = methods[j].m;
    r.iterations = iterations;
    r.failures = failures;
    MeanAndSd(err, &r.mean_error, &r.sd_error);
    MeanAndSd(abs_err, &r.mean_abs_error, &r.sd_abs_error);
    out.push_back(r);
  }
  return out;
}

}  // namespace

std::vector<ScalarCellResult> RunScalarSweep(const ScalarSweepConfig& config) {
  const std::vector<double> a_values =
      config.a_values.empty() ? Figure1AValues() : config.a_values;
  std::vector<ScalarCellResult> out;
  uint64_t cell = 0;
  for (double sigma_r : config.sigma_r) {
    for (double a : a_values) {
      auto r = RunScalarCell(a, sigma_r, config.n_trials, config.samples, config.iterations,
                             config.methods, config.seed, cell++, config.threads);
      out.insert(out.end(), r.begin(), r.end());
    }
  }
  return out;
}

HyperparameterResult RunHyperparameterSweep(const HyperparameterConfig& config) {
  const std::vector<double> a_values =
      config.a_values.empty() ? Figure1AValues() : config.a_values;
  HyperparameterResult out;
  // Panel A: the same data sets (per a) for every m, as a fair comparison.
  std::vector<ScalarMethod> methods;
  for (int m : config.m_values) methods.push_back({"CR(" + std::to_string(m) + ")", m});
  uint64_t cell = 0;
  for (double a : a_values) {
    auto r = RunScalarCell(a, 1.0, config.fixed_n_trials, config.samples, config.iterations,
                           methods, config.seed, cell++, config.threads);
    out.m_sweep.insert(out.m_sweep.end(), r.begin(), r.end());
  }
  // Panel B: n_T changes the data set, so each n_T is its own cell.
  const std::vector<ScalarMethod> fixed = {
      {"CR(" + std::to_string(config.fixed_m) + ")", config.fixed_m}};
  for (int n_trials : config.n_trials_values) {
    for (double a : a_values) {
      auto r = RunScalarCell(a, 1.0, n_trials, config.samples, config.iterations, fixed,
                             config.seed, cell++, config.threads);
      out.n_trials_sweep.insert(out.n_trials_sweep.end(), r.begin(), r.end());
    }
  }
  return out;
}

const char* ToString(LqrCase c) {
  switch (c) {
    case LqrCase::kCase1: return "case1";
    case LqrCase::kCase2: return "case2";
  }
  return "unknown";
}

DipErrors EvaluateDipEstimate(const Eigen::Ref<const Eigen::MatrixXd>& a_discrete,
                              const DipTruth& truth, double dt) {
  const ContinuousEstimate estimate = ToContinuousClosedLoop(truth, a_discrete, dt);
  DipErrors e;
  e.e_a = RelativeSpectralError(truth.a_closed, estimate.a_closed);  // eq. (19)
  e.e_k = RelativeSpectralError(truth.k, estimate.k);                // eq. (20)
  return e;
}

std::vector<DipCellResult> RunDipGrid(const DipGridConfig& config, const std::vector<int>& cells) {
  const DipTruth truth = MakeDipTruth(config.lqr_case);
  const int n_cells = static_cast<int>(config.sigma_e.size() * config.sigma_v.size());
  std::vector<int> todo = cells;
  if (todo.empty()) {
    for (int c = 0; c < n_cells; ++c) todo.push_back(c);
  }
  for (int c : todo) {
    if (c < 0 || c >= n_cells) throw std::invalid_argument("RunDipGrid: cell index out of range");
  }
  // Flatten (cell, iteration) so both cores stay busy even for one cell.
  const int total = static_cast<int>(todo.size()) * config.iterations;
  std::vector<DipErrors> ols(total), cr(total);
  const uint64_t case_seed = Mix64(config.seed) ^ static_cast<uint64_t>(config.lqr_case);
  ParallelFor(total, config.threads, [&](int job) {
    const int c = todo[job / config.iterations];
    const int it = job % config.iterations;
    const double sigma_e = config.sigma_e[c / config.sigma_v.size()];
    const double sigma_v = config.sigma_v[c % config.sigma_v.size()];
    const std::vector<Eigen::MatrixXd> trials =
        SimulateDipTrials(truth, sigma_e, config.sigma_eta, sigma_v, config.n_trials,
                          config.samples, config.dt, IterationSeed(case_seed, c, it));
    ols[job] = EvaluateDipEstimate(EstimateClosedLoop(trials, config.dt, 0), truth, config.dt);
    cr[job] = EvaluateDipEstimate(EstimateClosedLoop(trials, config.dt, config.m), truth,
                                  config.dt);
  });
  std::vector<DipCellResult> out;
  for (size_t ci = 0; ci < todo.size(); ++ci) {
    const int c = todo[ci];
    DipCellResult r;
    r.sigma_e = config.sigma_e[c / config.sigma_v.size()];
    r.sigma_v = config.sigma_v[c % config.sigma_v.size()];
    r.iterations = config.iterations;
    for (int it = 0; it < config.iterations; ++it) {
      const int job = static_cast<int>(ci) * config.iterations + it;
      r.ols_e_a.push_back(ols[job].e_a);
      r.ols_e_k.push_back(ols[job].e_k);
      r.cr_e_a.push_back(cr[job].e_a);
      r.cr_e_k.push_back(cr[job].e_k);
    }
    MeanAndSd(r.ols_e_a, &r.ols_e_a_mean, &r.ols_e_a_sd);
    MeanAndSd(r.ols_e_k, &r.ols_e_k_mean, &r.ols_e_k_sd);
    MeanAndSd(r.cr_e_a, &r.cr_e_a_mean, &r.cr_e_a_sd);
    MeanAndSd(r.cr_e_k, &r.cr_e_k_mean, &r.cr_e_k_sd);
    out.push_back(std::move(r));
  }
  return out;
}

GridSummary Summarize(const std::vector<DipCellResult>& cells) {
  std::vector<double> ols_a, ols_k, cr_a, cr_k;
  GridSummary s;
  for (const DipCellResult& c : cells) {
    ols_a.insert(ols_a.end(), c.ols_e_a.begin(), c.ols_e_a.end());
    ols_k.insert(ols_k.end(), c.ols_e_k.begin(), c.ols_e_k.end());
    cr_a.insert(cr_a.end(), c.cr_e_a.begin(), c.cr_e_a.end());
    cr_k.insert(cr_k.end(), c.cr_e_k.begin(), c.cr_e_k.end());
    s.ols_e_k_max_cell = std::max(s.ols_e_k_max_cell, c.ols_e_k_mean);
  }
  double unused;
  MeanAndSd(ols_a, &s.ols_e_a_mean, &unused);
  MeanAndSd(ols_k, &s.ols_e_k_mean, &unused);
  MeanAndSd(cr_a, &s.cr_e_a_mean, &s.cr_e_a_sd);
  MeanAndSd(cr_k, &s.cr_e_k_mean, &s.cr_e_k_sd);
  return s;
}

}  // namespace balance::reproduction
