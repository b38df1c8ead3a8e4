// Output-error (simulation-based) fit of the delayed-PD model eq. (3) to a
// push recovery, used to refine the eq. (11) sweep of recovery_fit.h.
//
// Why: eq. (11) is an equation-error criterion on theta'' from a smoothing
// differentiator. At 0.02 deg tilt noise (120 Hz) the noise of theta'' is of
// the size of the recovery's theta'' itself and eq. (11) is nearly flat along
// a (p, d, tau) valley, so tau moves by tens of ms (docs/recovery.md). The
// output-error criterion compares theta itself (SNR ~ 200 per sample):
//
//   J(p, d, tau) = min_{x0, v0, delta} sum_k (theta_sim(t_k) - theta_k)^2,
//                  t_k in [t1, t1 + t_p],
//
// theta_sim = x + delta where x solves eq. (3)
//   x''(t) = a x(t) - p x(t - tau) - d x'(t - tau)       (t >= t1)
// with x(t1) = x0, x'(t1) = v0 (free: the standard output-error treatment of
// the unknown initial state, no differentiated noise enters) and the initial
// function x(s) = theta_h(s) - delta for s < t1, theta_h the measured,
// smoothed history (Savitzky-Golay value and slope, cubic Hermite, C^1 in s).
// delta is a residual posture offset (optional; c = (a - p) delta of
// FitGainsAtFixedDelay in output form).
//
// x is linear in (x0, v0, delta) for fixed (p, d, tau): four solutions of
// eq. (3) are integrated at once and (x0, v0, delta) are eliminated by linear
// least squares (variable projection, Golub & Pereyra 1973). Ceres minimises
// the projected residual over (p, d, tau) with central numeric derivatives.
// The DDE is integrated by the method of steps with RK4 on a step dividing
// tau (breaking points t1 + k tau on nodes; delayed values by cubic Hermite
// interpolation of the stored (x, x', x'') nodes, as in dde_simulator.h), so
// J is smooth in tau except where the step count changes, at tau = k
// max_step_s (jumps of ~1e-7 rad in theta_sim, far below tilt noise; a
// Cramer-Rao Jacobian by differences must not straddle them: use a finer
// step there, docs/recovery.md).
//
// Force-release model (model_force_release; the force-release protocol of Zelei et al. 2021, Methods
// "Procedure"): the subject leans against a held force, which is released
// at t1 = t0. The controller keeps acting on the pre-release reference
// posture x_r until the release is sensed, so for t >= t0
//   x''(t) = a x(t) - p (x(t - tau) - x_r 1[t < t0 + tau]) - d x'(t - tau),
// i.e. eq. (3) plus the held-reference input p x_r on [t0, t0 + tau). With
// a still pre-release lean (x = x_r) the body only falls passively
// (x'' = a x) until t0 + tau, where theta'' jumps: the inflection point
// at t0 + tau that Zelei et al. 2021 (Results) names as the reaction time. x_r is
// one more linear parameter of the projection, and its response needs no
// extra integration: the held input equals the feedback to a history
// shifted by -x_r, which the offset column already integrates. t0 may fall
// between samples (PreparedRecovery::fit_start_offset_s).
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/recovery/fixed_delay_fit.h"

