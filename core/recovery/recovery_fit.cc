#include "core/recovery/recovery_fit.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "core/common/check.h"
#include "core/delay/rightmost_roots.h"

namespace balance::recovery {

namespace {

std::vector<double> Grid(double lo, double hi, double step) {
  std::vector<double> grid;
  const long count = static_cast<long>(std::floor((hi - lo) / step + 1e-9));
  for (long i = 0; i <= count; ++i) grid.push_back(lo + step * static_cast<double>(i));
  return grid;
}

FixedDelayFit FitAt(const PreparedRecovery& prepared, double a, double tau,
                    const RecoveryFitOptions& options) {
  return FitGainsAtFixedDelay(prepared, a, tau, options.compensate_noise,
                              options.fit_posture_offset,
                              options.start_model == FitStartModel::kForceRelease);
}

TauSweepPoint ToPoint(const FixedDelayFit& f) {
  return {f.tau_s, f.p, f.d, f.residual, f.compensated_residual};
}

}  // namespace

const char* ToString(RecoveryRefinement refinement) {
  switch (refinement) {
    case RecoveryRefinement::kNone:
      return "none";
    case RecoveryRefinement::kEquationErrorCeres:
      return "equation_error_ceres";
    case RecoveryRefinement::kOutputError:
      return "output_error";
  }
  return "unknown";
}

const char* ToString(FitStartModel model) {
  switch (model) {
    case FitStartModel::kFreeResponse:
      return "free_response";
    case FitStartModel::kForceRelease:
      return "force_release";
  }
  return "unknown";
}

RecoveryRefinement RecoveryFitOptions::EffectiveRefinement() const {
  return refine_continuously ? RecoveryRefinement::kEquationErrorCeres
                             : refinement_method;
}

bool RecoveryFitOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  std::string inner;
  if (!window.IsValid(&inner)) return fail("window." + inner);
  if (!differentiator.IsValid(&inner)) return fail("differentiator." + inner);
  if (!std::isfinite(tau_min_s) || !std::isfinite(tau_max_s) ||
      tau_min_s < 0.0 || tau_max_s <= tau_min_s) {
    return fail("tau_min_s and tau_max_s must satisfy 0 <= tau_min_s < tau_max_s");
  }
  if (!std::isfinite(coarse_step_s) || coarse_step_s <= 0.0 ||
      coarse_step_s > tau_max_s - tau_min_s) {
    return fail("coarse_step_s must be in (0, tau_max_s - tau_min_s]");
  }
  if (!std::isfinite(fine_step_s) || fine_step_s <= 0.0 ||
      fine_step_s > coarse_step_s) {
    return fail("fine_step_s must be in (0, coarse_step_s]");
  }
  if ((tau_max_s - tau_min_s) / fine_step_s > 1e6) {
    return fail("fine_step_s is too small for the delay range");
  }
  DelayRefinementOptions r = refinement;
  r.tau_min_s = tau_min_s;
  r.tau_max_s = tau_max_s;
  if (!r.IsValid(&inner)) return fail("refinement." + inner);
  if (refinement_method != RecoveryRefinement::kNone &&
      refinement_method != RecoveryRefinement::kEquationErrorCeres &&
      refinement_method != RecoveryRefinement::kOutputError) {
    return fail("refinement_method must be kNone, kEquationErrorCeres or kOutputError");
  }
  if (!output_error.IsValid(&inner)) return fail("output_error." + inner);
  if (start_model != FitStartModel::kFreeResponse &&
      start_model != FitStartModel::kForceRelease) {
    return fail("start_model must be kFreeResponse or kForceRelease");
  }
  if (start_model == FitStartModel::kForceRelease) {
    if (!window.max_excursion_time_s) {
      return fail("start_model kForceRelease needs window.max_excursion_time_s = the release instant t0");
    }
    if (EffectiveRefinement() != RecoveryRefinement::kOutputError) {
      // The eq. (11) sweep alone is biased there: the SG theta'' smears the
      // jumps at t0 and t0 + tau (noise-free tau = 0.10 s: +5 ms, p -4 %).
      return fail("start_model kForceRelease needs refinement_method kOutputError "
                  "(and refine_continuously false)");
    }
  }
  if (output_error.tau_min_s >= tau_max_s) {
    return fail("output_error.tau_min_s must be < tau_max_s");
  }
  return true;
}

