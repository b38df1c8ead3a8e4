// Continuous joint refinement of (p, d, tau) of eq. (11) with Ceres, started
// from the grid-sweep optimum. The delayed signals are the cubic Hermite
// interpolants of delayed_signal.h, C^1 in tau, so the Jacobian
//   dr/dtau = -p theta'(t - tau) - d theta''(t - tau)
// (derivatives of the interpolants) is exact and Levenberg-Marquardt
// converges in a few iterations.
#pragma once

#include <string>

#include "core/recovery/fixed_delay_fit.h"

namespace balance::recovery {

/// Robust loss applied to each sample's residual in the Ceres refinement.
enum class RobustLoss { kNone, kHuber, kCauchy, kSoftLOne };
const char* ToString(RobustLoss loss);

struct DelayRefinementOptions {
  /// Loss on each residual r_k = theta''_k - a theta_k + p theta(t_k - tau)
  /// + d theta'(t_k - tau) [rad/s^2]. Default kNone (plain eq. 11).
  RobustLoss loss = RobustLoss::kNone;
  /// Scale of the robust loss in rad/s^2 (residuals above it are
  /// down-weighted). Default 0.05 rad/s^2 (~3 deg/s^2). Must be > 0.
  double loss_scale = 0.05;
  /// Levenberg-Marquardt iterations. Default 50.
  int max_iterations = 50;
  /// Bounds of tau [s] during the refinement. Defaults [0, 0.4] (Zelei et al. 2021).
  double tau_min_s = 0.0;
  double tau_max_s = 0.4;

  bool IsValid(std::string* error) const;
};

struct DelayRefinementSummary {
  double p = 0.0;
  double d = 0.0;
  double tau_s = 0.0;
  double residual_constant = 0.0;  ///< c (refined when start has one)
  double initial_cost = 0.0;  ///< Ceres cost (0.5 sum of loss) at the start
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string ceres_report;  ///< ceres::Solver::Summary::BriefReport()
};

/// Refines (p, d, tau) from `start`; when `fit_offset` also the residual
/// constant c of FitGainsAtFixedDelay. Throws InvalidInput for invalid options
/// or inputs (including tau bounds beyond the data before t1).
DelayRefinementSummary RefineDelayedPdFit(const PreparedRecovery& prepared,
                                          double a, const FixedDelayFit& start,
                                          const DelayRefinementOptions& options = {},
                                          bool fit_offset = false);

}  // namespace balance::recovery
