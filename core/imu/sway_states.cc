#include "core/imu/sway_states.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <tuple>

#include "core/common/check.h"
#include "core/common/parallel_for.h"
#include "core/imu/sensor_alignment.h"
#include "core/imu/tilt_fusion.h"

namespace balance::imu {
namespace {

constexpr const char* kDeriveSwayStates = "DeriveSwayStates";

std::string SensorPath(int trial, int sensor) {
  return "trials[" + std::to_string(trial) + "].sensors[" + std::to_string(sensor) + "]";
}

// First row with a non-finite entry, or -1.
Eigen::Index FirstNonFiniteRow(const Eigen::MatrixXd& m) {
  // x - x is 0 for finite x and NaN otherwise, so one vectorised sum finds
  // any (allFinite's early-exit loop is not vectorised); rows only on failure.
  if ((m.array() - m.array()).sum() == 0.0) return -1;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (!m.row(r).allFinite()) return r;
  }
  return -1;
}

// One sensor's samples in SI units: the recording's own matrices when they
// are in m/s^2 and rad/s (no copy), converted copies otherwise.
struct SiSamples {
  SiSamples() = default;
  SiSamples(const SiSamples&) = delete;  // points into itself
  SiSamples& operator=(const SiSamples&) = delete;

  const Eigen::MatrixXd* acceleration = nullptr;  // m/s^2
  const Eigen::MatrixXd* angular_rate = nullptr;  // rad/s
  Eigen::VectorXd step;                           // step(k) = t_k - t_{k-1}
  Eigen::MatrixXd converted_acceleration, converted_angular_rate;
};

// Checks one sensor and converts it to SI units.
void CheckAndConvert(const ImuSensorRecording& s, const std::string& path, double sample_period,
                     const ImuOptions& options, SiSamples* out) {
  Require(s.placement != SensorPlacement::kUnspecified &&
              (IsUpperBodyPlacement(s.placement) || IsLowerBodyPlacement(s.placement)),
          kDeriveSwayStates, Argument(path + ".placement"), "must be a known SensorPlacement");
  Require(s.acceleration_unit == AccelerationUnit::kMetersPerSecondSquared ||
              s.acceleration_unit == AccelerationUnit::kStandardGravity,
          kDeriveSwayStates, Argument(path + ".acceleration_unit"), "must be M_PER_S2 or G (never guessed)");
  Require(s.angular_rate_unit == AngularRateUnit::kRadiansPerSecond ||
              s.angular_rate_unit == AngularRateUnit::kDegreesPerSecond,
          kDeriveSwayStates, Argument(path + ".angular_rate_unit"), "must be RAD_PER_S or DEG_PER_S (never guessed)");
  const Eigen::Index n = s.acceleration.rows();
  Require(s.acceleration.cols() == 3, kDeriveSwayStates, Argument(path + ".acceleration"), "must have 3 columns");
  Require(s.angular_rate.cols() == 3, kDeriveSwayStates, Argument(path + ".angular_rate"), "must have 3 columns");
  Require(n >= options.min_samples_per_trial, kDeriveSwayStates, Argument(path + ".acceleration"), "has ", n,
          " samples; at least options.min_samples_per_trial = ", options.min_samples_per_trial,
          " are needed");
  Require(s.angular_rate.rows() == n, kDeriveSwayStates, Argument(path + ".angular_rate"), "has ",
          s.angular_rate.rows(), " rows; acceleration has ", n);
  const Eigen::Index bad_acc = FirstNonFiniteRow(s.acceleration);
  Require(bad_acc < 0, kDeriveSwayStates, Argument(path + ".acceleration"), "row ", bad_acc,
          " is not finite (NaN or Inf)");
  const Eigen::Index bad_gyro = FirstNonFiniteRow(s.angular_rate);
  Require(bad_gyro < 0, kDeriveSwayStates, Argument(path + ".angular_rate"), "row ", bad_gyro,
          " is not finite (NaN or Inf)");
  if (s.magnetic_field.size() > 0) {
    Require(s.magnetic_field.rows() == n && s.magnetic_field.cols() == 3, kDeriveSwayStates,
            Argument(path + ".magnetic_field"), "must be empty or N x 3 like acceleration");
  }
  Require(std::isfinite(s.height_above_joint_m) && s.height_above_joint_m >= 0.0 &&
              s.height_above_joint_m <= 3.0,
          kDeriveSwayStates, Argument(path + ".height_above_joint_m"), "must be in [0, 3] m (0: not compensated)");
  out->acceleration = &s.acceleration;
  if (s.acceleration_unit == AccelerationUnit::kStandardGravity) {
    out->converted_acceleration = s.acceleration * kStandardGravityMps2;
    out->acceleration = &out->converted_acceleration;
  }
  out->angular_rate = &s.angular_rate;
  if (s.angular_rate_unit == AngularRateUnit::kDegreesPerSecond) {
    out->converted_angular_rate = s.angular_rate * (std::numbers::pi / 180.0);
    out->angular_rate = &out->converted_angular_rate;
  }
  out->step = Eigen::VectorXd::Constant(n, sample_period);
  out->step(0) = 0.0;
  if (s.timestamps.size() == 0) return;
  const Argument time_arg(path + ".timestamps");
  Require(s.timestamps.size() == n, kDeriveSwayStates, time_arg, "has ", s.timestamps.size(),
          " entries; acceleration has ", n, " rows");
  for (Eigen::Index k = 0; k < n; ++k) {
    Require(std::isfinite(s.timestamps(k)), kDeriveSwayStates, time_arg, "row ", k, " is not finite");
    if (k == 0) continue;
    const double dt = s.timestamps(k) - s.timestamps(k - 1);
    Require(dt > 0.0, kDeriveSwayStates, time_arg, "row ", k, " is not after row ", k - 1,
            " (timestamps must be strictly increasing)");
    Require(dt <= 1.5 * sample_period, kDeriveSwayStates, time_arg, "row ", k, " follows row ", k - 1,
            " after more than 1.5 sample periods (gap)");
    out->step(k) = dt;
  }
}

// The sample times of a sensor: its timestamps, or k * sample_period.
Eigen::VectorXd SampleTimes(const ImuSensorRecording& s, double sample_period) {
  if (s.timestamps.size() > 0) return s.timestamps;
  const Eigen::Index n = s.acceleration.rows();
  return Eigen::VectorXd::LinSpaced(n, 0.0, sample_period * static_cast<double>(n - 1));
}

int CountSaturatedRows(const Eigen::MatrixXd& m, double full_scale, double tolerance,
                       Eigen::Index* first) {
  const double limit = (1.0 - tolerance) * full_scale;
  int count = 0;
  *first = -1;
  // The usual case in one vectorised pass (the samples are finite here).
  if (m.size() == 0 || m.cwiseAbs().maxCoeff() < limit) return 0;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (m.row(r).cwiseAbs().maxCoeff() >= limit) {
      if (count == 0) *first = r;
      ++count;
    }
  }
  return count;
}

