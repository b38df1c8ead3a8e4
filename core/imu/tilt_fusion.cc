#include "core/imu/tilt_fusion.h"

#include <algorithm>
#include <cmath>

namespace balance::imu {
namespace {

// One complementary-filter pass over a plane, forward (direction +1) or
// backward (-1) in time; starts from the mean accelerometer tilt of the
// first `warm` samples in that direction.
void Pass(const Eigen::VectorXd& acc_tilt, const Eigen::Ref<const Eigen::VectorXd>& rate,
          const Eigen::Ref<const Eigen::VectorXd>& step, double tau, Eigen::Index warm,
          int direction, Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::Index n = acc_tilt.size();
  const Eigen::Index first = direction > 0 ? 0 : n - 1;
  const double start = direction > 0 ? acc_tilt.head(warm).mean() : acc_tilt.tail(warm).mean();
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
  const double tau = options.time_constant_s;
  const double first_step = n > 1 ? step(1) : 1.0;
  const Eigen::Index warm =
      std::clamp<Eigen::Index>(static_cast<Eigen::Index>(std::ceil(tau / first_step)), 1, n);
  Pass(acc_ap, out.col(2), step, tau, warm, +1, out.col(0));
  Pass(acc_ml, out.col(3), step, tau, warm, +1, out.col(1));
  if (options.zero_phase) {
    Eigen::VectorXd backward(n);
    Pass(acc_ap, out.col(2), step, tau, warm, -1, backward);
    out.col(0) = 0.5 * (out.col(0) + backward);
    Pass(acc_ml, out.col(3), step, tau, warm, -1, backward);
    out.col(1) = 0.5 * (out.col(1) + backward);
  }
  return out;
}

}  // namespace balance::imu
