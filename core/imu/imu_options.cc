#include "core/imu/imu_options.h"

#include <cmath>

namespace balance::imu {
namespace {

bool Fail(std::string* error, const char* message) {
  if (error != nullptr) *error = message;
  return false;
}

bool Positive(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

bool StillWindowOptions::IsValid(std::string* error) const {
  if (mode != StillWindowMode::kWholeTrial && mode != StillWindowMode::kGiven &&
      mode != StillWindowMode::kDetect) {
    return Fail(error, "still.mode must be a known StillWindowMode");
  }
  if (!std::isfinite(start_s) || start_s < 0.0) return Fail(error, "still.start_s must be >= 0");
  if (!Positive(duration_s)) return Fail(error, "still.duration_s must be > 0");
  if (!Positive(max_acceleration_magnitude_sd)) {
    return Fail(error, "still.max_acceleration_magnitude_sd must be > 0");
  }
  if (!Positive(max_angular_rate_rms)) return Fail(error, "still.max_angular_rate_rms must be > 0");
  if (min_samples < 2) return Fail(error, "still.min_samples must be >= 2");
  return true;
}

bool FusionOptions::IsValid(std::string* error) const {
  if (!Positive(time_constant_s) || time_constant_s > 1e4) {
    return Fail(error, "fusion.time_constant_s must be in (0, 1e4] s");
  }
  if (angular_acceleration_half_window < 1 || angular_acceleration_half_window > 1000) {
    return Fail(error, "fusion.angular_acceleration_half_window must be in [1, 1000]");
  }
  return true;
}

bool SaturationOptions::IsValid(std::string* error) const {
  if (!Positive(acceleration_full_scale)) {
    return Fail(error, "saturation.acceleration_full_scale must be > 0");
  }
  if (!Positive(angular_rate_full_scale)) {
    return Fail(error, "saturation.angular_rate_full_scale must be > 0");
  }
  if (!std::isfinite(relative_tolerance) || relative_tolerance < 0.0 || relative_tolerance >= 1.0) {
    return Fail(error, "saturation.relative_tolerance must be in [0, 1)");
  }
  return true;
}

bool ImuOptions::IsValid(std::string* error) const {
  if (!still.IsValid(error) || !fusion.IsValid(error) || !saturation.IsValid(error)) return false;
  if (min_samples_per_trial < 2) return Fail(error, "min_samples_per_trial must be >= 2");
  if (threads < 1 || threads > 64) return Fail(error, "threads must be in [1, 64]");
  return true;
}

}  // namespace balance::imu
