// Characteristic instants of a push recovery and posture calibration
// (Zelei et al. 2021, Fig. 2c and Methods "Procedure"): t1 maximum excursion,
// t2 recovery to normal posture, t3 end of trial; fit window [t1, t1 + t_p];
// normal posture calibrated so that mean(theta) over [t2, t3] is zero.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

namespace balance::recovery {

/// A tilt recording theta(t): time stamps strictly increasing and uniform
/// (motion capture frames; Zelei et al. 2021 uses 120 Hz).
struct RecoveryRecording {
  Eigen::VectorXd time_s;     ///< sample times [s]
  Eigen::VectorXd theta_rad;  ///< tilt angle [rad], e.g. from ComputeTiltAngle
};

struct RecoveryWindowOptions {
  /// t1 [s], the start of the fit window. Empty (default): the sample of
  /// maximum |theta - final posture| (Zelei et al. 2021), the final posture being the
  /// mean over the last `tail_duration_s`. When the end of the external
  /// perturbation is known (perturbation device, force sensor), giving it
  /// here fits from when eq. (3) holds again with the fast modes still in
  /// the data: the Cramer-Rao SD of tau at 0.02 deg falls from 4.2 to
  /// 1.1 ms at tau = 0.15 s and from 400 to 5.8 ms at 0.10 s
  /// (docs/recovery.md, "Window start"). It cannot be detected from theta
  /// alone (a smooth push leaves no mark in theta at its end).
  std::optional<double> max_excursion_time_s;
  /// t_p [s]: fit window length after t1. Default 10 s (Zelei et al. 2021).
  double fit_duration_s = 10.0;
  /// t2 [s]. Empty (default): the first time after t1 from which theta stays
  /// within a band around the final posture until the end; the band half-width
  /// is max(settle_fraction * |excursion|, 5 * SD of the tail) (5 SD: a
  /// noise sample leaves it with probability < 1e-6).
  std::optional<double> calibration_start_s;
  /// t3 [s]. Empty (default): the last sample time.
  std::optional<double> calibration_end_s;
  /// Band for detecting t2 as a fraction of the excursion. Default 0.01: the
  /// decaying tail inside a looser band biases the posture offset (a 5% band
  /// moved the fitted delay by 10 ms on noise-free data).
  double settle_fraction = 0.01;
  /// Tail used as the provisional final posture for detection. Default 2 s.
  double tail_duration_s = 2.0;
  /// Shortest accepted calibration window t3 - t2. Default 1 s.
  double min_calibration_duration_s = 1.0;
  /// Subtract the calibration mean (Zelei et al. 2021). Default true; false uses theta
  /// as given (e.g. when already calibrated).
  bool calibrate = true;
  /// Largest accepted relative deviation of a time step from the mean step.
  /// Default 0.01.
  double uniform_time_tolerance = 0.01;

  bool IsValid(std::string* error) const;
};

struct RecoveryWindow {
  double sample_period_s = 0.0;
  double t1_s = 0.0;  ///< start of the fit window (maximum excursion unless given)
  /// The instant the fitted model starts from: the given t1 exactly (it may
  /// fall between samples, e.g. a release trigger), else t1_s. t1_s is the
  /// first sample at or after it (within half a sample of rounding).
  double model_start_s = 0.0;
  double t2_s = 0.0;  ///< start of the calibration window
  double t3_s = 0.0;  ///< end of the calibration window
  double fit_end_s = 0.0;  ///< t1 + t_p
  Eigen::Index fit_begin_index = 0;  ///< first sample with t >= t1
  Eigen::Index fit_end_index = 0;    ///< last sample with t <= t1 + t_p
  double posture_offset_rad = 0.0;   ///< mean of theta over [t2, t3]
  bool t1_detected = false;
  bool t2_detected = false;
};

/// Validates time stamps (finite, strictly increasing, uniform within the
/// tolerance, same length as theta, >= `min_samples`) and returns the mean
/// sample period. `function` names the caller in error messages.
double ValidateUniformRecording(const RecoveryRecording& recording,
                                double uniform_time_tolerance,
                                Eigen::Index min_samples, const char* function);

/// Finds t1, t2, t3, the fit window and the posture offset. Throws
/// InvalidInput naming the field when the recording is invalid, a given
/// instant lies outside it, the fit window extends beyond the last sample, or
/// no calibration window of the minimum length exists.
RecoveryWindow DetectRecoveryWindow(const RecoveryRecording& recording,
                                    const RecoveryWindowOptions& options = {});

}  // namespace balance::recovery
