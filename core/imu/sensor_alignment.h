// Sensor-to-segment alignment and gyro bias from a still period: gravity
// gives the segment's vertical in sensor coordinates (pitch and roll of the
// mounting), the mean gyro the bias.
#pragma once

#include <Eigen/Core>

namespace balance::imu {

/// Statistics of samples [start, start + length) of one sensor (SI units).
struct StillnessStatistics {
  int start = 0;
  int length = 0;
  Eigen::Vector3d mean_acceleration = Eigen::Vector3d::Zero();   ///< m/s^2, sensor frame
  Eigen::Vector3d mean_angular_rate = Eigen::Vector3d::Zero();   ///< rad/s: the gyro bias
  double acceleration_magnitude_sd = 0.0;  ///< SD of |a| (m/s^2), 1/n
  double angular_rate_rms = 0.0;  ///< sqrt(mean |w - mean w|^2) (rad/s)
};

/// Stillness statistics of a window; acceleration and angular_rate are
/// N x 3 in m/s^2 and rad/s. Requires 1 <= length and start + length <= N.
StillnessStatistics ComputeStillness(const Eigen::Ref<const Eigen::MatrixXd>& acceleration,
                                     const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                     int start, int length);

/// Start of the window of `length` samples with the least gyro energy
/// sum |w - mean w|^2, searched at starts 0, step, 2 step, ... and N - length
/// (step = max(1, length / 4)).
int DetectStillWindowStart(const Eigen::Ref<const Eigen::MatrixXd>& angular_rate, int length);

/// Sensor-to-segment rotation R (v_segment = R v_sensor): the nominal
/// rotation followed by the smallest rotation that turns the still-period
/// gravity reaction N mean_specific_force (nominal segment coordinates) onto
/// +z. The rotation axis lies in the horizontal plane, so the heading of the
/// nominal axes is kept. Requires a non-zero mean_specific_force.
Eigen::Matrix3d AlignToGravity(const Eigen::Matrix3d& nominal_sensor_to_segment,
                               const Eigen::Vector3d& mean_specific_force_sensor);

/// Angle (rad) between the sensor's nominal up axis and the segment
/// vertical: the mounting tilt the alignment removed.
double MountingTiltAngle(const Eigen::Matrix3d& nominal_sensor_to_segment,
                         const Eigen::Matrix3d& sensor_to_segment);

}  // namespace balance::imu

namespace balance::imu {

/// Residual gyro bias (segment frame, x and y; z = 0) left after removing
/// the still-window mean: over the window the segment may turn, so the mean
/// rate is bias + (theta_end - theta_start) / T. The accelerometer tilt
/// measures that turn: D(t) = integral of rate - theta_acc(t) = delta t + c
/// + noise, and delta is the least-squares slope of D over the window
/// (AP plane: y axis; ML plane: -x axis, rate_ML = -w_x). Inputs are
/// segment-frame N x 3 specific force and mean-removed angular rate;
/// step(k) = t_k - t_{k-1}.
Eigen::Vector3d ResidualGyroBias(const Eigen::Ref<const Eigen::MatrixXd>& specific_force,
                                 const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                 const Eigen::Ref<const Eigen::VectorXd>& step, int start,
                                 int length);

}  // namespace balance::imu
