// The linearized inverted pendulum with delayed PD feedback, eq. (3) of
// Zelei, Milton, Stepan & Insperger (2021):
//   theta''(t) - a theta(t) = -p theta(t - tau) - d theta'(t - tau).
#pragma once

#include <string>

namespace balance::delay {

/// Plant parameters of eq. (3): a = (m g h - k_t) / J_A [1/s^2] (eq. 4) and
/// the feedback delay tau [s].
struct DelayedPdPlant {
  double a = 0.0;    ///< [1/s^2], finite and > 0 (eq. 4: a > 0).
  double tau = 0.0;  ///< [s], finite and >= 1e-6.

  /// True when a and tau are finite and positive; otherwise writes the field
  /// and the rule it broke to *error (when non-null).
  bool IsValid(std::string* error) const;

  /// True when some (p, d) stabilizes the plant: a tau^2 < 2 (the D-shaped
  /// region of Fig. 1b closes at a tau^2 = 2).
  bool IsStabilizable() const { return a * tau * tau < 2.0; }
};

namespace internal {
/// Throws InvalidInput naming `function` unless plant.IsValid().
void RequireValidPlant(const DelayedPdPlant& plant, const char* function);
/// Also requires plant.IsStabilizable().
void RequireStabilizablePlant(const DelayedPdPlant& plant,
                              const char* function);
/// Throws InvalidInput unless gain is finite.
void RequireFiniteGain(double gain, const char* function, const char* name);
}  // namespace internal

}  // namespace balance::delay
