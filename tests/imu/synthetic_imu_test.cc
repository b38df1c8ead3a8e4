// SynthesizeImu against kinematics written out in the test: sensor
// positions on the planar DIP by trigonometry, their acceleration by a
// central second difference at a fine step, gravity added, and the
// rotation into the sensor frame built from explicit matrices.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/imu/synthetic_imu.h"
#include "core/common/angles.h"

namespace balance::imu {
namespace {


// Rotation about the world/segment left (y) axis: z turns toward +x.
Eigen::Matrix3d RotY(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d RotX(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}

struct Motion {  // q1(t), q2(t) smooth, with derivatives
  double q1(double t) const { return 0.02 * std::sin(2.1 * t) + 0.01; }
  double dq1(double t) const { return 0.042 * std::cos(2.1 * t); }
  double q2(double t) const { return -0.03 * std::sin(3.3 * t + 0.4); }
  double dq2(double t) const { return -0.099 * std::cos(3.3 * t + 0.4); }
};

// World position (x anterior, z up) of a point at height h and anterior
// offset d on link k of the DIP.
Eigen::Vector3d Position(const Motion& m, double t, int link, double h, double d, double l1) {
  const double a1 = m.q1(t), a2 = m.q1(t) + m.q2(t);
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  double a = a1;
  if (link == 1) {
    base = Eigen::Vector3d(l1 * std::sin(a1), 0, l1 * std::cos(a1));
    a = a2;
  }
  // along-axis unit (sin a, 0, cos a), anterior normal (cos a, 0, -sin a)
  return base + h * Eigen::Vector3d(std::sin(a), 0, std::cos(a)) +
         d * Eigen::Vector3d(std::cos(a), 0, -std::sin(a));
}

TEST(SynthesizeImu, DipSensorsMatchSecondDifferencesOfPosition) {
  const Motion m;
  const double dt = 1e-4;  // forward differences in SynthesizeImu: error O(dt)
  const int n = 20001;     // 2 s
  Eigen::MatrixXd states(n, 4);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    states.row(k) << m.q1(t), m.q2(t), m.dq1(t), m.dq2(t);
  }
  for (int link = 0; link < 2; ++link) {
    SyntheticSensorSpec spec;
    spec.segment = link;
    spec.height_on_segment = 0.35;
    spec.anterior_offset = link == 0 ? 0.04 : -0.1;
    spec.link1_length = 0.857;
    spec.axes = {SensorAxis::kPlusX, SensorAxis::kMinusZ};
    spec.mounting_pitch_rad = 12.0 * kDegree;
    spec.mounting_roll_rad = -4.0 * kDegree;
    const ImuSensorRecording rec = SynthesizeImu(states, dt, PendulumKind::kDouble, spec);
    // Rows: the segment axes in sensor coordinates. anterior = -Z, up = X,
    // left = up x anterior = X x (-Z) = +Y.
    Eigen::Matrix3d nominal;
    nominal << 0, 0, -1, 0, 1, 0, 1, 0, 0;
    const Eigen::Matrix3d sensor_to_segment = RotY(12.0 * kDegree) * RotX(-4.0 * kDegree) * nominal;
    for (int k : {3000, 10000, 17000}) {
      const double t = k * dt, h = 1e-3;
      const Eigen::Vector3d acc =
          (Position(m, t + h, link, 0.35, spec.anterior_offset, 0.857) -
           2.0 * Position(m, t, link, 0.35, spec.anterior_offset, 0.857) +
           Position(m, t - h, link, 0.35, spec.anterior_offset, 0.857)) / (h * h);
      const double a = link == 0 ? m.q1(t) : m.q1(t) + m.q2(t);
      const double rate = link == 0 ? m.dq1(t) : m.dq1(t) + m.dq2(t);
      const Eigen::Vector3d force_world = acc + Eigen::Vector3d(0, 0, 9.81);
      const Eigen::Vector3d force_sensor = sensor_to_segment.transpose() * RotY(a).transpose() * force_world;
      const Eigen::Vector3d rate_sensor = sensor_to_segment.transpose() * Eigen::Vector3d(0, rate, 0);
      // Tolerance: forward-difference angular acceleration is off by
      // dt/2 * jerk ~ 5e-5 * 0.4 rad/s^3 x 1.2 m ~ 3e-5 m/s^2; the central
      // second difference by h^2/12 * a'''' ~ 1e-7; 1e-4 m/s^2 covers both.
      EXPECT_LT((Eigen::Vector3d(rec.acceleration.row(k).transpose()) - force_sensor).norm(), 1e-4)
          << "link " << link << " sample " << k;
      EXPECT_LT((Eigen::Vector3d(rec.angular_rate.row(k).transpose()) - rate_sensor).norm(), 1e-12);
    }
  }
}

TEST(SynthesizeImu, UprightAtRestMeasuresOneGAlongTheTiltedUpAxis) {
  const Eigen::MatrixXd states = Eigen::MatrixXd::Zero(10, 2);
  SyntheticSensorSpec spec;
  spec.mounting_pitch_rad = 15.0 * kDegree;
  spec.gravity = 9.81;
  const ImuSensorRecording rec = SynthesizeImu(states, 0.01, PendulumKind::kSingle, spec);
  const Eigen::Vector3d f = rec.acceleration.row(4).transpose();
  EXPECT_NEAR(f.norm(), 9.81, 1e-12);
  // Sensor X (nominal up) is 15 deg off the vertical: f_X = g cos 15 deg.
  EXPECT_NEAR(f(0), 9.81 * std::cos(15.0 * kDegree), 1e-12);
  EXPECT_NEAR(std::abs(f(2)), 9.81 * std::sin(15.0 * kDegree), 1e-12);
  EXPECT_NEAR(f(1), 0.0, 1e-12);
  EXPECT_LT(rec.angular_rate.norm(), 1e-15);
}

TEST(SynthesizeImu, SinglePendulumLeaningLeftShowsGravityOnTheRightSideAxis) {
  // Static lean of 3 deg to the left (theta_ML > 0): in segment coordinates
  // gravity's reaction is g [0, -sin 3 deg, cos 3 deg] (docs/imu.md).
  Eigen::MatrixXd states = Eigen::MatrixXd::Zero(5, 4);
  states.col(1).setConstant(3.0 * kDegree);
  SyntheticSensorSpec spec;
  spec.axes = {SensorAxis::kPlusZ, SensorAxis::kPlusX};  // sensor = segment frame
  const ImuSensorRecording rec = SynthesizeImu(states, 0.01, PendulumKind::kSingle, spec);
  EXPECT_NEAR(rec.acceleration(2, 0), 0.0, 1e-12);
  EXPECT_NEAR(rec.acceleration(2, 1), -9.81 * std::sin(3.0 * kDegree), 1e-12);
  EXPECT_NEAR(rec.acceleration(2, 2), 9.81 * std::cos(3.0 * kDegree), 1e-12);
}

TEST(SynthesizeImu, NoiseBiasAndUnitsAreAsSpecified) {
  const int n = 40000;
  const Eigen::MatrixXd states = Eigen::MatrixXd::Zero(n, 2);
  SyntheticSensorSpec spec;
  spec.axes = {SensorAxis::kPlusZ, SensorAxis::kPlusX};
  spec.acceleration_noise_sd = 0.02;
  spec.angular_rate_noise_sd = 0.005;
  spec.angular_rate_bias = Eigen::Vector3d(0.01, -0.02, 0.03);
  spec.seed = 5;
  const ImuSensorRecording si = SynthesizeImu(states, 0.01, PendulumKind::kSingle, spec);
  const Eigen::RowVector3d expected_force(0, 0, 9.81);
  const Eigen::MatrixXd acc_noise = si.acceleration.rowwise() - expected_force;
  const Eigen::MatrixXd gyro_noise = si.angular_rate.rowwise() - spec.angular_rate_bias.transpose();
  for (int c = 0; c < 3; ++c) {
    // Sample SD of n = 40000 normal draws: relative SE 1/sqrt(2n) = 0.35 %;
    // 2 % is > 5 SE. Means: SE = sigma / sqrt(n) = 0.5 % of sigma; 3 % of sigma.
    const double sa = std::sqrt(acc_noise.col(c).squaredNorm() / n);
    const double sg = std::sqrt(gyro_noise.col(c).squaredNorm() / n);
    EXPECT_NEAR(sa, 0.02, 0.02 * 0.02);
    EXPECT_NEAR(sg, 0.005, 0.02 * 0.005);
    EXPECT_NEAR(gyro_noise.col(c).mean(), 0.0, 0.03 * 0.005);
  }
  // Same seed in g and deg/s: the same draws, converted.
  spec.acceleration_unit = AccelerationUnit::kStandardGravity;
  spec.angular_rate_unit = AngularRateUnit::kDegreesPerSecond;
  const ImuSensorRecording other = SynthesizeImu(states, 0.01, PendulumKind::kSingle, spec);
  EXPECT_LT((other.acceleration * 9.80665 - si.acceleration).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((other.angular_rate * (std::numbers::pi / 180.0) - si.angular_rate).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(other.acceleration_unit, AccelerationUnit::kStandardGravity);
}

TEST(SynthesizeImu, RejectsBadArguments) {
  const Eigen::MatrixXd states = Eigen::MatrixXd::Zero(10, 4);
  SyntheticSensorSpec spec;
  spec.segment = 1;
  EXPECT_THROW(SynthesizeImu(states, 0.01, PendulumKind::kSingle, spec), InvalidInput);
  spec.segment = 2;
  EXPECT_THROW(SynthesizeImu(states, 0.01, PendulumKind::kDouble, spec), InvalidInput);
  spec.segment = 0;
  EXPECT_THROW(SynthesizeImu(states, 0.0, PendulumKind::kDouble, spec), InvalidInput);
  EXPECT_THROW(SynthesizeImu(Eigen::MatrixXd::Zero(10, 3), 0.01, PendulumKind::kDouble, spec),
               InvalidInput);
  spec.acceleration_noise_sd = -1.0;
  try {
    SynthesizeImu(states, 0.01, PendulumKind::kDouble, spec);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.argument(), "spec.acceleration_noise_sd");
  }
  spec.acceleration_noise_sd = 0.0;
  spec.axes = {SensorAxis::kPlusX, SensorAxis::kMinusX};
  EXPECT_THROW(SynthesizeImu(states, 0.01, PendulumKind::kDouble, spec), InvalidInput);
}

}  // namespace
}  // namespace balance::imu
