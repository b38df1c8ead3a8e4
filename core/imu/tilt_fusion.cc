#include "core/imu/tilt_fusion.h"

#include <algorithm>
#include <cmath>

namespace balance::imu {
namespace {

// One complementary-filter pass over a plane, forward (direction +1) or
// backward (-1) in time, starting from `start` at its first sample.
void Pass(const Eigen::VectorXd& acc_tilt, const Eigen::Ref<const Eigen::VectorXd>& rate,
          const Eigen::Ref<const Eigen::VectorXd>& step, double tau, double start, int direction,
          Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::Index n = acc_tilt.size();
  const Eigen::Index first = direction > 0 ? 0 : n - 1;
  double theta = start;
  out(first) = theta;
  for (Eigen::Index i = 1; i < n; ++i) {
    const Eigen::Index k = direction > 0 ? i : n - 1 - i;
    // theta_k - theta_{k-1} = step(k) rate(k) in both directions.
    const Eigen::Index later = direction > 0 ? k : k + 1;
    const double dt = step(later);
    const double predicted = theta + direction * dt * rate(later);
    const double alpha = tau / (tau + dt);
    theta = acc_tilt(k) + alpha * (predicted - acc_tilt(k));
    out(k) = theta;
  }
}

// Forward pass started where a backward pass from the last sample ends, so
// its start-up error is that of the converged filter, not of one sample;
// with zero_phase averaged with a backward pass started where the forward
// pass ends (the same edge trick as forward-backward filtering).
void FusePlane(const Eigen::VectorXd& acc_tilt, const Eigen::Ref<const Eigen::VectorXd>& rate,
               const Eigen::Ref<const Eigen::VectorXd>& step, const FusionOptions& options,
               Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::Index n = acc_tilt.size();
  const double tau = options.time_constant_s;
  Eigen::VectorXd backward(n);
  Pass(acc_tilt, rate, step, tau, acc_tilt(n - 1), -1, backward);
  Pass(acc_tilt, rate, step, tau, backward(0), +1, out);
  if (!options.zero_phase) return;
  Pass(acc_tilt, rate, step, tau, out(n - 1), -1, backward);
  out = 0.5 * (out + backward);
}

}  // namespace

Eigen::MatrixXd FuseTilt(const Eigen::Ref<const Eigen::MatrixXd>& specific_force,
                         const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                         const Eigen::Ref<const Eigen::VectorXd>& step,
                         const FusionOptions& options) {
  const Eigen::Index n = specific_force.rows();
  Eigen::MatrixXd out(n, 4);
  if (n == 0) return out;
  Eigen::VectorXd acc_ap(n), acc_ml(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    acc_ap(k) = std::atan2(-specific_force(k, 0), specific_force(k, 2));
    acc_ml(k) = std::atan2(-specific_force(k, 1), specific_force(k, 2));
    out(k, 2) = angular_rate(k, 1);
    out(k, 3) = -angular_rate(k, 0);
  }
  FusePlane(acc_ap, out.col(2), step, options, out.col(0));
  FusePlane(acc_ml, out.col(3), step, options, out.col(1));
  return out;
}

Eigen::MatrixXd AngularAcceleration(const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                    const Eigen::Ref<const Eigen::VectorXd>& step,
                                    const FusionOptions& options) {
  const Eigen::Index n = angular_rate.rows();
  Eigen::MatrixXd alpha = Eigen::MatrixXd::Zero(n, 3);
  if (n < 2) return alpha;
  Eigen::VectorXd time(n);
  time(0) = 0.0;
  for (Eigen::Index k = 1; k < n; ++k) time(k) = time(k - 1) + step(k);
  const Eigen::Index h = options.angular_acceleration_half_window;
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index a = std::max<Eigen::Index>(0, k - h);
    const Eigen::Index b = std::min<Eigen::Index>(n - 1, k + h);
    alpha.row(k) = (angular_rate.row(b) - angular_rate.row(a)) / (time(b) - time(a));
  }
  return alpha;
}

Eigen::MatrixXd LeverArmAcceleration(const Eigen::Ref<const Eigen::MatrixXd>& angular_acceleration,
                                     const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                     double height) {
  const Eigen::Index n = angular_rate.rows();
  Eigen::MatrixXd a(n, 3);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double ax = angular_acceleration(k, 0), ay = angular_acceleration(k, 1);
    const double wx = angular_rate(k, 0), wy = angular_rate(k, 1), wz = angular_rate(k, 2);
    // alpha x [0,0,h] = h [ay, -ax, 0]; w x (w x s) = h [wx wz, wy wz, -(wx^2 + wy^2)].
    a(k, 0) = height * (ay + wx * wz);
    a(k, 1) = height * (-ax + wy * wz);
    a(k, 2) = -height * (wx * wx + wy * wy);
  }
  return a;
}

}  // namespace balance::imu
