// AssessBalance -> core/imu (IMU alignment, tilt fusion, sway states; the
// sway measures of Prieto et al. 1996) and the IdentifySystem entry (CR(m),
// eq. 9 of Lee, Zhang & Hogan 2021, or its ML / GMM estimators, with
// jackknife errors and, for the double inverted pendulum, the gains of
// eq. 13). One request carries an
// IMU recording, a COP recording or ready states; the response holds the
// per-trial sway measures, the identification of the states and the
// calibration the still window gave.
#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>
#include <thread>
#include <vector>

#include "balance/v1/assess.pb.h"
#include "core/common/check.h"
#include "core/common/parallel_for.h"
#include "core/imu/sway_measures.h"
#include "core/imu/sway_states.h"
#include "server/service/assess_csv.h"
#include "server/service/core_error_status.h"
#include "server/service/method.h"
#include "server/service/validation.h"
#include "server/service/cr_defaults.h"

namespace balance::server {

MethodSpec IdentifySystemMethod();

namespace {

using balance::v1::AssessBalanceRequest;
using balance::v1::AssessBalanceResponse;
namespace imu = balance::imu;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr int kMaxImuSensors = 2;
// Trials are derived, and their sway measured, on at most two threads: a
// request's latency halves on two cores, and the server's concurrency
// limit (one call per core) keeps busy servers from oversubscribing much.
constexpr unsigned kMaxThreads = 2;

int Threads() {
  return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, kMaxThreads));
}

// --- validation of what the core cannot know: shapes and limits ---------

void CheckImuShapes(const balance::v1::ImuRecording& r, const ServiceLimits& limits,
                    Violations* v) {
  if (r.trials_size() == 0) v->Add("imu.trials", "must hold at least one trial");
  if (static_cast<uint32_t>(r.trials_size()) > limits.max_trials) {
    v->Add("imu.trials", "must hold at most " + std::to_string(limits.max_trials) + " trials");
    return;
  }
  uint64_t values = 0;
  for (int i = 0; i < r.trials_size(); ++i) {
    const std::string trial = Index("imu.trials", i);
    const auto& sensors = r.trials(i).sensors();
    if (sensors.size() > kMaxImuSensors) {
      v->Add(Path(trial, "sensors"), "must hold one or two sensors");
      continue;
    }
    for (int j = 0; j < sensors.size(); ++j) {
      const auto& s = sensors[j];
      const std::string path = Index(Path(trial, "sensors"), j);
      if (s.acceleration_size() % 3 != 0) {
        v->Add(Path(path, "acceleration"), "must hold N x 3 values (x, y, z per sample)");
      }
      if (s.angular_rate_size() != s.acceleration_size()) {
        v->Add(Path(path, "angular_rate"), "must hold as many values as acceleration (N x 3)");
      }
      const int n = s.acceleration_size() / 3;
      if (s.timestamps_s_size() != 0 && s.timestamps_s_size() != n) {
        v->Add(Path(path, "timestamps_s"), "must be empty or hold one time per sample");
      }
      if (s.magnetic_field_size() != 0 && s.magnetic_field_size() != s.acceleration_size()) {
        v->Add(Path(path, "magnetic_field"), "must be empty or N x 3 like acceleration");
      }
      values += s.acceleration_size() + s.angular_rate_size() + s.magnetic_field_size();
    }
  }
  if (values > limits.max_total_values) {
    v->Add("imu.trials", "must hold at most " + std::to_string(limits.max_total_values) +
                             " values in total");
  }
}

