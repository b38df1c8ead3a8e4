#include "core/delay/separation_line.h"

#include <cmath>
#include <complex>
#include <limits>

#include "core/common/check.h"
#include "core/delay/sinc.h"
#include "core/delay/fastest_decay.h"

namespace balance::delay {

const char* ToString(SeparationBranch branch) {
  switch (branch) {
    case SeparationBranch::kLower: return "lower";
    case SeparationBranch::kUpper: return "upper";
  }
  return "unknown";
}

namespace {

using internal::Sinc;

// Real-root condition of the upper branch divided by w^2 (stable form of
// ((A - w^2) cos w - 2 x w sin w - A) / w^2, see header).
double UpperBranchResidual(double x, double a_tilde, double w) {
  const double big_a = x * x - a_tilde;
  const double s = Sinc(0.5 * w);
  return -0.5 * big_a * s * s - std::cos(w) - 2.0 * x * Sinc(w);
}

// First positive zero of UpperBranchResidual; the residual at w -> 0 is
// -(x^2 + 4x + 2 - a~)/2 < 0 for x > x*, and at the first zero it turns
// positive. Returns 0 at x = x* (triple root: the pair meets the real axis).
double UpperBranchFrequency(double x, double a_tilde) {
  double low = 0.0;
  double f_low = UpperBranchResidual(x, a_tilde, low);
  if (f_low >= 0.0) return 0.0;
  // The residual tends to -cos w plus O(1/w) terms: its zeros are about pi
  // apart, so a 0.05 scan does not skip the first one.
  const double step = 0.05;
  double high = low;
  double f_high = f_low;
  while (f_high < 0.0) {
    low = high;
    f_low = f_high;
    high += step;
    f_high = UpperBranchResidual(x, a_tilde, high);
    if (high > 4.0 * M_PI)
      throw NumericalFailure(
          "SeparationPointAt: no complex pair found on the upper branch");
  }
  for (int it = 0; it < 200 && high - low > 1e-15 * (1.0 + high); ++it) {
    const double mid = 0.5 * (low + high);
    if (UpperBranchResidual(x, a_tilde, mid) < 0.0) low = mid; else high = mid;
  }
  return 0.5 * (low + high);
}

// Dimensionless point of a branch at x = gamma tau in [x*, 0].
SeparationLinePoint DimensionlessPoint(double a_tilde, SeparationBranch branch,
                                       double x) {
  SeparationLinePoint point;
  point.branch = branch;
  point.gamma = x;
  if (branch == SeparationBranch::kLower) {
    // D~(x) = D~'(x) = 0 with u = (p~ + d~ x) e^{-x} = a~ - x^2 and
    // d~ e^{-x} = u - 2x.
    const double growth = std::exp(x);
    point.d = (a_tilde - x * x - 2.0 * x) * growth;
    point.p = (a_tilde - x * x) * growth - point.d * x;
    return point;
  }
  const double w = UpperBranchFrequency(x, a_tilde);
  point.omega = w;
  if (w == 0.0) return DimensionlessPoint(a_tilde, SeparationBranch::kLower, x);
  const std::complex<double> z(x, w);
  const std::complex<double> big_w = -(z * z - a_tilde) * std::exp(z);
  point.d = big_w.imag() / w;
  point.p = big_w.real() - x * point.d;
  return point;
}

SeparationLinePoint ToPhysical(SeparationLinePoint point, double tau) {
  point.p /= tau * tau;
  point.d /= tau;
  point.gamma /= tau;
  point.omega /= tau;
  return point;
}

}  // namespace

SeparationLinePoint SeparationPointAt(const DelayedPdPlant& plant,
                                      SeparationBranch branch, double gamma) {
  constexpr const char* kFunction = "SeparationPointAt";
  internal::RequireStabilizablePlant(plant, kFunction);
  const double gamma_star = ComputeFastestDecayPoint(plant).gamma;
  Require(std::isfinite(gamma), kFunction, Argument("gamma"), "must be finite");
  Require(gamma >= gamma_star * (1.0 + 1e-12) && gamma <= 0.0, kFunction,
          Argument("gamma"), "must be in [gamma*, 0]");
  const double x = std::max(gamma * plant.tau, gamma_star * plant.tau);
  return ToPhysical(
      DimensionlessPoint(plant.a * plant.tau * plant.tau, branch, x),
      plant.tau);
}

Polyline SeparationLine::LowerPolyline() const {
  Polyline line;
  for (const auto& q : lower) line.push_back({q.p, q.d});
  return line;
}

Polyline SeparationLine::UpperPolyline() const {
  Polyline line;
  for (const auto& q : upper) line.push_back({q.p, q.d});
  return line;
}

SeparationLine ComputeSeparationLine(const DelayedPdPlant& plant,
                                     int points_per_branch) {
  constexpr const char* kFunction = "ComputeSeparationLine";
  internal::RequireStabilizablePlant(plant, kFunction);
  Require(points_per_branch >= 2 && points_per_branch <= 100000, kFunction,
          Argument("points_per_branch"), "must be in [2, 100000]");
  const double a_tilde = plant.a * plant.tau * plant.tau;
  const double x_star = -2.0 + std::sqrt(2.0 + a_tilde);
  SeparationLine line;
  for (int i = 0; i < points_per_branch; ++i) {
    const double s = static_cast<double>(i) / (points_per_branch - 1);
    const double x = x_star * (1.0 - s);
    line.lower.push_back(ToPhysical(
        DimensionlessPoint(a_tilde, SeparationBranch::kLower, x), plant.tau));
    SeparationLinePoint up =
        DimensionlessPoint(a_tilde, SeparationBranch::kUpper, x);
    up.branch = SeparationBranch::kUpper;
    line.upper.push_back(ToPhysical(up, plant.tau));
  }
  return line;
}

ClosestSeparationPoint FindClosestSeparationPoint(const DelayedPdPlant& plant,
                                                  double p_bar, double d_bar) {
  constexpr const char* kFunction = "FindClosestSeparationPoint";
  internal::RequireStabilizablePlant(plant, kFunction);
  internal::RequireFiniteGain(p_bar, kFunction, "p_bar");
  internal::RequireFiniteGain(d_bar, kFunction, "d_bar");
  const double tau = plant.tau;
  const double a_tilde = plant.a * tau * tau;
  const double x_star = -2.0 + std::sqrt(2.0 + a_tilde);
  const double target_p = p_bar * tau * tau, target_d = d_bar * tau;
  auto distance2 = [&](SeparationBranch branch, double s) {
    const SeparationLinePoint q =
        DimensionlessPoint(a_tilde, branch, x_star * (1.0 - s));
    return (q.p - target_p) * (q.p - target_p) +
           (q.d - target_d) * (q.d - target_d);
  };
  // Global: dense sampling of both branches; local: golden section on the
  // bracket around the best sample (the distance along a smooth curve is
  // unimodal on a bracket of one sample spacing either side).
  constexpr int kSamples = 400;
  double best = std::numeric_limits<double>::infinity();
  double best_s = 0.0;
  SeparationBranch best_branch = SeparationBranch::kLower;
  for (SeparationBranch branch :
       {SeparationBranch::kLower, SeparationBranch::kUpper}) {
    for (int i = 0; i <= kSamples; ++i) {
      const double s = static_cast<double>(i) / kSamples;
      const double value = distance2(branch, s);
      if (value < best) {
        best = value;
        best_s = s;
        best_branch = branch;
      }
    }
  }
  double low = std::max(0.0, best_s - 1.0 / kSamples);
  double high = std::min(1.0, best_s + 1.0 / kSamples);
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = high - ratio * (high - low), x2 = low + ratio * (high - low);
  double f1 = distance2(best_branch, x1), f2 = distance2(best_branch, x2);
  for (int it = 0; it < 100 && high - low > 1e-13; ++it) {
    if (f1 < f2) {
      high = x2; x2 = x1; f2 = f1;
      x1 = high - ratio * (high - low);
      f1 = distance2(best_branch, x1);
    } else {
      low = x1; x1 = x2; f1 = f2;
      x2 = low + ratio * (high - low);
      f2 = distance2(best_branch, x2);
    }
  }
  double s = 0.5 * (low + high);
  double value = distance2(best_branch, s);
  if (best < value) {  // a sample (e.g. an end point) beat the refinement
    s = best_s;
    value = best;
  }
  const SeparationLinePoint q = ToPhysical(
      DimensionlessPoint(a_tilde, best_branch, x_star * (1.0 - s)), tau);
  ClosestSeparationPoint result;
  result.p = q.p;
  result.d = q.d;
  result.distance_dimensionless = std::sqrt(value);
  result.gamma = q.gamma;
  // At s = 0 both branches meet at (p*, d*); call it the lower branch there.
  result.branch = (best_branch == SeparationBranch::kUpper && s > 0.0)
                      ? SeparationBranch::kUpper
                      : SeparationBranch::kLower;
  const FastestDecayPoint star = ComputeFastestDecayPoint(plant);
  result.h3_upper = result.p > star.p && result.d > star.d;
  return result;
}

}  // namespace balance::delay
