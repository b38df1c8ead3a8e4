// Options of DeriveSwayStates: still window (alignment and gyro bias),
// tilt fusion and saturation detection. Every default is documented with
// its reason; IsValid names the offending field.
#pragma once

#include <string>

namespace balance::imu {

enum class StillWindowMode {
  /// The whole trial is the still period: right for quiet-standing
  /// recordings, where the mean posture over the trial is the reference.
  kWholeTrial = 0,
  /// [start_s, start_s + duration_s) of every trial (e.g. the standing
  /// seconds before a walk).
  kGiven,
  /// The window of duration_s with the least gyro energy, searched in steps
  /// of duration_s / 4.
  kDetect,
};

struct StillWindowOptions {
  StillWindowMode mode = StillWindowMode::kWholeTrial;
  double start_s = 0.0;     ///< kGiven: window start from the first sample (s)
  double duration_s = 2.0;  ///< kGiven/kDetect: window length (s)
  /// The window counts as still when the SD of |a| is at most this (m/s^2).
  /// 0.2 m/s^2 is ~10x the white noise of a consumer accelerometer and
  /// well below walking (~1-3 m/s^2); quiet standing moves |a| by < 0.05.
  double max_acceleration_magnitude_sd = 0.2;
  /// ... and the RMS of the gyro about its window mean (all three axes
  /// together) is at most this (rad/s). 0.1 rad/s = 5.7 deg/s: quiet-standing
  /// trunk rates are below ~1 deg/s, walking exceeds 20 deg/s.
  double max_angular_rate_rms = 0.1;
  /// true: a window that is not still throws InvalidInput (the alignment
  /// and bias would be wrong for every sample). false: warning
  /// kStillWindowNotStill and the estimates are used anyway.
  bool fail_if_not_still = true;
  /// The window must hold at least this many samples.
  int min_samples = 10;

  bool IsValid(std::string* error) const;
};

/// Complementary filter per anatomical plane (docs/imu.md):
///   theta_k = theta_acc,k + alpha_k (theta_{k-1} + dt_k omega_k - theta_acc,k),
///   alpha_k = tau / (tau + dt_k).
struct FusionOptions {
  /// Crossover time constant tau (s): below 1/(2 pi tau) the accelerometer
  /// tilt dominates, above it the integrated gyro. 1 s balances white
  /// accelerometer noise (error ~ sigma_a/g sqrt(dt / 2 tau)) against gyro
  /// noise and residual bias (error ~ sigma_w sqrt(dt tau / 2) + b tau) for
  /// typical MEMS sensors, and keeps body accelerations of quiet standing
  /// (mostly above 0.5 Hz) out of the tilt.
  double time_constant_s = 1.0;
  /// Offline recordings: average the forward pass with a backward pass
  /// (theta_{k-1} = theta_k - dt_k omega_k), which cancels the filter's
  /// phase lag and, the two passes' errors being nearly uncorrelated,
  /// lowers the noise-induced error by about sqrt(2).
  bool zero_phase = true;
  /// Lever-arm compensation: angular acceleration by the central difference
  /// (w[k+h] - w[k-h]) / (t[k+h] - t[k-h]) over h = this many samples
  /// (one-sided at the ends). h = 1 keeps the compensation exact up to
  /// O(dt^2) at every frequency the filter passes; a wider h smooths the
  /// differentiated gyro noise but leaves the high-frequency body
  /// acceleration in the accelerometer, a coloured angle error that biased
  /// CR(10) gains (e_K 0.16 at h = 5 against 0.06 at h = 1 in the DIP test,
  /// docs/imu.md).
  int angular_acceleration_half_window = 1;

  bool IsValid(std::string* error) const;
};

/// A sample component whose magnitude is at least
/// (1 - relative_tolerance) x full scale is counted as saturated (units
/// after conversion to m/s^2 and rad/s).
struct SaturationOptions {
  /// +-16 g, the range of common body-worn IMUs (Xsens MTw, APDM Opal).
  double acceleration_full_scale = 16.0 * 9.80665;
  /// +-2000 deg/s in rad/s, the same sensors' gyro range.
  double angular_rate_full_scale = 2000.0 * 3.14159265358979323846 / 180.0;
  double relative_tolerance = 1e-3;
  /// false: warning kSaturation; true: InvalidInput.
  bool fail_on_saturation = false;

  bool IsValid(std::string* error) const;
};

struct ImuOptions {
  StillWindowOptions still;
  FusionOptions fusion;
  SaturationOptions saturation;
  /// Trials shorter than this are rejected.
  int min_samples_per_trial = 10;
  /// Threads the trials are shared between, in [1, 64]. Trials are
  /// independent and each writes its own result, so the result (errors and
  /// warnings included) is the same for every count; 1 keeps the caller's
  /// thread only, the right default for a library.
  int threads = 1;

  bool IsValid(std::string* error) const;
};

}  // namespace balance::imu
