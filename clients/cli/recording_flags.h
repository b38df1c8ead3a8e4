// The recording-reading flags shared by the subcommands that take files
// (--format, --columns, --time-column, --sample-period, --time-tolerance,
// --max-samples, --require-units).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "clients/io/recording_reader.h"

namespace balance::clients {

class RecordingFlags {
 public:
  /// Adds the flags to app in the group "Recording".
  void Add(CLI::App& app);
  /// The read options the flags give (throws InputError on a bad --format).
  RecordingReadOptions Options() const;

 private:
  std::string format_ = "auto";
  std::vector<std::string> columns_;
  std::string time_column_;
  double sample_period_s_ = 0.0;
  double time_tolerance_ = 0.0;
  size_t max_samples_ = 0;
  bool require_units_ = false;
};

}  // namespace balance::clients