void CheckCopShapes(const balance::v1::CopRecording& r, const ServiceLimits& limits,
                    Violations* v) {
  // The unit is echoed into every sway measure and the clinician's report,
  // so only the length units a force plate exports are taken.
  if (r.unit().empty()) {
    v->Add("cop.unit", "is required, e.g. \"cm\" (never guessed)");
  } else if (r.unit() != "m" && r.unit() != "cm" && r.unit() != "mm") {
    v->Add("cop.unit", "must be \"m\", \"cm\" or \"mm\"");
  }
  if (r.trials_size() == 0) v->Add("cop.trials", "must hold at least one trial");
  if (static_cast<uint32_t>(r.trials_size()) > limits.max_trials) {
    v->Add("cop.trials", "must hold at most " + std::to_string(limits.max_trials) + " trials");
    return;
  }
  uint64_t values = 0;
  for (int i = 0; i < r.trials_size(); ++i) {
    if (r.trials(i).ml_size() != r.trials(i).ap_size()) {
      v->Add(Path(Index("cop.trials", i), "ml"), "must hold as many samples as ap");
    }
    values += 2 * r.trials(i).ap_size();
  }
  if (values > limits.max_total_values) {
    v->Add("cop.trials", "must hold at most " + std::to_string(limits.max_total_values) +
                             " values in total");
  }
}

Status Normalize(AssessBalanceRequest* r, const ServiceLimits& limits) {
  Violations v;
  if (r->max_lag() == 0) r->set_max_lag(kDefaultCrLags);
  if (r->estimator() == balance::v1::ESTIMATOR_UNSPECIFIED) {
    r->set_estimator(balance::v1::ESTIMATOR_CR);
  }
  if (r->estimator() != balance::v1::ESTIMATOR_CR && r->estimator() != balance::v1::ESTIMATOR_ML &&
      r->estimator() != balance::v1::ESTIMATOR_GMM) {
    v.Add("estimator", "must be ESTIMATOR_CR, ESTIMATOR_ML or ESTIMATOR_GMM");
  }
  switch (r->source_case()) {
    case AssessBalanceRequest::kImu:
      CheckImuShapes(r->imu(), limits, &v);
      break;
    case AssessBalanceRequest::kCop:
      CheckCopShapes(r->cop(), limits, &v);
      break;
    case AssessBalanceRequest::kStates: {
      const auto& s = r->states();
      if (s.model() != balance::v1::SwayStates::MODEL_SINGLE_INVERTED_PENDULUM &&
          s.model() != balance::v1::SwayStates::MODEL_DOUBLE_INVERTED_PENDULUM) {
        v.Add("states.model", "must be MODEL_SINGLE_INVERTED_PENDULUM or "
                              "MODEL_DOUBLE_INVERTED_PENDULUM");
      }
      if (s.recording().channel_count() != 4) {
        v.Add("states.recording.channel_count", "must be 4 (angles and rates)");
        break;
      }
      CheckRecording(s.recording(), "states.recording", limits, 1, &v);
      break;
    }
    case AssessBalanceRequest::SOURCE_NOT_SET:
      v.Add("source", "exactly one of imu, cop, states must be set");
      break;
  }
  const bool double_pendulum =
      r->has_states() &&
      r->states().model() == balance::v1::SwayStates::MODEL_DOUBLE_INVERTED_PENDULUM;
  if (r->has_double_pendulum() && !r->has_imu() && !double_pendulum) {
    v.Add("double_pendulum", "applies to two-sensor IMU recordings and double-pendulum states");
  }
  return v.ToStatus();
}

// --- core errors, qualified by the part of the request they came from ----

// Runs `stage`, rethrowing core errors with their argument as a request
// path: `prefix` + the core's argument, with core names that differ from the
// proto's renamed.
template <class Stage>
auto RunStage(const std::string& prefix, Stage&& stage) {
  auto qualify = [&prefix](const std::string& argument) {
    std::string path = argument;
    for (const auto& [core, proto] :
         {std::pair<std::string, std::string>{"sample_period", "sample_period_s"},
          {"options.still", "still_window"},
          {"options.fusion", "fusion_time_constant_s"},
          {"hip_height_m", "hip_height_m"}}) {
      if (path.rfind(core, 0) == 0) path = proto + path.substr(core.size());
    }
    const std::string ts = ".timestamps";
    if (path.size() >= ts.size() && path.compare(path.size() - ts.size(), ts.size(), ts) == 0) {
      path += "_s";
    }
    return path.empty() ? prefix.substr(0, prefix.size() - 1) : prefix + path;
  };
  try {
    return stage();
  } catch (const balance::InvalidInput& e) {
    throw balance::InvalidInput(e.function(), qualify(e.argument()), e.rule());
  } catch (const balance::NumericalFailure& e) {
    throw balance::NumericalFailure(e.function(), qualify(e.argument()), e.rule());
  }
}

