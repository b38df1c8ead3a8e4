#include "core/recovery/output_error_fit.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/recovery/ceres_solver_options.h"
#include "core/recovery/delayed_signal.h"

namespace balance::recovery {

namespace {

// Four solutions of eq. (3) integrated together (columns): 0 the measured
// history with zero initial state, 1 x(t1) = 1, 2 x'(t1) = 1, 3 the history
// x = -1 (the offset delta enters the initial function as -delta).
//
// Column 3 is also the force-release model's held-reference response
// (output_error_fit.h): with zero state, the input p x_r 1[t < t1 + tau]
// gives x'' = a x + p x_r on [t1, t1 + tau) and eq. (3) after, exactly what
// a history of -x_r gives (-p x(t - tau) = p x_r there, x'(t - tau) = 0).
using State = Eigen::Array4d;

State Hermite(const HermiteBasis& b, const State& y0, const State& m0,
              const State& y1, const State& m1, double step) {
  return b.h00 * y0 + (b.h10 * step) * m0 + b.h01 * y1 + (b.h11 * step) * m1;
}

// The smoothed measured signal (SG value and slope, cubic Hermite) at
// `since_start` seconds after the model start t(fit_begin) - offset.
struct HistoryPoint {
  double value = 0.0, slope = 0.0;
};
HistoryPoint SmoothedHistoryAt(const PreparedRecovery& s, double since_start) {
  const double h = s.sample_period_s;
  const double q = static_cast<double>(s.fit_begin) + (since_start - s.fit_start_offset_s) / h;
  Eigen::Index i = static_cast<Eigen::Index>(std::floor(q));
  i = std::clamp<Eigen::Index>(i, 0, s.theta.size() - 2);
  const HermiteBasis b = EvaluateHermiteBasis(q - static_cast<double>(i));
  HistoryPoint out;
  out.value = b.h00 * s.theta(i) + b.h10 * h * s.theta_dot(i) + b.h01 * s.theta(i + 1) +
              b.h11 * h * s.theta_dot(i + 1);
  out.slope = (b.dh00 * s.theta(i) + b.dh01 * s.theta(i + 1)) / h + b.dh10 * s.theta_dot(i) +
              b.dh11 * s.theta_dot(i + 1);
  return out;
}

struct WindowSolution {
  Eigen::MatrixXd columns;  // N x 4, the four solutions at the window samples
  bool finite = true;
};

// Method of steps, RK4 on a step dividing tau (dde_simulator.h). Delayed
// values at the stages t_n + f step, f in {0, 1/2, 1}, lie in the interval
// [t_{n-m}, t_{n-m+1}], m = tau / step: the measured history for n < m,
// otherwise the stored nodes (x, x') and (x', x'') by cubic Hermite. x''
// may jump at the breaking points t1 + k tau, which are nodes, so left and
// right limits are kept. The model starts at t(fit_begin) - offset (a given
// t1 between samples).
WindowSolution IntegrateWindow(const PreparedRecovery& s, double a, double p,
                               double d, double tau, double max_step) {
  const double h = s.sample_period_s;
  const Eigen::Index count = s.fit_end - s.fit_begin + 1;
  const double offset = s.fit_start_offset_s;
  const double duration = static_cast<double>(count - 1) * h + offset;
  const long per_delay = std::max<long>(1, static_cast<long>(std::ceil(tau / max_step - 1e-9)));
  const double step = tau / static_cast<double>(per_delay);
  const long steps = static_cast<long>(std::ceil(duration / step - 1e-9));

  // Measured history theta_h(s), theta_h'(s) at s = t1 + (j + f) step, j < 0.
  auto history = [&](long j, double f, State* x, State* v) {
    const double since_start = (static_cast<double>(j) + f) * step;
    const HistoryPoint hp = SmoothedHistoryAt(s, since_start);
    *x = State(hp.value, 0.0, 0.0, -1.0);
    *v = State(hp.slope, 0.0, 0.0, 0.0);
  };

  std::vector<State> xs(steps + 1), vs(steps + 1), acc_left(steps + 1),
      acc_right(steps + 1);
  xs[0] = State(0.0, 1.0, 0.0, 0.0);
  vs[0] = State(0.0, 0.0, 1.0, 0.0);
  const HermiteBasis mid = EvaluateHermiteBasis(0.5);
  for (long n = 0; n < steps; ++n) {
    const long j = n - per_delay;
    State xd[3], vd[3];
    if (j < 0) {
      history(j, 0.0, &xd[0], &vd[0]);
      history(j, 0.5, &xd[1], &vd[1]);
      history(j, 1.0, &xd[2], &vd[2]);
    } else {
      xd[0] = xs[j];
      vd[0] = vs[j];
      xd[1] = Hermite(mid, xs[j], vs[j], xs[j + 1], vs[j + 1], step);
      vd[1] = Hermite(mid, vs[j], acc_right[j], vs[j + 1], acc_left[j + 1], step);
      xd[2] = xs[j + 1];
      vd[2] = vs[j + 1];
    }
    auto rhs = [&](const State& x, int stage) {
      return a * x - p * xd[stage] - d * vd[stage];  // eq. (3)
    };
    const State& x = xs[n];
    const State& v = vs[n];
    const State k1x = v, k1v = rhs(x, 0);
    const State k2x = v + 0.5 * step * k1v, k2v = rhs(x + 0.5 * step * k1x, 1);
    const State k3x = v + 0.5 * step * k2v, k3v = rhs(x + 0.5 * step * k2x, 1);
    const State k4x = v + step * k3v, k4v = rhs(x + step * k3x, 2);
    acc_right[n] = k1v;
    xs[n + 1] = x + (step / 6.0) * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    vs[n + 1] = v + (step / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    acc_left[n + 1] = rhs(xs[n + 1], 2);
  }

  WindowSolution out;
  out.columns.resize(count, 4);
  for (Eigen::Index k = 0; k < count; ++k) {
    const double position = (static_cast<double>(k) * h + offset) / step;
    long n = std::clamp<long>(static_cast<long>(std::floor(position)), 0, steps - 1);
    const HermiteBasis b = EvaluateHermiteBasis(position - static_cast<double>(n));
    out.columns.row(k) =
        Hermite(b, xs[n], vs[n], xs[n + 1], vs[n + 1], step).matrix().transpose();
  }
  out.finite = AllFinite(out.columns);
  return out;
}

struct Projection {
  Eigen::VectorXd simulated;  // theta_sim at the window samples
  double x0 = 0.0, v0 = 0.0, delta = 0.0, held = 0.0;
  bool finite = true;
};

// theta_sim = X0 + x0 X1 + v0 X2 + delta (X3 + 1) [+ x_r X3]; (x0, v0,
// delta[, x_r]) by least squares against the measured theta (variable
// projection).
Projection Project(const PreparedRecovery& s, double a, double p, double d,
                   double tau, const OutputErrorFitOptions& options) {
  const bool fit_offset = options.fit_posture_offset;
  const bool fit_initial_state = options.fit_initial_state;
  Projection out;
  const WindowSolution w = IntegrateWindow(s, a, p, d, tau, options.max_step_s);
  if (!w.finite) {
    out.finite = false;
    return out;
  }
  const Eigen::Index count = w.columns.rows();
  const auto measured = s.theta_raw.segment(s.fit_begin, count);
  Eigen::VectorXd fixed = w.columns.col(0);
  // Force release with the reference tied to the released posture
  // (x_r = x(t1)): x0 multiplies X1 + X3 (column 3 is the held-reference response).
  const bool release = options.model_force_release;
  const bool tied = release && !options.fit_held_reference;
  const Eigen::VectorXd initial =
      tied ? Eigen::VectorXd(w.columns.col(1) + w.columns.col(3)) : Eigen::VectorXd(w.columns.col(1));
  std::vector<Eigen::VectorXd> columns;
  if (fit_initial_state) {
    columns.push_back(initial);
    columns.push_back(w.columns.col(2));
    if (fit_offset) columns.push_back(w.columns.col(3).array() + 1.0);
  } else {
    // Continuity with the measured history at the model start t1 (between
    // samples when fit_start_offset_s > 0): x(t1) = theta_h(t1) - delta,
    // x'(t1) = theta_h'(t1).
    const HistoryPoint start = SmoothedHistoryAt(s, 0.0);
    out.x0 = start.value;
    out.v0 = start.slope;
    fixed += out.x0 * initial + out.v0 * w.columns.col(2);
    if (fit_offset) {
      columns.push_back(w.columns.col(3).array() + 1.0 - initial.array());
    }
  }
  if (release && !tied) columns.push_back(w.columns.col(3));
  out.simulated = fixed;
  if (!columns.empty()) {
    Eigen::MatrixXd basis(count, static_cast<Eigen::Index>(columns.size()));
    for (std::size_t i = 0; i < columns.size(); ++i) basis.col(i) = columns[i];
    const Eigen::VectorXd c = basis.colPivHouseholderQr().solve(measured - fixed);
    out.simulated += basis * c;
    if (!AllFinite(c)) out.finite = false;
    if (fit_initial_state) {
      out.x0 = c(0);
      out.v0 = c(1);
      out.delta = fit_offset ? c(2) : 0.0;
    } else if (fit_offset) {
      out.delta = c(0);
      out.x0 -= out.delta;
    }
    if (release && !tied) out.held = c(c.size() - 1);
  }
  if (tied) out.held = out.x0;
  out.finite = out.finite && AllFinite(out.simulated);
  return out;
}

class OutputErrorResidual {
 public:
  OutputErrorResidual(const PreparedRecovery* s, double a,
                      const OutputErrorFitOptions& options, double tau_lo,
                      double tau_hi)
      : s_(s), a_(a), options_(options), tau_lo_(tau_lo), tau_hi_(tau_hi) {}

  bool operator()(const double* x, double* residuals) const {
    const double tau = x[2];
    // Central differences may step just past the bounds; allow a margin.
    if (!(tau > 0.5 * tau_lo_) || !(tau <= tau_hi_ * (1.0 + 1e-3))) return false;
    const Projection pr = Project(*s_, a_, x[0], x[1], tau, options_);
    if (!pr.finite) return false;
    const Eigen::Index count = pr.simulated.size();
    Eigen::Map<Eigen::VectorXd>(residuals, count) =
        pr.simulated - s_->theta_raw.segment(s_->fit_begin, count);
    return true;
  }

 private:
  const PreparedRecovery* s_;
  double a_;
  OutputErrorFitOptions options_;
  double tau_lo_, tau_hi_;
};

void CheckPreparedForOutputError(const PreparedRecovery& s, const char* fn) {
  const Eigen::Index n = s.theta.size();
  Require(std::isfinite(s.sample_period_s) && s.sample_period_s > 0.0, fn,
          Argument("prepared.sample_period_s"), "must be finite and > 0");
  Require(s.theta_dot.size() == n && s.theta_raw.size() == n && n >= 4, fn,
          Argument("prepared"),
          "theta, theta_dot and theta_raw must have equal sizes >= 4");
  Require(s.fit_begin >= 1 && s.fit_end < n && s.fit_end > s.fit_begin + 4, fn,
          Argument("prepared"),
          "fit_begin/fit_end must select at least 6 samples after some "
          "history");
  Require(
      AllFinite(s.theta) && AllFinite(s.theta_dot) && AllFinite(s.theta_raw),
      fn, Argument("prepared"), "signals must be finite");
}

}  // namespace

bool OutputErrorFitOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(max_step_s) || max_step_s <= 0.0 || max_step_s > 0.05) {
    return fail("max_step_s must be in (0, 0.05]");
  }
  if (!std::isfinite(tau_min_s) || !std::isfinite(tau_max_s) ||
      tau_min_s < 1e-3 || tau_max_s <= tau_min_s) {
    return fail(
        "tau_min_s and tau_max_s must satisfy 1e-3 <= tau_min_s < tau_max_s");
  }
  if (max_iterations < 1 || max_iterations > 10000) {
    return fail("max_iterations must be in [1, 10000]");
  }
  if (!std::isfinite(relative_difference_step) || relative_difference_step <= 0.0 ||
      relative_difference_step > 1e-2) {
    return fail("relative_difference_step must be in (0, 1e-2]");
  }
  return true;
}

