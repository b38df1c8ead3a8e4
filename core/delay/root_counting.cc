#include "core/delay/root_counting.h"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "core/common/check.h"
#include "core/delay/characteristic_function.h"
#include "core/delay/quad_math.h"

namespace balance::delay {
namespace internal {
namespace {

inline double Abs(double x) { return std::fabs(x); }
inline double Hypot(double x, double y) { return std::hypot(x, y); }
inline double Atan2(double y, double x) { return std::atan2(y, x); }

template <typename Real>
RootCount Count(double a_d, double p_d, double d_d, double c_d,
                const std::complex<double>* known, int num_known) {
  const Real a = a_d, p = p_d, d = d_d, c = c_d;
  RootCount result;
  // Radius beyond which |-a + (p + d mu) e^{-mu}| <= |mu|^2 / 2 on the line:
  // |.| <= |a| + (|p| + |d| (|c| + w)) e^{-c} <= w^2 / 2 for w >= omega_max.
  const double growth = std::exp(-c_d);
  const double b = std::fabs(d_d) * growth;
  const double k =
      std::fabs(a_d) + (std::fabs(p_d) + std::fabs(d_d) * std::fabs(c_d)) * growth;
  const double omega_max = (b + std::sqrt(b * b + 2.0 * k)) + 1.0;  // eta = 1/2

  // Deflated roots r and conj(r) (real roots once).
  std::vector<Cplx<Real>> deflate;
  for (int i = 0; i < num_known; ++i) {
    const std::complex<double> r = known[i];
    if (!(r.real() < c_d)) return result;  // precondition: left of the line
    deflate.push_back({Real(r.real()), Real(std::fabs(r.imag()))});
    if (r.imag() != 0.0)
      deflate.push_back({Real(r.real()), Real(-std::fabs(r.imag()))});
  }
  // F = D / prod(mu - r); returns F and |F'/F|.
  struct Sample {
    Cplx<Real> f;
    double magnitude;
    double log_slope;
  };
  auto eval = [&](double omega) {
    ++result.evaluations;
    const Cplx<Real> mu{c, Real(omega)};
    const CharacteristicValues<Real> v = EvaluateCharacteristic<Real>(a, p, d, mu);
    Cplx<Real> f = v.d0;
    Cplx<Real> log_derivative = v.d1 / v.d0;
    for (const auto& r : deflate) {
      const Cplx<Real> diff = mu - r;
      f = f / diff;
      log_derivative = log_derivative - Cplx<Real>{Real(1), Real(0)} / diff;
    }
    return Sample{f, static_cast<double>(Hypot(v.d0.re, v.d0.im)),
                  static_cast<double>(Hypot(log_derivative.re, log_derivative.im))};
  };
  auto arg = [](Cplx<Real> z) { return static_cast<double>(Atan2(z.im, z.re)); };

  // Scale of the terms of D for "is this zero within rounding" decisions.
  const double unit = std::is_same_v<Real, double> ? 1e-16 : 1e-33;
  const double scale = std::fabs(a_d) + (std::fabs(p_d) + std::fabs(d_d) *
                       std::fabs(c_d)) * growth + c_d * c_d + 1.0;
  Sample v = eval(0.0);
  if (v.magnitude <= 64 * unit * scale || !std::isfinite(v.log_slope))
    return result;
  double total = 0.0;  // accumulated arg change of F
  double omega = 0.0;
  const double max_step = 0.3;  // radians of e^{-i omega}
  const double min_step = 1e-15;
  while (omega < omega_max) {
    if (v.magnitude <= 64 * unit * (scale + omega * omega)) return result;
    // |F'/F| h <= 0.2: arg F turns by ~0.2 rad per step at most.
    double step = max_step;
    if (v.log_slope > 0.0) step = std::min(step, 0.2 / v.log_slope);
    if (step < min_step) return result;  // root on (or at rounding of) line
    if (result.evaluations > 200000) return result;
    double next = std::min(omega + step, omega_max);
    Sample w = eval(next);
    // The principal arg of the ratio is the true increment when the turn is
    // small; otherwise halve the step.
    double turn = arg(w.f / v.f);
    int halvings = 0;
    while ((std::fabs(turn) > 0.6 || !std::isfinite(turn)) && halvings < 60) {
      step *= 0.5;
      if (step < min_step) return result;
      next = omega + step;
      w = eval(next);
      turn = arg(w.f / v.f);
      ++halvings;
    }
    total += turn;
    omega = next;
    v = w;
  }
  // Closed-form arg change of the deflated factors over [0, omega]: each
  // mu - r with Re r < c stays in the right half-plane, so no wrapping.
  for (const auto& r : deflate) {
    const double re = static_cast<double>(c - r.re);
    total += std::atan2(omega - static_cast<double>(r.im), re) -
             std::atan2(-static_cast<double>(r.im), re);
  }
  // Tail: arg D = arg(mu^2) + arg(1 + eps), |eps| <= 1/2; arg mu^2 -> pi.
  const Cplx<Real> mu{c, Real(omega)};
  Cplx<Real> d_end = v.f;
  for (const auto& r : deflate) d_end = d_end * (mu - r);
  const double arg_mu2 = 2.0 * std::atan2(omega, c_d);
  total += (M_PI - arg_mu2) - arg(d_end / (mu * mu));
  const double n = 1.0 - total / M_PI;
  const double rounded = std::round(n);
  if (std::fabs(n - rounded) > 0.05) return result;
  result.count = static_cast<int>(rounded);
  return result;
}

}  // namespace

RootCount CountRootsRightOfDimensionless(double a, double p, double d,
                                         double c, bool quad_precision,
                                         const std::complex<double>* known_roots,
                                         int num_known) {
  return quad_precision ? Count<Quad>(a, p, d, c, known_roots, num_known)
                        : Count<double>(a, p, d, c, known_roots, num_known);
}

}  // namespace internal

RootCount CountRootsRightOf(const DelayedPdPlant& plant, double p, double d,
                            double c, bool quad_precision) {
  constexpr const char* kFunction = "CountRootsRightOf";
  internal::RequireValidPlant(plant, kFunction);
  internal::RequireFiniteGain(p, kFunction, "p");
  internal::RequireFiniteGain(d, kFunction, "d");
  internal::RequireFiniteGain(c, kFunction, "c");
  Require(c * plant.tau > -700.0, kFunction, Argument("c"),
          "times tau must be > -700");
  const DimensionlessCoefficients k =
      MakeDimensionless(plant.a, plant.tau, p, d);
  return internal::CountRootsRightOfDimensionless(k.a, k.p, k.d, c * plant.tau,
                                                  quad_precision);
}

}  // namespace balance::delay