namespace balance::recovery {

struct OutputErrorFitOptions {
  /// Largest RK4 step [s]; the step used is tau / ceil(tau / max_step_s).
  /// Default 1/120 s (one sample): against dde_simulator.h at 1 ms the
  /// window differs by <= 5e-7 rad (measured; 1/1000 s gives 1e-7, the
  /// floor set by the smoothed history), far below 0.02 deg = 3.5e-4 rad;
  /// half the cost of 1/240 s.
  double max_step_s = 1.0 / 120.0;
  /// Bounds of tau [s]. Defaults [0.005, 0.4]: Zelei et al.'s sweep range; the
  /// lower bound keeps the step (<= tau) from vanishing.
  double tau_min_s = 0.005;
  double tau_max_s = 0.4;
  /// Fit the residual posture offset delta. Default true.
  bool fit_posture_offset = true;
  /// Fit x(t1), x'(t1) freely (variable projection) instead of continuing
  /// the measured, smoothed history: x(t1) = theta_h(t1) - delta,
  /// x'(t1) = theta_h'(t1). Default true: measured at 0.02 deg noise over
  /// 8 seeds it gave the smaller worst-case errors at tau = 0.15 s (tau
  /// 7.9 vs 9.8 ms, docs/recovery.md); theta_h'(t1) from the differentiator
  /// carries noise that the free state avoids.
  bool fit_initial_state = true;
  /// Fit from a force release at t1 (the model above) instead of a free
  /// response. Default false. Set by FitRecovery from
  /// RecoveryFitOptions::start_model.
  bool model_force_release = false;
  /// With model_force_release: fit x_r as a free linear parameter. Default
  /// false: x_r = x(t1), the posture at the release. Zelei et al. 2021, (Methods):
  /// "the subject's preferred standing position was slightly tilted in
  /// order to resist the applied force", i.e. the controller regulated the
  /// lean it held. Measured at 0.02 deg noise, tau = 0.10 s: Cramer-Rao SD
  /// of tau 6.7 ms with x_r free vs ~1 ms tied (docs/recovery.md); a free
  /// x_r also absorbs a controller that had not settled.
  bool fit_held_reference = false;
  /// Levenberg-Marquardt iterations. Default 50.
  int max_iterations = 50;
  /// Relative step of the central differences. Default 1e-5 (tau step
  /// ~1.5e-6 s: the difference quotient error from the O(1e-9 rad)
  /// discretization changes is then < 1e-3 relative).
  double relative_difference_step = 1e-5;

  bool IsValid(std::string* error) const;
};

struct OutputErrorFitSummary {
  double p = 0.0;      ///< [s^-2]
  double d = 0.0;      ///< [s^-1]
  double tau_s = 0.0;  ///< [s]
  double initial_theta_rad = 0.0;   ///< theta_sim(t1) = x0 + delta
  double initial_rate_rad_s = 0.0;  ///< theta_sim'(t1) = v0
  double posture_offset_rad = 0.0;  ///< delta (0 unless fitted)
  /// theta_r = x_r + delta: the reference posture held until the release is
  /// sensed (0 unless model_force_release) [rad].
  double held_reference_rad = 0.0;
  /// sqrt(mean (theta_sim - theta)^2) over the window [rad]; ~ the noise SD
  /// when the model is right.
  double rms_rad = 0.0;
  /// 1 - SS_res / sum theta_k^2 (uncentred: the null model is the calibrated
  /// normal posture theta = 0).
  double r_squared = 0.0;
  double initial_cost = 0.0;  ///< Ceres cost 0.5 |r|^2 at the start [rad^2]
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string ceres_report;  ///< ceres::Solver::Summary::BriefReport()
};

/// The simulated window theta_sim(t_k), k = fit_begin..fit_end, for given
/// (p, d, tau) with (x0, v0, delta) eliminated by least squares against the
/// measured theta (prepared.theta_raw). Writes them to `summary` if non-null.
/// Throws InvalidInput for invalid inputs (tau outside (0, data before t1]).
/// Uses options.max_step_s, fit_posture_offset and fit_initial_state.
Eigen::VectorXd SimulateOutputErrorWindow(const PreparedRecovery& prepared,
                                          double a, double p, double d,
                                          double tau_s,
                                          const OutputErrorFitOptions& options,
                                          OutputErrorFitSummary* summary = nullptr);

/// Cramer-Rao lower bound on the SD of any unbiased tau estimate from this
/// window at white tilt noise of SD noise_sd_rad:
/// \f$ \sigma \sqrt{[(J^\top J)^{-1}]_{\tau\tau}} \f$, J the central-difference
/// Jacobian of SimulateOutputErrorWindow at (p, d, tau) (steps 1e-3 s^-2,
/// 1e-3 s^-1, 1e-5 s). Pass a fine options.max_step_s (1e-3 s): on the fit's
/// 1/120 s step the step count changes at tau = k/120 s and corrupts J
/// (docs/recovery.md, "Window start").
double DelayCramerRaoSd(const PreparedRecovery& prepared, double a, double p, double d,
                        double tau_s, double noise_sd_rad,
                        const OutputErrorFitOptions& options);

/// Refines (p, d, tau) from (start_p, start_d, start_tau_s) by minimising
/// the output error J. Requires at least tau_max_s of history before t1
/// (clamped to the data). Throws InvalidInput for invalid options/inputs,
/// NumericalFailure if the start simulation is not finite.
OutputErrorFitSummary FitOutputError(const PreparedRecovery& prepared, double a,
                                     double start_p, double start_d,
                                     double start_tau_s,
                                     const OutputErrorFitOptions& options = {});

}  // namespace balance::recovery