Eigen::VectorXd SimulateOutputErrorWindow(const PreparedRecovery& prepared,
                                          double a, double p, double d,
                                          double tau_s,
                                          const OutputErrorFitOptions& options,
                                          OutputErrorFitSummary* summary) {
  constexpr const char* kFn = "SimulateOutputErrorWindow";
  CheckPreparedForOutputError(prepared, kFn);
  Require(std::isfinite(a), kFn, Argument("a"), "must be finite");
  Require(std::isfinite(p), kFn, Argument("p"), "must be finite");
  Require(std::isfinite(d), kFn, Argument("d"), "must be finite");
  RequireValid(options, kFn);
  Require(std::isfinite(tau_s) && tau_s > 0.0 &&
              tau_s <= MaxDelayWithData(prepared) - prepared.sample_period_s,
          kFn, Argument("tau_s"),
          "must be > 0 and leave one sample of history before t1 - tau");
  const Projection pr = Project(prepared, a, p, d, tau_s, options);
  if (!pr.finite) {
    throw NumericalFailure("SimulateOutputErrorWindow: simulation is not finite");
  }
  if (summary != nullptr) {
    summary->p = p;
    summary->d = d;
    summary->tau_s = tau_s;
    summary->initial_theta_rad = pr.x0 + pr.delta;
    summary->initial_rate_rad_s = pr.v0;
    summary->posture_offset_rad = pr.delta;
    summary->held_reference_rad = options.model_force_release ? pr.held + pr.delta : 0.0;
    const Eigen::Index count = pr.simulated.size();
    const auto measured = prepared.theta_raw.segment(prepared.fit_begin, count);
    const double ss = (pr.simulated - measured).squaredNorm();
    summary->rms_rad = std::sqrt(ss / static_cast<double>(count));
    const double total = measured.squaredNorm();
    summary->r_squared = total > 0.0 ? 1.0 - ss / total : 0.0;
  }
  return pr.simulated;
}

