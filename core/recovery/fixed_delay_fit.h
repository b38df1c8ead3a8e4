// Residual cost of eq. (11) and its closed-form minimiser over (p, d) for a
// fixed delay tau (Zelei et al. 2021, Methods "Parameter estimation").
//
// R(p, d, tau) = \int_{t1}^{t1+tp} (theta'' - a theta + p theta(t - tau)
//                                   + d theta'(t - tau))^2 dt        (11)
//
// With y = theta'' - a theta, X = [theta(t - tau), theta'(t - tau)] and the
// trapezoid weights W of the integral, R = |W^{1/2} (y + X [p d]^T)|^2, a
// linear least-squares problem: [p d]^T = -(X^T W X)^{-1} X^T W y.
#pragma once

#include <Eigen/Core>

#include "core/recovery/recovery_window.h"
#include "core/recovery/savitzky_golay.h"

namespace balance::recovery {

/// Calibrated, smoothed signals of a whole recording plus the fit window.
struct PreparedRecovery {
  double start_time_s = 0.0;
  double sample_period_s = 0.0;
  Eigen::VectorXd theta_raw;   ///< calibrated measured theta [rad]
  Eigen::VectorXd theta;       ///< calibrated smoothed theta [rad]
  Eigen::VectorXd theta_dot;   ///< theta' [rad/s]
  Eigen::VectorXd theta_ddot;  ///< theta'' [rad/s^2]
  Eigen::Index fit_begin = 0;  ///< first sample of [t1, t1 + tp]
  Eigen::Index fit_end = 0;    ///< last sample (inclusive)
  /// t(fit_begin) - model start, >= 0 (below one sample period up to the
  /// time-stamp tolerance): > 0 when a given
  /// t1 (a release instant) falls between samples. The output-error model
  /// and the release indicator of eq. (11) start at t(fit_begin) - this.
  double fit_start_offset_s = 0.0;
  /// Centred differentiator weights (rows: value, first, second derivative;
  /// columns: sample offsets -M..M) and the white-noise variance of theta
  /// [rad^2] estimated from the raw-minus-smoothed residual. Used only by
  /// the noise-compensated fit; empty/0 disables it.
  Eigen::MatrixXd differentiator_weights;
  double noise_variance = 0.0;
};

/// Subtracts the posture offset of `window`, differentiates with the
/// Savitzky-Golay filter and estimates the white-noise variance of theta as
/// mean((theta - theta_smoothed)^2) / (1 - w_0) over the calibration window
/// [t2, t3] (quiet standing, so the residual is noise, not signal), w_0 the
/// centre weight of the smoothing filter (the residual of a projection). Throws InvalidInput for invalid inputs.
PreparedRecovery PrepareRecovery(const RecoveryRecording& recording,
                                 const RecoveryWindow& window,
                                 const SavitzkyGolayOptions& differentiator = {});

/// Largest delay whose delayed samples for the whole window exist.
double MaxDelayWithData(const PreparedRecovery& prepared);

/// eq. (11) by the trapezoid rule on the samples of the fit window; delayed
/// values by cubic Hermite interpolation (delayed_signal.h).
/// `residual_constant` is the constant c of the offset-compensated fit
/// (0 for eq. 11 exactly); `held_reference_term` the coefficient e of the
/// force-release indicator (HeldReferenceIndicator).
double EvaluateResidualCost(const PreparedRecovery& prepared, double a,
                            double p, double d, double tau_s,
                            double residual_constant = 0.0,
                            double held_reference_term = 0.0);

/// 1 on the window samples with t - t0 < tau (t0 = the model start, see
/// fit_start_offset_s), else 0: where the force-release model of
/// output_error_fit.h adds the held-reference input p x_r, so eq. (11) for
/// that protocol gains the term e I(t) with e = -p x_r.
Eigen::VectorXd HeldReferenceIndicator(const PreparedRecovery& prepared, double tau_s);

/// Integral of (theta'' - a theta)^2 over the window: the cost of p = d = 0,
/// the reference of R^2.
double EvaluateTotalCost(const PreparedRecovery& prepared, double a);

struct FixedDelayFit {
  double tau_s = 0.0;
  double p = 0.0;          ///< [s^-2]
  double d = 0.0;          ///< [s^-1]
  double residual = 0.0;   ///< R(p, d, tau) of eq. (11) [rad^2 s^-3]
  /// 1 - R / \int (theta'' - a theta)^2 dt. Uncentred because the model has
  /// no intercept: p = d = 0 is the natural null model.
  double r_squared = 0.0;
  /// Constant c added to the residual when the posture offset is fitted:
  /// a calibrated theta that lies delta above the model's gives
  /// c = (a - p) delta (theta = x + delta in eq. 3).
  double residual_constant = 0.0;
  /// Coefficient e = -p x_r of the force-release indicator (0 unless
  /// fitted).
  double held_reference_term = 0.0;
  /// R minus its expected white-noise part (equals `residual` without
  /// compensation): the criterion the delay sweep minimizes. May be < 0.
  double compensated_residual = 0.0;
};

/// Why noise compensation: theta'' and theta'(t - tau) come from overlapping
/// differentiator windows of the same noisy samples, so their noise is
/// correlated for tau < window. Plain least squares then converges to biased
/// gains and, worse, the tau sweep is pulled to small tau (measured: 0.02 deg
/// noise at 120 Hz moves a 0.15 s delay to ~0.03 s). With white noise of
/// variance s^2 the expected noise parts of the normal equations are
/// T s^2 C(tau) and T s^2 c(tau), C and c inner products of the effective
/// filter kernels; subtracting them (bias-compensated least squares,
/// Stoica & Soderstrom 1982) gives consistent (p, d) and an unbiased
/// estimate of the noise-free cost for comparing delays.
///
/// Closed-form least-squares (p, d) at fixed tau; with `compensate_noise`
/// and prepared.noise_variance > 0 the bias-compensated solution. Throws InvalidInput when
/// tau is negative, non-finite or reaches before the recording; throws
/// NumericalFailure when the normal equations are singular (e.g. theta == 0).
///
/// With `fit_offset` a constant c is added to the residual and fitted with
/// (p, d): the calibration of normal posture over [t2, t3] leaves an offset
/// error delta of order noise / sqrt(samples), and eq. (11) is so flat along
/// its (p, d, tau) valley that delta = 1e-5 rad (0.001 deg) moves the fitted
/// tau by 25 ms (measured); c = (a - p) delta removes that sensitivity.
///
/// With `fit_held_reference` the force-release term e I(t) is fitted too
/// (HeldReferenceIndicator; the release at the window start).
FixedDelayFit FitGainsAtFixedDelay(const PreparedRecovery& prepared, double a,
                                   double tau_s, bool compensate_noise = false,
                                   bool fit_offset = false,
                                   bool fit_held_reference = false);

}  // namespace balance::recovery
