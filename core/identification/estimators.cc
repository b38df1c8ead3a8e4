#include "core/identification/estimators.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/identification/pseudo_inverse.h"
#include "core/identification/spectral_radius.h"

namespace balance::identification {
namespace {

// H must be invertible well beyond rounding: H^{-1} amplifies errors by its
// condition number, and 1e12 already leaves ~4 significant digits.
constexpr double kMinReciprocalConditionOfH = 1e-12;

void ThrowIfInvalid(const EstimatorOptions& options, const char* function) {
  RequireValid(options, function);
}

void RequireHMatchesChannels(const EstimatorOptions& options, int channels,
                             const char* function) {
  if (options.H.size() == 0) return;
  Require(options.H.rows() == channels, function, Argument("options.H"), "is ",
          options.H.rows(), " x ", options.H.cols(), " but the trials have ",
          channels, " channels; H must be n_z x n_z");
}

// Columns of the stacked [R(0) .. R(L)] that eqs. (8), (9), (21) use:
// A_z X = Y with X = [R(first) .. R(first+count-1)], Y shifted by one lag.
internal::RightSolve SolveLags(const Eigen::MatrixXd& stacked,
                               EstimatorMethod method, int lags,
                               double tolerance) {
  const Eigen::Index n = stacked.rows();
  int first = 0;
  int count = 1;
  switch (method) {
    case EstimatorMethod::kCr: first = 1; count = lags; break;       // eq. (9)
    case EstimatorMethod::kCrAtLag: first = lags; count = 1; break;  // eq. (8)
    default: first = 0; count = 1; break;                            // eq. (21)
  }
  return internal::SolveRightPseudoInverse(
      stacked.middleCols((first + 1) * n, count * n),
      stacked.middleCols(first * n, count * n), tolerance);
}

// H^{-1} A_z H: back from measurement to state coordinates, eqs. (8), (9).
Eigen::MatrixXd ToStateCoordinates(const Eigen::MatrixXd& a_z,
                                   const Eigen::MatrixXd& h) {
  if (h.size() == 0) return a_z;
  return h.fullPivLu().solve(a_z * h);
}

using internal::SpectralRadius;

void AddWarning(EstimateDiagnostics& d, WarningCode code,
                const std::string& message) {
  d.warnings.push_back({code, message});
}

int MinLength(const Autocorrelation& r) {
  long shortest = r.trial_lengths.empty() ? 0 : r.trial_lengths[0];
  for (long length : r.trial_lengths) shortest = std::min(shortest, length);
  return static_cast<int>(shortest);
}

}  // namespace

bool EstimatorOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (m < 0) return fail("m must be >= 0 (0 = choose automatically)");
  if (max_automatic_m < 1) return fail("max_automatic_m must be >= 1");
  if (!(std::isfinite(pinv_relative_tolerance) &&
        pinv_relative_tolerance >= 0.0 && pinv_relative_tolerance < 1.0)) {
    return fail("pinv_relative_tolerance must be finite and in [0, 1)");
  }
  if (!(std::isfinite(near_zero_threshold) && near_zero_threshold >= 0.0)) {
    return fail("near_zero_threshold must be finite and >= 0");
  }
  if (!(ill_conditioned_threshold > 1.0)) {
    return fail("ill_conditioned_threshold must be > 1");
  }
  if (!(std::isfinite(min_samples_per_unknown) &&
        min_samples_per_unknown >= 0.0)) {
    return fail("min_samples_per_unknown must be finite and >= 0");
  }
  if (H.size() != 0) {
    if (H.rows() != H.cols()) {
      return fail("H must be square (n_z x n_z) or empty for identity");
    }
    if (!AllFinite(H)) return fail("H must be finite (no NaN or Inf)");
    const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(H)
                                      .singularValues();
    if (!(sigma(sigma.size() - 1) >
          kMinReciprocalConditionOfH * sigma(0))) {
      return fail(
          "H must be invertible (sigma_min / sigma_max > 1e-12); the method "
          "needs as many independent measurements as states");
    }
  }
  return true;
}

Eigen::MatrixXd JackknifeStandardErrors(
    const std::vector<Eigen::MatrixXd>& replicates) {
  Require(replicates.size() >= 2, "JackknifeStandardErrors",
          Argument("replicates"), "must hold at least 2 replicates");
  const Eigen::Index rows = replicates[0].rows();
  const Eigen::Index cols = replicates[0].cols();
  Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(rows, cols);
  for (std::size_t j = 0; j < replicates.size(); ++j) {
    Require(replicates[j].rows() == rows && replicates[j].cols() == cols,
            "JackknifeStandardErrors", Argument("replicates", j),
            "differs in size from replicates[0]");
    mean += replicates[j];
  }
  const double n = static_cast<double>(replicates.size());
  mean /= n;
  Eigen::MatrixXd sum_sq = Eigen::MatrixXd::Zero(rows, cols);
  for (const auto& r : replicates) sum_sq += (r - mean).array().square().matrix();
  return ((n - 1.0) / n * sum_sq).cwiseSqrt();
}