struct StillWindow {
  int start = 0, length = 0;
};

StillWindow ChooseStillWindow(const SiSamples& si, double sample_period,
                              const StillWindowOptions& o, int trial) {
  const int n = static_cast<int>(si.acceleration->rows());
  const Argument trial_arg("trials", trial);
  if (o.mode == StillWindowMode::kWholeTrial) {
    Require(n >= o.min_samples, kDeriveSwayStates, trial_arg, "has ", n,
            " samples; the still window needs options.still.min_samples = ", o.min_samples);
    return {0, n};
  }
  const int length = static_cast<int>(std::lround(o.duration_s / sample_period));
  Require(length >= o.min_samples, kDeriveSwayStates, Argument("options.still.duration_s"), "gives ", length,
          " samples; at least options.still.min_samples = ", o.min_samples, " are needed");
  if (o.mode == StillWindowMode::kGiven) {
    const int start = static_cast<int>(std::lround(o.start_s / sample_period));
    Require(start + length <= n, kDeriveSwayStates, Argument("options.still"), "window ends at sample ",
            start + length, " beyond trial ", trial, " (", n, " samples)");
    return {start, length};
  }
  Require(length <= n, kDeriveSwayStates, Argument("options.still.duration_s"), "gives ", length,
          " samples; trial ", trial, " has ", n);
  return {DetectStillWindowStart(*si.angular_rate, length), length};
}

struct TrialLayout {
  SwayModel model;
  int lower = -1, upper = -1;
};

