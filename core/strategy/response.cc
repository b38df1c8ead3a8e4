#include "core/strategy/response.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/control/lyapunov.h"

namespace balance::strategy {

const char* ToString(SettlingSignal signal) {
  switch (signal) {
    case SettlingSignal::kCenterOfMass:
      return "center_of_mass";
    case SettlingSignal::kJointAngles:
      return "joint_angles";
  }
  return "unknown";
}

bool ResponseOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(duration) || duration < 0.0) {
    return fail("duration must be finite and >= 0 (0 = automatic)");
  }
  if (!std::isfinite(time_step) || time_step <= 0.0) {
    return fail("time_step must be finite and > 0");
  }
  if (duration > 0.0 && duration / time_step > 1e7) {
    return fail("duration / time_step must not exceed 1e7 samples");
  }
  if (!std::isfinite(settling_fraction) || settling_fraction <= 0.0 ||
      settling_fraction >= 1.0) {
    return fail("settling_fraction must be in (0, 1)");
  }
  if (settling_signal != SettlingSignal::kCenterOfMass &&
      settling_signal != SettlingSignal::kJointAngles) {
    return fail("settling_signal must be a known SettlingSignal");
  }
  return true;
}

namespace {

void CheckOptions(const ResponseOptions& options, const char* fn) {
  RequireValid(options, fn);
}

// Slowest decay rate min |Re lambda|; throws if the loop is not stable.
double SlowestDecayRate(const Eigen::Matrix4d& A_cl, const char* fn) {
  const Eigen::Vector4cd poles = Eigen::EigenSolver<Eigen::Matrix4d>(A_cl).eigenvalues();
  const double max_real = poles.real().maxCoeff();
  if (!(max_real < 0.0)) {
    throw NumericalFailure(std::string(fn) +
                           ": closed loop A_r - B_r K_r is not asymptotically stable");
  }
  return -max_real;
}

double Duration(const Eigen::Matrix4d& A_cl, const ResponseOptions& options,
                const char* fn) {
  const double rate = SlowestDecayRate(A_cl, fn);
  const double duration = options.duration > 0.0 ? options.duration : 12.0 / rate;
  Require(duration / options.time_step <= 1e7, fn,
          Argument("options.time_step"),
          "too small for the automatic duration (> 1e7 samples)");
  return duration;
}

}  // namespace

