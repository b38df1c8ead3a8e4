// Per-subject summary of many recovery fits (Zelei et al. 2021: 10 PA + 10 AP trials
// per subject): Table 1 statistics, the stability chart landmarks at the mean
// delay, hypotheses H1-H3 (Table 2) and the PA-vs-AP Welch test.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/delay/delayed_pd.h"
#include "core/recovery/descriptive_stats.h"
#include "core/recovery/t_tests.h"

namespace balance::recovery {

/// Direction of the released force (Zelei et al. 2021, Fig. 2a-b).
enum class PerturbationDirection { kPosteroAnterior, kAnteroPosterior };
/// "PA" or "AP".
const char* ToString(PerturbationDirection direction);

/// One fitted trial.
struct TrialEstimate {
  PerturbationDirection direction = PerturbationDirection::kPosteroAnterior;
  double tau_s = 0.0;  ///< [s]
  double p = 0.0;      ///< [s^-2]
  double d = 0.0;      ///< [s^-1]
};

/// A row of Table 1: PA, AP and both. `pa`/`ap` are empty when that
/// direction has fewer than 2 trials.
struct DirectionalStats {
  std::optional<DescriptiveStats> pa;
  std::optional<DescriptiveStats> ap;
  DescriptiveStats both;
};

struct SubjectSummaryOptions {
  /// alpha of the t-tests (h = 1 when v_p < alpha). Default 0.05.
  double significance_level = 0.05;
  /// Median/IQR convention. Default kMatlab (the paper's tool).
  QuantileMethod quantile_method = QuantileMethod::kMatlab;

  bool IsValid(std::string* error) const;
};

struct SubjectSummary {
  // Table 1.
  DirectionalStats tau_s;
  DirectionalStats p;
  DirectionalStats d;
  // Stability chart at the mean delay (Fig. 3 panels).
  delay::DelayedPdPlant plant_at_mean_delay;  ///< (a, mean tau)
  double mean_p = 0.0;                        ///< p-bar
  double mean_d = 0.0;                        ///< d-bar
  double gamma1_at_mean = 0.0;                ///< gamma_1 at (p-bar, d-bar)
  bool mean_stable = false;                   ///< gamma1_at_mean < 0
  delay::FastestDecayPoint fastest;           ///< (p*, d*, gamma*)
  delay::ClosestSeparationPoint closest;      ///< (p-hat, d-hat), branch
  // Table 2: H1 p-bar vs p-hat, d-bar vs d-hat; H2 vs (p*, d*).
  TTestResult h1_p;
  TTestResult h1_d;
  TTestResult h2_p;
  TTestResult h2_d;
  /// H3: (p-hat, d-hat) on the upper branch, i.e. p-hat > p* and d-hat > d*.
  bool h3_upper_branch = false;
  // PA vs AP (Welch), present when both directions have >= 2 trials.
  std::optional<TTestResult> pa_vs_ap_tau;
  std::optional<TTestResult> pa_vs_ap_p;
  std::optional<TTestResult> pa_vs_ap_d;

  /// Multi-line report in the layout of Tables 1 and 2.
  std::string FullReport() const;
};

/// Summarizes the trials of one subject with plant parameter a [s^-2].
/// Throws InvalidInput for fewer than 2 trials, non-finite or non-positive
/// estimates, a mean delay for which the plant cannot be stabilized
/// (a tau^2 >= 2), or invalid options.
SubjectSummary SummarizeSubject(double a, const std::vector<TrialEstimate>& trials,
                                const SubjectSummaryOptions& options = {});

}  // namespace balance::recovery
