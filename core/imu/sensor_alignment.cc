#include "core/imu/sensor_alignment.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/imu/accelerometer_tilt.h"

namespace balance::imu {

StillnessStatistics ComputeStillness(const Eigen::Ref<const Eigen::MatrixXd>& acceleration,
                                     const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                     int start, int length) {
  StillnessStatistics s;
  s.start = start;
  s.length = length;
  const auto acc = acceleration.middleRows(start, length);
  const auto gyro = angular_rate.middleRows(start, length);
  s.mean_acceleration = acc.colwise().mean().transpose();
  s.mean_angular_rate = gyro.colwise().mean().transpose();
  // Column by column (row-wise reductions of a column-major N x 3 are not
  // vectorised).
  const Eigen::ArrayXd magnitude =
      (acc.col(0).array().square() + acc.col(1).array().square() + acc.col(2).array().square()).sqrt();
  const double mean_magnitude = magnitude.mean();
  s.acceleration_magnitude_sd = std::sqrt((magnitude - mean_magnitude).square().mean());
  const Eigen::Vector3d& m = s.mean_angular_rate;
  s.angular_rate_rms = std::sqrt(((gyro.col(0).array() - m(0)).square() +
                                  (gyro.col(1).array() - m(1)).square() +
                                  (gyro.col(2).array() - m(2)).square())
                                     .mean());
  return s;
}

int DetectStillWindowStart(const Eigen::Ref<const Eigen::MatrixXd>& angular_rate, int length) {
  const int n = static_cast<int>(angular_rate.rows());
  const int step = std::max(1, length / 4);
  int best = 0;
  double best_energy = INFINITY;
  auto consider = [&](int start) {
    const auto w = angular_rate.middleRows(start, length);
    const Eigen::RowVector3d mean = w.colwise().mean();
    const double energy = (w.rowwise() - mean).squaredNorm();
    if (energy < best_energy) {
      best_energy = energy;
      best = start;
    }
  };
  for (int start = 0; start + length <= n; start += step) consider(start);
  consider(n - length);
  return best;
}

Eigen::Matrix3d AlignToGravity(const Eigen::Matrix3d& nominal_sensor_to_segment,
                               const Eigen::Vector3d& mean_specific_force_sensor) {
  const Eigen::Vector3d up = (nominal_sensor_to_segment * mean_specific_force_sensor).normalized();
  // Quaternion::FromTwoVectors is the minimal rotation taking up to +z (its
  // axis up x z is horizontal); it handles the antiparallel case too.
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ());
  return q.toRotationMatrix() * nominal_sensor_to_segment;
}

double MountingTiltAngle(const Eigen::Matrix3d& nominal_sensor_to_segment,
                         const Eigen::Matrix3d& sensor_to_segment) {
  // Both rows 2 are the segment vertical in sensor coordinates.
  const double c = nominal_sensor_to_segment.row(2).dot(sensor_to_segment.row(2));
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace balance::imu

namespace balance::imu {

Eigen::Vector3d ResidualGyroBias(const Eigen::Ref<const Eigen::MatrixXd>& specific_force,
                                 const Eigen::Ref<const Eigen::MatrixXd>& angular_rate,
                                 const Eigen::Ref<const Eigen::VectorXd>& step, int start,
                                 int length) {
  if (length < 3) return Eigen::Vector3d::Zero();
  // Integrate with the rectangle rule of the filter (theta_k = theta_{k-1} + dt_k w_k).
  const Eigen::MatrixXd acc_tilt = AccelerometerTilt(specific_force.middleRows(start, length));
  double t = 0.0, int_ap = 0.0, int_ml = 0.0;
  double st = 0.0, stt = 0.0, sd_ap = 0.0, sd_ml = 0.0, std_ap = 0.0, std_ml = 0.0;
  for (int k = start; k < start + length; ++k) {
    if (k > start) {
      t += step(k);
      int_ap += step(k) * angular_rate(k, 1);
      int_ml -= step(k) * angular_rate(k, 0);
    }
    const double d_ap = int_ap - acc_tilt(k - start, 0);
    const double d_ml = int_ml - acc_tilt(k - start, 1);
    st += t;
    stt += t * t;
    sd_ap += d_ap;
    sd_ml += d_ml;
    std_ap += t * d_ap;
    std_ml += t * d_ml;
  }
  const double n = static_cast<double>(length);
  const double denominator = stt - st * st / n;
  if (!(denominator > 0.0)) return Eigen::Vector3d::Zero();
  const double slope_ap = (std_ap - st * sd_ap / n) / denominator;
  const double slope_ml = (std_ml - st * sd_ml / n) / denominator;
  return Eigen::Vector3d(-slope_ml, slope_ap, 0.0);
}

}  // namespace balance::imu