double SettlingTime(const Eigen::Matrix4d& A_cl, const Eigen::Vector4d& x0,
                    const Eigen::Vector2d& c_cm, const ResponseOptions& options) {
  const char* fn = "SettlingTime";
  CheckOptions(options, fn);
  Require(AllFinite(A_cl), fn, Argument("A_cl"), "must be finite");
  Require(AllFinite(x0), fn, Argument("x0"), "must be finite");
  Require(AllFinite(c_cm), fn, Argument("c_cm"), "must be finite");
  const bool com = options.settling_signal == SettlingSignal::kCenterOfMass;
  auto signal = [&](const Eigen::Vector4d& x) {
    return com ? std::abs(c_cm.dot(x.head<2>())) : x.head<2>().norm();
  };
  const double theta0_norm = signal(x0);
  Require(theta0_norm > 0.0, fn, Argument("x0"),
          "must give a non-zero settling signal (theta0, or c_cm' theta0 for "
          "the COM)");
  const double duration = Duration(A_cl, options, fn);
  const double threshold = options.settling_fraction * theta0_norm;
  const double dt = options.time_step;
  const Eigen::Matrix4d step = (A_cl * dt).exp();
  const auto steps = static_cast<long>(std::ceil(duration / dt - 1e-9));
  Eigen::Vector4d x = x0;
  long last_outside = -1;  // last sample index with ||theta|| > threshold
  for (long k = 0; k <= steps; ++k) {
    if (signal(x) > threshold) last_outside = k;
    x = step * x;
  }
  if (last_outside < 0) return 0.0;
  if (last_outside == steps) return std::numeric_limits<double>::infinity();
  // Bisection on [t_k, t_k + dt] where the signal crosses the threshold.
  const double base = last_outside * dt;
  const Eigen::Vector4d x_base = (A_cl * base).exp() * x0;
  double lo = base;
  double hi = base + dt;
  for (int i = 0; i < 60 && hi - lo > 1e-14 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    const Eigen::Vector4d x_mid = (A_cl * (mid - base)).exp() * x_base;
    (signal(x_mid) > threshold ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Response SimulateResponse(const StrategySpace& space, const Matrix24& K_r,
                          const Eigen::Vector2d& theta0,
                          const Eigen::Vector2d& c_cm,
                          const ResponseOptions& options) {
  const char* fn = "SimulateResponse";
  CheckOptions(options, fn);
  Require(AllFinite(K_r), fn, Argument("K_r"), "must be finite");
  Require(AllFinite(theta0), fn, Argument("theta0"), "must be finite");
  Require(AllFinite(c_cm), fn, Argument("c_cm"), "must be finite");
  const Eigen::Matrix4d A_cl = space.A_r - space.B_r * K_r;  // eqs. (8)-(9)
  const double duration = Duration(A_cl, options, fn);
  const double dt = options.time_step;
  const auto samples = static_cast<long>(std::ceil(duration / dt - 1e-9)) + 1;
  const Eigen::Matrix4d step = (A_cl * dt).exp();

  Response response;
  response.time.resize(samples);
  response.states.resize(samples, 4);
  response.controls.resize(samples, 2);
  response.com_acceleration.resize(samples);
  Eigen::Vector4d x;
  x << theta0, 0.0, 0.0;  // x0 = [theta0, 0], Sec. IV-D
  const Eigen::RowVector2d com_row = c_cm.transpose() * space.B_r2;  // eq. (19)
  for (long k = 0; k < samples; ++k) {
    response.time(k) = k * dt;
    response.states.row(k) = x.transpose();
    const Eigen::Vector2d u = -K_r * x;  // eq. (9)
    response.controls.row(k) = u.transpose();
    response.com_acceleration(k) = com_row * u;  // eqs. (10), (18)
    x = step * x;
  }
  response.sampled_peak_com_acceleration =
      response.com_acceleration.cwiseAbs().maxCoeff();
  Eigen::Vector4d x0;
  x0 << theta0, 0.0, 0.0;
  const bool has_signal = options.settling_signal == SettlingSignal::kCenterOfMass
                              ? c_cm.dot(theta0) != 0.0
                              : theta0.norm() > 0.0;
  response.settling_time = has_signal ? SettlingTime(A_cl, x0, c_cm, options) : 0.0;
  return response;
}

double PeakComAcceleration(const StrategySpace& space,
                           const StrategyGains& gains,
                           const Eigen::Vector2d& theta0,
                           const Eigen::Vector2d& c_cm) {
  const char* fn = "PeakComAcceleration";
  Require(AllFinite(theta0), fn, Argument("theta0"), "must be finite");
  Require(AllFinite(c_cm), fn, Argument("c_cm"), "must be finite");
  Require(
      AllFinite(gains.K1) && std::isfinite(gains.sigma) && gains.sigma > 0.0,
      fn, Argument("gains.K1"), "must be finite and gains.sigma > 0");
  // eq. (20); the sign follows u = -K x.
  return std::abs(gains.sigma * c_cm.dot(space.B_r2 * gains.K1 * theta0));
}

double SigmaForPeakComAcceleration(const StrategySpace& space, double mu,
                                   double peak, const Eigen::Vector2d& theta0,
                                   const GainOptions& options) {
  const char* fn = "SigmaForPeakComAcceleration";
  Require(std::isfinite(peak) && peak > 0.0, fn, Argument("peak"),
          "must be finite and > 0");
  Require(AllFinite(theta0), fn, Argument("theta0"), "must be finite");
  const StrategyGains nominal = ComputeStrategyGains(space, mu, 1.0, options);
  const double unit = PeakComAcceleration(space, nominal, theta0, options.objective.c_cm);
  if (!(unit > 0.0)) {
    throw NumericalFailure("SigmaForPeakComAcceleration", "theta0",
                           "produces no COM acceleration (eq. 20 is zero)");
  }
  return peak / unit;  // eq. (20) is linear in sigma
}

double HipStrategyEffortShare(const StrategySpace& space, const Matrix24& K_r,
                              const Eigen::Vector2d& theta0) {
  const char* fn = "HipStrategyEffortShare";
  Require(AllFinite(K_r), fn, Argument("K_r"), "must be finite");
  Require(AllFinite(theta0), fn, Argument("theta0"), "must be finite");
  Require(theta0.norm() > 0.0, fn, Argument("theta0"), "must not be zero");
  const Eigen::Matrix4d A_cl = space.A_r - space.B_r * K_r;
  SlowestDecayRate(A_cl, fn);
  // int_0^inf x' M x dt = x0' P x0 with A_cl' P + P A_cl + M = 0.
  Eigen::Vector4d x0;
  x0 << theta0, 0.0, 0.0;
  auto integral = [&](const Eigen::Matrix4d& M) {
    const Eigen::MatrixXd P = control::SolveContinuousLyapunov(A_cl, M);
    return x0.dot(P * x0);
  };
  const Eigen::Matrix4d hip = K_r.row(1).transpose() * K_r.row(1);
  const Eigen::Matrix4d all = K_r.transpose() * K_r;
  return integral(hip) / integral(all);
}

}  // namespace balance::strategy
