// AssessBalance from a CSV/TSV upload: one trial per body, columns chosen by
// name in query parameters (docs/api.md lists them), so the exports of
// phones, Xsens MT software and force plates go in as they are. Numbers are
// parsed with std::from_chars; errors name the parameter, the column and
// the row, never a value.
#include "server/service/assess_csv.h"

#include <charconv>
#include <optional>
#include <string>
#include <vector>

#include "server/service/validation.h"

namespace balance::server {
namespace {

using balance::v1::AssessBalanceRequest;

std::optional<std::string> Param(const QueryParams& params, const std::string& key) {
  auto it = params.find(key);
  if (it == params.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> Split(std::string_view s, char sep) {
  std::vector<std::string> out;
  size_t begin = 0;
  while (true) {
    const size_t end = s.find(sep, begin);
    std::string_view part = s.substr(begin, end == std::string_view::npos ? s.npos : end - begin);
    while (!part.empty() && (part.front() == ' ' || part.front() == '"')) part.remove_prefix(1);
    while (!part.empty() && (part.back() == ' ' || part.back() == '"' || part.back() == '\r')) {
      part.remove_suffix(1);
    }
    out.emplace_back(part);
    if (end == std::string_view::npos) return out;
    begin = end + 1;
  }
}

bool ParseDouble(std::string_view s, double* out) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '"')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '"' || s.back() == '\r')) s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}

// The table: header names and one column of doubles per name requested.
class CsvTable {
 public:
  // Parses `body`; leading lines without the delimiter are a preamble (an
  // Xsens "Acquisition frequency: 100 Hz" line is read as the period).
  Status Parse(std::string_view body) {
    size_t pos = 0;
    int line_no = 0;
    std::string_view header;
    while (pos < body.size()) {
      const size_t end = body.find('\n', pos);
      std::string_view line = body.substr(pos, end == body.npos ? body.npos : end - pos);
      pos = end == body.npos ? body.size() : end + 1;
      ++line_no;
      if (line.find('\t') != line.npos || line.find(',') != line.npos ||
          line.find(';') != line.npos) {
        header = line;
        break;
      }
      ReadPreamble(line);
    }
    if (header.empty()) {
      return Status::InvalidField("body", "has no header line with tab-, comma- or "
                                          "semicolon-separated column names");
    }
    delimiter_ = header.find('\t') != header.npos ? '\t'
                 : header.find(',') != header.npos ? ','
                                                   : ';';
    names_ = Split(header, delimiter_);
    header_line_ = line_no;
    body_ = body.substr(pos);
    first_data_line_ = line_no + 1;
    return Status::Ok();
  }

  std::optional<double> preamble_period() const { return preamble_period_; }

  // Index of `name` in the header; an error naming `param` otherwise.
  Status Find(const std::string& name, const std::string& param, int* index) const {
    for (size_t k = 0; k < names_.size(); ++k) {
      if (names_[k] == name) {
        *index = static_cast<int>(k);
        return Status::Ok();
      }
    }
    return Status::InvalidField(
        param, "column '" + name + "' is not in the header (line " +
                   std::to_string(header_line_) + ")");
  }

