// Builds AssessBalanceRequest from recording files (one file per trial):
// an IMU export (Xsens MT text, phone CSV, or a table with --acc/--gyr
// columns) or a force-plate table (--ap/--ml COP columns). Units come from
// the file (header units, the Xsens export's documented defaults) or from
// an explicit flag; a channel with neither is an input error, never a guess.
// Shared by `assess` and `report` so both send the same request.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>
#include <vector>

#include "balance/v1/assess.pb.h"
#include "clients/cli/recording_flags.h"
#include "clients/io/recording_reader.h"

namespace balance::clients {

/// Sample range [begin, end) kept from every trial; end 0 = to the end.
struct SampleRange {
  size_t begin = 0;
  size_t end = 0;
};

/// "A:B", "A:" or ":B" (0-based, B exclusive); throws InputError naming
/// `flag` otherwise.
SampleRange ParseSampleRange(const std::string& text, const std::string& flag);

/// Keeps rows [range.begin, range.end) of every trial; throws InputError
/// (naming `source`) when a trial is shorter than range.end or the range
/// is empty.
void SliceTrials(const SampleRange& range, const std::string& source, TextRecording* recording);

/// One sensor's columns and mounting, as given on the command line.
struct SensorFlags {
  std::vector<std::string> acc, gyr;
  std::string acc_unit, gyr_unit;
  std::string placement;
  std::string up_axis, anterior_axis;
  double height_above_joint_m = 0.0;
};

class AssessFlags {
 public:
  /// Adds the recording flags (RecordingFlags) and the assess flags.
  void Add(CLI::App& app);
  /// Reads `files` (one per trial) and builds the request.
  v1::AssessBalanceRequest MakeRequest(const std::vector<std::string>& files) const;
  bool return_states = false;

 private:
  RecordingFlags recording_;
  std::string source_ = "auto";
  std::string samples_;
  SensorFlags sensor1_, sensor2_;
  std::vector<std::string> ap_ml_;
  std::string cop_unit_;
  std::string still_ = "whole";
  double still_start_s_ = 0.0, still_duration_s_ = 0.0;
  bool allow_not_still_ = false;
  double fusion_time_constant_s_ = 0.0, hip_height_m_ = 0.0;
  uint32_t max_lag_ = 0;
  std::string estimator_;  ///< "" (the server's default, CR), cr, ml or gmm
  double body_mass_kg_ = 0.0, body_height_m_ = 0.0;
  bool bypass_cache_ = false;
};

}  // namespace balance::clients
