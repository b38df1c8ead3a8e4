#include "core/recovery/pendulum_model.h"

#include <cmath>

#include "core/common/check.h"

namespace balance::recovery {

bool PendulumModelOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(inertia_shape_factor) || inertia_shape_factor <= 0.0) {
    return fail("inertia_shape_factor must be finite and > 0");
  }
  if (!std::isfinite(ankle_stiffness_ratio) || ankle_stiffness_ratio < 0.0 ||
      ankle_stiffness_ratio >= 1.0) {
    return fail("ankle_stiffness_ratio must be in [0, 1) so that a > 0");
  }
  if (!std::isfinite(gravity_mps2) || gravity_mps2 <= 0.0) {
    return fail("gravity_mps2 must be finite and > 0");
  }
  if (!std::isfinite(com_height_ratio) || !std::isfinite(ankle_height_ratio) ||
      ankle_height_ratio < 0.0 || com_height_ratio <= ankle_height_ratio ||
      com_height_ratio > 1.0) {
    return fail(
        "com_height_ratio and ankle_height_ratio must satisfy "
        "0 <= ankle_height_ratio < com_height_ratio <= 1");
  }
  return true;
}

InvertedPendulumModel ComputeInvertedPendulum(
    const SubjectBody& body, const PendulumModelOptions& options) {
  constexpr const char* kFn = "ComputeInvertedPendulum";
  RequireValid(options, kFn);
  Require(std::isfinite(body.mass_kg) && body.mass_kg > 0.0, kFn,
          Argument("body.mass_kg"), "must be finite and > 0");
  Require(std::isfinite(body.height_m) && body.height_m > 0.0, kFn,
          Argument("body.height_m"), "must be finite and > 0");
  const double m = body.mass_kg;
  const double l = body.height_m;
  double h = (options.com_height_ratio - options.ankle_height_ratio) * l;
  if (body.com_height_m.has_value()) {
    h = *body.com_height_m;
    Require(std::isfinite(h) && h > 0.0 && h <= l, kFn,
            Argument("body.com_height_m"),
            "must be finite, > 0 and <= body.height_m");
  }
  InvertedPendulumModel model;
  model.com_height_m = h;
  model.inertia_about_com = options.inertia_shape_factor * m * l * l / 12.0;
  model.inertia_about_ankle = model.inertia_about_com + m * h * h;
  model.gravity_stiffness = m * options.gravity_mps2 * h;
  model.ankle_stiffness = options.ankle_stiffness_ratio * model.gravity_stiffness;
  // eq. (4): a = (m g h - k_t) / J_A.
  model.a = (model.gravity_stiffness - model.ankle_stiffness) /
            model.inertia_about_ankle;
  model.gravity_over_inertia =
      model.gravity_stiffness / model.inertia_about_ankle;
  return model;
}

NormalizedGains NormalizeGains(double proportional_gain,
                               double derivative_gain,
                               double inertia_about_ankle) {
  constexpr const char* kFn = "NormalizeGains";
  Require(std::isfinite(proportional_gain), kFn, Argument("proportional_gain"),
          "must be finite");
  Require(std::isfinite(derivative_gain), kFn, Argument("derivative_gain"),
          "must be finite");
  Require(std::isfinite(inertia_about_ankle) && inertia_about_ankle > 0.0, kFn,
          Argument("inertia_about_ankle"), "must be finite and > 0");
  // eq. (5).
  return {proportional_gain / inertia_about_ankle,
          derivative_gain / inertia_about_ankle};
}

}  // namespace balance::recovery
