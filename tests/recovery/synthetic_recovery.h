// Synthetic recoveries for the recovery tests, sampled at 120 Hz from
// t = -1 s and scaled to a maximum excursion of 3.87 deg (the mean
// excursion of Zelei et al. 2021, Results):
//  - MakeSyntheticRecovery: quiet standing (theta = 0) until a smooth push
//    of push_duration_s (default 0.3 s) at t = 0, then the delayed-PD
//    response of eq. (3);
//  - MakeSyntheticRelease: the force-release protocol of Zelei et al. 2021, a still lean theta_s held
//    against a force released at t = 0; the controller regulates theta_s
//    until the release is sensed at tau (output_error_fit.h, "Force-release
//    model"): eq. (3) plus the input p theta_s on [0, tau).
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>

#include "core/recovery/dde_simulator.h"
#include "core/recovery/pendulum_model.h"
#include "core/recovery/recovery_window.h"

namespace balance::recovery::testing {

inline constexpr double kDegree = M_PI / 180.0;

/// a of eq. (4) for a subject of this mass and height (default COM height).
inline double SubjectA(double mass_kg, double height_m) {
  return ComputeInvertedPendulum({mass_kg, height_m, std::nullopt}).a;
}

struct SyntheticTrial {
  double a = 0.75, p = 5.4, d = 3.6, tau = 0.15;
  double noise_sd_rad = 0.02 * kDegree;  // acceptance: 0.02 deg
  double posture_offset_rad = 0.0;       // added lean (calibration test)
  double duration_s = 14.0;
  double sample_rate_hz = 120.0;
  double excursion_rad = 3.87 * kDegree;
  double push_direction = 1.0;
  double push_duration_s = 0.3;
  /// Sample times are t = -1 + sample_phase_s + k / rate: a phase puts the
  /// perturbation instant t = 0 between samples.
  double sample_phase_s = 0.0;
  std::uint64_t seed = 1;
};

// Simulates eq. (3) for a perturbation that is linear in `scale` (history
// and input scaled together; `perturbation(scale)` returns both), with the
// scale that makes the peak |theta| the trial's excursion: the model is
// linear, so the scaling is exact.
template <class Perturbation>
RecoveryRecording SimulateScaled(const SyntheticTrial& trial, const Perturbation& perturbation) {
  const DelayedPdParameters prm{trial.a, trial.p, trial.d, trial.tau};
  DdeSimulationOptions options;
  options.output_start_s = -1.0 + trial.sample_phase_s;
  options.duration_s = trial.duration_s;
  options.sample_rate_hz = trial.sample_rate_hz;
  const auto [unit_history, unit_input] = perturbation(1.0);
  const SimulatedRecovery unit = SimulateDelayedPd(prm, unit_history, unit_input, options);
  const double scale =
      trial.push_direction * trial.excursion_rad / unit.clean_theta_rad.cwiseAbs().maxCoeff();
  options.noise_sd_rad = trial.noise_sd_rad;
  options.seed = trial.seed;
  const auto [history, input] = perturbation(scale);
  const SimulatedRecovery sim = SimulateDelayedPd(prm, history, input, options);
  RecoveryRecording recording;
  recording.time_s = sim.time_s;
  recording.theta_rad = sim.theta_rad.array() + trial.posture_offset_rad;
  return recording;
}

inline RecoveryRecording MakeSyntheticRecovery(const SyntheticTrial& trial) {
  return SimulateScaled(trial, [&](double scale) {
    return std::pair<HistoryFunction, InputFunction>(
        LinearHistory(0.0, 0.0), SmoothPulse(scale, 0.0, trial.push_duration_s));
  });
}

inline RecoveryRecording MakeSyntheticRelease(const SyntheticTrial& trial) {
  // The held input ends at tau, a node of the simulator's step (which
  // divides tau); the factor keeps the node itself out of it.
  const double p = trial.p, tau = trial.tau;
  return SimulateScaled(trial, [=](double lean) {
    return std::pair<HistoryFunction, InputFunction>(
        LinearHistory(lean, 0.0), [=](double t) { return t < tau * (1.0 - 1e-12) ? p * lean : 0.0; });
  });
}

/// The delayed-PD fit acceptance cases: tau in {0.10, 0.15, 0.20} s, (p, d) around
/// the paper's means (5.4, 3.6), a of a Zelei et al. 2021 subject (Table 3 mass and
/// height, eq. 4).
struct AcceptanceCase {
  double tau, p, d, mass, height;
};
inline constexpr AcceptanceCase kTau010{0.10, 5.4, 3.6, 95, 1.92}, kTau010Low{0.10, 4.8, 3.2, 62, 1.84};
inline constexpr AcceptanceCase kTau015{0.15, 5.4, 3.6, 77, 1.76}, kTau015High{0.15, 6.0, 3.9, 83, 1.78};
inline constexpr AcceptanceCase kTau020{0.20, 5.4, 3.6, 50, 1.61}, kTau020Low{0.20, 5.0, 3.4, 70, 1.73};
inline constexpr AcceptanceCase kAcceptanceCases[] = {kTau010, kTau010Low, kTau015,
                                                      kTau015High, kTau020, kTau020Low};

inline SyntheticTrial TrialOf(const AcceptanceCase& c, std::uint64_t seed = 1) {
  SyntheticTrial trial;
  trial.a = SubjectA(c.mass, c.height);
  trial.tau = c.tau;
  trial.p = c.p;
  trial.d = c.d;
  trial.seed = seed;
  return trial;
}

/// The lean theta_s of MakeSyntheticRelease (noise-free peak / lean ratio).
inline double SyntheticReleaseLean(const SyntheticTrial& trial) {
  SyntheticTrial clean = trial;
  clean.noise_sd_rad = 0.0;
  clean.posture_offset_rad = 0.0;
  const RecoveryRecording r = MakeSyntheticRelease(clean);
  return r.theta_rad(0);
}

}  // namespace balance::recovery::testing
