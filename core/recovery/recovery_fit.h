// Fit of the delayed-PD model eq. (3) to one push recovery theta(t)
// (Zelei et al. 2021, Methods "Procedure" and "Parameter estimation"):
//  1. t1, t2, t3 and posture calibration (recovery_window.h);
//  2. theta', theta'' by Savitzky-Golay (savitzky_golay.h);
//  3. for each tau on the grid [tau_min, tau_max] step 0.025 s, the
//     closed-form least-squares (p, d) of eq. (11) (fixed_delay_fit.h); the
//     best tau is refined on a 0.005 s grid within one coarse step;
//  4. a refinement (RecoveryFitOptions::refinement_method): by default the
//     output-error fit of output_error_fit.h (simulate eq. 3 from the
//     measured history and fit theta itself), or the continuous Ceres
//     refinement of eq. (11) (ceres_delay_refinement.h), or none (the
//     paper's grid procedure exactly);
//  5. stability of the fitted point (core/delay).
#pragma once

#include <string>
#include <vector>

#include "core/recovery/ceres_delay_refinement.h"
#include "core/recovery/fixed_delay_fit.h"
#include "core/recovery/output_error_fit.h"
#include "core/recovery/recovery_window.h"
#include "core/recovery/savitzky_golay.h"

namespace balance::recovery {

/// Stage after the eq. (11) delay sweep.
enum class RecoveryRefinement {
  kNone,                ///< the grid sweep result (Zelei et al.'s procedure)
  kEquationErrorCeres,  ///< joint (p, d, tau) Ceres refinement of eq. (11)
  kOutputError,         ///< output-error fit of theta (output_error_fit.h)
};
const char* ToString(RecoveryRefinement refinement);

/// What the fit window starts with.
enum class FitStartModel {
  /// eq. (3) holds from t1 on, with the measured history before t1: t1 at
  /// the maximum excursion (Zelei et al. 2021) or at the end of a push.
  kFreeResponse,
  /// t1 is the instant t0 a held force was released (the force-release protocol of Zelei et al. 2021):
  /// the controller acts on the pre-release reference posture until
  /// t0 + tau (output_error_fit.h, "Force-release model"), so the reaction
  /// at t0 + tau is inside the window and tau is sharply determined.
  /// Requires window.max_excursion_time_s = t0 (from the release trigger)
  /// and the output-error refinement.
  kForceRelease,
};
const char* ToString(FitStartModel model);

struct RecoveryFitOptions {
  RecoveryWindowOptions window;            ///< t1, t_p, t2, t3, calibration
  /// Default kFreeResponse (Zelei et al.'s fit from the maximum excursion).
  FitStartModel start_model = FitStartModel::kFreeResponse;
  SavitzkyGolayOptions differentiator;     ///< theta', theta''
  /// Delay sweep [s]. Defaults: [0, 0.4] with coarse step 0.025 s and fine
  /// step 0.005 s (Zelei et al. 2021).
  double tau_min_s = 0.0;
  double tau_max_s = 0.4;
  double coarse_step_s = 0.025;
  double fine_step_s = 0.005;
  /// Bias-compensated least squares for white tilt noise (see
  /// fixed_delay_fit.h). Default true: without it 0.02 deg of noise at
  /// 120 Hz biases tau by ~-100 ms. false gives the plain minimizer of
  /// eq. (11) as in the paper.
  bool compensate_noise = true;
  /// Fit a constant residual term with (p, d) (see FitGainsAtFixedDelay):
  /// absorbs the posture calibration error. Default true; false is eq. (11)
  /// with the calibrated theta exactly as in the paper.
  bool fit_posture_offset = true;
  /// Refinement after the sweep. Default kOutputError: the only method that
  /// meets the delayed-PD fit acceptance at 0.02 deg tilt noise (tau +-5 ms, p, d
  /// +-5 %; eq. 11 alone misses tau by up to ~100 ms, docs/recovery.md).
  /// kNone reproduces the paper's grid procedure exactly.
  RecoveryRefinement refinement_method = RecoveryRefinement::kOutputError;
  /// Legacy switch (server adapter): true selects kEquationErrorCeres,
  /// overriding refinement_method. Default false.
  bool refine_continuously = false;
  DelayRefinementOptions refinement;       ///< eq. (11) Ceres: loss,
                                           ///< iterations (bounds are taken
                                           ///< from tau_min/max_s)
  /// Output-error stage (tau bounds: [max(tau_min_s, its tau_min_s),
  /// tau_max_s]; fit_posture_offset is taken from fit_posture_offset).
  OutputErrorFitOptions output_error;

