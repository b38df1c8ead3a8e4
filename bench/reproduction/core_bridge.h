// The only file of the reproduction tool that calls the core libraries
// (bid_identification, bid_control). Keeping the calls here lets the
// experiment code read like the paper's "Simulation setup" paragraphs.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "bench/reproduction/experiments.h"

namespace balance::reproduction {

/// n_trials trials (samples x 1) of the scalar system eq. (14) with g = h = 1.
std::vector<Eigen::MatrixXd> SimulateScalarTrials(double a, double sigma_w, double sigma_v,
                                                  int n_trials, int samples, uint64_t seed);

/// n_trials trials (samples x 4) of the nonlinear DIP under
/// tau = -K_x (x + e) + eta, measured as z = x + v, semi-implicit Euler at dt.
std::vector<Eigen::MatrixXd> SimulateDipTrials(const DipTruth& truth, double sigma_e,
                                               double sigma_eta, double sigma_v, int n_trials,
                                               int samples, double dt, uint64_t seed);

/// Discrete-time closed-loop estimate from the trials: OLS eq. (21) when
/// m == 0, CR(m) eq. (9) otherwise; H = I, trial means removed.
Eigen::MatrixXd EstimateClosedLoop(const std::vector<Eigen::MatrixXd>& trials, double dt, int m);

/// The same from one of the estimators beyond the paper (ClosedLoopEstimator):
/// kOls and kCr as EstimateClosedLoop, kGmm two-step GMM with `lags` lag
/// equations, kMl maximum likelihood by EM with the semi-implicit-Euler
/// structure when the trials have positions then velocities (even channel
/// count > 1) and the general model otherwise; default options otherwise,
/// no jackknife.
Eigen::MatrixXd EstimateClosedLoopWith(ClosedLoopEstimator estimator,
                                       const std::vector<Eigen::MatrixXd>& trials, double dt,
                                       int lags);

/// The paper's pipeline from a discrete closed-loop estimate: App. 4
/// (semi-implicit Euler inverse), first n/2 rows replaced by [0 I], then
/// eq. (13) K_x = B_c^+ (A_c - A_cl_hat).
struct ContinuousEstimate {
  Eigen::MatrixXd a_closed;
  Eigen::MatrixXd k;
};
ContinuousEstimate ToContinuousClosedLoop(const DipTruth& truth,
                                          const Eigen::Ref<const Eigen::MatrixXd>& a_discrete,
                                          double dt);

}  // namespace balance::reproduction