TrialLayout ClassifyTrial(const ImuTrial& trial, int index) {
  const Argument arg = Argument("trials", index).Member("sensors");
  const int count = static_cast<int>(trial.sensors.size());
  Require(count == 1 || count == 2, kDeriveSwayStates, arg, "has ", count,
          " sensors; one (upper body) or two (lower + upper body) are supported");
  TrialLayout layout;
  for (int j = 0; j < count; ++j) {
    const SensorPlacement p = trial.sensors[j].placement;
    if (IsUpperBodyPlacement(p)) {
      Require(layout.upper < 0, kDeriveSwayStates, arg, "has two upper-body sensors; one lower-body sensor is needed");
      layout.upper = j;
    } else if (IsLowerBodyPlacement(p)) {
      Require(layout.lower < 0, kDeriveSwayStates, arg, "has two lower-body sensors");
      layout.lower = j;
    } else {
      Require(false, kDeriveSwayStates, Argument(SensorPath(index, j) + ".placement"),
              "must be a known SensorPlacement");
    }
  }
  Require(layout.upper >= 0, kDeriveSwayStates, arg, "needs an upper-body sensor (LOWER_BACK, PELVIS or TRUNK)");
  layout.model = count == 1 ? SwayModel::kSingleInvertedPendulum : SwayModel::kDoubleInvertedPendulum;
  return layout;
}

struct DerivedTrial {
  SwayTrialStates states;
  std::vector<ImuWarning> warnings;
};

// Units, checks, saturation, still-window calibration and the segment-frame
// specific force and bias-free rate of sensor j of trial i.
struct CalibratedSensor {
  SensorCalibration calibration;
  Eigen::MatrixXd force, rate;  // N x 3, segment frame
  Eigen::VectorXd step;
};

// Row k of the result is R v_k for row v_k of an N x 3 matrix, i.e. v R^T,
// as three column combinations (a GEMM call for an inner size of 3 spends
// its time packing).
Eigen::MatrixXd RotateRows(const Eigen::Ref<const Eigen::MatrixXd>& v, const Eigen::Matrix3d& r) {
  Eigen::MatrixXd out(v.rows(), 3);
  for (int j = 0; j < 3; ++j) {
    out.col(j) = r(j, 0) * v.col(0) + r(j, 1) * v.col(1) + r(j, 2) * v.col(2);
  }
  return out;
}

CalibratedSensor CalibrateSensor(const ImuSensorRecording& sensor, int i, int j, Eigen::Index n,
                                 double dt, const ImuOptions& options,
                                 std::vector<ImuWarning>* warnings) {
  const std::string path = SensorPath(i, j);
  SiSamples si;
  CheckAndConvert(sensor, path, dt, options, &si);
  Require(si.acceleration->rows() == n, kDeriveSwayStates, Argument(path + ".acceleration"), "has ",
          si.acceleration->rows(), " samples; sensors[0] of the trial has ", n,
          " (sensors must be sampled together)");
  const Eigen::Matrix3d nominal = NominalSensorToSegment(sensor.axes, path + ".axes");
  if (sensor.magnetic_field.size() > 0) {
    warnings->push_back({ImuWarningCode::kMagnetometerIgnored, i, j,
                         path + ".magnetic_field is ignored (tilt needs no heading)"});
  }

  CalibratedSensor out;
  SensorCalibration& cal = out.calibration;
  Eigen::Index first_acc = -1, first_gyro = -1;
  const SaturationOptions& sat = options.saturation;
  const int acc_sat = CountSaturatedRows(*si.acceleration, sat.acceleration_full_scale,
                                         sat.relative_tolerance, &first_acc);
  const int gyro_sat = CountSaturatedRows(*si.angular_rate, sat.angular_rate_full_scale,
                                          sat.relative_tolerance, &first_gyro);
  cal.saturated_samples = acc_sat + gyro_sat;
  for (const auto& [count, first_row, field] :
       {std::tuple{acc_sat, first_acc, ".acceleration"},
        std::tuple{gyro_sat, first_gyro, ".angular_rate"}}) {
    if (count == 0) continue;
    const std::string rule = "has " + std::to_string(count) +
                             " rows at full scale (saturated), first at row " +
                             std::to_string(first_row);
    Require(!sat.fail_on_saturation, kDeriveSwayStates, Argument(path + field), rule);
    warnings->push_back({ImuWarningCode::kSaturation, i, j, path + field + " " + rule});
  }

  const StillWindow window = ChooseStillWindow(si, dt, options.still, i);
  const StillnessStatistics still =
      ComputeStillness(*si.acceleration, *si.angular_rate, window.start, window.length);
  const bool acc_still =
      still.acceleration_magnitude_sd <= options.still.max_acceleration_magnitude_sd;
  const bool gyro_still = still.angular_rate_rms <= options.still.max_angular_rate_rms;
  if (!acc_still || !gyro_still) {
    std::ostringstream rule;
    rule << "still window (samples " << window.start << " to "
         << window.start + window.length - 1 << ") is not still: "
         << (acc_still ? "" : "SD of |acceleration| above options.still.max_acceleration_magnitude_sd")
         << (!acc_still && !gyro_still ? " and " : "")
         << (gyro_still ? "" : "angular-rate RMS above options.still.max_angular_rate_rms");
    Require(!options.still.fail_if_not_still, kDeriveSwayStates, Argument(path), rule.str());
    warnings->push_back({ImuWarningCode::kStillWindowNotStill, i, j, path + " " + rule.str()});
  }
  Require(still.mean_acceleration.norm() > 0.1 * kStandardGravityMps2, kDeriveSwayStates,
          Argument(path + ".acceleration"),
          "mean over the still window is far below 1 g; gravity direction undefined");
  cal.sensor_to_segment = AlignToGravity(nominal, still.mean_acceleration);
  cal.mounting_tilt_rad = MountingTiltAngle(nominal, cal.sensor_to_segment);
  cal.gyro_bias = still.mean_angular_rate;
  cal.still_start = window.start;
  cal.still_length = window.length;
  cal.still_acceleration_magnitude_sd = still.acceleration_magnitude_sd;
  cal.still_angular_rate_rms = still.angular_rate_rms;

  out.force = RotateRows(*si.acceleration, cal.sensor_to_segment);
  out.rate = RotateRows(si.angular_rate->rowwise() - cal.gyro_bias.transpose(), cal.sensor_to_segment);
  const Eigen::Vector3d residual =
      ResidualGyroBias(out.force, out.rate, si.step, window.start, window.length);
  out.rate.rowwise() -= residual.transpose();
  cal.gyro_bias += cal.sensor_to_segment.transpose() * residual;
  out.step = std::move(si.step);
  return out;
}

