// Tilt of a segment in the sagittal (AP) and frontal (ML) planes from its
// specific force and angular rate in segment coordinates (x anterior,
// y left, z up), by a complementary filter (docs/imu.md):
//   theta_acc,AP = atan2(-f_x, f_z),  theta_acc,ML = atan2(-f_y, f_z),
//   rate_AP = w_y,  rate_ML = -w_x                  (small angles),
//   theta_k = theta_acc,k + alpha_k (theta_{k-1} + dt_k rate_k - theta_acc,k),
//   alpha_k = tau / (tau + dt_k).
// Positive AP = forward lean (the segment top moves anterior), positive ML =
// lean to the left.
#pragma once

#include <Eigen/Core>

#include "core/imu/imu_options.h"

namespace balance::imu {

/// Returns N x 4 [theta_AP, theta_ML, rate_AP, rate_ML] (rad, rad/s).
/// specific_force and angular_rate are N x 3 in segment coordinates (bias
/// already removed); step(k) = t_k - t_{k-1} for k >= 1 (step(0) unused).
/// With options.zero_phase the mean of a forward and a backward pass.
/// The forward pass starts from the value a backward pass reaches at the
/// first sample, so no start-up transient remains when N >> tau / dt.
Eigen::MatrixXd FuseTilt(const Eigen::Ref<const Eigen::MatrixXd>& specific_force,
                         const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                         const Eigen::Ref<const Eigen::VectorXd>& step,
                         const FusionOptions& options);

/// N x 3 angular acceleration by the central difference of options'
/// half window (one-sided near the ends); step as for FuseTilt.
Eigen::MatrixXd AngularAcceleration(const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                    const Eigen::Ref<const Eigen::VectorXd>& step,
                                    const FusionOptions& options);

/// Linear acceleration (segment frame) of a point at height h on the segment
/// axis above a joint at rest: alpha x s + w x (w x s), s = [0, 0, h].
Eigen::MatrixXd LeverArmAcceleration(const Eigen::Ref<const Eigen::MatrixXd>& angular_acceleration,
                                     const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                     double height);

}  // namespace balance::imu
