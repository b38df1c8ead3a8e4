#include "core/recovery/ceres_delay_refinement.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <ceres/ceres.h>

#include "core/common/check.h"
#include "core/recovery/ceres_solver_options.h"
#include "core/recovery/delayed_signal.h"

namespace balance::recovery {

namespace {

// One sample's residual of eq. (11), scaled by sqrt(w_k / h) so that the sum
// of squares is R / h (trapezoid weights w_k = h, h/2 at the ends).
class DelayedPdResidual final : public ceres::SizedCostFunction<1, 3, 1> {
 public:
  DelayedPdResidual(const PreparedRecovery* s, double a, Eigen::Index k,
                    double weight)
      : s_(s), a_(a), k_(k), sqrt_weight_(std::sqrt(weight)) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double p = parameters[0][0];
    const double d = parameters[0][1];
    const double tau = parameters[0][2];
    const double c = parameters[1][0];
    const double h = s_->sample_period_s;
    if (!std::isfinite(tau) || tau < 0.0) return false;
    // Position of t_k - tau on the sample grid.
    const double position = static_cast<double>(k_) - tau / h;
    Eigen::Index j = static_cast<Eigen::Index>(std::floor(position));
    if (j < 0) return false;
    const Eigen::Index last = s_->theta.size() - 1;
    if (j >= last) j = last - 1;
    const double f = position - static_cast<double>(j);
    const HermiteBasis b = EvaluateHermiteBasis(f);
    const Eigen::VectorXd& y = s_->theta;
    const Eigen::VectorXd& v = s_->theta_dot;
    const Eigen::VectorXd& acc = s_->theta_ddot;
    // theta(t - tau) and its t-derivative from (theta, theta').
    const double delayed = b.h00 * y(j) + b.h10 * h * v(j) + b.h01 * y(j + 1) +
                           b.h11 * h * v(j + 1);
    const double delayed_slope =
        (b.dh00 * y(j) + b.dh01 * y(j + 1)) / h + b.dh10 * v(j) + b.dh11 * v(j + 1);
    // theta'(t - tau) and its t-derivative from (theta', theta'').
    const double delayed_rate = b.h00 * v(j) + b.h10 * h * acc(j) +
                                b.h01 * v(j + 1) + b.h11 * h * acc(j + 1);
    const double delayed_rate_slope = (b.dh00 * v(j) + b.dh01 * v(j + 1)) / h +
                                      b.dh10 * acc(j) + b.dh11 * acc(j + 1);
    residuals[0] = sqrt_weight_ * (acc(k_) - a_ * y(k_) + p * delayed +
                                   d * delayed_rate + c);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      jacobians[0][0] = sqrt_weight_ * delayed;
      jacobians[0][1] = sqrt_weight_ * delayed_rate;
      // d/dtau of g(t - tau) = -g'(t - tau).
      jacobians[0][2] =
          -sqrt_weight_ * (p * delayed_slope + d * delayed_rate_slope);
    }
    if (jacobians != nullptr && jacobians[1] != nullptr) {
      jacobians[1][0] = sqrt_weight_;
    }
    return true;
  }

 private:
  const PreparedRecovery* s_;
  double a_;
  Eigen::Index k_;
  double sqrt_weight_;
};

ceres::LossFunction* MakeLoss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kNone:
      return nullptr;
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case RobustLoss::kSoftLOne:
      return new ceres::SoftLOneLoss(scale);
  }
  return nullptr;
}

}  // namespace

const char* ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
    case RobustLoss::kSoftLOne:
      return "soft_l_one";
  }
  return "unknown";
}

bool DelayRefinementOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(loss_scale) || loss_scale <= 0.0) {
    return fail("loss_scale must be finite and > 0");
  }
  if (max_iterations < 1 || max_iterations > 10000) {
    return fail("max_iterations must be in [1, 10000]");
  }
  if (!std::isfinite(tau_min_s) || !std::isfinite(tau_max_s) ||
      tau_min_s < 0.0 || tau_max_s <= tau_min_s) {
    return fail(
        "tau_min_s and tau_max_s must satisfy 0 <= tau_min_s < tau_max_s");
  }
  return true;
}

DelayRefinementSummary RefineDelayedPdFit(const PreparedRecovery& prepared,
                                          double a, const FixedDelayFit& start,
                                          const DelayRefinementOptions& options,
                                          bool fit_offset) {
  constexpr const char* kFn = "RefineDelayedPdFit";
  RequireValid(options, kFn);
  Require(std::isfinite(a), kFn, Argument("a"), "must be finite");
  Require(std::isfinite(start.p), kFn, Argument("start.p"), "must be finite");
  Require(std::isfinite(start.d), kFn, Argument("start.d"), "must be finite");
  Require(std::isfinite(start.tau_s), kFn, Argument("start.tau_s"),
          "must be finite");
  const Eigen::Index n = prepared.theta.size();
  Require(prepared.theta_dot.size() == n && prepared.theta_ddot.size() == n,
          kFn, Argument("prepared"), "signals must have equal sizes");
  Require(prepared.fit_begin >= 0 && prepared.fit_end < n &&
              prepared.fit_end > prepared.fit_begin + 2,
          kFn, Argument("prepared"),
          "fit_begin/fit_end must select at least 4 samples");
  const double h = prepared.sample_period_s;
  // Leave one sample of margin so that t_k - tau_max stays inside the data.
  const double tau_upper = std::min(
      options.tau_max_s, static_cast<double>(prepared.fit_begin - 1) * h);
  Require(tau_upper > options.tau_min_s, kFn, Argument("options.tau_max_s"),
          "the recording has too little data before t1 for the delay bounds");

  double x[3] = {start.p, start.d,
                 std::clamp(start.tau_s, options.tau_min_s, tau_upper)};
  double c[1] = {fit_offset ? start.residual_constant : 0.0};
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (Eigen::Index k = prepared.fit_begin; k <= prepared.fit_end; ++k) {
    const bool end = (k == prepared.fit_begin || k == prepared.fit_end);
    problem.AddResidualBlock(
        new DelayedPdResidual(&prepared, a, k, end ? 0.5 : 1.0),
        MakeLoss(options.loss, options.loss_scale), x, c);
  }
  if (!fit_offset) problem.SetParameterBlockConstant(c);
  problem.SetParameterLowerBound(x, 2, options.tau_min_s);
  problem.SetParameterUpperBound(x, 2, tau_upper);

  const ceres::Solver::Options solver_options =
      internal::SmallProblemSolverOptions(options.max_iterations);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);

  DelayRefinementSummary out;
  out.p = x[0];
  out.d = x[1];
  out.tau_s = x[2];
  out.residual_constant = c[0];
  internal::CopySolverOutcome(summary, &out);
  return out;
}

}  // namespace balance::recovery