// Trial i: every sensor calibrated, its linear acceleration removed
// (lever-arm compensation), its tilt fused, the states assembled.
DerivedTrial DeriveTrial(const ImuRecording& recording, int i, const TrialLayout& first,
                         const ImuOptions& options) {
  const ImuTrial& trial = recording.trials[static_cast<size_t>(i)];
  const TrialLayout layout = ClassifyTrial(trial, i);
  Require(layout.model == first.model && layout.upper == first.upper, kDeriveSwayStates,
          Argument("trials", i).Member("sensors"), "must have the layout of trials[0]");
  DerivedTrial result;
  SwayTrialStates& out = result.states;
  const double dt = recording.sample_period;
  const Eigen::Index n = trial.sensors[0].acceleration.rows();
  std::vector<CalibratedSensor> sensors;
  sensors.reserve(trial.sensors.size());
  for (int j = 0; j < static_cast<int>(trial.sensors.size()); ++j) {
    sensors.push_back(CalibrateSensor(trial.sensors[j], i, j, n, dt, options, &result.warnings));
    if (j == 0) out.timestamps = SampleTimes(trial.sensors[0], dt);
  }
  const int lower = layout.lower >= 0 ? layout.lower : layout.upper;
  const Eigen::MatrixXd lower_alpha =
      AngularAcceleration(sensors[lower].rate, sensors[lower].step, options.fusion);
  for (int j = 0; j < static_cast<int>(trial.sensors.size()); ++j) {
    CalibratedSensor& c = sensors[j];
    const double h = trial.sensors[j].height_above_joint_m;
    const bool upper_of_two = layout.model == SwayModel::kDoubleInvertedPendulum && j == layout.upper;
    if (h > 0.0 || (upper_of_two && recording.hip_height_m > 0.0)) {
      if (j == lower) {
        c.force -= LeverArmAcceleration(lower_alpha, c.rate, h);
      } else {
        c.force -= LeverArmAcceleration(AngularAcceleration(c.rate, c.step, options.fusion), c.rate, h);
      }
      if (upper_of_two) {
        c.force -= LeverArmAcceleration(lower_alpha, sensors[lower].rate, recording.hip_height_m);
      }
    }
    out.segment_tilt.push_back(FuseTilt(c.force, c.rate, c.step, options.fusion));
    out.calibration.push_back(c.calibration);
  }
  if (layout.model == SwayModel::kSingleInvertedPendulum) {
    out.states = out.segment_tilt[layout.upper];
  } else {
    const Eigen::MatrixXd& lower_tilt = out.segment_tilt[layout.lower];
    const Eigen::MatrixXd& upper_tilt = out.segment_tilt[layout.upper];
    out.states.resize(n, 4);
    out.states.col(0) = lower_tilt.col(0);
    out.states.col(1) = upper_tilt.col(0) - lower_tilt.col(0);
    out.states.col(2) = lower_tilt.col(2);
    out.states.col(3) = upper_tilt.col(2) - lower_tilt.col(2);
  }
  return result;
}

}  // namespace

