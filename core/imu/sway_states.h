// From IMU recordings to the sway states of the balance models (docs/imu.md):
//  - one upper-body sensor (lower back, pelvis or trunk): whole-body sway as
//    a single inverted pendulum, states [theta_AP, theta_ML, rate_AP, rate_ML];
//  - a lower-body sensor (shank or thigh) plus an upper-body sensor: the
//    double inverted pendulum of Lee, Zhang & Hogan 2021 (Fig. 3) in the
//    sagittal plane, states [q1, q2, q1dot, q2dot] in core/control's order:
//    q1 = lower-body tilt (ankle angle with the feet flat),
//    q2 = trunk tilt - lower-body tilt (hip angle), both positive forward.
// Per trial and sensor: units converted, timestamps checked, saturation
// flagged, mounting rotation and gyro bias from the still window, then the
// complementary filter of tilt_fusion.h.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/imu/imu_options.h"
#include "core/imu/imu_recording.h"

namespace balance::imu {

enum class SwayModel {
  kSingleInvertedPendulum = 0,  ///< one upper-body sensor
  kDoubleInvertedPendulum,      ///< lower-body + upper-body sensor
};
const char* ToString(SwayModel model);

enum class ImuWarningCode {
  kSaturation = 0,        ///< samples at full scale (SaturationOptions)
  kStillWindowNotStill,   ///< still window above a threshold (fail_if_not_still = false)
  kMagnetometerIgnored,   ///< magnetometer samples were given and not used
};
const char* ToString(ImuWarningCode code);

struct ImuWarning {
  ImuWarningCode code = ImuWarningCode::kSaturation;
  int trial = -1;   ///< index into recording.trials
  int sensor = -1;  ///< index into trials[trial].sensors
  /// Names the field ("trials[0].sensors[1].acceleration") and the rule;
  /// counts and row indices only, never sample values.
  std::string message;
};

/// What the still window gave for one sensor of one trial.
struct SensorCalibration {
  /// v_segment = sensor_to_segment v_sensor (segment: x anterior, y left, z up).
  Eigen::Matrix3d sensor_to_segment = Eigen::Matrix3d::Identity();
  /// Angle between the nominal up axis and the measured vertical (rad).
  double mounting_tilt_rad = 0.0;
  /// Gyro bias in sensor coordinates (rad/s), subtracted from every sample.
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  int still_start = 0;   ///< first sample of the still window
  int still_length = 0;  ///< samples in the still window
  double still_acceleration_magnitude_sd = 0.0;  ///< m/s^2
  double still_angular_rate_rms = 0.0;           ///< rad/s
  int saturated_samples = 0;  ///< rows with a component at full scale
};

struct SwayTrialStates {
  /// N x 4: [theta_AP, theta_ML, rate_AP, rate_ML] (single) or
  /// [q1, q2, q1dot, q2dot] (double); rad and rad/s.
  Eigen::MatrixXd states;
  /// N sample times (s): the first sensor's timestamps, or k * sample_period.
  Eigen::VectorXd timestamps;
  /// Per sensor (same order as the input): N x 4 segment tilt
  /// [theta_AP, theta_ML, rate_AP, rate_ML].
  std::vector<Eigen::MatrixXd> segment_tilt;
  std::vector<SensorCalibration> calibration;
};

struct SwayStatesSummary {
  SwayModel model = SwayModel::kSingleInvertedPendulum;
  int num_trials = 0;
  int num_sensors = 0;
  long total_samples = 0;
  double max_mounting_tilt_rad = 0.0;
  double max_gyro_bias_norm = 0.0;  ///< rad/s
  int num_warnings = 0;
  /// One-paragraph human-readable account (no sample values).
  std::string BriefReport() const;
};

struct SwayStatesResult {
  SwayModel model = SwayModel::kSingleInvertedPendulum;
  /// "theta_ap", "theta_ml", "theta_ap_rate", "theta_ml_rate" or
  /// "q1", "q2", "q1_rate", "q2_rate".
  std::vector<std::string> state_names;
  std::vector<SwayTrialStates> trials;
  std::vector<ImuWarning> warnings;
  SwayStatesSummary summary;
};

/// Every trial must have the same sensor layout: one upper-body sensor, or
/// one lower-body and one upper-body sensor (either order).
/// @throws InvalidInput naming the argument ("options.still",
///         "sample_period", "trials[i].sensors[j].timestamps",
///         "trials[i].sensors[j].acceleration_unit", ...) and, for row
///         checks, the first offending row index; never a sample value.
SwayStatesResult DeriveSwayStates(const ImuRecording& recording, const ImuOptions& options = {});

}  // namespace balance::imu