  // The requested columns, each as a vector of rows. Blank lines are
  // skipped; every other row must have every requested column as a number.
  Status Read(const std::vector<int>& columns, const std::vector<std::string>& labels,
              std::vector<std::vector<double>>* out) const {
    out->assign(columns.size(), {});
    int max_column = 0;
    for (int c : columns) max_column = std::max(max_column, c);
    std::vector<std::string_view> cells;
    size_t pos = 0;
    int line_no = first_data_line_ - 1;
    while (pos < body_.size()) {
      const size_t end = body_.find('\n', pos);
      std::string_view line = body_.substr(pos, end == body_.npos ? body_.npos : end - pos);
      pos = end == body_.npos ? body_.size() : end + 1;
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.find_first_not_of(" \t") == line.npos) continue;
      cells.clear();
      size_t b = 0;
      while (true) {
        const size_t e = line.find(delimiter_, b);
        cells.push_back(line.substr(b, e == line.npos ? line.npos : e - b));
        if (e == line.npos) break;
        b = e + 1;
      }
      if (static_cast<int>(cells.size()) <= max_column) {
        return Status::InvalidField("body", "line " + std::to_string(line_no) + " has " +
                                                std::to_string(cells.size()) +
                                                " cells; the header has " +
                                                std::to_string(names_.size()));
      }
      for (size_t k = 0; k < columns.size(); ++k) {
        double x;
        if (!ParseDouble(cells[static_cast<size_t>(columns[k])], &x)) {
          return Status::InvalidField("body", "line " + std::to_string(line_no) +
                                                  ", column '" + labels[k] +
                                                  "': not a number");
        }
        (*out)[k].push_back(x);
      }
    }
    return Status::Ok();
  }

 private:
  void ReadPreamble(std::string_view line) {
    const size_t f = line.find("requency:");
    const size_t hz = line.find("Hz");
    if (f == line.npos || hz == line.npos || hz < f) return;
    double rate;
    if (ParseDouble(line.substr(f + 9, hz - f - 9), &rate) && rate > 0) {
      preamble_period_ = 1.0 / rate;
    }
  }

  char delimiter_ = ',';
  std::vector<std::string> names_;
  int header_line_ = 0, first_data_line_ = 0;
  std::string_view body_;
  std::optional<double> preamble_period_;
};

template <class Enum>
struct Name {
  const char* text;
  Enum value;
};

