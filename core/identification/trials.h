// Multi-trial time series for the identification estimators of Lee, Zhang &
// Hogan (2021), "Identifying human postural dynamics and control from
// unperturbed balance": n_T trials of the measured output z_t.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace balance::identification {

/// n_T recordings of the same subject/condition. Trial i is an N_i x n_z
/// matrix whose row t is z_t^T (eq. (1)); lengths N_i may differ, the channel
/// count n_z may not.
struct TrialSet {
  std::vector<Eigen::MatrixXd> trials;
  /// Sample period dt in seconds (the paper: 0.01 s, 100 Hz).
  double sample_period = 0.01;
};

/// Checks `data` for use by `function` and throws balance::InvalidInput
/// naming the field and the rule otherwise: at least one trial, every trial
/// with >= `min_samples_per_trial` rows and >= 1 column, the same column count
/// in every trial, all samples finite, sample_period finite and > 0.
/// Messages name the trial ("trials[2]") but never sample values.
void ValidateTrialSet(const TrialSet& data, const char* function,
                      int min_samples_per_trial);

/// n_z of a validated set (columns of trials[0]).
int NumChannels(const TrialSet& data);

/// Shortest trial length min_i N_i (0 for an empty set).
int MinTrialLength(const TrialSet& data);

/// Total number of samples sum_i N_i.
long TotalSamples(const TrialSet& data);

/// Copy of `data` with each trial's own column means subtracted. The
/// autocorrelation identity (2)-(6) holds for zero-mean z; a force-plate COP
/// has an offset of centimetres that would otherwise dominate R(k).
TrialSet RemoveTrialMeans(const TrialSet& data);

}  // namespace balance::identification
