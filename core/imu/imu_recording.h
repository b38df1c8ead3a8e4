// Body-worn IMU recordings as the service receives them: per trial, one or
// two sensors, each with accelerometer (specific force) and gyroscope
// samples in the sensor's own frame and explicit units. Units are never
// guessed: kUnspecified is rejected.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace balance::imu {

/// Standard gravity (m/s^2), used only to convert accelerometer samples in g.
inline constexpr double kStandardGravityMps2 = 9.80665;

enum class AccelerationUnit {
  kUnspecified = 0,
  kMetersPerSecondSquared,
  kStandardGravity,  ///< multiples of g = 9.80665 m/s^2
};

enum class AngularRateUnit {
  kUnspecified = 0,
  kRadiansPerSecond,
  kDegreesPerSecond,
};

/// Body segment the sensor is strapped to. kLowerBack, kPelvis and kTrunk
/// are upper-body placements (whole-body sway with one sensor, link 2 of the
/// double inverted pendulum with two); kShank and kThigh are lower-body
/// placements (link 1: legs with locked knees).
enum class SensorPlacement {
  kUnspecified = 0,
  kLowerBack,
  kPelvis,
  kTrunk,
  kShank,
  kThigh,
};

/// A signed sensor axis.
enum class SensorAxis {
  kUnspecified = 0,
  kPlusX,
  kMinusX,
  kPlusY,
  kMinusY,
  kPlusZ,
  kMinusZ,
};

/// Which sensor axes point roughly upward along the segment and roughly
/// anterior (forward) when the subject stands upright. The still-period
/// alignment corrects tilts of any size about these nominal axes (gravity
/// fixes pitch and roll); the heading about the vertical cannot be seen by
/// gravity and is taken from `anterior`. The segment frame is x anterior,
/// y left, z up (right-handed). Defaults: an Xsens MTw on the lower back
/// (X up, Z out of the back, i.e. posterior).
struct SensorAxes {
  SensorAxis up = SensorAxis::kPlusX;
  SensorAxis anterior = SensorAxis::kMinusZ;
};

/// One sensor of one trial.
struct ImuSensorRecording {
  SensorPlacement placement = SensorPlacement::kUnspecified;
  SensorAxes axes;
  AccelerationUnit acceleration_unit = AccelerationUnit::kUnspecified;
  AngularRateUnit angular_rate_unit = AngularRateUnit::kUnspecified;
  /// N x 3 specific force (what an accelerometer measures: acceleration
  /// minus gravity, so +1 g upward at rest), sensor frame.
  Eigen::MatrixXd acceleration;
  /// N x 3 angular rate, sensor frame.
  Eigen::MatrixXd angular_rate;
  /// Optional sample times (s), N entries: strictly increasing with no step
  /// above 1.5 sample periods. Empty: uniform at the recording's period.
  Eigen::VectorXd timestamps;
  /// Sensor height along the segment above its lower joint (m): the ankle
  /// for a lower-body sensor or a single sensor (whole-body pendulum), the
  /// hip for the upper sensor of two. > 0 turns on the lever-arm
  /// compensation of the accelerometer (docs/imu.md); 0 = not compensated.
  double height_above_joint_m = 0.0;
  /// Optional N x 3 magnetometer samples; accepted and ignored (indoor
  /// fields are too disturbed for heading, and tilt does not need it).
  Eigen::MatrixXd magnetic_field;
};

/// The sensors of one trial, sampled synchronously (same N, row t of every
/// sensor at the same instant).
struct ImuTrial {
  std::vector<ImuSensorRecording> sensors;
};

struct ImuRecording {
  std::vector<ImuTrial> trials;
  /// Nominal sample period (s): the step when timestamps are absent and the
  /// reference of the gap check when they are present.
  double sample_period = 0.01;
  /// Ankle-to-hip height (m) of the subject, for the lever-arm compensation
  /// of the upper sensor of two (the hip's own acceleration); 0 = none.
  double hip_height_m = 0.0;
};

const char* ToString(AccelerationUnit unit);
const char* ToString(AngularRateUnit unit);
const char* ToString(SensorPlacement placement);
const char* ToString(SensorAxis axis);

/// True for kLowerBack, kPelvis and kTrunk.
bool IsUpperBodyPlacement(SensorPlacement placement);
/// True for kShank and kThigh.
bool IsLowerBodyPlacement(SensorPlacement placement);

/// Unit vector of a signed axis in sensor coordinates (zero for kUnspecified).
Eigen::Vector3d AxisVector(SensorAxis axis);

/// Rotation R with v_segment = R v_sensor for the nominal axes (no tilt).
/// @throws InvalidInput (argument `argument`) unless both axes are given and
///         perpendicular.
Eigen::Matrix3d NominalSensorToSegment(const SensorAxes& axes, const std::string& argument);

}  // namespace balance::imu