template <class Enum, size_t N>
Status ParseEnum(const QueryParams& params, const std::string& key, const Name<Enum> (&names)[N],
                 bool required, Enum* out) {
  const std::optional<std::string> v = Param(params, key);
  if (!v) {
    if (!required) return Status::Ok();
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + std::string(n.text);
    return Status::InvalidField(key, "is required (one of " + list + "; never guessed)");
  }
  for (const auto& n : names) {
    if (*v == n.text) {
      *out = n.value;
      return Status::Ok();
    }
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + std::string(n.text);
  return Status::InvalidField(key, "must be one of " + list);
}

constexpr Name<balance::v1::AccelerationUnit> kAccelerationUnits[] = {
    {"m/s^2", balance::v1::ACCELERATION_UNIT_METERS_PER_SECOND_SQUARED},
    {"m/s2", balance::v1::ACCELERATION_UNIT_METERS_PER_SECOND_SQUARED},
    {"g", balance::v1::ACCELERATION_UNIT_STANDARD_GRAVITY}};
constexpr Name<balance::v1::AngularRateUnit> kAngularRateUnits[] = {
    {"rad/s", balance::v1::ANGULAR_RATE_UNIT_RADIANS_PER_SECOND},
    {"deg/s", balance::v1::ANGULAR_RATE_UNIT_DEGREES_PER_SECOND}};
constexpr Name<balance::v1::SensorPlacement> kPlacements[] = {
    {"lower_back", balance::v1::SENSOR_PLACEMENT_LOWER_BACK},
    {"pelvis", balance::v1::SENSOR_PLACEMENT_PELVIS},
    {"trunk", balance::v1::SENSOR_PLACEMENT_TRUNK},
    {"shank", balance::v1::SENSOR_PLACEMENT_SHANK},
    {"thigh", balance::v1::SENSOR_PLACEMENT_THIGH}};
constexpr Name<balance::v1::SensorAxis> kAxes[] = {
    {"+x", balance::v1::SENSOR_AXIS_PLUS_X}, {"-x", balance::v1::SENSOR_AXIS_MINUS_X},
    {"+y", balance::v1::SENSOR_AXIS_PLUS_Y}, {"-y", balance::v1::SENSOR_AXIS_MINUS_Y},
    {"+z", balance::v1::SENSOR_AXIS_PLUS_Z}, {"-z", balance::v1::SENSOR_AXIS_MINUS_Z}};
constexpr Name<balance::v1::StillWindow::Mode> kStillModes[] = {
    {"whole", balance::v1::StillWindow::MODE_WHOLE_TRIAL},
    {"given", balance::v1::StillWindow::MODE_GIVEN},
    {"detect", balance::v1::StillWindow::MODE_DETECT}};
constexpr Name<balance::v1::Estimator> kEstimatorNames[] = {
    {"cr", balance::v1::ESTIMATOR_CR},
    {"ml", balance::v1::ESTIMATOR_ML},
    {"gmm", balance::v1::ESTIMATOR_GMM}};

Status ParseNumber(const QueryParams& params, const std::string& key, double* out) {
  const std::optional<std::string> v = Param(params, key);
  if (!v) return Status::Ok();
  if (!ParseDouble(*v, out)) return Status::InvalidField(key, "must be a number");
  return Status::Ok();
}

// Three column names "a,b,c" of parameter `key`.
Status ThreeColumns(const CsvTable& table, const QueryParams& params, const std::string& key,
                    std::vector<int>* columns, std::vector<std::string>* labels) {
  const std::optional<std::string> v = Param(params, key);
  if (!v) return Status::InvalidField(key, "is required: three column names x,y,z");
  const std::vector<std::string> names = Split(*v, ',');
  if (names.size() != 3) return Status::InvalidField(key, "must name three columns x,y,z");
  for (const std::string& name : names) {
    int index;
    Status s = table.Find(name, key, &index);
    if (!s.ok()) return s;
    columns->push_back(index);
    labels->push_back(name);
  }
  return Status::Ok();
}

// Sensor `suffix` ("" or "2") of the IMU upload.
Status ReadSensor(const CsvTable& table, const QueryParams& params, const std::string& suffix,
                  balance::v1::ImuSensor* sensor, std::vector<double>* times) {
  std::vector<int> columns;
  std::vector<std::string> labels;
  Status s = ThreeColumns(table, params, "acc" + suffix, &columns, &labels);
  if (s.ok()) s = ThreeColumns(table, params, "gyr" + suffix, &columns, &labels);
  int time_column = -1;
  if (s.ok() && suffix.empty() && Param(params, "time")) {
    s = table.Find(*Param(params, "time"), "time", &time_column);
    if (s.ok()) {
      columns.push_back(time_column);
      labels.push_back(*Param(params, "time"));
    }
  }
  balance::v1::AccelerationUnit acc_unit{};
  balance::v1::AngularRateUnit gyr_unit{};
  balance::v1::SensorPlacement placement{};
  balance::v1::SensorAxis up{}, anterior{};
  if (s.ok()) s = ParseEnum(params, "acc_unit" + suffix, kAccelerationUnits, true, &acc_unit);
  if (s.ok()) s = ParseEnum(params, "gyr_unit" + suffix, kAngularRateUnits, true, &gyr_unit);
  if (s.ok()) s = ParseEnum(params, "placement" + suffix, kPlacements, true, &placement);
  if (s.ok()) s = ParseEnum(params, "up_axis" + suffix, kAxes, false, &up);
  if (s.ok()) s = ParseEnum(params, "anterior_axis" + suffix, kAxes, false, &anterior);
  std::vector<std::vector<double>> values;
  if (s.ok()) s = table.Read(columns, labels, &values);
  if (!s.ok()) return s;
  sensor->set_acceleration_unit(acc_unit);
  sensor->set_angular_rate_unit(gyr_unit);
  sensor->set_placement(placement);
  sensor->set_up_axis(up);
  sensor->set_anterior_axis(anterior);
  double height = 0;
  s = ParseNumber(params, "height_above_joint_m" + suffix, &height);
  if (!s.ok()) return s;
  sensor->set_height_above_joint_m(height);
  const size_t n = values[0].size();
  sensor->mutable_acceleration()->Reserve(static_cast<int>(3 * n));
  sensor->mutable_angular_rate()->Reserve(static_cast<int>(3 * n));
  for (size_t t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) sensor->add_acceleration(values[k][t]);
    for (int k = 0; k < 3; ++k) sensor->add_angular_rate(values[3 + k][t]);
  }
  if (time_column >= 0) *times = std::move(values[6]);
  return Status::Ok();
}

