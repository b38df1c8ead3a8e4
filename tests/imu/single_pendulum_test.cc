// One lower-back sensor: whole-body sway as a single inverted pendulum in
// the AP and ML planes. Trajectories are sums of sinusoids written in the
// test (angles and their analytic rates).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/imu/sway_states.h"
#include "core/imu/synthetic_imu.h"
#include "core/common/angles.h"

namespace balance::imu {
namespace {


// [theta_AP, theta_ML, rate_AP, rate_ML]: quiet-standing-sized sway (~0.5 deg).
Eigen::MatrixXd Sway(int n, double dt) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, 4);
  const double scale = 1.0;
  const double w1 = 2 * std::numbers::pi * 0.3, w2 = 2 * std::numbers::pi * 0.9, w3 = 2 * std::numbers::pi * 0.2, w4 = 2 * std::numbers::pi * 1.3;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    x(k, 0) = scale * (0.008 * std::sin(w1 * t) + 0.004 * std::sin(w2 * t + 1.0));
    x(k, 1) = scale * (0.005 * std::sin(w3 * t + 0.5) + 0.002 * std::sin(w4 * t));
    x(k, 2) = scale * (0.008 * w1 * std::cos(w1 * t) + 0.004 * w2 * std::cos(w2 * t + 1.0));
    x(k, 3) = scale * (0.005 * w3 * std::cos(w3 * t + 0.5) + 0.002 * w4 * std::cos(w4 * t));
  }
  return x;
}

// Still for still_s, then large AP/ML motion that starts with zero rate
// (theta = A (1 - cos w t)), so the rate has no jump at the start.
Eigen::MatrixXd StillThenMoving(int n, double dt, double still_s) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, 4);
  const double w_ap = 2 * std::numbers::pi * 0.7, w_ml = 2 * std::numbers::pi * 0.4;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt - still_s;
    if (t < 0) continue;
    x(k, 0) = 0.06 * (1 - std::cos(w_ap * t));
    x(k, 1) = 0.03 * (1 - std::cos(w_ml * t));
    x(k, 2) = 0.06 * w_ap * std::sin(w_ap * t);
    x(k, 3) = 0.03 * w_ml * std::sin(w_ml * t);
  }
  return x;
}

SyntheticSensorSpec LowerBack() {
  SyntheticSensorSpec s;
  s.placement = SensorPlacement::kLowerBack;
  s.height_on_segment = 1.0;
  s.anterior_offset = -0.1;
  s.mounting_pitch_rad = 18.0 * kDegree;
  s.mounting_roll_rad = 4.0 * kDegree;
  s.acceleration_noise_sd = 0.02;
  s.angular_rate_noise_sd = 0.005;
  s.angular_rate_bias = Eigen::Vector3d(0.01, -0.005, 0.008);
  s.seed = 3;
  return s;
}

ImuRecording OneTrial(const ImuSensorRecording& sensor, double dt) {
  ImuRecording rec;
  rec.sample_period = dt;
  rec.trials.push_back(ImuTrial{{sensor}});
  rec.trials[0].sensors[0].height_above_joint_m = 1.0;
  return rec;
}

double CenteredRms(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd e = (a.array() - a.mean()) - (b.array() - b.mean());
  return std::sqrt(e.squaredNorm() / e.size());
}

TEST(SinglePendulum, RecoversApAndMlSway) {
  const double dt = 0.01;
  const Eigen::MatrixXd truth = Sway(6000, dt);
  const ImuSensorRecording sensor = SynthesizeImu(truth, dt, PendulumKind::kSingle, LowerBack());
  const SwayStatesResult r = DeriveSwayStates(OneTrial(sensor, dt));
  ASSERT_EQ(r.model, SwayModel::kSingleInvertedPendulum);
  const Eigen::MatrixXd& x = r.trials[0].states;
  // White-noise floor of the fused angle: sigma_a / g sqrt(dt / 4 tau)
  // (accelerometer, zero-phase halves the variance) ~ 1e-4 rad and gyro
  // sigma_w sqrt(dt tau / 4) ~ 2.5e-4 rad; 0.05 deg = 8.7e-4 rad leaves room
  // for the small-angle coupling of the two planes (theta_AP theta_ML ~ 1e-4).
  EXPECT_LT(CenteredRms(x.col(0), truth.col(0)), 0.05 * kDegree);
  EXPECT_LT(CenteredRms(x.col(1), truth.col(1)), 0.05 * kDegree);
  // Rates: bias-corrected gyro, error = its white noise 0.005 rad/s (+ the
  // bias-estimate error ~ 0.005 / sqrt(6000)); 10 % margin on the SD.
  EXPECT_LT(CenteredRms(x.col(2), truth.col(2)), 1.1 * 0.005);
  EXPECT_LT(CenteredRms(x.col(3), truth.col(3)), 1.1 * 0.005);
  // The gravity alignment removes the mounting: acos(cos 18 deg cos 4 deg)
  // (the angle Ry(18) Rx(4) turns z by), plus the mean posture over the
  // trial (zero for these sinusoids up to 1e-4 rad).
  EXPECT_NEAR(r.trials[0].calibration[0].mounting_tilt_rad,
              std::acos(std::cos(18.0 * kDegree) * std::cos(4.0 * kDegree)), 0.02 * kDegree);
}

