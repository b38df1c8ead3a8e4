#include "core/recovery/recovery_window.h"

#include <algorithm>
#include <cmath>

#include "core/common/check.h"

namespace balance::recovery {

namespace {

bool IsFinitePositive(double v) { return std::isfinite(v) && v > 0.0; }

// Index of the first sample with time >= t (up to half a step of rounding).
Eigen::Index FirstAtOrAfter(const Eigen::VectorXd& time, double t, double dt) {
  const double t0 = time(0);
  Eigen::Index k = static_cast<Eigen::Index>(std::ceil((t - t0) / dt - 0.5));
  k = std::clamp<Eigen::Index>(k, 0, time.size() - 1);
  while (k > 0 && time(k - 1) >= t - 0.5 * dt) --k;
  while (k < time.size() - 1 && time(k) < t - 0.5 * dt) ++k;
  return k;
}

// Index of the last sample with time <= t (up to half a step of rounding).
Eigen::Index LastAtOrBefore(const Eigen::VectorXd& time, double t, double dt) {
  Eigen::Index k = FirstAtOrAfter(time, t, dt);
  while (k > 0 && time(k) > t + 0.5 * dt) --k;
  return k;
}

}  // namespace

bool RecoveryWindowOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (max_excursion_time_s && !std::isfinite(*max_excursion_time_s)) {
    return fail("max_excursion_time_s must be finite");
  }
  if (calibration_start_s && !std::isfinite(*calibration_start_s)) {
    return fail("calibration_start_s must be finite");
  }
  if (calibration_end_s && !std::isfinite(*calibration_end_s)) {
    return fail("calibration_end_s must be finite");
  }
  if (calibration_start_s && calibration_end_s &&
      !(*calibration_start_s < *calibration_end_s)) {
    return fail("calibration_start_s must be < calibration_end_s");
  }
  if (!IsFinitePositive(fit_duration_s)) {
    return fail("fit_duration_s must be finite and > 0");
  }
  if (!std::isfinite(settle_fraction) || settle_fraction <= 0.0 ||
      settle_fraction >= 1.0) {
    return fail("settle_fraction must be in (0, 1)");
  }
  if (!IsFinitePositive(tail_duration_s)) {
    return fail("tail_duration_s must be finite and > 0");
  }
  if (!std::isfinite(min_calibration_duration_s) ||
      min_calibration_duration_s < 0.0) {
    return fail("min_calibration_duration_s must be finite and >= 0");
  }
  if (!std::isfinite(uniform_time_tolerance) || uniform_time_tolerance <= 0.0 ||
      uniform_time_tolerance >= 0.5) {
    return fail("uniform_time_tolerance must be in (0, 0.5)");
  }
  return true;
}

double ValidateUniformRecording(const RecoveryRecording& recording,
                                double uniform_time_tolerance,
                                Eigen::Index min_samples, const char* function) {
  const Eigen::VectorXd& t = recording.time_s;
  Require(t.size() == recording.theta_rad.size(), function,
          Argument("recording.theta_rad"),
          "must have as many samples as recording.time_s");
  Require(t.size() >= std::max<Eigen::Index>(min_samples, 3), function,
          Argument("recording.time_s"), "has too few samples; need at least ",
          std::max<Eigen::Index>(min_samples, 3));
  Require(AllFinite(t), function, Argument("recording.time_s"),
          "must be finite (no NaN/Inf)");
  Require(AllFinite(recording.theta_rad), function,
          Argument("recording.theta_rad"), "must be finite (no NaN/Inf)");
  for (Eigen::Index k = 1; k < t.size(); ++k) {
    Require(t(k) > t(k - 1), function, Argument("recording.time_s"),
            "must be strictly increasing");
  }
  const double dt = (t(t.size() - 1) - t(0)) / static_cast<double>(t.size() - 1);
  for (Eigen::Index k = 1; k < t.size(); ++k) {
    Require(std::abs((t(k) - t(k - 1)) - dt) <= uniform_time_tolerance * dt,
            function, Argument("recording.time_s"),
            "must be uniformly sampled (step deviation above "
            "uniform_time_tolerance)");
  }
  return dt;
}