imu::SensorPlacement ToCore(balance::v1::SensorPlacement p) {
  switch (p) {
    case balance::v1::SENSOR_PLACEMENT_LOWER_BACK: return imu::SensorPlacement::kLowerBack;
    case balance::v1::SENSOR_PLACEMENT_PELVIS: return imu::SensorPlacement::kPelvis;
    case balance::v1::SENSOR_PLACEMENT_TRUNK: return imu::SensorPlacement::kTrunk;
    case balance::v1::SENSOR_PLACEMENT_SHANK: return imu::SensorPlacement::kShank;
    case balance::v1::SENSOR_PLACEMENT_THIGH: return imu::SensorPlacement::kThigh;
    default: return imu::SensorPlacement::kUnspecified;
  }
}

imu::SensorAxis ToCore(balance::v1::SensorAxis a) {
  switch (a) {
    case balance::v1::SENSOR_AXIS_PLUS_X: return imu::SensorAxis::kPlusX;
    case balance::v1::SENSOR_AXIS_MINUS_X: return imu::SensorAxis::kMinusX;
    case balance::v1::SENSOR_AXIS_PLUS_Y: return imu::SensorAxis::kPlusY;
    case balance::v1::SENSOR_AXIS_MINUS_Y: return imu::SensorAxis::kMinusY;
    case balance::v1::SENSOR_AXIS_PLUS_Z: return imu::SensorAxis::kPlusZ;
    case balance::v1::SENSOR_AXIS_MINUS_Z: return imu::SensorAxis::kMinusZ;
    default: return imu::SensorAxis::kUnspecified;
  }
}

// N x 3 row-major values as a matrix.
Eigen::MatrixXd Rows3(const google::protobuf::RepeatedField<double>& values) {
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      values.data(), values.size() / 3, 3);
}

imu::ImuRecording ToCore(const balance::v1::ImuRecording& r) {
  imu::ImuRecording out;
  out.sample_period = r.sample_period_s();
  out.hip_height_m = r.hip_height_m();
  for (const auto& trial : r.trials()) {
    imu::ImuTrial& t = out.trials.emplace_back();
    for (const auto& s : trial.sensors()) {
      imu::ImuSensorRecording& c = t.sensors.emplace_back();
      c.placement = ToCore(s.placement());
      if (s.up_axis() != balance::v1::SENSOR_AXIS_UNSPECIFIED) c.axes.up = ToCore(s.up_axis());
      if (s.anterior_axis() != balance::v1::SENSOR_AXIS_UNSPECIFIED) {
        c.axes.anterior = ToCore(s.anterior_axis());
      }
      switch (s.acceleration_unit()) {
        case balance::v1::ACCELERATION_UNIT_METERS_PER_SECOND_SQUARED:
          c.acceleration_unit = imu::AccelerationUnit::kMetersPerSecondSquared;
          break;
        case balance::v1::ACCELERATION_UNIT_STANDARD_GRAVITY:
          c.acceleration_unit = imu::AccelerationUnit::kStandardGravity;
          break;
        default:
          c.acceleration_unit = imu::AccelerationUnit::kUnspecified;
      }
      switch (s.angular_rate_unit()) {
        case balance::v1::ANGULAR_RATE_UNIT_RADIANS_PER_SECOND:
          c.angular_rate_unit = imu::AngularRateUnit::kRadiansPerSecond;
          break;
        case balance::v1::ANGULAR_RATE_UNIT_DEGREES_PER_SECOND:
          c.angular_rate_unit = imu::AngularRateUnit::kDegreesPerSecond;
          break;
        default:
          c.angular_rate_unit = imu::AngularRateUnit::kUnspecified;
      }
      c.acceleration = Rows3(s.acceleration());
      c.angular_rate = Rows3(s.angular_rate());
      if (s.timestamps_s_size() > 0) {
        c.timestamps = Eigen::Map<const Eigen::VectorXd>(s.timestamps_s().data(),
                                                         s.timestamps_s_size());
      }
      if (s.magnetic_field_size() > 0) c.magnetic_field = Rows3(s.magnetic_field());
      c.height_above_joint_m = s.height_above_joint_m();
    }
  }
  return out;
}

