#include "clients/io/recording_reader.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sys/stat.h>

#include "clients/io/delimited_table.h"
#include "clients/io/input_error.h"
#include "clients/io/units.h"
#include "clients/io/text_format.h"

namespace balance::clients {
namespace {

constexpr std::string_view kXsensFirstLine = "Acquisition frequency:";

bool AllDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

struct Column {
  std::string name, unit;
};

// Xsens MT export columns carry no units; these are the export's defaults.
std::string XsensUnit(const std::string& name) {
  static const std::pair<const char*, const char*> kPrefixes[] = {
      {"FreeAcc_", "m/s^2"}, {"Acc_", "m/s^2"}, {"Gyr_", "rad/s"},
      {"Mag_", "a.u."},      {"Roll", "deg"},   {"Pitch", "deg"},
      {"Yaw", "deg"},        {"Quat_", "1"}};
  for (const auto& [prefix, unit] : kPrefixes) {
    if (name.rfind(prefix, 0) == 0) return unit;
  }
  return "";
}

double XsensFrequencyHz(std::string_view text, const std::string& source) {
  const size_t nl = text.find('\n');
  std::string_view line = text.substr(kXsensFirstLine.size(), nl == std::string_view::npos ? nl : nl - kXsensFirstLine.size());
  while (!line.empty() && line.front() == ' ') line.remove_prefix(1);
  double hz = 0.0;
  const auto [stop, ec] = std::from_chars(line.data(), line.data() + line.size(), hz);
  std::string_view rest(stop, line.data() + line.size() - stop);
  while (!rest.empty() && (rest.front() == ' ')) rest.remove_prefix(1);
  while (!rest.empty() && (rest.back() == '\r' || rest.back() == ' ')) rest.remove_suffix(1);
  if (ec != std::errc() || !(hz > 0.0) || !std::isfinite(hz)) {
    FailAt(source, 1, "", "the acquisition frequency is not a positive number");
  }
  if (rest != "Hz") FailAt(source, 1, "", "the acquisition frequency must be given in Hz");
  return hz;
}

int ResolveColumn(const std::string& spec, const std::vector<Column>& columns,
                  const std::vector<std::string>& raw, const std::string& source,
                  size_t header_line) {
  if (AllDigits(spec)) {
    const long index = std::stol(spec);
    if (index < 1 || index > static_cast<long>(columns.size())) {
      FailAt(source, header_line, spec, "no such column: the file has " +
                                            std::to_string(columns.size()) + " columns");
    }
    return static_cast<int>(index - 1);
  }
  const std::string wanted = Lower(spec);
  for (size_t i = 0; i < columns.size(); ++i) {
    if (Lower(raw[i]) == wanted || Lower(columns[i].name) == wanted) return static_cast<int>(i);
  }
  std::string known;
  for (size_t i = 0; i < raw.size(); ++i) known += (i ? ", " : "") + raw[i];
  FailAt(source, header_line, spec, "no such column (the header has: " + known + ")");
}

bool IsTimeName(const std::string& name) {
  const std::string lower = Lower(name);
  return lower.rfind("time", 0) == 0 || lower == "t" || lower == "packetcounter";
}

}  // namespace

InputFormat ParseInputFormat(const std::string& name) {
  if (name == "auto") return InputFormat::kAuto;
  if (name == "table" || name == "csv") return InputFormat::kTable;
  if (name == "xsens") return InputFormat::kXsens;
  if (name == "phone") return InputFormat::kPhone;
  throw InputError("--format must be one of auto, table, xsens, phone");
}

bool RecordingReadOptions::IsValid(std::string* error) const {
  if (!(sample_period_s >= 0.0) || !std::isfinite(sample_period_s)) {
    *error = "the sample period must be finite and >= 0";
    return false;
  }
  if (!(time_tolerance >= 0.0 && time_tolerance < 1.0)) {
    *error = "the time tolerance must be in [0, 1)";
    return false;
  }
  return true;
}

void SplitNameUnit(const std::string& header, std::string* name, std::string* unit) {
  *name = header;
  unit->clear();
  if (header.empty()) return;
  const char close = header.back();
  const char open = close == ']' ? '[' : close == ')' ? '(' : 0;
  if (open == 0) return;
  const size_t at = header.rfind(open);
  if (at == std::string::npos || at == 0) return;
  *unit = header.substr(at + 1, header.size() - at - 2);
  size_t end = at;
  while (end > 0 && header[end - 1] == ' ') --end;
  *name = header.substr(0, end);
}

TextRecording ParseRecordingText(std::string_view text, const std::string& source,
                                 const RecordingReadOptions& options) {
  std::string options_error;
  if (!options.IsValid(&options_error)) throw InputError(options_error);
  InputFormat format = options.format;
  const bool xsens_text = text.substr(0, kXsensFirstLine.size()) == kXsensFirstLine;
  if (format == InputFormat::kAuto && xsens_text) format = InputFormat::kXsens;
  if (format == InputFormat::kXsens && !xsens_text) {
    FailAt(source, 1, "", "not an Xsens export (line 1 must be 'Acquisition frequency: <f> Hz')");
  }
  const size_t skip = format == InputFormat::kXsens ? 1 : 0;
  const TableHeader header = ReadTableHeader(text, skip, source);
  const size_t header_line = skip + 1;
  std::vector<Column> columns(header.names.size());
  for (size_t i = 0; i < columns.size(); ++i) {
    SplitNameUnit(header.names[i], &columns[i].name, &columns[i].unit);
    if (format == InputFormat::kXsens && columns[i].unit.empty()) {
      columns[i].unit = XsensUnit(columns[i].name);
    }
  }
  if (format == InputFormat::kAuto) {
    format = InputFormat::kTable;
    for (const Column& c : columns) {
      const std::string lower = Lower(c.name);
      if (lower.rfind("acceleration ", 0) == 0 || lower.rfind("gyroscope ", 0) == 0) {
        format = InputFormat::kPhone;
      }
    }
  }
  const bool require_units = options.require_units || format == InputFormat::kPhone;
  const double tolerance = options.time_tolerance > 0.0 ? options.time_tolerance
                           : format == InputFormat::kPhone ? 0.05 : 1e-3;

  int time_index = -1;
  if (options.time_column.empty()) {
    for (size_t i = 0; i < columns.size(); ++i) {
      if (IsTimeName(columns[i].name)) {
        time_index = static_cast<int>(i);
        break;
      }
    }
  } else if (Lower(options.time_column) != "none") {
    time_index = ResolveColumn(options.time_column, columns, header.names, source, header_line);
  }
  const bool packet_counter = time_index >= 0 && Lower(columns[time_index].name) == "packetcounter";
  double time_factor = 1.0;
  if (time_index >= 0 && !packet_counter && options.sample_period_s == 0.0) {
    const std::string& unit = columns[time_index].unit;
    if (unit.empty()) {
      FailAt(source, header_line, header.names[time_index],
             "the time column has no unit (name it e.g. 'time[s]' or 'Time (s)')");
    }
    const SiConversion si = ToSi(unit);
    if (si.unit != "s") {
      FailAt(source, header_line, header.names[time_index], "the time unit must be s or ms");
    }
    time_factor = si.factor;
  }

  std::vector<int> wanted;
  if (options.columns.empty()) {
    for (size_t i = 0; i < columns.size(); ++i) {
      if (static_cast<int>(i) != time_index) wanted.push_back(static_cast<int>(i));
    }
  } else {
    for (const std::string& spec : options.columns) {
      wanted.push_back(ResolveColumn(spec, columns, header.names, source, header_line));
    }
  }
  if (wanted.empty()) FailAt(source, header_line, "", "no data columns besides the time column");
  TextRecording recording;
  std::vector<double> factors;
  for (const int index : wanted) {
    const Column& c = columns[index];
    if (require_units && c.unit.empty()) {
      FailAt(source, header_line, header.names[index], "the column has no unit (e.g. 'name[m]' or 'name (m)')");
    }
    const SiConversion si = ToSi(c.unit);
    recording.channel_names.push_back(c.name);
    recording.channel_units.push_back(si.unit);
    factors.push_back(si.factor);
  }
  const size_t channels = wanted.size();
  if (time_index >= 0) wanted.push_back(time_index);
  const size_t stride = wanted.size();

  std::vector<double> parsed;
  const size_t rows = ParseTableRows(text, header, wanted, options.max_samples, source, &parsed);
  if (rows == 0) FailAt(source, 0, "", "no data rows");

  const bool any_conversion = std::any_of(factors.begin(), factors.end(), [](double f) { return f != 1.0; });
  std::vector<double> values;
  if (time_index < 0 && !any_conversion) {
    values = std::move(parsed);
  } else {
    values.resize(rows * channels);
    for (size_t r = 0; r < rows; ++r) {
      for (size_t c = 0; c < channels; ++c) values[r * channels + c] = parsed[r * stride + c] * factors[c];
    }
  }

  const auto time_at = [&](size_t r) { return parsed[r * stride + channels] * time_factor; };
  if (options.sample_period_s > 0.0) {
    recording.sample_period_s = options.sample_period_s;
  } else if (format == InputFormat::kXsens) {
    recording.sample_period_s = 1.0 / XsensFrequencyHz(text, source);
    if (packet_counter) {
      for (size_t r = 1; r < rows; ++r) {
        const double step = time_at(r) - time_at(r - 1);
        if (step != 1.0 && step != -65535.0) {  // the counter wraps at 2^16
          FailAt(source, header.data_line + r, header.names[time_index],
                 "PacketCounter does not step by one: samples are missing or repeated");
        }
      }
    }
  } else {
    if (time_index < 0) {
      FailAt(source, 0, "", "no time column: give the sample period (--sample-period)");
    }
    if (rows < 2) FailAt(source, 0, "", "cannot infer the sample period from fewer than 2 rows");
    const double period = (time_at(rows - 1) - time_at(0)) / static_cast<double>(rows - 1);
    for (size_t r = 1; r < rows; ++r) {
      if (!(time_at(r) > time_at(r - 1))) {
        FailAt(source, header.data_line + r, header.names[time_index], "time does not increase");
      }
    }
    for (size_t r = 1; r < rows; ++r) {
      const double step = time_at(r) - time_at(r - 1);
      if (std::abs(step - period) > tolerance * period) {
        FailAt(source, header.data_line + r, header.names[time_index],
               "time step differs from the mean sample period by more than " +
                   std::to_string(tolerance * 100.0).substr(0, 5) + " % (a gap or jitter)");
      }
    }
    recording.sample_period_s = period;
  }
  recording.trials.push_back(std::move(values));
  return recording;
}

std::string ReadWholeFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot open the file");
  struct stat st {};
  std::string text;
  // One read into a buffer of the file's size; a growing file (or a pipe)
  // falls back to appending.
  size_t size = ::fstat(fd, &st) == 0 && st.st_size > 0 ? static_cast<size_t>(st.st_size) : 0;
  text.resize(size + 1);
  size_t used = 0;
  for (;;) {
    if (used == text.size()) text.resize(text.size() * 2 + 4096);
    const ssize_t n = ::read(fd, text.data() + used, text.size() - used);
    if (n < 0) {
      ::close(fd);
      throw InputError(path + ": cannot read the file");
    }
    if (n == 0) break;
    used += static_cast<size_t>(n);
  }
  text.resize(used);
  ::close(fd);
  return text;
}

TextRecording ReadRecordingFiles(const std::vector<std::string>& paths,
                                 const RecordingReadOptions& options) {
  if (paths.empty()) throw InputError("no recording files given");
  TextRecording merged;
  for (size_t k = 0; k < paths.size(); ++k) {
    TextRecording trial = ParseRecordingText(ReadWholeFile(paths[k]), paths[k], options);
    if (k == 0) {
      merged = std::move(trial);
      continue;
    }
    if (trial.channel_names != merged.channel_names) {
      FailAt(paths[k], 0, "", "has other channels than " + paths[0]);
    }
    if (std::abs(trial.sample_period_s - merged.sample_period_s) >
        1e-6 * merged.sample_period_s + 1e-9) {
      FailAt(paths[k], 0, "", "has another sample period than " + paths[0]);
    }
    merged.trials.push_back(std::move(trial.trials.front()));
  }
  return merged;
}

}  // namespace balance::clients