double DecayRate(double a, double tau_s, double p, double d) {
  constexpr const char* kFn = "DecayRate";
  Require(std::isfinite(a), kFn, Argument("a"), "must be finite");
  Require(std::isfinite(p), kFn, Argument("p"), "must be finite");
  Require(std::isfinite(d), kFn, Argument("d"), "must be finite");
  Require(std::isfinite(tau_s) && tau_s >= 0.0, kFn, Argument("tau_s"),
          "must be finite and >= 0");
  if (tau_s == 0.0) {
    // lambda^2 + d lambda + (p - a) = 0.
    const std::complex<double> disc(d * d - 4.0 * (p - a), 0.0);
    const std::complex<double> root = (-d + std::sqrt(disc)) / 2.0;
    return root.real();
  }
  Require(a > 0.0, kFn, Argument("a"), "must be > 0 (eq. 4)");
  return delay::ComputeRightmostRoots(delay::DelayedPdPlant{a, tau_s}, p, d)
      .gamma1;
}

RecoveryFit FitPreparedRecovery(const PreparedRecovery& prepared, double a,
                                const RecoveryFitOptions& options) {
  constexpr const char* kFn = "FitPreparedRecovery";
  RequireValid(options, kFn);
  Require(std::isfinite(a) && a > 0.0, kFn, Argument("a"),
          "must be finite and > 0 (eq. 4)");
  const double h = prepared.sample_period_s;
  Require(std::isfinite(h) && h > 0.0, kFn,
          Argument("prepared.sample_period_s"), "must be finite and > 0");
  Require(options.tau_max_s <= MaxDelayWithData(prepared) + 1e-9 * h, kFn,
          Argument("options.tau_max_s"),
          "the recording needs at least tau_max_s of samples before t1 (the "
          "delayed signals theta(t - tau) of eq. 11)");

  RecoveryFit fit;
  // Coarse sweep (Zelei et al. 2021: [0, 0.4] s, step 0.025 s).
  FixedDelayFit best{};
  bool have_best = false;
  for (double tau : Grid(options.tau_min_s, options.tau_max_s, options.coarse_step_s)) {
    const FixedDelayFit f = FitAt(prepared, a, tau, options);
    fit.coarse_sweep.push_back(ToPoint(f));
    if (!have_best || f.compensated_residual < best.compensated_residual) {
      best = f;
      have_best = true;
    }
  }
  // Fine sweep within one coarse step of the best (step 0.005 s).
  const double lo = std::max(options.tau_min_s, best.tau_s - options.coarse_step_s);
  const double hi = std::min(options.tau_max_s, best.tau_s + options.coarse_step_s);
  for (double tau : Grid(lo, hi, options.fine_step_s)) {
    const FixedDelayFit f = FitAt(prepared, a, tau, options);
    fit.fine_sweep.push_back(ToPoint(f));
    if (f.compensated_residual < best.compensated_residual) best = f;
  }
  fit.p = best.p;
  fit.d = best.d;
  fit.tau_s = best.tau_s;
  fit.residual = best.residual;
  fit.r_squared = best.r_squared;
  fit.residual_constant = best.residual_constant;
  fit.noise_sd_rad = std::sqrt(std::max(prepared.noise_variance, 0.0));
  fit.sweep_p = best.p;
  fit.sweep_d = best.d;
  fit.sweep_tau_s = best.tau_s;
  fit.refinement_method = options.EffectiveRefinement();
  fit.start_model = options.start_model;
  const bool release = options.start_model == FitStartModel::kForceRelease;

  if (fit.refinement_method == RecoveryRefinement::kOutputError) {
    OutputErrorFitOptions o = options.output_error;
    o.tau_min_s = std::max(o.tau_min_s, options.tau_min_s);
    o.tau_max_s = options.tau_max_s;
    o.fit_posture_offset = options.fit_posture_offset;
    o.model_force_release = release;
    fit.output_error = FitOutputError(prepared, a, best.p, best.d, best.tau_s, o);
    fit.p = fit.output_error.p;
    fit.d = fit.output_error.d;
    fit.tau_s = fit.output_error.tau_s;
    // The output-error offset delta is the residual constant of eq. (11)
    // with an offset, which is reported at this point: theta = x + delta in
    // eq. (3) gives c = (a - p) delta and the held term e = -p (theta_r -
    // delta).
    const double delta = fit.output_error.posture_offset_rad;
    fit.residual_constant = (a - fit.p) * delta;
    const double held_term =
        release ? -fit.p * (fit.output_error.held_reference_rad - delta) : 0.0;
    fit.held_reference_rad = release ? fit.output_error.held_reference_rad : 0.0;
    fit.residual = EvaluateResidualCost(prepared, a, fit.p, fit.d, fit.tau_s,
                                        fit.residual_constant, held_term);
    const double total = EvaluateTotalCost(prepared, a);
    fit.r_squared = total > 0.0 ? 1.0 - fit.residual / total : 0.0;
  }

  if (fit.refinement_method == RecoveryRefinement::kEquationErrorCeres) {
    DelayRefinementOptions r = options.refinement;
    r.tau_min_s = options.tau_min_s;
    r.tau_max_s = options.tau_max_s;
    fit.refinement =
        RefineDelayedPdFit(prepared, a, best, r, options.fit_posture_offset);
    fit.refined = true;
    const double refined_residual =
        EvaluateResidualCost(prepared, a, fit.refinement.p, fit.refinement.d,
                             fit.refinement.tau_s, fit.refinement.residual_constant);
    // Keep the grid optimum if the (possibly robust) refinement made eq. (11)
    // worse only when no robust loss was requested.
    if (options.refinement.loss != RobustLoss::kNone ||
        refined_residual <= best.residual) {
      fit.p = fit.refinement.p;
      fit.d = fit.refinement.d;
      fit.tau_s = fit.refinement.tau_s;
      fit.residual_constant = fit.refinement.residual_constant;
      fit.residual = refined_residual;
      const double total = EvaluateTotalCost(prepared, a);
      fit.r_squared = total > 0.0 ? 1.0 - fit.residual / total : 0.0;
    }
  }

  if (std::abs(fit.p - a) > 1e-12) {
    // c = (a - p) delta (a calibrated theta that is delta above the model).
    fit.residual_posture_offset_rad = fit.residual_constant / (a - fit.p);
  }
  fit.gamma1 = DecayRate(a, fit.tau_s, fit.p, fit.d);
  fit.outside_stable_region = !(fit.gamma1 < 0.0);
  return fit;
}

