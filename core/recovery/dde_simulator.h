// Simulation of push recoveries for tests and benchmarks: the delayed-PD
// pendulum, linear eq. (3)
//   theta'' = a theta - p theta(t - tau) - d theta'(t - tau) + u(t)
// or nonlinear eq. (1) divided by J_A
//   theta'' = b sin(theta) - (b - a) theta - p theta(t - tau)
//             - d theta'(t - tau) + u(t),      b = m g h / J_A,
// with an initial history on [-tau, 0] and an optional external input u(t)
// (a push). Method of steps with classical RK4 on a step h that divides tau;
// delayed values at the RK4 half steps come from the cubic Hermite
// interpolant of the stored (theta, theta', theta'') nodes, which keeps the
// scheme fourth order because the breaking points k tau of the solution fall
// on nodes. Output at any rate by Hermite dense output, plus optional
// Gaussian measurement noise from a seeded generator (deterministic).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <Eigen/Core>

namespace balance::recovery {

/// theta(t) and theta'(t) on the history interval t <= 0.
struct HistoryValue {
  double theta = 0.0;
  double theta_dot = 0.0;
};
using HistoryFunction = std::function<HistoryValue(double t)>;
/// External input u(t) [rad/s^2] for t >= 0 (a push or a released force).
using InputFunction = std::function<double(double t)>;

/// History theta(t) = theta0 + rate * t (t <= 0).
HistoryFunction LinearHistory(double theta0, double rate);
/// u(t) = amplitude sin^2(pi t / duration) on [start, start + duration], else
/// 0: a smooth push whose u and u' vanish at both ends.
InputFunction SmoothPulse(double amplitude, double start_s, double duration_s);

struct DelayedPdParameters {
  double a = 0.0;    ///< [s^-2]
  double p = 0.0;    ///< [s^-2]
  double d = 0.0;    ///< [s^-1]
  double tau = 0.0;  ///< [s], >= 0 (0 gives the ODE)
};

struct DdeSimulationOptions {
  /// Largest integration step [s]; the step used is tau / ceil(tau / step)
  /// so that it divides tau. Default 1e-3 s (RK4 error ~1e-12 rad here).
  double max_step_s = 1e-3;
  /// Output sampling rate [Hz]. Default 120 Hz (Zelei et al. 2021 motion capture).
  double sample_rate_hz = 120.0;
  /// First output time [s]; may be negative to include the history.
  double output_start_s = 0.0;
  /// Simulated time after 0 [s]. Default 12 s.
  double duration_s = 12.0;
  /// SD of additive white Gaussian noise on the output theta [rad].
  double noise_sd_rad = 0.0;
  /// Seed of the noise generator (std::mt19937_64 + Box-Muller, identical
  /// on every platform). Default 1.
  std::uint64_t seed = 1;
  /// b = m g h / J_A [s^-2] of the nonlinear eq. (1). 0 (default) simulates
  /// the linear eq. (3); b > 0 uses b sin(theta) - (b - a) theta.
  double nonlinear_gravity_over_inertia = 0.0;

  bool IsValid(std::string* error) const;
};

struct SimulatedRecovery {
  Eigen::VectorXd time_s;
  Eigen::VectorXd theta_rad;        ///< with measurement noise
  Eigen::VectorXd clean_theta_rad;  ///< without noise
  Eigen::VectorXd clean_theta_dot;  ///< [rad/s]
  double step_s = 0.0;              ///< integration step used
};

/// Integrates the model. Throws InvalidInput for non-finite parameters,
/// tau < 0, invalid options or an empty history function; NumericalFailure
/// when the response overflows (an unstable plant over a long run).
SimulatedRecovery SimulateDelayedPd(const DelayedPdParameters& parameters,
                                    const HistoryFunction& history,
                                    const InputFunction& input = nullptr,
                                    const DdeSimulationOptions& options = {});

}  // namespace balance::recovery
