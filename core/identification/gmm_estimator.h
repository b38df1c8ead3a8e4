// Two-step generalised method of moments (GMM) over the lag equations behind
// CR(m) (Lee, Zhang & Hogan 2021, eqs. (8)-(9)):
//   g_k(A) = \hat R(k+1) - A \hat R(k) = 0,  k = 1..L,
// i.e. E[eps_{t+k+1} z_t^T] = 0 with eps_{t+1} = z_{t+1} - A z_t. CR(L) is
// GMM with the identity weight; step two weights the n_z^2 L moments by the
// inverse of their long-run covariance. Under Gaussian z (Isserlis' theorem,
// keeping the term that does not vanish at the truth) and eps an MA(1)
// (eps_{t+1} = w_t + v_{t+1} - A v_t):
//   C_{kl} = sum_{m=-1}^{1} R(l-k+m) (x) Gamma(m),  R(-p) = R(p)^T,
//   Gamma(m) = E[eps_{t+m} eps_t^T], from \hat R and the step-one A:
//   Gamma(0) = R(0) - A R(1)^T - R(1) A^T + A R(0) A^T,
//   Gamma(1) = R(1) - R(2) A^T - A R(0) + A R(1) A^T.
// vec(\hat A) = (G C^{-1} G^T)^{-1} G C^{-1} vec(Y), G = X (x) I,
// X = [R(1)..R(L)], Y = [R(2)..R(L+1)]. Measurement matrix H = I.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/identification/autocorrelation.h"
#include "core/identification/iterative_diagnostics.h"
#include "core/identification/trials.h"

namespace balance::identification {

struct GmmOptions {
  /// Number of lag equations L. 10 as CR(10); larger L makes the
  /// n_z^2 L square weight harder to estimate (with L = 20 one of a dozen
  /// simulated DIP data sets gave a 58 % gain error).
  int lags = 10;
  /// Subtract each trial's mean first (the method assumes zero-mean z).
  bool remove_mean = true;
  /// The moment covariance C is inverted through its eigen-decomposition;
  /// eigenvalues below min_weight_rcond * lambda_max are raised to that
  /// value (kWeightRegularized). If C has no positive eigenvalue, or the
  /// weighted estimate is unstable while CR(L) is not, CR(L) is returned
  /// (kWeightFallback).
  double min_weight_rcond = 1e-10;
  /// CR(L) is also returned (kWeightFallback) when Hansen's J exceeds
  /// max_j_per_dof * n_z^2 (L - 1): under the model J ~ chi^2 with that many
  /// degrees of freedom, so J/dof > 2 has p < 1e-12 at the DIP's 144. On 10
  /// simulated DIP data sets J/dof was 0.9-1.4, and 3.3 on the one where
  /// step two broke (e_K 41 %).
  double max_j_per_dof = 2.0;
  /// Leave-one-trial-out jackknife (weight re-estimated per replicate from
  /// the kept per-trial autocorrelations; no second pass over the data).
  bool compute_standard_errors = true;

  bool IsValid(std::string* error) const;
};

struct GmmEstimate {
  Eigen::MatrixXd A;  ///< n_z x n_z
  /// First step, CR(L) (eq. (9) with m = L).
  Eigen::MatrixXd first_step_A;
  /// Hansen's J = n_eff g^T C^{-1} g at \hat A, n_eff = n_T^2 / sum_i 1/N_i
  /// (the trial average of R^(i) has covariance C / n_eff); approximately
  /// chi^2 with n_z^2 (L - 1) degrees of freedom under the model. Of the
  /// step-two fit, also when it was rejected; 0 when step two failed.
  double j_statistic = 0.0;
  IterativeDiagnostics diagnostics;
  /// Same meaning as Estimate::standard_errors / jackknife_replicates.
  Eigen::MatrixXd standard_errors;
  std::vector<Eigen::MatrixXd> jackknife_replicates;
};

/// Throws InvalidInput for bad options or data (every N_i must exceed
/// lags + 2, see ValidateTrialSet).
GmmEstimate EstimateGmm(const TrialSet& data, const GmmOptions& options);

/// The same from precomputed autocorrelations (max_lag >= options.lags + 1).
GmmEstimate EstimateGmmFromAutocorrelation(const Autocorrelation& r,
                                           const GmmOptions& options);

}  // namespace balance::identification