  /// The method that runs (refine_continuously taken into account).
  RecoveryRefinement EffectiveRefinement() const;

  bool IsValid(std::string* error) const;
};

/// One point of the delay sweep.
struct TauSweepPoint {
  double tau_s = 0.0;
  double p = 0.0;
  double d = 0.0;
  double residual = 0.0;              ///< eq. (11)
  double compensated_residual = 0.0;  ///< the minimized criterion
};

struct RecoveryFit {
  double p = 0.0;         ///< [s^-2]
  double d = 0.0;         ///< [s^-1]
  double tau_s = 0.0;     ///< [s]
  /// R(p, d, tau) of eq. (11) [rad^2 s^-3] at the reported (p, d, tau) (also
  /// after the output-error stage, so fits stay comparable with the paper).
  double residual = 0.0;
  double r_squared = 0.0; ///< 1 - R / \int (theta'' - a theta)^2 dt
  /// Fitted residual constant c (0 unless fit_posture_offset) and the
  /// implied posture offset c / (p - a) [rad] left after calibration.
  double residual_constant = 0.0;
  double residual_posture_offset_rad = 0.0;
  /// kForceRelease only: the fitted reference posture theta_r held until
  /// the release is sensed [rad] (calibrated, i.e. relative to the normal
  /// posture; 0 otherwise).
  double held_reference_rad = 0.0;
  FitStartModel start_model = FitStartModel::kFreeResponse;
  /// White-noise SD of theta estimated from the data [rad].
  double noise_sd_rad = 0.0;
  /// gamma_1 = Re(lambda_1) of eq. (7) at the fitted point [1/s].
  double gamma1 = 0.0;
  /// True when gamma_1 >= 0: the fitted point is outside the D-shaped stable
  /// region of Fig. 1b (the fit does not describe a recovery).
  bool outside_stable_region = false;
  RecoveryWindow window;
  std::vector<TauSweepPoint> coarse_sweep;
  std::vector<TauSweepPoint> fine_sweep;
  /// The refinement that ran and its result.
  RecoveryRefinement refinement_method = RecoveryRefinement::kNone;
  bool refined = false;                 ///< the eq. (11) Ceres refinement ran
  DelayRefinementSummary refinement;    ///< valid when refined
  /// Valid when refinement_method == kOutputError: p, d, tau, initial
  /// state, output-error RMS [rad], R^2 on theta, Ceres report.
  OutputErrorFitSummary output_error;
  /// The eq. (11) sweep optimum (the start of any refinement).
  double sweep_p = 0.0, sweep_d = 0.0, sweep_tau_s = 0.0;

  /// One line: p, d, tau, R^2, stability.
  std::string BriefReport() const;
};

/// Fits (p, d, tau) of eq. (3) with plant parameter `a` [s^-2] to a
/// recording. Throws InvalidInput naming the field for invalid recordings or
/// options (NaN, non-monotone or non-uniform time, too short, fit window
/// beyond the data, too little data before t1 for tau_max), and
/// NumericalFailure when the least-squares problem is singular.
RecoveryFit FitRecovery(const RecoveryRecording& recording, double a,
                        const RecoveryFitOptions& options = {});

/// Steps 3-5 on already prepared signals (for callers that differentiate
/// themselves).
RecoveryFit FitPreparedRecovery(const PreparedRecovery& prepared, double a,
                                const RecoveryFitOptions& options = {});

/// gamma_1 at (p, d) for plant (a, tau); for tau == 0 the ODE
/// theta'' + d theta' + (p - a) theta = 0 is used.
double DecayRate(double a, double tau_s, double p, double d);

}  // namespace balance::recovery