Status ReadImu(const CsvTable& table, const QueryParams& params, AssessBalanceRequest* r) {
  auto* imu = r->mutable_imu();
  double period = 0;
  Status s = ParseNumber(params, "sample_period_s", &period);
  if (!s.ok()) return s;
  if (period == 0 && table.preamble_period()) period = *table.preamble_period();
  if (period == 0) {
    return Status::InvalidField("sample_period_s",
                                "is required (or a preamble line 'frequency: N Hz')");
  }
  imu->set_sample_period_s(period);
  double hip = 0;
  s = ParseNumber(params, "hip_height_m", &hip);
  if (!s.ok()) return s;
  imu->set_hip_height_m(hip);
  auto* trial = imu->add_trials();
  std::vector<double> times;
  s = ReadSensor(table, params, "", trial->add_sensors(), &times);
  if (s.ok() && Param(params, "acc2")) s = ReadSensor(table, params, "2", trial->add_sensors(), nullptr);
  if (!s.ok()) return s;
  if (!times.empty()) {
    // Timestamps relative to the first sample; the core checks monotonicity
    // and gaps and names the row.
    for (auto& sensor : *trial->mutable_sensors()) {
      for (double t : times) sensor.add_timestamps_s(t - times.front());
    }
  }
  auto* still = imu->mutable_still_window();
  balance::v1::StillWindow::Mode mode = balance::v1::StillWindow::MODE_WHOLE_TRIAL;
  s = ParseEnum(params, "still", kStillModes, false, &mode);
  still->set_mode(mode);
  double x = 0;
  if (s.ok()) s = ParseNumber(params, "still_start_s", &x);
  still->set_start_s(x);
  x = 0;
  if (s.ok()) s = ParseNumber(params, "still_duration_s", &x);
  still->set_duration_s(x);
  return s;
}

Status ReadCop(const CsvTable& table, const QueryParams& params, AssessBalanceRequest* r) {
  auto* cop = r->mutable_cop();
  double period = 0;
  Status s = ParseNumber(params, "sample_period_s", &period);
  if (!s.ok()) return s;
  if (period == 0) return Status::InvalidField("sample_period_s", "is required");
  cop->set_sample_period_s(period);
  const std::optional<std::string> unit = Param(params, "unit");
  if (!unit || unit->empty()) return Status::InvalidField("unit", "is required, e.g. cm");
  cop->set_unit(*unit);
  std::vector<int> columns(2);
  std::vector<std::string> labels;
  for (const char* key : {"ap", "ml"}) {
    const std::optional<std::string> name = Param(params, key);
    if (!name) return Status::InvalidField(key, "is required: the column name");
    s = table.Find(*name, key, &columns[labels.size()]);
    if (!s.ok()) return s;
    labels.push_back(*name);
  }
  std::vector<std::vector<double>> values;
  s = table.Read(columns, labels, &values);
  if (!s.ok()) return s;
  auto* trial = cop->add_trials();
  trial->mutable_ap()->Add(values[0].begin(), values[0].end());
  trial->mutable_ml()->Add(values[1].begin(), values[1].end());
  return Status::Ok();
}

}  // namespace

Status DecodeAssessCsv(std::string_view body, const QueryParams& params,
                       google::protobuf::Message* message) {
  auto* r = static_cast<AssessBalanceRequest*>(message);
  CsvTable table;
  Status s = table.Parse(body);
  if (!s.ok()) return s;
  const std::string source = Param(params, "source").value_or("imu");
  if (source == "imu") {
    s = ReadImu(table, params, r);
  } else if (source == "cop") {
    s = ReadCop(table, params, r);
  } else {
    return Status::InvalidField("source", "must be imu or cop");
  }
  if (!s.ok()) return s;
  double lags = 0;
  s = ParseNumber(params, "max_lag", &lags);
  if (!s.ok()) return s;
  if (lags < 0 || lags > 1000 || lags != static_cast<uint32_t>(lags)) {
    return Status::InvalidField("max_lag", "must be a whole number in [0, 1000]");
  }
  r->set_max_lag(static_cast<uint32_t>(lags));
  balance::v1::Estimator estimator = balance::v1::ESTIMATOR_UNSPECIFIED;  // CR
  s = ParseEnum(params, "estimator", kEstimatorNames, false, &estimator);
  if (!s.ok()) return s;
  r->set_estimator(estimator);
  r->set_return_states(Param(params, "return_states").value_or("") == "true");
  return Status::Ok();
}

}  // namespace balance::server
