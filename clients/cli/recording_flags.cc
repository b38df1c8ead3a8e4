#include "clients/cli/recording_flags.h"

#include "clients/cli/flag_checks.h"

namespace balance::clients {

void RecordingFlags::Add(CLI::App& app) {
  const std::string group = "Recording";
  app.add_option("--format", format_, "auto (sniffed), table, xsens or phone")
      ->check(CLI::IsMember({"auto", "table", "csv", "xsens", "phone"}))
      ->group(group);
  app.add_option("--columns", columns_,
                 "channels by header name (unit optional) or 1-based index, comma-separated "
                 "(default: all but the time column)")
      ->delimiter(',')
      ->expected(1)  // one value per occurrence: files after it stay positional
      ->allow_extra_args(false)
      ->take_all()
      ->group(group);
  app.add_option("--time-column", time_column_, "time column (default: auto-detect; 'none')")
      ->group(group);
  app.add_option("--sample-period", sample_period_s_, "sample period in s (default: from the file)")
      ->check(PositiveNumber())
      ->group(group);
  app.add_option("--time-tolerance", time_tolerance_,
                 "largest relative deviation of a time step from the mean (default 0.001; phone 0.05)")
      ->check(CLI::Range(0.0, 0.5))
      ->group(group);
  app.add_option("--max-samples", max_samples_, "keep at most N samples per trial")->group(group);
  app.add_flag("--require-units", require_units_, "every channel header must carry a unit")
      ->group(group);
}

RecordingReadOptions RecordingFlags::Options() const {
  RecordingReadOptions options;
  options.format = ParseInputFormat(format_);
  options.columns = columns_;
  options.time_column = time_column_;
  options.sample_period_s = sample_period_s_;
  options.time_tolerance = time_tolerance_;
  options.max_samples = max_samples_;
  options.require_units = require_units_;
  return options;
}

}  // namespace balance::clients
