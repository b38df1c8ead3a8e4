// Writes docs/REPRODUCTION.md: the reproduced numbers beside the paper's.
#pragma once

#include <string>
#include <vector>

#include "bench/reproduction/estimator_comparison.h"
#include "bench/reproduction/experiments.h"

namespace balance::reproduction {

struct ReproductionResults {
  bool quick = false;
  int threads = 0;
  ScalarSweepConfig figure1_config;
  std::vector<ScalarCellResult> figure1;
  HyperparameterConfig figure2_config;
  HyperparameterResult figure2;
  DipGridConfig figure4_config, figure5_config;
  std::vector<DipCellResult> figure4, figure5;
  double seconds_figure1 = 0, seconds_figure2 = 0, seconds_figure4 = 0, seconds_figure5 = 0;

  /// --estimators: GMM and ML beside CR(m) on the Figs. 4-5 grids, on the
  /// figures' seeds and on a second seed set, and on the Fig. 1 system.
  bool estimators = false;
  EstimatorComparison estimators_fig4, estimators_fig5;
  EstimatorComparison estimators_fig4_second, estimators_fig5_second;
  ScalarSweepConfig scalar_estimators_config;
  std::vector<ScalarCellResult> scalar_estimators;
  double seconds_scalar_estimators = 0;
};

/// The OLS bias predicted by eq. (17) for g = h = 1, sigma_w = 1:
/// a / (1 + (1 - a^2) sigma_r^2) - a.
double OlsBiasEq17(double a, double sigma_r);

/// Markdown text of docs/REPRODUCTION.md. figures_dir is the path of the
/// figures relative to the markdown file (e.g. "figures").
std::string RenderReproductionMarkdown(const ReproductionResults& results,
                                       const std::string& figures_dir);

}  // namespace balance::reproduction
