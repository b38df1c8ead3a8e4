#include "core/delay/stability_boundary.h"

#include <cmath>

#include "core/common/check.h"
#include "core/delay/sinc.h"

namespace balance::delay {
namespace {

using internal::Sinc;

// (p~(w) - a~) / w^2 in a form without cancellation at small w:
// ((w^2 + a~) cos w - a~) / w^2 = cos w - (a~/2) sinc^2(w/2).
// Positive at w = 0 (1 - a~/2 > 0) and negative at w = pi/2.
double CornerResidual(double a_tilde, double w) {
  const double s = Sinc(0.5 * w);
  return std::cos(w) - 0.5 * a_tilde * s * s;
}

}  // namespace

StabilityBoundary ComputeStabilityBoundary(const DelayedPdPlant& plant,
                                           int points) {
  constexpr const char* kFunction = "ComputeStabilityBoundary";
  internal::RequireStabilizablePlant(plant, kFunction);
  Require(points >= 2 && points <= 100000, kFunction, Argument("points"),
          "must be in [2, 100000]");
  const double tau = plant.tau, a = plant.a;
  const double a_tilde = a * tau * tau;
  double low = 0.0, high = 0.5 * M_PI;
  for (int it = 0; it < 200 && high - low > 1e-16; ++it) {
    const double mid = 0.5 * (low + high);
    if (CornerResidual(a_tilde, mid) > 0.0) low = mid; else high = mid;
  }
  const double w_c = 0.5 * (low + high);
  StabilityBoundary boundary;
  boundary.omega_crossing = w_c / tau;
  for (int i = 0; i < points; ++i) {
    const double w = w_c * static_cast<double>(i) / (points - 1);
    const double k = w * w + a_tilde;
    // Dimensionless p~ = k cos w, d~ = k sin(w)/w; p = p~/tau^2, d = d~/tau.
    boundary.hopf_curve.push_back(
        {k * std::cos(w) / (tau * tau), k * Sinc(w) / tau});
  }
  boundary.hopf_curve.back().p = a;  // the corner lies on p = a exactly
  boundary.static_segment = {{a, a * tau}, {a, boundary.hopf_curve.back().d}};
  return boundary;
}

}  // namespace balance::delay