Estimate EstimateFromAutocorrelation(const Autocorrelation& autocorrelation,
                                     EstimatorMethod method, int lags,
                                     const EstimatorOptions& options) {
  const char* function = "EstimateFromAutocorrelation";
  ThrowIfInvalid(options, function);
  Require(method != EstimatorMethod::kMvar, function, Argument("method"),
          "kMvar is served by EstimateMvar");
  if (method == EstimatorMethod::kOls) lags = 0;
  Require(lags >= (method == EstimatorMethod::kOls ? 0 : 1), function,
          Argument("lags"), "must be >= 1 for CR");
  Require(autocorrelation.max_lag >= lags + 1, function,
          Argument("autocorrelation.max_lag"), "must be >= lags + 1");
  const int n = autocorrelation.num_channels;
  Require(n > 0 && autocorrelation.num_trials() > 0, function,
          Argument("autocorrelation"), "is empty");
  const Eigen::Index stacked_cols =
      static_cast<Eigen::Index>(n) * (autocorrelation.max_lag + 1);
  Require(autocorrelation.mean.rows() == n &&
              autocorrelation.mean.cols() == stacked_cols &&
              autocorrelation.trial_lengths.size() ==
                  autocorrelation.per_trial.size(),
          function, Argument("autocorrelation"),
          "is inconsistent: mean must be n_z x n_z(max_lag+1) and "
          "trial_lengths must have one entry per trial");
  for (const auto& r : autocorrelation.per_trial) {
    Require(r.rows() == n && r.cols() == stacked_cols, function,
            Argument("autocorrelation.per_trial"),
            "entries must be n_z x n_z(max_lag+1)");
  }
  if (!AllFinite(autocorrelation.mean)) {
    // Finite samples whose products overflow (|z| ~ 1e154 or more).
    throw NumericalFailure(function, "autocorrelation",
                           "overflowed; rescale the data");
  }
  RequireHMatchesChannels(options, n, function);
  // Every lag product zero: the trials do not vary once each trial's mean
  // is removed (constant data), or their products underflow. The pseudo-
  // inverse would return A = 0 with an infinite condition number, an
  // "estimate" of nothing.
  Require((autocorrelation.mean.array() != 0.0).any(), function, Argument("autocorrelation"),
          "is zero at every lag: the trials do not vary (constant after removing each "
          "trial's mean, or smaller than ~1e-154 so their products underflow); there is "
          "nothing to identify");
  const double tol = options.pinv_relative_tolerance;

  const internal::RightSolve solve =
      SolveLags(autocorrelation.mean, method, lags, tol);
  Estimate estimate;
  estimate.A = ToStateCoordinates(solve.solution, options.H);

  EstimateDiagnostics& d = estimate.diagnostics;
  d.method = method;
  d.lags = lags;
  d.condition_number = solve.condition_number;
  d.rank = solve.rank;
  d.num_trials = autocorrelation.num_trials();
  for (long length : autocorrelation.trial_lengths) d.total_samples += length;
  d.min_trial_samples = MinLength(autocorrelation);
  d.eigenvalues = estimate.A.eigenvalues();
  d.spectral_radius = d.eigenvalues.cwiseAbs().maxCoeff();
  // Similarity by H does not change eigenvalues, so A_z suffices here.
  d.ols_spectral_radius =
      method == EstimatorMethod::kOls
          ? d.spectral_radius
          : SpectralRadius(
                SolveLags(autocorrelation.mean, EstimatorMethod::kOls, 0, tol)
                    .solution);

  if (method != EstimatorMethod::kOls &&
      d.ols_spectral_radius < options.near_zero_threshold) {
    AddWarning(d, WarningCode::kNearZeroDynamics,
               "spectral radius of the OLS estimate is below "
               "near_zero_threshold; CR is imprecise for near-zero dynamics "
               "(Lee 2021, Fig. 1: use OLS when |a_OLS| < 0.1)");
  }
  if (d.spectral_radius >= 1.0) {
    AddWarning(d, WarningCode::kUnstableEstimate,
               "spectral radius of the estimate is >= 1: the fitted system is "
               "unstable, contradicting the stationarity the method assumes");
  }
  // Unknowns per row of the least-squares system: n_z m for the stacked
  // eq. (9), n_z for a single square block (eqs. (8), (21)).
  const int unknowns_per_row =
      method == EstimatorMethod::kCr ? n * lags : n;
  if (d.min_trial_samples - (lags + 1) <
      options.min_samples_per_unknown * unknowns_per_row) {
    std::ostringstream message;
    message << "shortest trial gives fewer than "
            << options.min_samples_per_unknown
            << " lag products per unknown (n_z * lags = " << unknowns_per_row
            << "); the estimate is noisy, reduce m or record longer trials";
    AddWarning(d, WarningCode::kFewSamplesForLags, message.str());
  }
  if (!(solve.condition_number <= options.ill_conditioned_threshold)) {
    AddWarning(d, WarningCode::kIllConditionedLagStack,
               "condition number of the inverted autocorrelation matrix "
               "exceeds ill_conditioned_threshold; large lags amplify "
               "estimation error (Lee 2021, text before eq. (9))");
  }
  if (solve.rank < n) {
    AddWarning(d, WarningCode::kRankDeficient,
               "the pseudo-inverse dropped singular values: some directions "
               "of A are not identifiable (constant or duplicated channels?)");
  }

  if (options.compute_standard_errors && autocorrelation.num_trials() >= 2) {
    estimate.jackknife_replicates.reserve(autocorrelation.num_trials());
    for (int j = 0; j < autocorrelation.num_trials(); ++j) {
      estimate.jackknife_replicates.push_back(ToStateCoordinates(
          SolveLags(autocorrelation.MeanWithout(j), method, lags, tol)
              .solution,
          options.H));
    }
    estimate.standard_errors =
        JackknifeStandardErrors(estimate.jackknife_replicates);
  }
  return estimate;
}

