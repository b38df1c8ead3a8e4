#include "clients/report/assess_request.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string_view>

#include "clients/cli/flag_checks.h"
#include "clients/io/input_error.h"
#include "clients/io/units.h"
#include "clients/io/text_format.h"

namespace balance::clients {
namespace {

size_t ParseIndex(const std::string& text, const std::string& flag) {
  if (text.empty() || !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); })) {
    throw InputError(flag + ": '" + text + "' is not a sample index (want A:B, 0-based, B exclusive)");
  }
  return std::stoull(text);
}

// What the first file looks like, to pick the source and default columns.
enum class Sniffed { kUnknown, kXsens, kPhone, kCop };

Sniffed SniffFile(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  const std::string head = Lower(text.substr(0, std::min<size_t>(text.size(), 4096)));
  if (head.rfind("acquisition frequency:", 0) == 0) return Sniffed::kXsens;
  const std::string first_line = head.substr(0, head.find('\n'));
  if (first_line.find("acceleration x") != std::string::npos) return Sniffed::kPhone;
  if (first_line.find("copx") != std::string::npos && first_line.find("copy") != std::string::npos) {
    return Sniffed::kCop;
  }
  return Sniffed::kUnknown;
}

v1::SensorPlacement ParsePlacement(const std::string& name, const std::string& flag) {
  static const std::pair<const char*, v1::SensorPlacement> kNames[] = {
      {"lower_back", v1::SENSOR_PLACEMENT_LOWER_BACK}, {"pelvis", v1::SENSOR_PLACEMENT_PELVIS},
      {"trunk", v1::SENSOR_PLACEMENT_TRUNK},           {"shank", v1::SENSOR_PLACEMENT_SHANK},
      {"thigh", v1::SENSOR_PLACEMENT_THIGH}};
  for (const auto& [n, p] : kNames) {
    if (name == n) return p;
  }
  throw InputError(flag + " must be one of lower_back, pelvis, trunk, shank, thigh");
}

v1::SensorAxis ParseAxis(const std::string& name, const std::string& flag) {
  if (name.empty()) return v1::SENSOR_AXIS_UNSPECIFIED;
  static const std::pair<const char*, v1::SensorAxis> kNames[] = {
      {"+x", v1::SENSOR_AXIS_PLUS_X}, {"-x", v1::SENSOR_AXIS_MINUS_X}, {"+y", v1::SENSOR_AXIS_PLUS_Y},
      {"-y", v1::SENSOR_AXIS_MINUS_Y}, {"+z", v1::SENSOR_AXIS_PLUS_Z}, {"-z", v1::SENSOR_AXIS_MINUS_Z}};
  for (const auto& [n, a] : kNames) {
    if (Lower(name) == n) return a;
  }
  throw InputError(flag + " must be one of +x, -x, +y, -y, +z, -z");
}

// The SI unit of three columns starting at `first`: the file's (already
// converted to SI by the reader) or the flag's, never a guess. Returns the
// factor that brings the values to that unit (1 when the file gave it).
std::string ResolveUnit(const TextRecording& recording, size_t first, const std::string& flag_unit,
                        const std::string& flag, double* factor) {
  *factor = 1.0;
  const std::string file_unit = recording.channel_units[first];
  for (size_t c = first; c < first + 3; ++c) {
    if (recording.channel_units[c] != file_unit) {
      throw InputError(flag + ": the columns " + recording.channel_names[first] + " and " +
                       recording.channel_names[c] + " have different units");
    }
  }
  if (file_unit.empty()) {
    if (flag_unit.empty()) {
      throw InputError("column '" + recording.channel_names[first] + "' has no unit: give " + flag +
                       "-unit (units are never guessed)");
    }
    const SiConversion si = ToSi(flag_unit);
    *factor = si.factor;
    return si.unit;
  }
  // The header's unit is already applied; a flag as well would be a second,
  // possibly contradicting, statement of it.
  if (!flag_unit.empty()) {
    throw InputError(flag + "-unit: the file gives the unit of column '" + recording.channel_names[first] +
                     "' (drop the flag)");
  }
  return file_unit;
}

// Copies three columns (scaled) of every row into a row-major N x 3 field.
void CopyColumns(const std::vector<double>& trial, size_t channels, size_t first, double factor,
                 google::protobuf::RepeatedField<double>* out) {
  const size_t rows = trial.size() / channels;
  out->Reserve(static_cast<int>(rows * 3));
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < 3; ++c) out->Add(trial[r * channels + first + c] * factor);
  }
}

