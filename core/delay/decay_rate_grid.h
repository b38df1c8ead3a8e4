// gamma_1 over a rectangular grid of (p, d) (stability charts, Fig. 1b and
// Fig. 3) and its contour lines, e.g. gamma_1 = 0, gamma*/3, 2 gamma*/3.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/delay/chart_types.h"
#include "core/delay/plant.h"
#include "core/delay/rightmost_roots.h"

namespace balance::delay {

struct DecayRateGridOptions {
  /// Per-point options; num_roots is the number of roots carried to the
  /// neighbouring point as a warm start.
  RootOptions roots = [] {
    RootOptions o;
    o.num_roots = 3;
    return o;
  }();
  /// Worker threads (rows are split between them). Range [1, 64].
  int threads = 1;
  /// Polled before each row (by every worker thread, so it must be
  /// thread-safe); when it returns true the
  /// grid stops early and DecayRateGrid::stopped is set. Empty = never
  /// stop. Lets a caller end work nobody waits for (a deadline, a client
  /// gone) without the core knowing why.
  std::function<bool()> should_stop;
  bool IsValid(std::string* error) const;
};

/// gamma1(i, j) and omega1(i, j) at (p_values[j], d_values[i]) [1/s].
struct DecayRateGrid {
  Eigen::VectorXd p_values;
  Eigen::VectorXd d_values;
  Eigen::MatrixXd gamma1;
  Eigen::MatrixXd omega1;
  int uncertified = 0;  ///< points whose certificate failed (expected 0)
  int cold_starts = 0;  ///< points that needed the collocation eigenproblem
  /// should_stop returned true: rows not reached hold NaN.
  bool stopped = false;
};

/// Each point is warm-started from its left neighbour's roots (the first of
/// a row from the row below) and accepted only with the argument-principle
/// certificate (no root right of gamma_1 + margin); otherwise it is solved
/// from scratch, so warm starting never changes the answer. Each axis needs
/// 2 to 4000 finite values, increasing.
DecayRateGrid ComputeDecayRateGrid(const DelayedPdPlant& plant,
                                   const Eigen::Ref<const Eigen::VectorXd>& p_values,
                                   const Eigen::Ref<const Eigen::VectorXd>& d_values,
                                   const DecayRateGridOptions& options = {});

/// Contour lines `value(i, j) = level` by marching squares with linear
/// interpolation on the grid of (p_values[j], d_values[i]); segments are
/// joined into polylines (closed ones repeat their first vertex).
std::vector<Polyline> ExtractContourLines(
    const Eigen::Ref<const Eigen::VectorXd>& p_values,
    const Eigen::Ref<const Eigen::VectorXd>& d_values,
    const Eigen::Ref<const Eigen::MatrixXd>& values, double level);

}  // namespace balance::delay