const char* ToString(SwayModel model) {
  switch (model) {
    case SwayModel::kSingleInvertedPendulum: return "SINGLE_INVERTED_PENDULUM";
    case SwayModel::kDoubleInvertedPendulum: return "DOUBLE_INVERTED_PENDULUM";
  }
  return "UNKNOWN";
}

const char* ToString(ImuWarningCode code) {
  switch (code) {
    case ImuWarningCode::kSaturation: return "SATURATION";
    case ImuWarningCode::kStillWindowNotStill: return "STILL_WINDOW_NOT_STILL";
    case ImuWarningCode::kMagnetometerIgnored: return "MAGNETOMETER_IGNORED";
  }
  return "UNKNOWN";
}

std::string SwayStatesSummary::BriefReport() const {
  std::ostringstream out;
  out << ToString(model) << ": " << num_trials << " trial(s), " << num_sensors
      << " sensor(s) per trial, " << total_samples << " samples; largest mounting tilt "
      << max_mounting_tilt_rad * 180.0 / std::numbers::pi << " deg, largest gyro bias "
      << max_gyro_bias_norm << " rad/s; " << num_warnings << " warning(s).";
  return out.str();
}

SwayStatesResult DeriveSwayStates(const ImuRecording& recording, const ImuOptions& options) {
  std::string error;
  Require(options.IsValid(&error), kDeriveSwayStates, Argument("options"), error);
  const double dt = recording.sample_period;
  Require(std::isfinite(dt) && dt > 0.0 && dt <= 1.0, kDeriveSwayStates, Argument("sample_period"),
          "must be in (0, 1] s");
  Require(!recording.trials.empty(), kDeriveSwayStates, Argument("trials"), "must not be empty");
  Require(std::isfinite(recording.hip_height_m) && recording.hip_height_m >= 0.0 &&
              recording.hip_height_m <= 3.0,
          kDeriveSwayStates, Argument("hip_height_m"), "must be in [0, 3] m (0: not compensated)");

  SwayStatesResult result;
  const TrialLayout first = ClassifyTrial(recording.trials[0], 0);
  result.model = first.model;
  result.state_names = first.model == SwayModel::kSingleInvertedPendulum
                           ? std::vector<std::string>{"theta_ap", "theta_ml", "theta_ap_rate",
                                                      "theta_ml_rate"}
                           : std::vector<std::string>{"q1", "q2", "q1_rate", "q2_rate"};
  SwayStatesSummary& summary = result.summary;
  summary.model = first.model;
  summary.num_trials = static_cast<int>(recording.trials.size());
  summary.num_sensors = static_cast<int>(recording.trials[0].sensors.size());

  // Trials are independent: each fills its own slot, and the lowest
  // failing trial's error is the one thrown, as in a serial loop.
  std::vector<DerivedTrial> trials(recording.trials.size());
  ParallelFor(summary.num_trials, options.threads, [&](int i) {
    trials[static_cast<size_t>(i)] = DeriveTrial(recording, i, first, options);
  });
  result.trials.reserve(trials.size());
  for (DerivedTrial& t : trials) {
    for (const SensorCalibration& cal : t.states.calibration) {
      summary.max_mounting_tilt_rad = std::max(summary.max_mounting_tilt_rad, cal.mounting_tilt_rad);
      summary.max_gyro_bias_norm = std::max(summary.max_gyro_bias_norm, cal.gyro_bias.norm());
    }
    summary.total_samples += static_cast<long>(t.states.states.rows());
    for (ImuWarning& w : t.warnings) result.warnings.push_back(std::move(w));
    result.trials.push_back(std::move(t.states));
  }
  summary.num_warnings = static_cast<int>(result.warnings.size());
  return result;
}

}  // namespace balance::imu
