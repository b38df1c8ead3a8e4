// What a body-worn IMU on a pendulum segment measures, from simulated
// trajectories (core/control SimulateDip states, or a single inverted
// pendulum): ground truth for DeriveSwayStates and for end-to-end tests.
//
// Segment k's orientation is R_k = Ry(phi_AP) Rx(-phi_ML) (segment to world,
// world x anterior, y left, z up), phi the segment's absolute tilt (positive
// forward / to the left); the DIP is sagittal: phi_1 = q1, phi_2 = q1 + q2,
// phi_ML = 0. A sensor fixed at s = [anterior_offset, 0, height_on_segment]
// in segment coordinates (from the segment's lower joint) measures
//   f_seg = R^T a_joint + alpha x s + omega x (omega x s) + R^T [0, 0, g],
//   omega_seg = [-dphi_ML, cos(phi_ML) dphi_AP, sin(phi_ML) dphi_AP],
// with alpha = d omega_seg / dt and a_joint the acceleration of the joint
// (zero at the ankle; for the DIP hip, the same formula on link 1 at
// s = [0, 0, l1]). Angular accelerations are forward differences of the
// rates, (rate[t+1] - rate[t]) / dt, which is exact for core/control's
// semi-implicit Euler integrator (rate[t+1] = rate[t] + dt qddot[t]); the
// last sample repeats the one before. The sensor frame is the segment frame
// turned by the nominal axes and the mounting tilt, then white noise and a
// constant bias are added (seeded, reproducible).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "core/imu/imu_recording.h"

namespace balance::imu {

enum class PendulumKind {
  /// states N x 2 [phi_AP, phi_AP rate] or N x 4 [phi_AP, phi_ML, rate_AP, rate_ML].
  kSingle = 0,
  /// states N x 4 [q1, q2, q1dot, q2dot] (core/control's DIP order).
  kDouble,
};

struct SyntheticSensorSpec {
  SensorPlacement placement = SensorPlacement::kLowerBack;
  /// 0: the single pendulum / DIP link 1 (legs); 1: DIP link 2 (trunk).
  int segment = 0;
  /// Sensor position along the segment from its lower joint (m).
  double height_on_segment = 0.5;
  /// Sensor position in front of (+) or behind (-) the segment axis (m).
  double anterior_offset = 0.0;
  /// DIP only: link 1 length, ankle to hip (m); Table 1 of Lee et al. 2021.
  double link1_length = 0.857;
  SensorAxes axes;
  /// Mounting tilt relative to the nominal axes: the sensor frame is the
  /// nominal frame turned by Ry(mounting_pitch_rad) Rx(mounting_roll_rad)
  /// in segment coordinates (pitch: about the left axis, roll: about the
  /// anterior axis).
  double mounting_pitch_rad = 0.0;
  double mounting_roll_rad = 0.0;
  double gravity = 9.81;  ///< m/s^2 (core/control's Table 1 value)
  double acceleration_noise_sd = 0.0;  ///< white, per axis and sample (m/s^2)
  double angular_rate_noise_sd = 0.0;  ///< white, per axis and sample (rad/s)
  Eigen::Vector3d acceleration_bias = Eigen::Vector3d::Zero();  ///< sensor frame (m/s^2)
  Eigen::Vector3d angular_rate_bias = Eigen::Vector3d::Zero();  ///< sensor frame (rad/s)
  std::uint64_t seed = 1;
  /// Units of the returned samples (converted from SI after the noise).
  AccelerationUnit acceleration_unit = AccelerationUnit::kMetersPerSecondSquared;
  AngularRateUnit angular_rate_unit = AngularRateUnit::kRadiansPerSecond;
};

/// Sensor-to-segment rotation of a spec (what DeriveSwayStates should find).
Eigen::Matrix3d SyntheticSensorToSegment(const SyntheticSensorSpec& spec);

/// One sensor's recording of a trajectory sampled every sample_period s
/// (timestamps left empty). Draw order per sample: 3 accelerometer, then 3
/// gyro N(0, 1) values from control::NormalRng(spec.seed).
/// @throws InvalidInput for a bad shape, non-finite states, segment not
///         0 (single) or 0/1 (double), bad units or axes, negative noise.
ImuSensorRecording SynthesizeImu(const Eigen::Ref<const Eigen::MatrixXd>& states,
                                 double sample_period, PendulumKind kind,
                                 const SyntheticSensorSpec& spec);

}  // namespace balance::imu