OutputErrorFitSummary FitOutputError(const PreparedRecovery& prepared, double a,
                                     double start_p, double start_d,
                                     double start_tau_s,
                                     const OutputErrorFitOptions& options) {
  constexpr const char* kFn = "FitOutputError";
  RequireValid(options, kFn);
  CheckPreparedForOutputError(prepared, kFn);
  Require(std::isfinite(a), kFn, Argument("a"), "must be finite");
  Require(std::isfinite(start_p), kFn, Argument("start_p"), "must be finite");
  Require(std::isfinite(start_d), kFn, Argument("start_d"), "must be finite");
  Require(std::isfinite(start_tau_s), kFn, Argument("start_tau_s"),
          "must be finite");
  const double h = prepared.sample_period_s;
  // One sample of margin (and the central-difference step) before t1 - tau.
  const double tau_hi =
      std::min(options.tau_max_s, MaxDelayWithData(prepared) - 2.0 * h);
  Require(
      tau_hi > options.tau_min_s, kFn, Argument("options.tau_max_s"),
      "the recording has too little history before t1 for the delay bounds");

  double x[3] = {start_p, start_d, std::clamp(start_tau_s, options.tau_min_s, tau_hi)};
  const Eigen::Index count = prepared.fit_end - prepared.fit_begin + 1;
  ceres::NumericDiffOptions diff_options;
  diff_options.relative_step_size = options.relative_difference_step;
  auto* cost = new ceres::NumericDiffCostFunction<OutputErrorResidual, ceres::CENTRAL,
                                                  ceres::DYNAMIC, 3>(
      new OutputErrorResidual(&prepared, a, options, options.tau_min_s, tau_hi),
      ceres::TAKE_OWNERSHIP, static_cast<int>(count), diff_options);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, x);
  problem.SetParameterLowerBound(x, 2, options.tau_min_s);
  problem.SetParameterUpperBound(x, 2, tau_hi);

  const ceres::Solver::Options solver_options =
      internal::SmallProblemSolverOptions(options.max_iterations);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  Require(std::isfinite(summary.initial_cost), kFn, Argument("start_p"),
          "(with start_d, start_tau_s) gives a simulation that is not "
          "finite");

  OutputErrorFitSummary out;
  SimulateOutputErrorWindow(prepared, a, x[0], x[1], x[2], options, &out);
  internal::CopySolverOutcome(summary, &out);
  return out;
}

