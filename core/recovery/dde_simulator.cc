#include "core/recovery/dde_simulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/common/check.h"
#include "core/recovery/delayed_signal.h"

namespace balance::recovery {

namespace {

struct Node {
  double theta, omega, accel;
};

// Stored solution on t_j = j h, j >= 0, with history for t < 0.
class Trajectory {
 public:
  Trajectory(double h, const HistoryFunction* history) : h_(h), history_(history) {}

  void Push(const Node& n) { nodes_.push_back(n); }
  std::size_t size() const { return nodes_.size(); }
  const Node& node(std::size_t j) const { return nodes_[j]; }

  // theta and theta' at t (t <= last node time). Interval [t_j, t_{j+1}] is
  // interpolated by cubic Hermite; t < 0 uses the history exactly.
  HistoryValue At(double t) const {
    if (t < 0.0 || nodes_.empty()) return (*history_)(std::min(t, 0.0));
    const double s = t / h_;
    std::size_t j = static_cast<std::size_t>(std::floor(s));
    if (j + 1 >= nodes_.size()) {
      if (std::abs(s - static_cast<double>(nodes_.size() - 1)) < 1e-9) {
        const Node& n = nodes_.back();
        return {n.theta, n.omega};
      }
      j = nodes_.size() - 2;
    }
    double f = s - static_cast<double>(j);
    if (f < 1e-12) {
      return {nodes_[j].theta, nodes_[j].omega};
    }
    const Node& n0 = nodes_[j];
    const Node& n1 = nodes_[j + 1];
    const HermiteBasis b = EvaluateHermiteBasis(f);
    return {b.h00 * n0.theta + b.h10 * h_ * n0.omega + b.h01 * n1.theta +
                b.h11 * h_ * n1.omega,
            b.h00 * n0.omega + b.h10 * h_ * n0.accel + b.h01 * n1.omega +
                b.h11 * h_ * n1.accel};
  }

 private:
  double h_;
  const HistoryFunction* history_;
  std::vector<Node> nodes_;
};

}  // namespace

HistoryFunction LinearHistory(double theta0, double rate) {
  return [theta0, rate](double t) { return HistoryValue{theta0 + rate * t, rate}; };
}

InputFunction SmoothPulse(double amplitude, double start_s, double duration_s) {
  return [=](double t) {
    if (t < start_s || t > start_s + duration_s) return 0.0;
    const double s = std::sin(std::numbers::pi * (t - start_s) / duration_s);
    return amplitude * s * s;
  };
}

bool DdeSimulationOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(max_step_s) || max_step_s <= 0.0 || max_step_s > 0.1) {
    return fail("max_step_s must be in (0, 0.1]");
  }
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0 ||
      sample_rate_hz > 1e5) {
    return fail("sample_rate_hz must be in (0, 1e5]");
  }
  if (!std::isfinite(duration_s) || duration_s <= 0.0 || duration_s > 1e4) {
    return fail("duration_s must be in (0, 1e4]");
  }
  if (!std::isfinite(output_start_s) || output_start_s >= duration_s ||
      output_start_s < -1e4) {
    return fail("output_start_s must be finite and < duration_s");
  }
  if ((duration_s - output_start_s) * sample_rate_hz > 1e8) {
    return fail("duration_s * sample_rate_hz gives too many output samples");
  }
  if (!std::isfinite(noise_sd_rad) || noise_sd_rad < 0.0) {
    return fail("noise_sd_rad must be finite and >= 0");
  }
  if (!std::isfinite(nonlinear_gravity_over_inertia) ||
      nonlinear_gravity_over_inertia < 0.0) {
    return fail("nonlinear_gravity_over_inertia must be finite and >= 0");
  }
  return true;
}

