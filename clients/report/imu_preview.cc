#include "clients/report/imu_preview.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <ostream>

#include "clients/io/input_error.h"
#include "clients/report/assess_table.h"
#include "core/common/check.h"
#include "core/imu/sway_measures.h"
#include "core/imu/sway_states.h"
#include "clients/io/text_format.h"

namespace balance::clients {
namespace {


Eigen::MatrixXd RowMajorN3(const google::protobuf::RepeatedField<double>& v) {
  const Eigen::Index n = v.size() / 3;
  Eigen::MatrixXd m(n, 3);
  for (Eigen::Index r = 0; r < n; ++r) {
    for (Eigen::Index c = 0; c < 3; ++c) m(r, c) = v.Get(static_cast<int>(r * 3 + c));
  }
  return m;
}

// The proto enums mirror core/imu's enums value for value (assess.proto).
imu::ImuRecording ToCore(const v1::ImuRecording& in) {
  imu::ImuRecording out;
  out.sample_period = in.sample_period_s();
  out.hip_height_m = in.hip_height_m();
  for (const v1::ImuTrial& t : in.trials()) {
    imu::ImuTrial& trial = out.trials.emplace_back();
    for (const v1::ImuSensor& s : t.sensors()) {
      imu::ImuSensorRecording& sensor = trial.sensors.emplace_back();
      sensor.placement = static_cast<imu::SensorPlacement>(s.placement());
      if (s.up_axis() != v1::SENSOR_AXIS_UNSPECIFIED) sensor.axes.up = static_cast<imu::SensorAxis>(s.up_axis());
      if (s.anterior_axis() != v1::SENSOR_AXIS_UNSPECIFIED) {
        sensor.axes.anterior = static_cast<imu::SensorAxis>(s.anterior_axis());
      }
      sensor.acceleration_unit = static_cast<imu::AccelerationUnit>(s.acceleration_unit());
      sensor.angular_rate_unit = static_cast<imu::AngularRateUnit>(s.angular_rate_unit());
      sensor.acceleration = RowMajorN3(s.acceleration());
      sensor.angular_rate = RowMajorN3(s.angular_rate());
      sensor.height_above_joint_m = s.height_above_joint_m();
    }
  }
  return out;
}

imu::ImuOptions ToCoreOptions(const v1::ImuRecording& in) {
  imu::ImuOptions options;
  const v1::StillWindow& w = in.still_window();
  options.still.mode = w.mode() == v1::StillWindow::MODE_GIVEN    ? imu::StillWindowMode::kGiven
                       : w.mode() == v1::StillWindow::MODE_DETECT ? imu::StillWindowMode::kDetect
                                                                  : imu::StillWindowMode::kWholeTrial;
  options.still.start_s = w.start_s();
  if (w.duration_s() > 0) options.still.duration_s = w.duration_s();
  options.still.fail_if_not_still = !w.allow_not_still();
  if (in.fusion_time_constant_s() > 0) options.fusion.time_constant_s = in.fusion_time_constant_s();
  return options;
}

double Sd(const Eigen::VectorXd& x) {
  return std::sqrt((x.array() - x.mean()).square().sum() / static_cast<double>(x.size()));
}

}  // namespace

ImuPreview PreviewImu(const v1::ImuRecording& recording) {
  ImuPreview preview;
  try {
    const imu::ImuRecording core = ToCore(recording);
    const imu::SwayStatesResult states = imu::DeriveSwayStates(core, ToCoreOptions(recording));
    preview.model = Lower(imu::ToString(states.model));
    for (size_t t = 0; t < states.trials.size(); ++t) {
      const imu::SwayTrialStates& trial = states.trials[t];
      for (size_t s = 0; s < trial.calibration.size(); ++s) {
        const imu::SensorCalibration& c = trial.calibration[s];
        SensorPreview p;
        p.trial = static_cast<int>(t);
        p.sensor = static_cast<int>(s);
        p.placement = Lower(imu::ToString(core.trials[t].sensors[s].placement));
        p.mounting_tilt_deg = c.mounting_tilt_rad * kDegreesPerRadian;
        for (int i = 0; i < 3; ++i) p.gyro_bias_deg_per_s[i] = c.gyro_bias(i) * kDegreesPerRadian;
        p.still_start = c.still_start;
        p.still_samples = c.still_length;
        p.still_acc_magnitude_sd = c.still_acceleration_magnitude_sd;
        p.still_gyro_rms_deg_per_s = c.still_angular_rate_rms * kDegreesPerRadian;
        p.saturated_samples = c.saturated_samples;
        preview.sensors.push_back(p);
      }
      // Whole-body (one sensor) or trunk (the upper sensor of two) tilt.
      const Eigen::MatrixXd& tilt = trial.segment_tilt.size() == 1 ? trial.segment_tilt[0]
                                    : imu::IsUpperBodyPlacement(core.trials[t].sensors[0].placement)
                                        ? trial.segment_tilt[0]
                                        : trial.segment_tilt[1];
      const Eigen::MatrixXd ap_ml = tilt.leftCols(2) * kDegreesPerRadian;
      const imu::SwayMeasures m = imu::ComputeSwayMeasures(ap_ml, recording.sample_period_s());
      TrialPreview tp;
      tp.samples = static_cast<int>(ap_ml.rows());
      tp.duration_s = m.duration_s;
      tp.sway_sd_ap_deg = Sd(ap_ml.col(0));
      tp.sway_sd_ml_deg = Sd(ap_ml.col(1));
      tp.mean_velocity_deg_per_s = m.resultant.mean_velocity;
      preview.trials.push_back(tp);
    }
    for (const imu::ImuWarning& w : states.warnings) preview.warnings.push_back(w.message);
  } catch (const InvalidInput& error) {
    throw InputError(std::string("imu: ") + error.what());
  }
  return preview;
}

void PrintImuPreview(const ImuPreview& p, std::ostream& out) {
  out << "model  " << p.model << " (local preview, no server)\n\n";
  out << "trial  sensor  placement   mounting_tilt_deg  gyro_bias_deg/s (x, y, z)  still_start  still_samples"
         "  still_|a|_sd_m/s^2  still_gyro_rms_deg/s  saturated\n";
  for (const SensorPreview& s : p.sensors) {
    char line[256];
    std::snprintf(line, sizeof line, "%-5d  %-6d  %-10s  %17s  %25s  %11d  %13d  %18s  %20s  %9d\n", s.trial + 1,
                  s.sensor + 1, s.placement.c_str(), FormatNumber(s.mounting_tilt_deg).c_str(),
                  (FormatNumber(s.gyro_bias_deg_per_s[0], 3) + ", " + FormatNumber(s.gyro_bias_deg_per_s[1], 3) +
                   ", " + FormatNumber(s.gyro_bias_deg_per_s[2], 3))
                      .c_str(),
                  s.still_start, s.still_samples, FormatNumber(s.still_acc_magnitude_sd, 3).c_str(),
                  FormatNumber(s.still_gyro_rms_deg_per_s, 3).c_str(), s.saturated_samples);
    out << line;
  }
  out << "\ntrial  samples  duration_s  sway_sd_ap_deg  sway_sd_ml_deg  mean_velocity_deg/s\n";
  for (size_t t = 0; t < p.trials.size(); ++t) {
    const TrialPreview& tp = p.trials[t];
    char line[192];
    std::snprintf(line, sizeof line, "%-5zu  %7d  %10s  %14s  %14s  %19s\n", t + 1, tp.samples,
                  FormatNumber(tp.duration_s).c_str(), FormatNumber(tp.sway_sd_ap_deg).c_str(),
                  FormatNumber(tp.sway_sd_ml_deg).c_str(), FormatNumber(tp.mean_velocity_deg_per_s).c_str());
    out << line;
  }
  out << "\nWarnings";
  if (p.warnings.empty()) out << ": none";
  out << "\n";
  for (const std::string& w : p.warnings) out << "  " << w << "\n";
}

}  // namespace balance::clients
