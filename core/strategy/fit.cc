#include "core/strategy/fit.h"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <limits>
#include <numbers>
#include <vector>

#include <ceres/ceres.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/check.h"
#include "core/control/lqr.h"
#include "core/strategy/objectives.h"

namespace balance::strategy {

bool FitOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(initial_mu) || initial_mu < 0.0 || initial_mu >= 1.0) {
    return fail("initial_mu must satisfy 0 <= initial_mu < 1");
  }
  if (!std::isfinite(initial_sigma) || initial_sigma <= 0.0) {
    return fail("initial_sigma must be finite and > 0");
  }
  if (max_iterations < 1 || max_iterations > 100000) {
    return fail("max_iterations must be in [1, 100000]");
  }
  for (double tol : {function_tolerance, parameter_tolerance, gradient_tolerance}) {
    if (!std::isfinite(tol) || tol <= 0.0 || tol >= 1.0) {
      return fail("function/parameter/gradient tolerances must be in (0, 1)");
    }
  }
  if (!gains.IsValid(error)) {
    if (error != nullptr) *error = "gains." + *error;
    return false;
  }
  return true;
}

std::string FitSummary::BriefReport() const {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer),
                "mu=%.6f sigma=%.6f residual_rms=%.4g deg iterations=%d %s", mu,
                sigma, residual_rms * 180.0 / std::numbers::pi, iterations,
                converged ? "CONVERGENCE" : termination.c_str());
  return buffer;
}

namespace {

// Angles at `time` for closed-loop matrix A_cl from x0 = [theta0, 0].
void PropagateAngles(const Eigen::Matrix4d& A_cl, const Eigen::VectorXd& time,
                     const Eigen::Vector2d& theta0, double* out /* 2 x N, col-major pairs */) {
  Eigen::Vector4d x;
  x << theta0, 0.0, 0.0;
  double t_prev = 0.0, dt_prev = -1.0;
  Eigen::Matrix4d step;
  for (Eigen::Index k = 0; k < time.size(); ++k) {
    const double dt = time(k) - t_prev;
    if (dt > 0.0) {
      if (std::abs(dt - dt_prev) > 1e-12 * dt) {  // uniform sampling: one expm
        step = (A_cl * dt).exp();
        dt_prev = dt;
      }
      x = step * x;
    }
    out[2 * k] = x(0);
    out[2 * k + 1] = x(1);
    t_prev = time(k);
  }
}

Eigen::Matrix4d ClosedLoop(const StrategySpace& space, double mu, double sigma,
                           const GainOptions& options) {
  const Eigen::MatrixXd Q = StateWeight(mu, sigma, options.objective);  // eq. (16)
  const control::LqrSolution lqr = control::SolveContinuousLqr(space.A_r, space.B_r, Q, options.R);
  return space.A_r - space.B_r * lqr.K;
}

class RecoveryResidual {
 public:
  RecoveryResidual(const StrategySpace& space, const Eigen::VectorXd& time,
                   const Eigen::MatrixXd& angles, const Eigen::Vector2d& theta0,
                   const GainOptions& options)
      : space_(space), time_(time), angles_(angles), theta0_(theta0), options_(options) {}

  bool operator()(const double* params, double* residuals) const {
    const double mu = 1.0 - std::exp(params[0]);
    const double sigma = std::exp(params[1]);
    if (!(mu >= 0.0 && mu < 1.0) || !std::isfinite(sigma)) return false;
    try {
      PropagateAngles(ClosedLoop(space_, mu, sigma, options_), time_, theta0_, residuals);
    } catch (const std::exception&) {
      return false;
    }
    for (Eigen::Index k = 0; k < time_.size(); ++k) {
      residuals[2 * k] -= angles_(k, 0);
      residuals[2 * k + 1] -= angles_(k, 1);
    }
    return true;
  }

 private:
  const StrategySpace& space_;
  const Eigen::VectorXd& time_;
  const Eigen::MatrixXd& angles_;
  const Eigen::Vector2d theta0_;
  const GainOptions& options_;
};

void CheckSeries(const Eigen::Ref<const Eigen::VectorXd>& time,
                 const Eigen::Ref<const Eigen::MatrixXd>& angles,
                 const Eigen::Vector2d& theta0, const char* fn) {
  Require(time.size() >= 3, fn, Argument("time"),
          "must have at least 3 samples");
  Require(angles.rows() == time.size(), fn, Argument("angles"),
          "must have one row per time sample");
  Require(angles.cols() == 2, fn, Argument("angles"),
          "must have 2 columns (ankle, hip)");
  Require(AllFinite(time), fn, Argument("time"), "must be finite");
  Require(AllFinite(angles), fn, Argument("angles"), "must be finite");
  Require(AllFinite(theta0), fn, Argument("theta0"), "must be finite");
  Require(theta0.norm() > 0.0, fn, Argument("theta0"),
          "must not be zero (no recovery to fit)");
  Require(time(0) >= 0.0, fn, Argument("time"),
          "must start at or after release (>= 0)");
  for (Eigen::Index k = 1; k < time.size(); ++k) {
    Require(time(k) > time(k - 1), fn, Argument("time"),
            "must be strictly increasing");
  }
}

}  // namespace

