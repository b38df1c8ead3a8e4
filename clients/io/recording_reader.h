// Reads at-home recordings into the packed row-major layout of
// balance.v1.Recording: one file is one trial. Formats (sniffed, or forced):
//  * table: CSV/TSV/';'/whitespace with a header line; units as
//    "name[unit]" or "name (unit)"; the time column (a header starting with
//    "time" or equal to "t") gives the sample period (force-plate exports
//    such as the BDS files: Time[s], COPx[cm], ...);
//  * xsens: the Xsens MT text export (line 1 "Acquisition frequency: 100 Hz",
//    then a tab-separated header PacketCounter, Acc_X..Z, Gyr_X..Z, Mag_X..Z);
//    the period comes from the frequency, PacketCounter must step by one;
//  * phone: phone sensor-app CSV ("Time (s)", "Acceleration x (m/s^2)", ...,
//    "Gyroscope x (rad/s)", ...); every column must carry a unit.
// Values are converted to SI (cm, mm -> m; deg -> rad; deg/s -> rad/s;
// g -> m/s^2; ms -> s) and the reported units are the SI ones.
// Errors are InputError naming the file, line and column, never a value.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace balance::clients {

enum class InputFormat { kAuto, kTable, kXsens, kPhone };

/// "auto", "table", "xsens", "phone"; throws InputError otherwise.
InputFormat ParseInputFormat(const std::string& name);

struct RecordingReadOptions {
  InputFormat format = InputFormat::kAuto;
  /// Channels by header name (with or without its unit, case-insensitive)
  /// or 1-based index. Empty = every column but the time column (xsens:
  /// but PacketCounter).
  std::vector<std::string> columns;
  /// Time column by name or index; "" = auto-detect, "none" = no time column.
  std::string time_column;
  /// Sample period in s; 0 = from the time column or the xsens frequency.
  double sample_period_s = 0.0;
  /// Largest allowed relative deviation of a time step from the mean step;
  /// 0 = the format's default (1e-3; phone 0.05, their clocks jitter).
  double time_tolerance = 0.0;
  /// Keep at most this many samples per trial from the start; 0 = all.
  size_t max_samples = 0;
  /// Every selected channel must carry a unit (phone: always).
  bool require_units = false;

  bool IsValid(std::string* error) const;
};

struct TextRecording {
  std::vector<std::string> channel_names;
  /// SI unit of each channel ("" when the file gives none).
  std::vector<std::string> channel_units;
  double sample_period_s = 0.0;
  /// trials[k]: samples x channel_names.size() values, row-major.
  std::vector<std::vector<double>> trials;

  size_t channel_count() const { return channel_names.size(); }
};

/// Parses one trial from a file's contents; `source` names it in errors.
TextRecording ParseRecordingText(std::string_view text, const std::string& source,
                                 const RecordingReadOptions& options);

/// Reads the whole file (throws InputError naming it when it cannot).
std::string ReadWholeFile(const std::string& path);

/// Each path is one trial; all must have the same channels and period.
TextRecording ReadRecordingFiles(const std::vector<std::string>& paths,
                                 const RecordingReadOptions& options);

/// Splits "name[unit]" / "name (unit)" into name and unit ("" when none).
void SplitNameUnit(const std::string& header, std::string* name, std::string* unit);

}  // namespace balance::clients
