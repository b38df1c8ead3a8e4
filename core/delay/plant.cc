#include "core/delay/plant.h"

#include <cmath>

#include "core/common/check.h"

namespace balance::delay {

bool DelayedPdPlant::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(a)) return fail("a must be finite");
  if (!(a > 0.0)) return fail("a must be > 0 (eq. 4: a = (m g h - k_t)/J_A > 0)");
  if (!std::isfinite(tau)) return fail("tau must be finite");
  if (!(tau > 0.0)) return fail("tau must be > 0");
  // The gains scale as 1/tau^2 (p* and d* of the fastest decay) and overflow
  // near tau = 1e-154 s; a microsecond keeps them far inside the range.
  if (!(tau >= 1e-6)) return fail("tau must be >= 1e-6 s (the gains scale as 1/tau^2)");
  // Keep the dimensionless numbers a tau^2 representable and meaningful.
  if (!(a * tau * tau < 1e6)) return fail("a * tau^2 must be < 1e6");
  return true;
}

namespace internal {

void RequireValidPlant(const DelayedPdPlant& plant, const char* function) {
  RequireValid(plant, function, Argument("plant"));
}

void RequireStabilizablePlant(const DelayedPdPlant& plant,
                              const char* function) {
  RequireValidPlant(plant, function);
  Require(plant.IsStabilizable(), function, Argument("plant"),
          "a * tau^2 must be < 2, otherwise no (p, d) stabilizes it");
}

void RequireFiniteGain(double gain, const char* function, const char* name) {
  Require(std::isfinite(gain), function, Argument(name), "must be finite");
}

}  // namespace internal
}  // namespace balance::delay
