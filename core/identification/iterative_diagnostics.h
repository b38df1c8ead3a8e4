// Diagnostics of the estimators that go beyond the closed-form CR(m)/OLS of
// Lee, Zhang & Hogan (2021): maximum likelihood by EM (ml_estimator.h) and
// two-step GMM over the lag equations (gmm_estimator.h). Their caveats
// (non-convergence, a regularised or abandoned weight) have no counterpart in
// EstimateDiagnostics, so they get their own machine-readable codes.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace balance::identification {

enum class IterativeWarningCode {
  /// EM stopped at max_iterations before the tolerance was met: the
  /// estimate is the last iterate, not the maximum-likelihood estimate.
  kNotConverged,
  /// Spectral radius of the estimate >= 1 (the model assumes stationarity).
  kUnstableEstimate,
  /// The GMM weight (inverse moment covariance) was ill-conditioned and a
  /// ridge was added before inverting it.
  kWeightRegularized,
  /// The two-step GMM estimate was rejected (weight not positive definite or
  /// the weighted estimate unstable) and the first step, CR(L), returned.
  kWeightFallback,
  /// At least one leave-one-trial-out EM replicate stopped at its iteration
  /// limit; jackknife errors may be too small.
  kJackknifeNotConverged,
};
const char* ToString(IterativeWarningCode code);

struct IterativeWarning {
  IterativeWarningCode code;
  std::string message;  // names the rule; never contains sample values
};

struct IterativeDiagnostics {
  /// Eigenvalues of \hat A and their largest modulus.
  Eigen::VectorXcd eigenvalues;
  double spectral_radius = 0.0;
  int num_trials = 0;
  long total_samples = 0;
  int min_trial_samples = 0;
  std::vector<IterativeWarning> warnings;

  bool HasWarning(IterativeWarningCode code) const;
  void AddWarning(IterativeWarningCode code, std::string message);
};

}  // namespace balance::identification
