// Ceres solver settings shared by the (p, d, tau) refinements: a few
// parameters, dense QR, one thread (callers parallelize over trials), silent.
#pragma once

#include <ceres/ceres.h>

namespace balance::recovery::internal {

inline ceres::Solver::Options SmallProblemSolverOptions(int max_iterations) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = max_iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  return options;
}

/// Copies the outcome fields both refinement summaries share.
template <class RefinementSummary>
void CopySolverOutcome(const ceres::Solver::Summary& summary, RefinementSummary* out) {
  out->initial_cost = summary.initial_cost;
  out->final_cost = summary.final_cost;
  out->iterations = static_cast<int>(summary.iterations.size());
  out->converged = summary.termination_type == ceres::CONVERGENCE;
  out->ceres_report = summary.BriefReport();
}

}  // namespace balance::recovery::internal