void FillSensor(const SensorFlags& flags, const std::string& suffix, const TextRecording& recording,
                size_t first, const std::vector<double>& trial, v1::ImuSensor* sensor) {
  double acc_factor = 1.0, gyr_factor = 1.0;
  const std::string acc_unit = ResolveUnit(recording, first, flags.acc_unit, "--acc" + suffix, &acc_factor);
  const std::string gyr_unit = ResolveUnit(recording, first + 3, flags.gyr_unit, "--gyr" + suffix, &gyr_factor);
  if (acc_unit != "m/s^2") throw InputError("--acc" + suffix + "-unit must be m/s^2 or g");
  if (gyr_unit != "rad/s") throw InputError("--gyr" + suffix + "-unit must be rad/s or deg/s");
  // Values are sent in SI; the request states the unit explicitly.
  sensor->set_acceleration_unit(v1::ACCELERATION_UNIT_METERS_PER_SECOND_SQUARED);
  sensor->set_angular_rate_unit(v1::ANGULAR_RATE_UNIT_RADIANS_PER_SECOND);
  sensor->set_placement(ParsePlacement(flags.placement, "--placement" + suffix));
  sensor->set_up_axis(ParseAxis(flags.up_axis, "--up-axis" + suffix));
  sensor->set_anterior_axis(ParseAxis(flags.anterior_axis, "--anterior-axis" + suffix));
  sensor->set_height_above_joint_m(flags.height_above_joint_m);
  CopyColumns(trial, recording.channel_count(), first, acc_factor, sensor->mutable_acceleration());
  CopyColumns(trial, recording.channel_count(), first + 3, gyr_factor, sensor->mutable_angular_rate());
}

void AddSensorFlags(CLI::App& app, SensorFlags* s, const std::string& suffix, const std::string& which) {
  const std::string group = "Sensor" + suffix;
  auto list = [&](const std::string& name, std::vector<std::string>* v, const std::string& help) {
    app.add_option(name, *v, help)->delimiter(',')->expected(1)->allow_extra_args(false)->take_all()->group(group);
  };
  list("--acc" + suffix, &s->acc, which + " accelerometer columns x,y,z (Xsens/phone: found by name)");
  list("--gyr" + suffix, &s->gyr, which + " gyroscope columns x,y,z");
  app.add_option("--acc" + suffix + "-unit", s->acc_unit, "m/s^2 or g, when the header has none")
      ->check(CLI::IsMember({"m/s^2", "m/s2", "g"}))->group(group);
  app.add_option("--gyr" + suffix + "-unit", s->gyr_unit, "rad/s or deg/s, when the header has none")
      ->check(CLI::IsMember({"rad/s", "deg/s"}))->group(group);
  app.add_option("--placement" + suffix, s->placement, "lower_back (default for the first sensor), pelvis, trunk, shank or thigh")
      ->check(CLI::IsMember({"lower_back", "pelvis", "trunk", "shank", "thigh"}))->group(group);
  app.add_option("--up-axis" + suffix, s->up_axis, "sensor axis pointing up (+x..-z; default +x)")->group(group);
  app.add_option("--anterior-axis" + suffix, s->anterior_axis, "sensor axis pointing forward (default -z)")
      ->group(group);
  app.add_option("--height-above-joint" + suffix, s->height_above_joint_m,
                 "sensor height above its lower joint (m) for lever-arm compensation")
      ->check(NonNegativeNumber())->group(group);
}

}  // namespace

SampleRange ParseSampleRange(const std::string& text, const std::string& flag) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) throw InputError(flag + ": '" + text + "' is not a range A:B");
  SampleRange range;
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  if (!a.empty()) range.begin = ParseIndex(a, flag);
  if (!b.empty()) range.end = ParseIndex(b, flag);
  if (range.end != 0 && range.end <= range.begin) throw InputError(flag + ": the range is empty");
  return range;
}

void SliceTrials(const SampleRange& range, const std::string& source, TextRecording* recording) {
  const size_t channels = recording->channel_count();
  for (std::vector<double>& trial : recording->trials) {
    const size_t rows = trial.size() / channels;
    const size_t end = range.end == 0 ? rows : range.end;
    if (end > rows || range.begin >= end) {
      throw InputError(source + ": --samples asks for rows up to " + std::to_string(end) + " of a trial with " +
                       std::to_string(rows));
    }
    trial = std::vector<double>(trial.begin() + static_cast<std::ptrdiff_t>(range.begin * channels),
                                trial.begin() + static_cast<std::ptrdiff_t>(end * channels));
  }
}