Eigen::MatrixXd SimulateAngles(const StrategySpace& space, double mu, double sigma,
                               const Eigen::Ref<const Eigen::VectorXd>& time,
                               const Eigen::Vector2d& theta0,
                               const GainOptions& options) {
  const char* fn = "SimulateAngles";
  RequireValid(options, fn);
  Require(time.size() >= 1 && AllFinite(time), fn, Argument("time"),
          "must be non-empty and finite");
  Require(time(0) >= 0.0, fn, Argument("time"),
          "must start at or after release (>= 0)");
  for (Eigen::Index k = 1; k < time.size(); ++k) {
    Require(time(k) > time(k - 1), fn, Argument("time"),
            "must be strictly increasing");
  }
  Require(AllFinite(theta0), fn, Argument("theta0"), "must be finite");
  Require(std::isfinite(mu) && mu >= 0.0 && mu < 1.0, fn, Argument("mu"),
          "must satisfy 0 <= mu < 1");
  Require(std::isfinite(sigma) && sigma > 0.0, fn, Argument("sigma"),
          "must be finite and > 0");
  Eigen::Matrix<double, 2, Eigen::Dynamic> out(2, time.size());
  PropagateAngles(ClosedLoop(space, mu, sigma, options), time, theta0, out.data());
  return out.transpose();
}

FitSummary FitObjectiveParameters(const StrategySpace& space,
                                  const Eigen::Ref<const Eigen::VectorXd>& time,
                                  const Eigen::Ref<const Eigen::MatrixXd>& angles,
                                  const Eigen::Vector2d& theta0,
                                  const FitOptions& options) {
  const char* fn = "FitObjectiveParameters";
  RequireValid(options, fn);
  CheckSeries(time, angles, theta0, fn);
  const Eigen::VectorXd t = time;
  const Eigen::MatrixXd y = angles;
  const auto residual_count = static_cast<int>(2 * t.size());

  RecoveryResidual* functor = new RecoveryResidual(space, t, y, theta0, options.gains);
  auto* cost = new ceres::NumericDiffCostFunction<RecoveryResidual, ceres::CENTRAL,
                                                  ceres::DYNAMIC, 2>(
      functor, ceres::TAKE_OWNERSHIP, residual_count);

  // Start: the initial point, or the best of it and a coarse grid.
  double params[2] = {std::log(1.0 - options.initial_mu), std::log(options.initial_sigma)};
  std::vector<double> r(residual_count);
  auto cost_at = [&](const double* p) {
    return (*functor)(p, r.data()) ? Eigen::Map<Eigen::VectorXd>(r.data(), residual_count).squaredNorm()
                                   : std::numeric_limits<double>::infinity();
  };
  if (options.multi_start) {
    double best = cost_at(params);
    for (double mu : {0.9, 0.97, 0.99, 0.997, 0.999}) {
      for (double sigma : {0.1, 0.3, 1.0, 3.0, 10.0}) {
        const double p[2] = {std::log(1.0 - mu), std::log(sigma)};
        const double c = cost_at(p);
        if (c < best) {
          best = c;
          params[0] = p[0];
          params[1] = p[1];
        }
      }
    }
  }

  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, params);
  problem.SetParameterUpperBound(params, 0, std::log(1.0 - 1e-6));  // mu >= 1e-6
  problem.SetParameterLowerBound(params, 0, std::log(1e-9));         // mu <= 1 - 1e-9
  problem.SetParameterLowerBound(params, 1, std::log(1e-6));
  problem.SetParameterUpperBound(params, 1, std::log(1e6));
  params[0] = std::clamp(params[0], std::log(1e-9), std::log(1.0 - 1e-6));

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);

  FitSummary summary;
  summary.mu = 1.0 - std::exp(params[0]);
  summary.sigma = std::exp(params[1]);
  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;
  summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary.termination = ceres_summary.message;
  if (!(*functor)(params, r.data())) {
    throw NumericalFailure("FitObjectiveParameters: model failed at the fitted parameters");
  }
  const Eigen::Map<Eigen::VectorXd> res(r.data(), residual_count);
  summary.residual_rms = std::sqrt(res.squaredNorm() / residual_count);
  summary.residual_max = res.cwiseAbs().maxCoeff();
  return summary;
}

}  // namespace balance::strategy