RecoveryFit FitRecovery(const RecoveryRecording& recording, double a,
                        const RecoveryFitOptions& options) {
  constexpr const char* kFn = "FitRecovery";
  RequireValid(options, kFn);
  Require(std::isfinite(a) && a > 0.0, kFn, Argument("a"),
          "must be finite and > 0 (eq. 4)");
  const RecoveryWindow window = DetectRecoveryWindow(recording, options.window);
  const PreparedRecovery prepared =
      PrepareRecovery(recording, window, options.differentiator);
  RecoveryFit fit = FitPreparedRecovery(prepared, a, options);
  fit.window = window;
  return fit;
}

std::string RecoveryFit::BriefReport() const {
  std::ostringstream out;
  out << "delayed-PD fit: p=" << p << " 1/s^2, d=" << d << " 1/s, tau=" << tau_s
      << " s, R=" << residual << ", R^2=" << r_squared << ", gamma1=" << gamma1
      << " 1/s" << (outside_stable_region ? " (OUTSIDE stable region)" : " (stable)")
      << ", refinement=" << ToString(refinement_method);
  if (refinement_method == RecoveryRefinement::kOutputError) {
    out << " (theta RMS=" << output_error.rms_rad << " rad, R^2="
        << output_error.r_squared << ")";
  }
  return out.str();
}

}  // namespace balance::recovery