int ChooseNumberOfLags(const TrialSet& data, const EstimatorOptions& options,
                       std::vector<double>* scores) {
  const char* function = "ChooseNumberOfLags";
  ThrowIfInvalid(options, function);
  ValidateTrialSet(data, function, 3);
  const int shortest = MinTrialLength(data);
  const int n = NumChannels(data);
  // Folds: the trials, or the two halves of a single trial.
  TrialSet halves;
  if (data.trials.size() < 2) {
    const Eigen::MatrixXd& only = data.trials[0];
    const Eigen::Index half = only.rows() / 2;
    halves.sample_period = data.sample_period;
    halves.trials = {only.topRows(half), only.bottomRows(only.rows() - half)};
  }
  const TrialSet& folds = data.trials.size() >= 2 ? data : halves;
  const int fold_length = MinTrialLength(folds);
  // Each candidate needs its lags well inside the shortest fold.
  const int largest = std::max(
      1, std::min(options.max_automatic_m, fold_length / 10 - 1));
  Require(fold_length >= largest + 2, function, Argument("trials"),
          "are too short (", shortest, " samples) to choose m");
  const Autocorrelation r = internal::ComputeAutocorrelationUnchecked(
      folds, largest + 1, options.remove_mean);
  std::vector<double> score(largest, 0.0);
  for (int j = 0; j < r.num_trials(); ++j) {
    const Eigen::MatrixXd training = r.MeanWithout(j);
    const Eigen::MatrixXd& held_out = r.per_trial[j];
    // Same held-out equations R_j(k+1) = A R_j(k), k = 1..largest, for all m.
    const Eigen::MatrixXd y = held_out.middleCols(2 * n, largest * n);
    const Eigen::MatrixXd x = held_out.middleCols(n, largest * n);
    for (int m = 1; m <= largest; ++m) {
      const Eigen::MatrixXd a_z =
          SolveLags(training, EstimatorMethod::kCr, m,
                    options.pinv_relative_tolerance)
              .solution;
      score[m - 1] += (y - a_z * x).squaredNorm();
    }
  }
  const int best = static_cast<int>(
      std::min_element(score.begin(), score.end()) - score.begin()) + 1;
  if (scores != nullptr) *scores = score;
  return best;
}

namespace {

Estimate EstimateWithLags(const TrialSet& data, EstimatorMethod method,
                          int lags, bool automatic,
                          const EstimatorOptions& options,
                          const char* function) {
  ThrowIfInvalid(options, function);
  // Error (not warning) when a lag the estimator needs has no products:
  // every N_i must exceed the largest lag, lags + 1.
  ValidateTrialSet(data, function, automatic ? 3 : lags + 2);
  RequireHMatchesChannels(options, NumChannels(data), function);
  std::vector<double> scores;
  bool fallback = false;
  if (automatic) lags = ChooseNumberOfLags(data, options, &scores);
  fallback = automatic && data.trials.size() < 2;
  const Autocorrelation r = internal::ComputeAutocorrelationUnchecked(
      data, lags + 1, options.remove_mean);
  Estimate estimate = EstimateFromAutocorrelation(r, method, lags, options);
  estimate.diagnostics.lags_chosen_automatically = automatic;
  estimate.diagnostics.automatic_m_scores = std::move(scores);
  if (fallback) {
    AddWarning(estimate.diagnostics, WarningCode::kAutomaticMFallback,
               "one trial only: m was cross-validated between its two halves");
  }
  return estimate;
}

}  // namespace

Estimate EstimateCr(const TrialSet& data, const EstimatorOptions& options) {
  ThrowIfInvalid(options, "EstimateCr");
  return EstimateWithLags(data, EstimatorMethod::kCr, options.m,
                          options.m == 0, options, "EstimateCr");
}

Estimate EstimateCrAtLag(const TrialSet& data, int k,
                         const EstimatorOptions& options) {
  Require(k >= 1, "EstimateCrAtLag", Argument("k"),
          "must be >= 1 (k = 0 is OLS)");
  return EstimateWithLags(data, EstimatorMethod::kCrAtLag, k, false, options,
                          "EstimateCrAtLag");
}

Estimate EstimateOls(const TrialSet& data, const EstimatorOptions& options) {
  return EstimateWithLags(data, EstimatorMethod::kOls, 0, false, options,
                          "EstimateOls");
}

}  // namespace balance::identification
