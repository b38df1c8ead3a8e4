// The Figs. 4-5 grid (Lee, Zhang & Hogan 2021, Table 2) with the estimators
// beyond the paper: CR(m) against two-step GMM and maximum likelihood (EM),
// with the floor an estimator could reach, OLS eq. (21) on the noise-free
// states of the same iteration. Data sets are those of RunDipGrid (same
// seed per cell and iteration), so the CR(m) column equals Fig. 4/5's.
#pragma once

#include <string>
#include <vector>

#include "bench/reproduction/experiments.h"

namespace balance::reproduction {

struct ComparedEstimator {
  std::string name;  // "CR(10)", "GMM", "ML"
  ClosedLoopEstimator estimator = ClosedLoopEstimator::kCr;
};

/// CR(m) (the baseline), GMM with L = m lag equations, ML started at CR(m).
std::vector<ComparedEstimator> ComparedEstimators(int m);

/// One estimator over a cell's iterations: eqs. (19)-(20) as fractions, and
/// the thread CPU time per estimate.
struct EstimatorErrors {
  std::vector<double> e_a, e_k;
  double e_a_mean = 0, e_a_sd = 0, e_k_mean = 0, e_k_sd = 0;
  double cpu_seconds_mean = 0;
};

struct EstimatorCellResult {
  double sigma_e = 0, sigma_v = 0;
  int iterations = 0;
  std::vector<EstimatorErrors> methods;  // ComparedEstimators(m) order
  EstimatorErrors floor;                 // OLS on the noise-free states
};

/// Every cell of the grid, row-major (sigma_e outer) as RunDipGrid.
std::vector<EstimatorCellResult> RunDipEstimatorGrid(const DipGridConfig& config);

/// The goal for an estimator on the grid: every cell at mean e_K <= 5 % and
/// mean e_A within 1.2x of the noise-free-states floor's mean e_A.
inline constexpr double kGoalEk = 0.05;
inline constexpr double kGoalEaOverFloor = 1.2;

/// One estimator over the whole grid: grid mean (over every iteration of
/// every cell) and worst cell mean of e_A and e_K, how many cells meet each
/// half of the goal, and the mean CPU time per estimate.
struct EstimatorGridSummary {
  std::string name;
  double grid_e_a = 0, grid_e_k = 0, worst_e_a = 0, worst_e_k = 0;
  int cells = 0, cells_e_k_goal = 0, cells_e_a_goal = 0;
  double cpu_seconds_mean = 0;
};

/// ComparedEstimators order, then the floor (named "floor").
std::vector<EstimatorGridSummary> SummarizeEstimators(
    const std::vector<EstimatorCellResult>& cells, const std::vector<ComparedEstimator>& names);

/// The comparison for one LQR case on one seed set.
struct EstimatorComparison {
  DipGridConfig config;
  std::vector<ComparedEstimator> estimators;
  std::vector<EstimatorCellResult> cells;
  std::vector<EstimatorGridSummary> summary;
  double seconds = 0;  // wall time of the run
};
EstimatorComparison CompareEstimators(const DipGridConfig& config);

}  // namespace balance::reproduction