TEST(SinglePendulum, UnitsInGAndDegreesPerSecondGiveTheSameStates) {
  const double dt = 0.01;
  const Eigen::MatrixXd truth = Sway(3000, dt);
  SyntheticSensorSpec spec = LowerBack();
  const SwayStatesResult si =
      DeriveSwayStates(OneTrial(SynthesizeImu(truth, dt, PendulumKind::kSingle, spec), dt));
  spec.acceleration_unit = AccelerationUnit::kStandardGravity;
  spec.angular_rate_unit = AngularRateUnit::kDegreesPerSecond;
  const SwayStatesResult other =
      DeriveSwayStates(OneTrial(SynthesizeImu(truth, dt, PendulumKind::kSingle, spec), dt));
  // Only rounding of the two unit conversions differs.
  EXPECT_LT((si.trials[0].states - other.trials[0].states).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(SinglePendulum, GivenAndDetectedStillWindowsBeforeLargeMotion) {
  // 3 s standing still, then leaning up to 7 deg AP and 3.4 deg ML at
  // ~0.26 rad/s: the whole trial is not still, a window in the first 3 s is.
  const double dt = 0.01;
  const Eigen::MatrixXd truth = StillThenMoving(2000, dt, 3.0);
  SyntheticSensorSpec spec = LowerBack();
  const ImuRecording rec = OneTrial(SynthesizeImu(truth, dt, PendulumKind::kSingle, spec), dt);
  EXPECT_THROW(DeriveSwayStates(rec), InvalidInput);

  ImuOptions given;
  given.still.mode = StillWindowMode::kGiven;
  given.still.start_s = 0.5;
  given.still.duration_s = 2.0;
  const SwayStatesResult a = DeriveSwayStates(rec, given);
  EXPECT_EQ(a.trials[0].calibration[0].still_start, 50);
  EXPECT_EQ(a.trials[0].calibration[0].still_length, 200);
  // Truly still window: the removed tilt is the mounting alone. Error:
  // accelerometer noise 0.02 / 9.81 / sqrt(200) = 1.4e-4 rad = 0.008 deg.
  const double mount = std::acos(std::cos(18.0 * kDegree) * std::cos(4.0 * kDegree));
  EXPECT_NEAR(a.trials[0].calibration[0].mounting_tilt_rad, mount, 0.04 * kDegree);
  // Absolute angles (the reference posture is upright here). The small-
  // angle rate map (rate_AP = w_y, exact only at theta_ML = 0) and the
  // projected-angle definitions differ from the Euler angles of the
  // synthesis by O(theta_AP theta_ML) ~ 0.12 x 0.06 rad at the extremes:
  // 0.3 deg RMS bounds it.
  for (int c = 0; c < 2; ++c) {
    const Eigen::VectorXd err = a.trials[0].states.col(c) - truth.col(c);
    EXPECT_LT(std::sqrt(err.squaredNorm() / err.size()), 0.3 * kDegree) << "column " << c;
  }

  ImuOptions detect;
  detect.still.mode = StillWindowMode::kDetect;
  detect.still.duration_s = 2.0;
  const SwayStatesResult b = DeriveSwayStates(rec, detect);
  const SensorCalibration& cal = b.trials[0].calibration[0];
  EXPECT_LE(cal.still_start + cal.still_length, 300);  // inside the still 3 s
  EXPECT_NEAR(cal.mounting_tilt_rad, mount, 0.04 * kDegree);
  // Bias: the mean of 200 noisy samples, SE 0.005 / sqrt(200) = 3.5e-4.
  EXPECT_NEAR(cal.gyro_bias(0), 0.01, 1.5e-3);
  EXPECT_NEAR(cal.gyro_bias(1), -0.005, 1.5e-3);
  EXPECT_NEAR(cal.gyro_bias(2), 0.008, 1.5e-3);
}

TEST(SinglePendulum, JitteredTimestampsAreUsedAndReturned) {
  const double dt = 0.01;
  const Eigen::MatrixXd truth = Sway(3000, dt);
  ImuRecording rec = OneTrial(SynthesizeImu(truth, dt, PendulumKind::kSingle, LowerBack()), dt);
  Eigen::VectorXd t(3000);
  for (int k = 0; k < 3000; ++k) t(k) = 100.0 + k * dt + ((k % 3) - 1) * 0.2 * dt;  // <= 1.4 dt steps
  rec.trials[0].sensors[0].timestamps = t;
  const SwayStatesResult r = DeriveSwayStates(rec);
  EXPECT_EQ(r.trials[0].timestamps, t);
  // The samples were made on a uniform grid, so the jittered steps mis-scale
  // the gyro integration by up to 40 % per step; the accelerometer still
  // anchors the angle (0.1 deg, twice the uniform-time bound).
  EXPECT_LT(CenteredRms(r.trials[0].states.col(0), truth.col(0)), 0.1 * kDegree);
}

}  // namespace
}  // namespace balance::imu
