#include "core/identification/trials.h"

#include <cmath>

#include "core/common/check.h"

namespace balance::identification {

void ValidateTrialSet(const TrialSet& data, const char* function,
                      int min_samples_per_trial) {
  Require(std::isfinite(data.sample_period) && data.sample_period > 0.0,
          function, Argument("sample_period"), "must be finite and > 0");
  Require(!data.trials.empty(), function, Argument("trials"),
          "is empty; at least one trial is required");
  const Eigen::Index channels = data.trials.front().cols();
  for (std::size_t i = 0; i < data.trials.size(); ++i) {
    const Eigen::MatrixXd& trial = data.trials[i];
    Require(
        trial.rows() > 0 && trial.cols() > 0, function, Argument("trials", i),
        "is empty; every trial needs samples (rows) and channels (columns)");
    Require(trial.cols() == channels, function, Argument("trials", i), "has ",
            trial.cols(), " channels but trials[0] has ", channels,
            "; all trials must have the same channel count");
    Require(trial.rows() >= min_samples_per_trial, function,
            Argument("trials", i), "has ", trial.rows(), " samples; at least ",
            min_samples_per_trial, " are needed for the lags requested");
    // Fast path: an IEEE sum containing any NaN or +-Inf is NaN or +-Inf, so
    // a finite (vectorised) sum proves every sample finite. Only when the sum
    // is not finite (a bad sample, or overflow of huge values) is the exact
    // element-wise check needed.
    Require(std::isfinite(trial.sum()) || AllFinite(trial), function,
            Argument("trials", i),
            "contains NaN or Inf; all samples must be finite");
  }
}

int NumChannels(const TrialSet& data) {
  return data.trials.empty() ? 0 : static_cast<int>(data.trials[0].cols());
}

int MinTrialLength(const TrialSet& data) {
  if (data.trials.empty()) return 0;
  Eigen::Index shortest = data.trials[0].rows();
  for (const auto& trial : data.trials) {
    shortest = std::min(shortest, trial.rows());
  }
  return static_cast<int>(shortest);
}

long TotalSamples(const TrialSet& data) {
  long total = 0;
  for (const auto& trial : data.trials) total += trial.rows();
  return total;
}

TrialSet RemoveTrialMeans(const TrialSet& data) {
  TrialSet centered;
  centered.sample_period = data.sample_period;
  centered.trials.reserve(data.trials.size());
  for (const auto& trial : data.trials) {
    centered.trials.push_back(trial.rowwise() - trial.colwise().mean());
  }
  return centered;
}

}  // namespace balance::identification
