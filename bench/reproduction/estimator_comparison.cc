#include "bench/reproduction/estimator_comparison.h"

#include <algorithm>
#include <chrono>
#include <ctime>

#include "bench/reproduction/core_bridge.h"
#include "bench/reproduction/parallel.h"

namespace balance::reproduction {
namespace {

// CPU time of the calling thread: other work on a shared machine does not
// inflate it (wall time would).
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Sample {
  DipErrors errors;
  double cpu_seconds = 0;
};

void Finish(const std::vector<Sample>& samples, EstimatorErrors* out) {
  double cpu = 0;
  for (const Sample& s : samples) {
    out->e_a.push_back(s.errors.e_a);
    out->e_k.push_back(s.errors.e_k);
    cpu += s.cpu_seconds;
  }
  MeanAndSd(out->e_a, &out->e_a_mean, &out->e_a_sd);
  MeanAndSd(out->e_k, &out->e_k_mean, &out->e_k_sd);
  out->cpu_seconds_mean = samples.empty() ? 0.0 : cpu / static_cast<double>(samples.size());
}

EstimatorGridSummary Summarize(const std::string& name,
                               const std::vector<const EstimatorErrors*>& per_cell,
                               const std::vector<const EstimatorErrors*>& floor) {
  EstimatorGridSummary s;
  s.name = name;
  std::vector<double> e_a, e_k;
  double cpu = 0;
  for (size_t c = 0; c < per_cell.size(); ++c) {
    const EstimatorErrors& x = *per_cell[c];
    e_a.insert(e_a.end(), x.e_a.begin(), x.e_a.end());
    e_k.insert(e_k.end(), x.e_k.begin(), x.e_k.end());
    s.worst_e_a = std::max(s.worst_e_a, x.e_a_mean);
    s.worst_e_k = std::max(s.worst_e_k, x.e_k_mean);
    s.cells_e_k_goal += x.e_k_mean <= kGoalEk ? 1 : 0;
    s.cells_e_a_goal += x.e_a_mean <= kGoalEaOverFloor * floor[c]->e_a_mean ? 1 : 0;
    cpu += x.cpu_seconds_mean;
  }
  s.cells = static_cast<int>(per_cell.size());
  double unused;
  MeanAndSd(e_a, &s.grid_e_a, &unused);
  MeanAndSd(e_k, &s.grid_e_k, &unused);
  s.cpu_seconds_mean = per_cell.empty() ? 0.0 : cpu / static_cast<double>(per_cell.size());
  return s;
}

}  // namespace

std::vector<ComparedEstimator> ComparedEstimators(int m) {
  return {{"CR(" + std::to_string(m) + ")", ClosedLoopEstimator::kCr},
          {"GMM", ClosedLoopEstimator::kGmm},
          {"ML", ClosedLoopEstimator::kMl}};
}

std::vector<EstimatorCellResult> RunDipEstimatorGrid(const DipGridConfig& config) {
  const DipTruth truth = MakeDipTruth(config.lqr_case);
  const std::vector<ComparedEstimator> methods = ComparedEstimators(config.m);
  const int n_cells = static_cast<int>(config.sigma_e.size() * config.sigma_v.size());
  const int total = n_cells * config.iterations;
  const size_t k = methods.size();
  // Slot k of each job is the floor.
  std::vector<Sample> samples(static_cast<size_t>(total) * (k + 1));
  // The seed derivation of RunDipGrid: the same data sets.
  const uint64_t case_seed = Mix64(config.seed) ^ static_cast<uint64_t>(config.lqr_case);
  ParallelFor(total, config.threads, [&](int job) {
    const int c = job / config.iterations;
    const int it = job % config.iterations;
    const double sigma_e = config.sigma_e[c / config.sigma_v.size()];
    const double sigma_v = config.sigma_v[c % config.sigma_v.size()];
    const uint64_t seed = IterationSeed(case_seed, c, it);
    const std::vector<Eigen::MatrixXd> trials = SimulateDipTrials(
        truth, sigma_e, config.sigma_eta, sigma_v, config.n_trials, config.samples, config.dt, seed);
    for (size_t j = 0; j < k; ++j) {
      const double start = ThreadCpuSeconds();
      const Eigen::MatrixXd a =
          EstimateClosedLoopWith(methods[j].estimator, trials, config.dt, config.m);
      Sample& s = samples[job * (k + 1) + j];
      s.cpu_seconds = ThreadCpuSeconds() - start;
      s.errors = EvaluateDipEstimate(a, truth, config.dt);
    }
    // The simulator draws v whatever sigma_v is, so sigma_v = 0 with the
    // same seed gives the same states without measurement noise.
    const std::vector<Eigen::MatrixXd> states = SimulateDipTrials(
        truth, sigma_e, config.sigma_eta, 0.0, config.n_trials, config.samples, config.dt, seed);
    samples[job * (k + 1) + k].errors =
        EvaluateDipEstimate(EstimateClosedLoop(states, config.dt, 0), truth, config.dt);
  });
  std::vector<EstimatorCellResult> out;
  for (int c = 0; c < n_cells; ++c) {
    EstimatorCellResult r;
    r.sigma_e = config.sigma_e[c / config.sigma_v.size()];
    r.sigma_v = config.sigma_v[c % config.sigma_v.size()];
    r.iterations = config.iterations;
    r.methods.resize(k);
    for (size_t j = 0; j <= k; ++j) {
      std::vector<Sample> cell;
      for (int it = 0; it < config.iterations; ++it) {
        cell.push_back(samples[(c * config.iterations + it) * (k + 1) + j]);
      }
      Finish(cell, j < k ? &r.methods[j] : &r.floor);
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<EstimatorGridSummary> SummarizeEstimators(
    const std::vector<EstimatorCellResult>& cells, const std::vector<ComparedEstimator>& names) {
  std::vector<const EstimatorErrors*> floor;
  for (const EstimatorCellResult& c : cells) floor.push_back(&c.floor);
  std::vector<EstimatorGridSummary> out;
  for (size_t j = 0; j < names.size(); ++j) {
    std::vector<const EstimatorErrors*> per_cell;
    for (const EstimatorCellResult& c : cells) per_cell.push_back(&c.methods[j]);
    out.push_back(Summarize(names[j].name, per_cell, floor));
  }
  out.push_back(Summarize("floor", floor, floor));
  return out;
}

EstimatorComparison CompareEstimators(const DipGridConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  EstimatorComparison out;
  out.config = config;
  out.estimators = ComparedEstimators(config.m);
  out.cells = RunDipEstimatorGrid(config);
  out.summary = SummarizeEstimators(out.cells, out.estimators);
  out.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace balance::reproduction