imu::ImuOptions OptionsOf(const balance::v1::ImuRecording& r) {
  imu::ImuOptions o;
  const auto& w = r.still_window();
  switch (w.mode()) {
    case balance::v1::StillWindow::MODE_GIVEN: o.still.mode = imu::StillWindowMode::kGiven; break;
    case balance::v1::StillWindow::MODE_DETECT: o.still.mode = imu::StillWindowMode::kDetect; break;
    default: o.still.mode = imu::StillWindowMode::kWholeTrial;
  }
  o.still.start_s = w.start_s();
  if (w.duration_s() != 0) o.still.duration_s = w.duration_s();
  o.still.fail_if_not_still = !w.allow_not_still();
  if (r.fusion_time_constant_s() != 0) o.fusion.time_constant_s = r.fusion_time_constant_s();
  return o;
}

// What identification and the sway measures work on, whatever the source.
struct SwayData {
  std::string model;
  std::vector<std::string> state_names;
  bool double_pendulum = false;
  double sample_period = 0;
  std::vector<Eigen::MatrixXd> states;  ///< per trial, N x n (identified)
  std::vector<Eigen::MatrixXd> sway;    ///< per trial, N x 2 (AP, ML)
  std::string sway_unit;
};

SwayData FromImu(const balance::v1::ImuRecording& r, AssessBalanceResponse* out) {
  imu::SwayStatesResult derived = RunStage("imu.", [&] {
    imu::ImuOptions options = OptionsOf(r);
    options.threads = Threads();
    return imu::DeriveSwayStates(ToCore(r), options);
  });
  SwayData d;
  d.double_pendulum = derived.model == imu::SwayModel::kDoubleInvertedPendulum;
  d.model = d.double_pendulum ? "double_inverted_pendulum" : "single_inverted_pendulum";
  d.state_names = derived.state_names;
  d.sample_period = r.sample_period_s();
  d.sway_unit = "deg";
  // The trunk's (upper-body sensor's) AP and ML tilt is what sways.
  int upper = 0;
  const auto& sensors = r.trials(0).sensors();
  for (int j = 0; j < sensors.size(); ++j) {
    if (imu::IsUpperBodyPlacement(ToCore(sensors[j].placement()))) upper = j;
  }
  for (size_t i = 0; i < derived.trials.size(); ++i) {
    imu::SwayTrialStates& t = derived.trials[i];
    d.states.push_back(std::move(t.states));
    d.sway.push_back(t.segment_tilt[upper].leftCols(2) * kDegPerRad);
    for (size_t j = 0; j < t.calibration.size(); ++j) {
      const imu::SensorCalibration& c = t.calibration[j];
      auto* cal = out->add_calibration();
      cal->set_trial(static_cast<uint32_t>(i));
      cal->set_sensor(static_cast<uint32_t>(j));
      cal->set_mounting_tilt_deg(c.mounting_tilt_rad * kDegPerRad);
      for (int k = 0; k < 3; ++k) cal->add_gyro_bias_rad_per_s(c.gyro_bias(k));
      cal->set_still_start_sample(static_cast<uint32_t>(c.still_start));
      cal->set_still_sample_count(static_cast<uint32_t>(c.still_length));
      cal->set_saturated_samples(static_cast<uint32_t>(c.saturated_samples));
    }
  }
  for (const imu::ImuWarning& w : derived.warnings) {
    out->mutable_metadata()->add_warnings(std::string(imu::ToString(w.code)) + ": " +
                                          w.message);
  }
  return d;
}

SwayData FromCop(const balance::v1::CopRecording& r) {
  SwayData d;
  d.model = "cop";
  d.state_names = {"cop_ap", "cop_ml"};
  d.sample_period = r.sample_period_s();
  d.sway_unit = r.unit();
  for (const auto& trial : r.trials()) {
    Eigen::MatrixXd m(trial.ap_size(), 2);
    for (int t = 0; t < trial.ap_size(); ++t) {
      m(t, 0) = trial.ap(t);
      m(t, 1) = trial.ml(t);
    }
    d.states.push_back(m);
    d.sway.push_back(m);
  }
  return d;
}

