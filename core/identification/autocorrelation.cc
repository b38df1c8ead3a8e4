#include "core/identification/autocorrelation.h"

#include <vector>

#include "core/common/check.h"
#include "core/identification/lag_products.h"

namespace balance::identification {

Eigen::MatrixXd Autocorrelation::Lag(int k) const {
  Require(k >= 0 && k <= max_lag, "Autocorrelation::Lag", Argument("lag"),
          "must be in [0, max_lag]");
  return LagBlock(mean, k);
}

Eigen::MatrixXd Autocorrelation::MeanWithout(int left_out) const {
  const int n_t = num_trials();
  Require(n_t >= 2, "Autocorrelation::MeanWithout", Argument("per_trial"),
          "must hold at least 2 trials");
  Require(left_out >= 0 && left_out < n_t, "Autocorrelation::MeanWithout",
          Argument("left_out"), "must index a trial");
  return (n_t * mean - per_trial[left_out]) / (n_t - 1);
}

Autocorrelation ComputeAutocorrelation(const TrialSet& data, int max_lag,
                                       bool remove_mean) {
  Require(max_lag >= 0, "ComputeAutocorrelation", Argument("max_lag"),
          "must be >= 0");
  // N_i > max_lag so that the lag-max_lag sum has at least one term.
  ValidateTrialSet(data, "ComputeAutocorrelation", max_lag + 1);
  return internal::ComputeAutocorrelationUnchecked(data, max_lag, remove_mean);
}

namespace internal {

Autocorrelation ComputeAutocorrelationUnchecked(const TrialSet& data,
                                                int max_lag, bool remove_mean) {
  Autocorrelation result;
  result.max_lag = max_lag;
  result.num_channels = NumChannels(data);
  const Eigen::Index n = result.num_channels;
  result.per_trial.reserve(data.trials.size());
  result.mean = Eigen::MatrixXd::Zero(n, n * (max_lag + 1));
  // Centered copies go to one buffer reused across trials and calls on this
  // thread: a fresh 288 kB allocation per trial (5 x 9000 x 4) cost as much
  // as a third of the lag-product kernel. Buffers above 8 MB are released.
  thread_local std::vector<double> buffer;
  constexpr std::size_t kKeepBufferBytes = 8u << 20;
  for (const Eigen::MatrixXd& trial : data.trials) {
    Eigen::MatrixXd sums;
    if (remove_mean) {
      buffer.resize(static_cast<std::size_t>(trial.size()));
      Eigen::Map<Eigen::MatrixXd> centered(buffer.data(), trial.rows(),
                                           trial.cols());
      // Column by column (contiguous, vectorised): the Eigen broadcast
      // expression trial.rowwise() - trial.colwise().mean() measured 4x
      // slower here.
      for (Eigen::Index c = 0; c < trial.cols(); ++c) {
        const double mean = trial.col(c).sum() / static_cast<double>(trial.rows());
        centered.col(c) = trial.col(c).array() - mean;
      }
      sums = LagProductSums(centered, max_lag);
    } else {
      sums = LagProductSums(trial, max_lag);
    }
    const double length = static_cast<double>(trial.rows());
    for (int k = 0; k <= max_lag; ++k) {
      LagBlock(sums, k) /= (length - k);  // 1/(N_i - k), per trial
    }
    result.mean += sums;
    result.trial_lengths.push_back(static_cast<long>(trial.rows()));
    result.per_trial.push_back(std::move(sums));
  }
  result.mean /= static_cast<double>(data.trials.size());
  if (buffer.capacity() * sizeof(double) > kKeepBufferBytes) {
    std::vector<double>().swap(buffer);
  }
  return result;
}

}  // namespace internal

}  // namespace balance::identification
