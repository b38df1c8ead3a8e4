// Synthetic push recoveries for the recovery tests: quiet standing
// (theta = 0) until a smooth 0.3 s push at t = 0, then the delayed-PD
// response of eq. (3), scaled to a maximum excursion of 3.87 deg (the mean
// excursion of seed 002, Results), sampled at 120 Hz from t = -1 s.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>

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
  std::uint64_t seed = 1;
};

inline RecoveryRecording MakeSyntheticRecovery(const SyntheticTrial& trial) {
  const DelayedPdParameters prm{trial.a, trial.p, trial.d, trial.tau};
  DdeSimulationOptions options;
  options.output_start_s = -1.0;
  options.duration_s = trial.duration_s;
  options.sample_rate_hz = trial.sample_rate_hz;
  // Linear model: scale the push so that the peak is the requested one.
  const SimulatedRecovery unit =
      SimulateDelayedPd(prm, LinearHistory(0.0, 0.0), SmoothPulse(1.0, 0.0, trial.push_duration_s), options);
  const double peak = unit.clean_theta_rad.cwiseAbs().maxCoeff();
  options.noise_sd_rad = trial.noise_sd_rad;
  options.seed = trial.seed;
  const SimulatedRecovery sim = SimulateDelayedPd(
      prm, LinearHistory(0.0, 0.0),
      SmoothPulse(trial.push_direction * trial.excursion_rad / peak, 0.0, trial.push_duration_s), options);
  RecoveryRecording recording;
  recording.time_s = sim.time_s;
  recording.theta_rad = sim.theta_rad.array() + trial.posture_offset_rad;
  return recording;
}

}  // namespace balance::recovery::testing
