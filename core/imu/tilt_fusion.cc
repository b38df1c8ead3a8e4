#include "core/imu/tilt_fusion.h"

#include <algorithm>
#include <cmath>

namespace balance::imu {
namespace {

// The AP and ML planes, filtered together: their recurrences are
// independent, so one loop over both lets the CPU overlap the latency of
// one plane's theta chain with the other's. Each plane's arithmetic is
// exactly that of a pass of its own.
constexpr int kPlanes = 2;

// One complementary-filter pass over both planes, forward (direction +1) or
// backward (-1) in time, plane p starting from start[p] at its first sample.
void Pass(const double* const acc_tilt[kPlanes], const double* const rate[kPlanes],
          const double* step, Eigen::Index n, double tau, const double start[kPlanes],
          int direction, double* const out[kPlanes]) {
  const Eigen::Index first = direction > 0 ? 0 : n - 1;
  double theta[kPlanes];
  for (int p = 0; p < kPlanes; ++p) {
    theta[p] = start[p];
    out[p][first] = theta[p];
  }
  for (Eigen::Index i = 1; i < n; ++i) {
    const Eigen::Index k = direction > 0 ? i : n - 1 - i;
    // theta_k - theta_{k-1} = step(k) rate(k) in both directions.
    const Eigen::Index later = direction > 0 ? k : k + 1;
    const double dt = step[later];
    const double alpha = tau / (tau + dt);
    for (int p = 0; p < kPlanes; ++p) {
      const double predicted = theta[p] + direction * dt * rate[p][later];
      theta[p] = acc_tilt[p][k] + alpha * (predicted - acc_tilt[p][k]);
      out[p][k] = theta[p];
    }
  }
}

// Forward pass started where a backward pass from the last sample ends, so
// its start-up error is that of the converged filter, not of one sample;
// with zero_phase averaged with a backward pass started where the forward
// pass ends (the same edge trick as forward-backward filtering).
void FusePlanes(const double* const acc_tilt[kPlanes], const double* const rate[kPlanes],
                const double* step, Eigen::Index n, const FusionOptions& options,
                double* const out[kPlanes]) {
  const double tau = options.time_constant_s;
  Eigen::MatrixXd backward(n, kPlanes);
  double* const back[kPlanes] = {backward.col(0).data(), backward.col(1).data()};
  double start[kPlanes];
  for (int p = 0; p < kPlanes; ++p) start[p] = acc_tilt[p][n - 1];
  Pass(acc_tilt, rate, step, n, tau, start, -1, back);
  for (int p = 0; p < kPlanes; ++p) start[p] = back[p][0];
  Pass(acc_tilt, rate, step, n, tau, start, +1, out);
  if (!options.zero_phase) return;
  for (int p = 0; p < kPlanes; ++p) start[p] = out[p][n - 1];
  Pass(acc_tilt, rate, step, n, tau, start, -1, back);
  for (int p = 0; p < kPlanes; ++p) {
    Eigen::Map<Eigen::VectorXd> o(out[p], n);
    o = 0.5 * (o + backward.col(p));
  }
}

}  // namespace

Eigen::MatrixXd FuseTilt(const Eigen::Ref<const Eigen::MatrixXd>& specific_force,
                         const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                         const Eigen::Ref<const Eigen::VectorXd>& step,
                         const FusionOptions& options) {
  const Eigen::Index n = specific_force.rows();
  Eigen::MatrixXd out(n, 4);
  if (n == 0) return out;
  Eigen::MatrixXd acc(n, kPlanes);  // accelerometer tilt, AP and ML
  for (Eigen::Index k = 0; k < n; ++k) {
    acc(k, 0) = std::atan2(-specific_force(k, 0), specific_force(k, 2));
    acc(k, 1) = std::atan2(-specific_force(k, 1), specific_force(k, 2));
    out(k, 2) = angular_rate(k, 1);
    out(k, 3) = -angular_rate(k, 0);
  }
  const double* const acc_tilt[kPlanes] = {acc.col(0).data(), acc.col(1).data()};
  const double* const rate[kPlanes] = {out.col(2).data(), out.col(3).data()};
  double* const tilt[kPlanes] = {out.col(0).data(), out.col(1).data()};
  // Ref<const VectorXd> has unit inner stride (it copies anything else).
  FusePlanes(acc_tilt, rate, step.data(), n, options, tilt);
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