SimulatedRecovery SimulateDelayedPd(const DelayedPdParameters& prm,
                                    const HistoryFunction& history,
                                    const InputFunction& input,
                                    const DdeSimulationOptions& options) {
  constexpr const char* kFn = "SimulateDelayedPd";
  RequireValid(options, kFn);
  Require(std::isfinite(prm.a), kFn, Argument("parameters.a"),
          "must be finite");
  Require(std::isfinite(prm.p), kFn, Argument("parameters.p"),
          "must be finite");
  Require(std::isfinite(prm.d), kFn, Argument("parameters.d"),
          "must be finite");
  Require(std::isfinite(prm.tau) && prm.tau >= 0.0 && prm.tau <= 10.0, kFn,
          Argument("parameters.tau"), "must be in [0, 10] s");
  Require(static_cast<bool>(history), kFn, Argument("history"),
          "must be callable");

  const double tau = prm.tau;
  const std::size_t steps_per_delay =
      tau > 0.0 ? static_cast<std::size_t>(std::ceil(tau / options.max_step_s - 1e-9))
                : 0;
  const double h = tau > 0.0 ? tau / static_cast<double>(steps_per_delay)
                             : options.max_step_s;
  const double b = options.nonlinear_gravity_over_inertia;

  // Right-hand side theta'' given current and delayed states.
  auto acceleration = [&](double t, double theta, const HistoryValue& delayed) {
    const double gravity =
        b > 0.0 ? b * std::sin(theta) - (b - prm.a) * theta : prm.a * theta;
    const double u = input ? input(t) : 0.0;
    return gravity - prm.p * delayed.theta - prm.d * delayed.theta_dot + u;
  };

  Trajectory traj(h, &history);
  const HistoryValue start = history(0.0);
  Require(std::isfinite(start.theta) && std::isfinite(start.theta_dot), kFn,
          Argument("history"), "must be finite at t = 0");
  auto delayed_at = [&](double t, double theta, double omega) {
    // tau == 0: the "delayed" state is the current one.
    if (tau == 0.0) return HistoryValue{theta, omega};
    return traj.At(t - tau);
  };
  traj.Push({start.theta, start.theta_dot,
             acceleration(0.0, start.theta, delayed_at(0.0, start.theta,
                                                       start.theta_dot))});

  const std::size_t total_steps =
      static_cast<std::size_t>(std::ceil(options.duration_s / h - 1e-9));
  for (std::size_t j = 0; j < total_steps; ++j) {
    const double t = static_cast<double>(j) * h;
    const Node& n = traj.node(j);
    const double y0 = n.theta;
    const double v0 = n.omega;
    // RK4 stages; with tau > 0 the delayed states at t + c h - tau lie in
    // already computed intervals because h <= tau.
    const double k1y = v0;
    const double k1v = n.accel;
    const double y2 = y0 + 0.5 * h * k1y, v2 = v0 + 0.5 * h * k1v;
    const double k2y = v2;
    const double k2v = acceleration(t + 0.5 * h, y2, delayed_at(t + 0.5 * h, y2, v2));
    const double y3 = y0 + 0.5 * h * k2y, v3 = v0 + 0.5 * h * k2v;
    const double k3y = v3;
    const double k3v = acceleration(t + 0.5 * h, y3, delayed_at(t + 0.5 * h, y3, v3));
    const double y4 = y0 + h * k3y, v4 = v0 + h * k3v;
    const double k4y = v4;
    const double k4v = acceleration(t + h, y4, delayed_at(t + h, y4, v4));
    const double y1 = y0 + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
    const double v1 = v0 + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    const double t1 = t + h;
    traj.Push({y1, v1, acceleration(t1, y1, delayed_at(t1, y1, v1))});
  }

  // Output samples.
  const double period = 1.0 / options.sample_rate_hz;
  const Eigen::Index count = static_cast<Eigen::Index>(
      std::floor((options.duration_s - options.output_start_s) / period + 1e-9)) + 1;
  SimulatedRecovery out;
  out.step_s = h;
  out.time_s.resize(count);
  out.clean_theta_rad.resize(count);
  out.clean_theta_dot.resize(count);
  for (Eigen::Index k = 0; k < count; ++k) {
    const double t = options.output_start_s + static_cast<double>(k) * period;
    out.time_s(k) = t;
    const HistoryValue v = traj.At(t);
    out.clean_theta_rad(k) = v.theta;
    out.clean_theta_dot(k) = v.theta_dot;
  }
  if (!AllFinite(out.clean_theta_rad)) {
    throw NumericalFailure(
        "SimulateDelayedPd: the simulated response is not finite (history or "
        "input returned NaN/Inf, or the response diverged)");
  }
  out.theta_rad = out.clean_theta_rad;
  if (options.noise_sd_rad > 0.0) {
    // Box-Muller on mt19937_64 (both fully specified by the standard, unlike
    // std::normal_distribution), so noise is identical on every platform.
    std::mt19937_64 engine(options.seed);
    auto uniform = [&engine]() {
      return (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
    };
    for (Eigen::Index k = 0; k < count; k += 2) {
      const double r = std::sqrt(-2.0 * std::log(uniform()));
      const double phi = 2.0 * std::numbers::pi * uniform();
      out.theta_rad(k) += options.noise_sd_rad * r * std::cos(phi);
      if (k + 1 < count) out.theta_rad(k + 1) += options.noise_sd_rad * r * std::sin(phi);
    }
  }
  return out;
}

}  // namespace balance::recovery
