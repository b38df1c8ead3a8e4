#include "bench/reproduction/estimator_report.h"

#include <cmath>
#include <string>

#include "bench/reproduction/markdown_format.h"

namespace balance::reproduction {
namespace {

const EstimatorGridSummary& Named(const EstimatorComparison& c, const std::string& name) {
  for (const EstimatorGridSummary& s : c.summary) {
    if (s.name == name) return s;
  }
  return c.summary.back();
}

std::string YesNo(bool v) { return v ? "yes" : "no"; }

void CellTable(const EstimatorComparison& c, std::ostream& md) {
  md << "| σ_e | σ_v |";
  for (const ComparedEstimator& e : c.estimators) md << " " << e.name << " e_A % | " << e.name
                                                     << " e_K % |";
  md << " floor e_A % | floor e_K % |\n|---|---|";
  for (size_t j = 0; j <= c.estimators.size(); ++j) md << "---|---|";
  md << "\n";
  for (const EstimatorCellResult& x : c.cells) {
    md << "| " << Fmt("%g", x.sigma_e) << " | " << Fmt("%g", x.sigma_v) << " |";
    for (const EstimatorErrors& e : x.methods) {
      md << " " << PctSd(e.e_a_mean, e.e_a_sd) << " | " << PctSd(e.e_k_mean, e.e_k_sd) << " |";
    }
    md << " " << PctSd(x.floor.e_a_mean, x.floor.e_a_sd) << " | "
       << PctSd(x.floor.e_k_mean, x.floor.e_k_sd) << " |\n";
  }
  md << "\n";
}

void SummaryRows(const EstimatorComparison& c, std::ostream& md) {
  for (const EstimatorGridSummary& s : c.summary) {
    const bool floor = s.name == "floor";
    md << "| " << c.config.seed << " | " << (floor ? "floor (OLS on states)" : s.name) << " | "
       << Pct(s.grid_e_a) << " | " << Pct(s.grid_e_k) << " | " << Pct(s.worst_e_a) << " | "
       << Pct(s.worst_e_k) << " | " << s.cells_e_k_goal << " / " << s.cells << " | "
       << (floor ? std::string("—")
                 : std::to_string(s.cells_e_a_goal) + " / " + std::to_string(s.cells))
       << " | " << (floor ? std::string("—") : Fmt("%.1f", 1e3 * s.cpu_seconds_mean)) << " |\n";
  }
}

// "beats CR on grid mean and worst cell, e_A and e_K" for one estimator.
bool BeatsBaseline(const EstimatorComparison& c, const std::string& name) {
  const EstimatorGridSummary& base = c.summary.front();
  const EstimatorGridSummary& s = Named(c, name);
  return s.grid_e_a < base.grid_e_a && s.grid_e_k < base.grid_e_k &&
         s.worst_e_a < base.worst_e_a && s.worst_e_k < base.worst_e_k;
}

void DipEstimatorSection(int figure, const EstimatorComparison& first,
                         const EstimatorComparison& second, std::ostream& md) {
  const DipGridConfig& c = first.config;
  const std::string base = first.estimators.front().name;
  md << "### Fig. " << figure << " grid (LQR case " << static_cast<int>(c.lqr_case) << ")\n\n"
     << "Seed " << c.seed << " (the data sets of Fig. " << figure << " above, so the " << base
     << " columns repeat its CR columns), " << c.iterations
     << " iterations per cell, mean ± SD over iterations:\n\n";
  CellTable(first, md);
  md << "Grid summary on the figure's seeds (" << first.config.seed
     << ") and on a second seed set (" << second.config.seed
     << "); grid mean over every iteration of every cell, worst cell = largest cell mean; "
     << "goal: cell mean e_K ≤ " << Pct(kGoalEk) << " % and cell mean e_A ≤ "
     << Fmt("%g", kGoalEaOverFloor) << " × the floor's; CPU ms = thread CPU time per "
     << "estimate, mean over the grid:\n\n"
     << "| seed | estimator | grid mean e_A % | grid mean e_K % | worst cell e_A % | "
     << "worst cell e_K % | cells e_K ≤ " << Pct(kGoalEk) << " % | cells e_A ≤ "
     << Fmt("%g", kGoalEaOverFloor) << " × floor | CPU ms |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  SummaryRows(first, md);
  SummaryRows(second, md);
  md << "\n";
  for (size_t j = 1; j < first.estimators.size(); ++j) {
    const std::string& name = first.estimators[j].name;
    md << "- " << name << " below " << base << " on grid mean and worst cell, e_A and e_K: "
       << "seed " << first.config.seed << " " << YesNo(BeatsBaseline(first, name)) << ", seed "
       << second.config.seed << " " << YesNo(BeatsBaseline(second, name)) << ".\n";
  }
  md << "\n";
}

void ScalarEstimatorSection(const ReproductionResults& r, std::ostream& md) {
  const ScalarSweepConfig& c = r.scalar_estimators_config;
  md << "## Scalar system (Fig. 1 setup) with every estimator\n\n"
     << "Eq. (14), g = h = 1, σ_w = 1, σ_v = σ_r, n_T = " << c.n_trials << ", N = " << c.samples
     << ", " << c.iterations << " iterations per cell, seed " << c.seed
     << " (the data sets of Fig. 1). GMM uses L = 10 lag equations; ML is the general "
     << "model (a, σ_w², σ_v² free) fitted from CR(10) by the default quasi-Newton ascent on "
     << "EM's E-steps. Bias (mean of â − a) ± SD over "
     << "iterations";
  int failures = 0;
  for (const ScalarCellResult& x : r.scalar_estimators) failures += x.failures;
  md << "; " << failures << " estimates failed (the estimator threw) and are left out of the "
     << "means, counted per cell in brackets where not 0. Run time "
     << Fmt("%.1f", r.seconds_scalar_estimators) << " s.\n\n| σ_r | a |";
  for (const ScalarMethod& m : c.methods) md << " " << m.name << " |";
  md << "\n|---|---|";
  for (size_t j = 0; j < c.methods.size(); ++j) md << "---|";
  md << "\n";
  for (double s : c.sigma_r) {
    for (double a : {-0.9, -0.5, -0.2, -0.1, 0.0, 0.1, 0.2, 0.5, 0.9}) {
      std::string row;
      for (const ScalarMethod& m : c.methods) {
        for (const ScalarCellResult& x : r.scalar_estimators) {
          if (std::abs(x.a - a) > 1e-9 || std::abs(x.sigma_r - s) > 1e-9 || x.method != m.name) {
            continue;
          }
          row += " " + Fmt("%+.4f", x.mean_error) + " ± " + Fmt("%.4f", x.sd_error);
          if (x.failures > 0) row += " [" + std::to_string(x.failures) + "]";
          row += " |";
        }
      }
      if (row.empty()) continue;
      md << "| " << Fmt("%g", s) << " | " << Fmt("%.1f", a) << " |" << row << "\n";
    }
  }
  md << "\n";
}

}  // namespace

ScalarSweepConfig ScalarEstimatorConfig(const ScalarSweepConfig& figure1) {
  ScalarSweepConfig c = figure1;
  c.methods = {{"OLS", 0},
               {"CR(1)", 1},
               {"CR(10)", 10},
               {"GMM", 10, ClosedLoopEstimator::kGmm},
               {"ML", 10, ClosedLoopEstimator::kMl}};
  return c;
}

void EstimatorSections(const ReproductionResults& r, std::ostream& md) {
  md << "## Estimators beyond CR(m): two-step GMM and maximum likelihood\n\n"
     << "Generated with `--estimators` (core/identification/gmm_estimator.h, ml_estimator.h; "
     << "default options, no jackknife; ML with the semi-implicit-Euler structure). "
     << "The floor is OLS on the noise-free states of the same iteration (σ_v = 0, same seed). "
     << "Run time: Fig. 4 grid " << Fmt("%.1f", r.estimators_fig4.seconds) << " s and "
     << Fmt("%.1f", r.estimators_fig4_second.seconds) << " s, Fig. 5 grid "
     << Fmt("%.1f", r.estimators_fig5.seconds) << " s and "
     << Fmt("%.1f", r.estimators_fig5_second.seconds) << " s (two seed sets).\n\n";
  DipEstimatorSection(4, r.estimators_fig4, r.estimators_fig4_second, md);
  DipEstimatorSection(5, r.estimators_fig5, r.estimators_fig5_second, md);
  ScalarEstimatorSection(r, md);
}

}  // namespace balance::reproduction