RecoveryWindow DetectRecoveryWindow(const RecoveryRecording& recording,
                                    const RecoveryWindowOptions& options) {
  constexpr const char* kFn = "DetectRecoveryWindow";
  RequireValid(options, kFn);
  const double dt = ValidateUniformRecording(
      recording, options.uniform_time_tolerance, 3, kFn);
  const Eigen::VectorXd& t = recording.time_s;
  const Eigen::VectorXd& theta = recording.theta_rad;
  const Eigen::Index n = t.size();
  const double t_first = t(0);
  const double t_last = t(n - 1);
  const double half = 0.5 * dt;

  RecoveryWindow window;
  window.sample_period_s = dt;

  // Provisional final posture: mean over the tail of the recording.
  const Eigen::Index tail_begin =
      FirstAtOrAfter(t, t_last - options.tail_duration_s, dt);
  const Eigen::Index tail_count = n - tail_begin;
  const double tail_mean = theta.tail(tail_count).mean();
  const double tail_sd =
      tail_count > 1
          ? std::sqrt((theta.tail(tail_count).array() - tail_mean).square().sum() /
                      static_cast<double>(tail_count - 1))
          : 0.0;

  // t1: maximum excursion.
  Eigen::Index i1 = 0;
  if (options.max_excursion_time_s) {
    const double t1 = *options.max_excursion_time_s;
    Require(t1 >= t_first - half && t1 <= t_last + half, kFn,
            Argument("options.max_excursion_time_s"),
            "lies outside recording.time_s");
    i1 = FirstAtOrAfter(t, t1, dt);
    // At or after the given instant (a release trigger between samples must
    // not put a pre-release sample into the window), up to 1e-3 of a sample
    // of time-stamp rounding (float32 clocks).
    while (i1 < n - 1 && t(i1) < t1 - 1e-3 * dt) ++i1;
  } else {
    (theta.array() - tail_mean).abs().maxCoeff(&i1);
    window.t1_detected = true;
  }
  window.t1_s = t(i1);
  window.model_start_s =
      options.max_excursion_time_s ? std::min(*options.max_excursion_time_s, t(i1)) : t(i1);
  window.fit_begin_index = i1;

  // Fit window [t1, t1 + t_p] must lie inside the recording.
  window.fit_end_s = window.t1_s + options.fit_duration_s;
  Require(window.fit_end_s <= t_last + half, kFn, Argument("recording.time_s"),
          "ends before the fit window [t1, t1 + t_p] does "
          "(options.fit_duration_s)");
  window.fit_end_index = LastAtOrBefore(t, window.fit_end_s, dt);
  Require(window.fit_end_index > window.fit_begin_index + 2, kFn,
          Argument("options.fit_duration_s"),
          "the fit window holds fewer than 4 samples");

  // t3: end of the calibration window.
  Eigen::Index i3 = n - 1;
  if (options.calibration_end_s) {
    const double t3 = *options.calibration_end_s;
    Require(t3 >= t_first - half && t3 <= t_last + half, kFn,
            Argument("options.calibration_end_s"),
            "lies outside recording.time_s");
    i3 = LastAtOrBefore(t, t3, dt);
  }
  window.t3_s = t(i3);

  // t2: start of the calibration window.
  Eigen::Index i2 = 0;
  if (options.calibration_start_s) {
    const double t2 = *options.calibration_start_s;
    Require(t2 >= t_first - half && t2 <= t_last + half, kFn,
            Argument("options.calibration_start_s"),
            "lies outside recording.time_s");
    i2 = FirstAtOrAfter(t, t2, dt);
  } else {
    const double excursion = std::abs(theta(i1) - tail_mean);
    const double band =
        std::max(options.settle_fraction * excursion, 5.0 * tail_sd);
    // Walk back from t3 while theta stays inside the band.
    i2 = i3;
    while (i2 > i1 && std::abs(theta(i2 - 1) - tail_mean) <= band) --i2;
    window.t2_detected = true;
  }
  Require(i2 < i3, kFn, Argument("options.calibration_start_s"),
          "gives an empty calibration window [t2, t3]; check "
          "options.calibration_start_s and options.calibration_end_s");
  window.t2_s = t(i2);
  Require(
      window.t3_s - window.t2_s >= options.min_calibration_duration_s - half,
      kFn, Argument("recording.theta_rad"),
      "the calibration window [t2, t3] is shorter than "
      "options.min_calibration_duration_s (the recording does not settle; give "
      "options.calibration_start_s or record longer)");

  if (options.calibrate) {
    window.posture_offset_rad = theta.segment(i2, i3 - i2 + 1).mean();
  }
  return window;
}

}  // namespace balance::recovery
