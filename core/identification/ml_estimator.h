// Maximum-likelihood estimation of the closed loop from noisy multi-trial
// output, by EM (Shumway & Stoffer 1982) with a steady-state Kalman filter
// and Rauch-Tung-Striebel smoother. Model (eq. (1) of Lee, Zhang & Hogan
// 2021 with H = I and white Gaussian noises):
//   x_{t+1} = A x_t + w_t,  w ~ N(0, Q);   z_t = x_t + v_t,  v ~ N(0, diag r).
// Unlike CR(m), which discards R(0) to stay unbiased under measurement
// noise, ML uses every lag and separates v from the dynamics, so it stays
// precise where sigma_v is as large as the sway (see docs/identification.md).
//
// Two parameterisations:
// * kGeneral: A (n x n), Q (n x n), r (n).
// * kSemiImplicitEuler: x = [q; qdot] (n = 2p) stepped as the paper's
//   simulator does (semi-implicit Euler, App. 4):
//     qdot+ = qdot + dt a,  q+ = q + dt qdot+,  a = F x + u,  u ~ N(0, Sigma_u)
//   i.e. x+ = (T0 + S F) x + S u with T0 = [I dt I; 0 I], S = [dt^2 I; dt I],
//   dt = TrialSet::sample_period. For the DIP (p = 2) this leaves
//   F (2 x 4), Sigma_u (2 x 2 symmetric) and r (4): 15 parameters instead of
//   36, and a noise Q = S Sigma_u S^T of rank p, which is how the
//   linearised DIP's torque noise (tau = -K(x + e) + eta) enters.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/identification/iterative_diagnostics.h"
#include "core/identification/trials.h"

namespace balance::identification {

enum class MlStructure {
  kGeneral,            ///< A, Q, diagonal R free
  kSemiImplicitEuler,  ///< A = T0 + S F (header); needs an even n_z
};

/// Where EM starts (on a case-2 DIP data set all three reach the same
/// maximum, tests/identification/ml_gmm_test.cc).
enum class MlStart {
  kOls,  ///< eq. (21)
  kCr,   ///< CR(start_lags), eq. (9)
  kGmm,  ///< two-step GMM with start_lags lag equations (gmm_estimator.h)
};

/// How the EM iteration is accelerated.
enum class MlAcceleration {
  kNone,     ///< plain EM (monotone, slow where the noise is large)
  kSquarem,  ///< SQUAREM, Varadhan & Roland 2008, scheme S3
  kAnderson, ///< Anderson acceleration (anderson_acceleration.h)
  /// BFGS on the log-likelihood, gradient by Fisher's identity from each
  /// E-step, started at the inverse complete-data information (Lange 1995)
  kQuasiNewton,
};

struct MlOptions {
  MlStructure structure = MlStructure::kSemiImplicitEuler;
  MlStart start = MlStart::kCr;
  /// m of CR(m) / L of GMM for the start.
  int start_lags = 10;
  /// Upper bound on EM map evaluations (E-steps), SQUAREM steps included.
  /// On the paper's DIP at sigma_v = 0.005, 40-1200 were needed.
  int max_iterations = 3000;
  /// Converged when one EM step changes every parameter block (A or F; Q or
  /// Sigma_u; r) by less than tolerance relative to the block's norm.
  /// Plain EM creeps where the noise is as large as the sway (its step is
  /// then far smaller than its distance to the maximum); Anderson
  /// acceleration reaches the same test much closer to the maximum.
  double tolerance = 1e-6;
  /// kQuasiNewton: converged when the next step's predicted gain in
  /// log-likelihood, g^T H g / 2, is at most this (nats), or when a full
  /// step changes every block by less than `tolerance`; the gain test
  /// waits for one BFGS update per parameter. 1e-2 nats is a 200th of the
  /// ~2-nat half-width of a 95 % likelihood interval.
  double gain_tolerance = 1e-2;
  /// kAnderson: one E-step per iteration, a step that lowers the
  /// log-likelihood is replaced by the plain EM step and the history reset
  /// (so the likelihood never falls). kSquarem: monotone backtracking on the
  /// likelihood, blocks scaled to their start size. On the paper's DIP
  /// (tests, docs/identification.md) Anderson needs several times fewer
  /// E-steps than SQUAREM, and kQuasiNewton as many as Anderson where that
  /// is fast and ~6 x fewer where EM creeps (case 1, sigma_v = 0.005).
  MlAcceleration acceleration = MlAcceleration::kQuasiNewton;
  /// Difference pairs kept by kAnderson (the structured DIP model has 15
  /// parameters; memory >= that makes it GMRES-like near the maximum).
  int anderson_memory = 15;
  /// kAnderson keeps an accelerated step whose log-likelihood is at most
  /// this many nats below the best point seen (a 95 % likelihood interval
  /// is ~2 nats wide); larger drops reset it to the EM step. 0 = monotone.
  double anderson_slack = 1.0;
  /// Subtract each trial's mean first (the model is zero-mean).
  bool remove_mean = true;
  /// Leave-one-trial-out jackknife: EM re-run on each n_T - 1 subset,
  /// started at the full-data estimate. Needs n_T >= 2.
  bool compute_standard_errors = true;
  /// E-step limit per jackknife replicate (0 = max_iterations).
  int jackknife_max_iterations = 0;

  bool IsValid(std::string* error) const;
};

struct MlSummary {
  /// Log-likelihood of the returned parameters (steady-state filter, each
  /// trial's first sample with the steady-state prediction covariance).
  double log_likelihood = 0.0;
  /// E-steps used (each is one filter + smoother pass over every trial).
  int iterations = 0;
  /// Accelerated steps rejected (each costs one extra E-step).
  int rejected_steps = 0;
  bool converged = false;
  /// Estimated measurement-noise SD per channel, sqrt(r_i).
  Eigen::VectorXd measurement_noise_sd;
  /// Process noise: Sigma_u (p x p) for kSemiImplicitEuler, Q for kGeneral.
  Eigen::MatrixXd process_noise_covariance;
  /// F (p x n) of kSemiImplicitEuler (empty for kGeneral).
  Eigen::MatrixXd acceleration_matrix;
};

struct MlEstimate {
  Eigen::MatrixXd A;  ///< n_z x n_z, state coordinates (H = I)
  MlSummary summary;
  IterativeDiagnostics diagnostics;
  /// Same meaning as Estimate::standard_errors / jackknife_replicates
  /// (pass the replicates to JackknifeStandardErrors for derived gains).
  Eigen::MatrixXd standard_errors;
  std::vector<Eigen::MatrixXd> jackknife_replicates;
};

/// Throws InvalidInput for bad options or data (every N_i >= start_lags + 3
/// and >= 3; n_z even for kSemiImplicitEuler), NumericalFailure when the
/// start is unusable (e.g. constant channels). Non-convergence is a
/// kNotConverged warning, not an exception.
MlEstimate EstimateMl(const TrialSet& data, const MlOptions& options);

}  // namespace balance::identification
