// The accelerometer's tilt in the sagittal (AP) and frontal (ML) planes,
//   theta_acc,AP = atan2(-f_x, f_z),  theta_acc,ML = atan2(-f_y, f_z),
// of every row of a segment-frame specific force (docs/imu.md). It is the
// innermost work of the IMU path (two arctangents per sample, for the tilt
// filter and again for the residual gyro bias), and glibc's atan2 costs
// ~45 ns, so the usual case is done here without it (see the .cc).
#pragma once

#include <Eigen/Core>

namespace balance::imu {

/// Returns N x 2 [theta_acc,AP, theta_acc,ML] (rad) for an N x 3 specific
/// force (x anterior, y left, z up). Equal to std::atan2 within 2 ulp for
/// every finite input (tests/imu/accelerometer_tilt_test.cc); rows with
/// f_z <= 0 or non-finite entries are std::atan2 itself.
Eigen::MatrixXd AccelerometerTilt(const Eigen::Ref<const Eigen::MatrixXd>& specific_force);

}  // namespace balance::imu