SwayData FromStates(const balance::v1::SwayStates& s) {
  SwayData d;
  d.double_pendulum = s.model() == balance::v1::SwayStates::MODEL_DOUBLE_INVERTED_PENDULUM;
  d.model = d.double_pendulum ? "double_inverted_pendulum" : "single_inverted_pendulum";
  d.state_names = d.double_pendulum
                      ? std::vector<std::string>{"q1", "q2", "q1_rate", "q2_rate"}
                      : std::vector<std::string>{"theta_ap", "theta_ml", "theta_ap_rate",
                                                 "theta_ml_rate"};
  d.sample_period = s.recording().sample_period_s();
  d.sway_unit = "deg";
  for (int i = 0; i < s.recording().trials_size(); ++i) {
    Eigen::MatrixXd x = TrialMatrix(s.recording(), i);
    Eigen::MatrixXd sway(x.rows(), 2);
    if (d.double_pendulum) {
      // The trunk's tilt from vertical is q1 + q2; the sagittal model has no
      // medio-lateral sway, reported as zero.
      sway.col(0) = (x.col(0) + x.col(1)) * kDegPerRad;
      sway.col(1).setZero();
    } else {
      sway = x.leftCols(2) * kDegPerRad;
    }
    d.states.push_back(std::move(x));
    d.sway.push_back(std::move(sway));
  }
  return d;
}

void FillAxis(const imu::AxisSwayMeasures& a, balance::v1::AxisSway* out) {
  out->set_mean_distance(a.mean_distance);
  out->set_rms_distance(a.rms_distance);
  out->set_range(a.range);
  out->set_path_length(a.path_length);
  out->set_mean_velocity(a.mean_velocity);
  out->set_mean_power_frequency_hz(a.mean_power_frequency);
  out->set_median_power_frequency_hz(a.median_power_frequency);
}

// The source's trials as a request path, for errors found on the states.
std::string TrialsPath(const AssessBalanceRequest& r) {
  if (r.has_imu()) return "imu.trials";
  if (r.has_cop()) return "cop.trials";
  return "states.recording.trials";
}

// Identification errors name IdentifySystemRequest fields; point them at
// the source instead ("recording.trials[2].data" -> "imu.trials[2]").
Status ForSource(Status s, const AssessBalanceRequest& r) {
  if (s.ok()) return s;
  std::vector<FieldViolation> violations = s.violations();
  for (FieldViolation& v : violations) {
    const std::string trials = "recording.trials";
    if (v.field.rfind(trials, 0) == 0) {
      std::string rest = v.field.substr(trials.size());
      if (!r.has_states() && rest.size() >= 5 && rest.compare(rest.size() - 5, 5, ".data") == 0) {
        rest.resize(rest.size() - 5);
      }
      v.field = TrialsPath(r) + rest;
    } else if (v.field.rfind("recording", 0) == 0) {
      v.field = TrialsPath(r);
    } else if (v.field.rfind("plant.double_pendulum", 0) == 0) {
      v.field = "double_pendulum" + v.field.substr(std::string("plant.double_pendulum").size());
    }
  }
  return Status(s.code(), s.message(), std::move(violations));
}