void AssessFlags::Add(CLI::App& app) {
  recording_.Add(app);
  app.add_option("--source", source_, "imu, cop or auto (Xsens/phone exports: imu; COPx/COPy tables: cop)")
      ->check(CLI::IsMember({"auto", "imu", "cop"}));
  app.add_option("--samples", samples_, "keep samples A:B of every trial (0-based, B exclusive)");
  AddSensorFlags(app, &sensor1_, "", "the (upper-body) sensor's");
  AddSensorFlags(app, &sensor2_, "2", "a second sensor's");
  app.add_option("--ap-ml", ap_ml_, "COP: the anterior-posterior and medio-lateral columns (BDS: COPx,COPy)")
      ->delimiter(',')->expected(1)->allow_extra_args(false)->take_all()->group("COP");
  app.add_option("--cop-unit", cop_unit_, "COP unit (m, cm, mm) when the header has none")
      ->check(CLI::IsMember({"m", "cm", "mm"}))->group("COP");
  app.add_option("--still", still_, "IMU still window: whole (default), given or detect")
      ->check(CLI::IsMember({"whole", "given", "detect"}))->group("Calibration");
  app.add_option("--still-start-s", still_start_s_, "--still given: window start (s)")
      ->check(NonNegativeNumber())->group("Calibration");
  app.add_option("--still-duration-s", still_duration_s_, "window length (s; default 2)")
      ->check(PositiveNumber())->group("Calibration");
  app.add_flag("--allow-not-still", allow_not_still_, "a window that is not still is a warning, not an error")
      ->group("Calibration");
  app.add_option("--fusion-time-constant-s", fusion_time_constant_s_, "complementary-filter crossover (s; default 1)")
      ->check(PositiveNumber())->group("Calibration");
  app.add_option("--hip-height-m", hip_height_m_, "two sensors: hip height above the ankle (m)")
      ->check(PositiveNumber())->group("Calibration");
  app.add_option("--lag", max_lag_, "CR(m)'s m (default 10; ML: the lags of its CR start, GMM: the lag equations)");
  app.add_option("--estimator", estimator_,
                 "closed-loop estimator: cr (CR(m), Lee 2021 eq. 9; default), ml (maximum likelihood by EM), "
                 "gmm (two-step GMM)")
      ->check(CLI::IsMember({"cr", "ml", "gmm"}));
  app.add_option("--body-mass-kg", body_mass_kg_, "double pendulum gains: body mass (with --body-height-m)")
      ->check(PositiveNumber());
  app.add_option("--body-height-m", body_height_m_, "double pendulum gains: body height")->check(PositiveNumber());
  app.add_flag("--return-states", return_states, "also return the derived sway states");
  app.add_flag("--bypass-cache", bypass_cache_, "neither read nor write the server's result cache");
}

