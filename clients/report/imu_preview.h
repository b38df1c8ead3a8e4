// Local ingest preview of an IMU recording, without a server: the request
// `assess` would send is run through core/imu (DeriveSwayStates, then
// ComputeSwayMeasures on the tilt) so the mounting tilt, gyro bias,
// still-window statistics and sway size can be checked before any upload.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "balance/v1/assess.pb.h"

namespace balance::clients {

struct SensorPreview {
  int trial = 0, sensor = 0;
  std::string placement;
  double mounting_tilt_deg = 0.0;
  double gyro_bias_deg_per_s[3] = {0.0, 0.0, 0.0};
  int still_start = 0, still_samples = 0;
  double still_acc_magnitude_sd = 0.0;  ///< m/s^2
  double still_gyro_rms_deg_per_s = 0.0;
  int saturated_samples = 0;
};

struct TrialPreview {
  int samples = 0;
  double duration_s = 0.0;
  /// SD of the trunk (or whole-body) tilt, deg: AP and ML.
  double sway_sd_ap_deg = 0.0, sway_sd_ml_deg = 0.0;
  /// Prieto et al. 1996 mean velocity of the tilt, deg/s.
  double mean_velocity_deg_per_s = 0.0;
};

struct ImuPreview {
  std::string model;
  std::vector<SensorPreview> sensors;
  std::vector<TrialPreview> trials;
  std::vector<std::string> warnings;
};

/// Throws InputError (with core's message, which names the field) when
/// core/imu rejects the recording.
ImuPreview PreviewImu(const v1::ImuRecording& recording);

void PrintImuPreview(const ImuPreview& preview, std::ostream& out);

}  // namespace balance::clients