// The states as an IdentifySystem request: the estimator through the
// IdentifySystem entry itself, so AssessBalance and IdentifySystem give the
// same estimate for the same states.
balance::v1::IdentifySystemRequest IdentificationRequest(const AssessBalanceRequest& r,
                                                         const SwayData& d) {
  balance::v1::IdentifySystemRequest id;
  auto* rec = id.mutable_recording();
  rec->set_channel_count(static_cast<uint32_t>(d.states.front().cols()));
  rec->set_sample_period_s(d.sample_period);
  for (const std::string& name : d.state_names) rec->add_channel_names(name);
  for (const Eigen::MatrixXd& x : d.states) {
    auto* data = rec->add_trials()->mutable_data();
    data->Resize(static_cast<int>(x.size()), 0.0);
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        data->mutable_data(), x.rows(), x.cols()) = x;
  }
  id.set_estimator(r.estimator());
  id.set_max_lag(r.max_lag());
  id.set_jackknife(d.states.size() >= 2);
  if (d.double_pendulum) {
    auto* plant = id.mutable_plant();
    if (r.has_double_pendulum()) *plant->mutable_double_pendulum() = r.double_pendulum();
    plant->set_discretization(balance::v1::DISCRETIZATION_SEMI_IMPLICIT_EULER);
  }
  return id;
}

void FillSway(const imu::SwayMeasures& m, const std::string& unit, balance::v1::SwayMeasures* s) {
  FillAxis(m.ap, s->mutable_ap());
  FillAxis(m.ml, s->mutable_ml());
  FillAxis(m.resultant, s->mutable_resultant());
  s->set_confidence_ellipse_area(m.confidence_ellipse_area);
  s->set_sample_count(static_cast<uint32_t>(m.num_samples));
  s->set_duration_s(m.duration_s);
  s->set_unit(unit);
}

Status Compute(const AssessBalanceRequest& r, AssessBalanceResponse* out,
               const CallContext& ctx) {
  SwayData d = r.has_imu() ? FromImu(r.imu(), out)
               : r.has_cop() ? FromCop(r.cop())
                             : FromStates(r.states());
  out->set_model(d.model);
  for (const std::string& name : d.state_names) out->add_state_names(name);
  out->set_estimator(r.estimator());
  balance::v1::IdentifySystemRequest id = IdentificationRequest(r, d);
  if (r.return_states()) *out->mutable_states() = id.recording();
  static const MethodSpec identify = IdentifySystemMethod();
  Status identified = identify.normalize(&id, ServiceLimits{});
  if (ctx.IsCancelled()) return Status(Code::kCancelled, "cancelled");

  // The identification and each trial's sway measures are independent
  // tasks sharing the threads (the identification, the longest, first);
  // each writes only its own slot. Errors are reported as a serial run
  // would: the first trial's sway error, then the identification's.
  const std::string trials = TrialsPath(r);
  const int count = static_cast<int>(d.sway.size());
  std::vector<imu::SwayMeasures> measures(d.sway.size());
  std::vector<std::exception_ptr> errors(d.sway.size() + 1);  // trials, then identification
  balance::v1::IdentifySystemResponse* identification = out->mutable_identification();
  ParallelFor(count + 1, Threads(), [&](int task) {
    const size_t slot = task == 0 ? d.sway.size() : static_cast<size_t>(task - 1);
    try {
      if (task == 0) {
        if (identified.ok()) identified = ComputeWithFieldErrors(identify, id, identification, ctx);
        return;
      }
      measures[slot] = RunStage(Index(trials, slot) + ".", [&] {
        return imu::ComputeSwayMeasures(d.sway[slot], d.sample_period);
      });
    } catch (...) {
      errors[slot] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  if (ctx.IsCancelled()) return Status(Code::kCancelled, "cancelled");
  for (const imu::SwayMeasures& m : measures) FillSway(m, d.sway_unit, out->add_sway());
  if (!identified.ok()) return ForSource(std::move(identified), r);
  // The identification's warnings (e.g. few samples for m) are the
  // assessment's; its metadata is otherwise the outer response's.
  auto* inner = identification->mutable_metadata();
  for (const std::string& w : inner->warnings()) out->mutable_metadata()->add_warnings(w);
  identification->clear_metadata();
  return Status::Ok();
}

}  // namespace

MethodSpec AssessBalanceMethod() {
  MethodSpec m = MakeMethod<AssessBalanceRequest, AssessBalanceResponse>(
      "AssessBalance", "core/imu + core/identification + core/control", "source",
      &Normalize, &Compute);
  m.decode_csv = &DecodeAssessCsv;
  m.arguments = ArgumentMap::PassThrough();  // RunStage qualifies every core error
  return m;
}

}  // namespace balance::server