v1::AssessBalanceRequest AssessFlags::MakeRequest(const std::vector<std::string>& files) const {
  if (files.empty()) throw InputError("give one recording file per trial");
  RecordingReadOptions read = recording_.Options();
  if (!read.columns.empty()) throw InputError("--columns: use --acc/--gyr (IMU) or --ap-ml (COP) instead");
  const SampleRange range = samples_.empty() ? SampleRange{} : ParseSampleRange(samples_, "--samples");
  const Sniffed sniffed = SniffFile(files.front());
  std::string source = source_;
  if (source == "auto") {
    if (!ap_ml_.empty()) source = "cop";
    else if (!sensor1_.acc.empty() || sniffed == Sniffed::kXsens || sniffed == Sniffed::kPhone) source = "imu";
    else if (sniffed == Sniffed::kCop) source = "cop";
    else throw InputError(files.front() + ": give --acc/--gyr (IMU) or --ap-ml (COP) columns");
  }
  // Reading stops at range.end, so a lost packet after the segment is not an error.
  if (range.end != 0 && (read.max_samples == 0 || read.max_samples > range.end)) read.max_samples = range.end;

  v1::AssessBalanceRequest request;
  if (max_lag_ != 0) request.set_max_lag(max_lag_);
  if (estimator_ == "cr") request.set_estimator(v1::ESTIMATOR_CR);
  if (estimator_ == "ml") request.set_estimator(v1::ESTIMATOR_ML);
  if (estimator_ == "gmm") request.set_estimator(v1::ESTIMATOR_GMM);
  if (return_states) request.set_return_states(true);
  if (bypass_cache_) request.mutable_options()->set_bypass_cache(true);
  if ((body_mass_kg_ > 0) != (body_height_m_ > 0)) {
    throw InputError("--body-mass-kg and --body-height-m go together");
  }
  if (body_mass_kg_ > 0) {
    request.mutable_double_pendulum()->set_body_mass_kg(body_mass_kg_);
    request.mutable_double_pendulum()->set_body_height_m(body_height_m_);
  }

  if (source == "cop") {
    std::vector<std::string> cols = ap_ml_;
    if (cols.empty()) cols = {"COPx", "COPy"};
    if (cols.size() != 2) throw InputError("--ap-ml takes two columns: AP,ML");
    read.columns = cols;
    TextRecording recording = ReadRecordingFiles(files, read);
    SliceTrials(range, files.front(), &recording);
    if (recording.channel_units[0] != recording.channel_units[1]) {
      throw InputError("--ap-ml: the AP and ML columns have different units");
    }
    double factor = 1.0;  // to m
    if (recording.channel_units[0].empty()) {
      if (cop_unit_.empty()) throw InputError("the COP columns have no unit: give --cop-unit (never guessed)");
      factor = ToSi(cop_unit_).factor;
    } else if (recording.channel_units[0] != "m") {
      throw InputError("--ap-ml: the COP columns must be lengths (m, cm, mm)");
    } else if (!cop_unit_.empty()) {
      throw InputError("--cop-unit: the file gives the unit of the COP columns (drop the flag)");
    }
    // Sway measures of COP read best in cm (clinical force-plate reports).
    factor *= 100.0;
    v1::CopRecording* cop = request.mutable_cop();
    cop->set_sample_period_s(recording.sample_period_s);
    cop->set_unit("cm");
    for (const std::vector<double>& trial : recording.trials) {
      v1::CopTrial* t = cop->add_trials();
      for (size_t r = 0; r < trial.size() / 2; ++r) {
        t->add_ap(trial[2 * r] * factor);
        t->add_ml(trial[2 * r + 1] * factor);
      }
    }
    return request;
  }

  auto defaults = [&](const SensorFlags& s, std::vector<std::string>* acc, std::vector<std::string>* gyr) {
    *acc = s.acc;
    *gyr = s.gyr;
    if (acc->empty() && sniffed == Sniffed::kXsens) *acc = {"Acc_X", "Acc_Y", "Acc_Z"};
    if (gyr->empty() && sniffed == Sniffed::kXsens) *gyr = {"Gyr_X", "Gyr_Y", "Gyr_Z"};
    if (acc->empty() && sniffed == Sniffed::kPhone) *acc = {"Acceleration x", "Acceleration y", "Acceleration z"};
    if (gyr->empty() && sniffed == Sniffed::kPhone) *gyr = {"Gyroscope x", "Gyroscope y", "Gyroscope z"};
  };
  std::vector<std::string> acc1, gyr1, acc2, gyr2;
  defaults(sensor1_, &acc1, &gyr1);
  if (acc1.size() != 3 || gyr1.size() != 3) throw InputError("--acc and --gyr take three columns each: x,y,z");
  const bool two = !sensor2_.acc.empty() || !sensor2_.gyr.empty();
  read.columns = acc1;
  read.columns.insert(read.columns.end(), gyr1.begin(), gyr1.end());
  if (two) {
    if (sensor2_.acc.size() != 3 || sensor2_.gyr.size() != 3) {
      throw InputError("--acc2 and --gyr2 take three columns each: x,y,z");
    }
    read.columns.insert(read.columns.end(), sensor2_.acc.begin(), sensor2_.acc.end());
    read.columns.insert(read.columns.end(), sensor2_.gyr.begin(), sensor2_.gyr.end());
  }
  TextRecording recording = ReadRecordingFiles(files, read);
  SliceTrials(range, files.front(), &recording);

  v1::ImuRecording* imu = request.mutable_imu();
  imu->set_sample_period_s(recording.sample_period_s);
  if (fusion_time_constant_s_ > 0) imu->set_fusion_time_constant_s(fusion_time_constant_s_);
  if (hip_height_m_ > 0) imu->set_hip_height_m(hip_height_m_);
  v1::StillWindow* still = imu->mutable_still_window();
  still->set_mode(still_ == "given"    ? v1::StillWindow::MODE_GIVEN
                  : still_ == "detect" ? v1::StillWindow::MODE_DETECT
                                       : v1::StillWindow::MODE_WHOLE_TRIAL);
  still->set_start_s(still_start_s_);
  still->set_duration_s(still_duration_s_);
  still->set_allow_not_still(allow_not_still_);
  SensorFlags s1 = sensor1_, s2 = sensor2_;
  if (s1.placement.empty()) s1.placement = "lower_back";
  if (two && s2.placement.empty()) throw InputError("--placement2 is required with a second sensor");
  for (const std::vector<double>& trial : recording.trials) {
    v1::ImuTrial* t = imu->add_trials();
    FillSensor(s1, "", recording, 0, trial, t->add_sensors());
    if (two) FillSensor(s2, "2", recording, 6, trial, t->add_sensors());
  }
  return request;
}

}  // namespace balance::clients