double DelayCramerRaoSd(const PreparedRecovery& prepared, double a, double p, double d,
                        double tau_s, double noise_sd_rad,
                        const OutputErrorFitOptions& options) {
  Require(std::isfinite(noise_sd_rad) && noise_sd_rad > 0, "DelayCramerRaoSd",
          Argument("noise_sd_rad"), "must be finite and > 0");
  const double x[3] = {p, d, tau_s};
  const double step[3] = {1e-3, 1e-3, 1e-5};
  Eigen::MatrixXd jacobian;
  for (int i = 0; i < 3; ++i) {
    double plus[3] = {x[0], x[1], x[2]}, minus[3] = {x[0], x[1], x[2]};
    plus[i] += step[i];
    minus[i] -= step[i];
    const Eigen::VectorXd up =
        SimulateOutputErrorWindow(prepared, a, plus[0], plus[1], plus[2], options);
    const Eigen::VectorXd down =
        SimulateOutputErrorWindow(prepared, a, minus[0], minus[1], minus[2], options);
    if (i == 0) jacobian.resize(up.size(), 3);
    jacobian.col(i) = (up - down) / (2.0 * step[i]);
  }
  const Eigen::Matrix3d covariance =
      noise_sd_rad * noise_sd_rad * (jacobian.transpose() * jacobian).inverse();
  return std::sqrt(covariance(2, 2));
}

}  // namespace balance::recovery
