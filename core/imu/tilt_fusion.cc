#include "core/imu/tilt_fusion.h"

#include <algorithm>
#include <cmath>

#include "core/imu/accelerometer_tilt.h"

namespace balance::imu {
namespace {

// The AP and ML planes, filtered together: their recurrences are
// independent, so one loop over both lets the CPU overlap the latency of
// one plane's theta chain with the other's.
constexpr int kPlanes = 2;

// One complementary-filter pass over both planes, in time order (forward)
// or reversed (backward), plane p starting from start[p] at its first
// sample. The filter step
//   theta_k = theta_acc,k + alpha (theta_{k-1} + dt rate_k - theta_acc,k)
// is rewritten as theta_k = alpha theta_{k-1} + offset_k, with
//   offset_k = alpha dt rate_k + (1 - alpha) theta_acc,k
// computed for all k beforehand (vectorised), so the serial chain is one
// multiplication and one addition per sample instead of four operations.
// Backward, theta_k follows theta_{k+1} with the increment of step k + 1
// negated: alpha = alpha_{k+1}, offset_k = -alpha_{k+1} dt_{k+1} rate_{k+1}
// + (1 - alpha_{k+1}) theta_acc,k.
void Pass(const double* const offset[kPlanes], const double* gain, Eigen::Index n,
          const double start[kPlanes], bool forward, double* const out[kPlanes]) {
  double theta[kPlanes];
  for (int p = 0; p < kPlanes; ++p) theta[p] = start[p];
  if (forward) {
    for (int p = 0; p < kPlanes; ++p) out[p][0] = theta[p];
    for (Eigen::Index k = 1; k < n; ++k) {
      for (int p = 0; p < kPlanes; ++p) {
        theta[p] = gain[k] * theta[p] + offset[p][k];
        out[p][k] = theta[p];
      }
    }
    return;
  }
  for (int p = 0; p < kPlanes; ++p) out[p][n - 1] = theta[p];
  for (Eigen::Index k = n - 2; k >= 0; --k) {
    for (int p = 0; p < kPlanes; ++p) {
      theta[p] = gain[k + 1] * theta[p] + offset[p][k];
      out[p][k] = theta[p];
    }
  }
}

// Forward pass started where a backward pass from the last sample ends, so
// its start-up error is that of the converged filter, not of one sample;
// with zero_phase averaged with a backward pass started where the forward
// pass ends (the same edge trick as forward-backward filtering).
void FusePlanes(const Eigen::MatrixXd& acc_tilt, const Eigen::Ref<const Eigen::MatrixXd>& rates,
                const double* step_data, Eigen::Index n, const FusionOptions& options,
                double* const out[kPlanes]) {
  const Eigen::Map<const Eigen::ArrayXd> step(step_data, n);
  const double tau = options.time_constant_s;
  const Eigen::ArrayXd alpha = tau / (tau + step);
  const Eigen::ArrayXd one_minus_alpha = step / (tau + step);  // without cancellation
  Eigen::MatrixXd forward_offsets(n, kPlanes), backward_offsets(n, kPlanes);
  for (int p = 0; p < kPlanes; ++p) {
    const Eigen::ArrayXd turn = alpha * step * rates.col(p).array();
    forward_offsets.col(p).array() = turn + one_minus_alpha * acc_tilt.col(p).array();
    if (n > 1) {
      backward_offsets.col(p).head(n - 1).array() =
          one_minus_alpha.tail(n - 1) * acc_tilt.col(p).head(n - 1).array() - turn.tail(n - 1);
    }
    backward_offsets(n - 1, p) = 0.0;  // unused: the backward start
  }
  const double* const forward[kPlanes] = {forward_offsets.col(0).data(), forward_offsets.col(1).data()};
  const double* const backward[kPlanes] = {backward_offsets.col(0).data(), backward_offsets.col(1).data()};
  Eigen::MatrixXd back_pass(n, kPlanes);
  double* const back[kPlanes] = {back_pass.col(0).data(), back_pass.col(1).data()};
  double start[kPlanes];
  for (int p = 0; p < kPlanes; ++p) start[p] = acc_tilt(n - 1, p);
  Pass(backward, alpha.data(), n, start, false, back);
  for (int p = 0; p < kPlanes; ++p) start[p] = back[p][0];
  Pass(forward, alpha.data(), n, start, true, out);
  if (!options.zero_phase) return;
  for (int p = 0; p < kPlanes; ++p) start[p] = out[p][n - 1];
  Pass(backward, alpha.data(), n, start, false, back);
  for (int p = 0; p < kPlanes; ++p) {
    Eigen::Map<Eigen::VectorXd> o(out[p], n);
    o = 0.5 * (o + back_pass.col(p));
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
  const Eigen::MatrixXd acc = AccelerometerTilt(specific_force);  // AP and ML
  out.col(2) = angular_rate.col(1);
  out.col(3) = -angular_rate.col(0);
  double* const tilt[kPlanes] = {out.col(0).data(), out.col(1).data()};
  // Ref<const VectorXd> has unit inner stride (it copies anything else).
  FusePlanes(acc, out.rightCols(2), step.data(), n, options, tilt);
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
  // alpha_k = (w_b - w_a) / (t_b - t_a), a = max(0, k - h), b = min(n - 1, k + h):
  // whole columns where the window fits, one row at a time near the ends.
  auto row_at = [&](Eigen::Index k) {
    const Eigen::Index a = std::max<Eigen::Index>(0, k - h);
    const Eigen::Index b = std::min<Eigen::Index>(n - 1, k + h);
    alpha.row(k) = (angular_rate.row(b) - angular_rate.row(a)) / (time(b) - time(a));
  };
  const Eigen::Index interior = n - 2 * h;  // rows h .. n - 1 - h
  if (interior <= 0) {
    for (Eigen::Index k = 0; k < n; ++k) row_at(k);
    return alpha;
  }
  const Eigen::ArrayXd span = time.tail(interior).array() - time.head(interior).array();
  for (int c = 0; c < 3; ++c) {
    alpha.col(c).segment(h, interior).array() =
        (angular_rate.col(c).tail(interior).array() - angular_rate.col(c).head(interior).array()) / span;
  }
  for (Eigen::Index k = 0; k < h; ++k) row_at(k);
  for (Eigen::Index k = n - h; k < n; ++k) row_at(k);
  return alpha;
}

Eigen::MatrixXd LeverArmAcceleration(const Eigen::Ref<const Eigen::MatrixXd>& angular_acceleration,
                                     const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                     double height) {
  const Eigen::Index n = angular_rate.rows();
  Eigen::MatrixXd a(n, 3);
  const auto ax = angular_acceleration.col(0).array(), ay = angular_acceleration.col(1).array();
  const auto wx = angular_rate.col(0).array(), wy = angular_rate.col(1).array(),
             wz = angular_rate.col(2).array();
  // alpha x [0,0,h] = h [ay, -ax, 0]; w x (w x s) = h [wx wz, wy wz, -(wx^2 + wy^2)].
  a.col(0).array() = height * (ay + wx * wz);
  a.col(1).array() = height * (-ax + wy * wz);
  a.col(2).array() = -height * (wx * wx + wy * wy);
  return a;
}

}  // namespace balance::imu
