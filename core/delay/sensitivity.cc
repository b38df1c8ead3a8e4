#include "core/delay/sensitivity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/common/check.h"
#include "core/delay/fastest_decay.h"
#include "core/delay/rightmost_roots.h"

namespace balance::delay {

const char* ToString(PerturbationSet set) {
  switch (set) {
    case PerturbationSet::kBox: return "box";
    case PerturbationSet::kSeparate: return "separate";
  }
  return "unknown";
}

bool SensitivityOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!(relative_perturbation > 0.0 && relative_perturbation <= 0.9))
    return fail("relative_perturbation must be in (0, 0.9]");
  if (samples < 3 || samples > 401) return fail("samples must be in [3, 401]");
  return true;
}

std::string SensitivityResult::BriefReport() const {
  std::ostringstream out;
  out << "gamma1 " << gamma_nominal << " -> worst " << gamma_worst
      << " 1/s at eps_p = " << eps_p << ", eps_d = " << eps_d;
  return out.str();
}

SensitivityResult WorstCaseDecayRate(const DelayedPdPlant& plant, double p,
                                     double d,
                                     const SensitivityOptions& options) {
  constexpr const char* kFunction = "WorstCaseDecayRate";
  internal::RequireValidPlant(plant, kFunction);
  internal::RequireFiniteGain(p, kFunction, "p");
  internal::RequireFiniteGain(d, kFunction, "d");
  RequireValid(options, kFunction);
  RootOptions root_options;
  root_options.num_roots = 3;
  auto gamma = [&](double ep, double ed) {
    return ComputeRightmostRoots(plant, p * (1 + ep), d * (1 + ed), root_options)
        .gamma1;
  };
  const double r = options.relative_perturbation;
  const int n = options.samples;
  SensitivityResult result;
  result.gamma_nominal = gamma(0.0, 0.0);
  result.gamma_worst = result.gamma_nominal;
  auto consider = [&](double ep, double ed) {
    const double g = gamma(ep, ed);
    if (g > result.gamma_worst) {
      result.gamma_worst = g;
      result.eps_p = ep;
      result.eps_d = ed;
    }
  };
  const bool box = options.set == PerturbationSet::kBox;
  for (int i = 0; i < n; ++i) {
    const double ei = -r + 2 * r * i / (n - 1);
    if (box) {
      for (int j = 0; j < n; ++j) consider(ei, -r + 2 * r * j / (n - 1));
    } else {
      consider(ei, 0.0);
      consider(0.0, ei);
    }
  }
  // Pattern search: halve the step until it is below 1e-6 of r.
  double step = 2 * r / (n - 1);
  while (step > 1e-6 * r) {
    bool improved = false;
    const double base_p = result.eps_p, base_d = result.eps_d;
    const double moves[4][2] = {{step, 0}, {-step, 0}, {0, step}, {0, -step}};
    for (const auto& m : moves) {
      const double ep = base_p + m[0], ed = base_d + m[1];
      if (std::fabs(ep) > r || std::fabs(ed) > r) continue;
      if (!box && ep != 0.0 && ed != 0.0) continue;
      const double before = result.gamma_worst;
      consider(ep, ed);
      improved |= result.gamma_worst > before;
    }
    if (!improved) step *= 0.5;
  }
  return result;
}

const char* ToString(GainAxis axis) {
  switch (axis) {
    case GainAxis::kP: return "p";
    case GainAxis::kD: return "d";
    case GainAxis::kBoth: return "both";
  }
  return "unknown";
}

SeparationLineSensitivity WorstCaseAlongSeparationLine(
    const DelayedPdPlant& plant, double p0, double d0, GainAxis axis,
    double relative_perturbation) {
  constexpr const char* kFunction = "WorstCaseAlongSeparationLine";
  internal::RequireStabilizablePlant(plant, kFunction);
  Require(std::isfinite(p0) && p0 > 0.0, kFunction, Argument("p0"),
          "must be finite and > 0");
  Require(std::isfinite(d0) && d0 > 0.0, kFunction, Argument("d0"),
          "must be finite and > 0");
  const double r = relative_perturbation;
  Require(r > 0.0 && r <= 0.9, kFunction, Argument("relative_perturbation"),
          "must be in (0, 0.9]");
  const double gamma_star = ComputeFastestDecayPoint(plant).gamma;
  auto inside = [&](const SeparationLinePoint& q) {
    const bool in_p = std::fabs(q.p / p0 - 1.0) <= r;
    const bool in_d = std::fabs(q.d / d0 - 1.0) <= r;
    return axis == GainAxis::kP ? in_p : axis == GainAxis::kD ? in_d
                                                              : in_p && in_d;
  };
  auto at = [&](SeparationBranch b, double s) {
    return SeparationPointAt(plant, b, gamma_star * (1.0 - s));
  };
  SeparationLineSensitivity result;
  result.gamma_worst = -std::numeric_limits<double>::infinity();
  constexpr int kSamples = 2000;
  for (SeparationBranch b :
       {SeparationBranch::kLower, SeparationBranch::kUpper}) {
    // gamma grows with s; scan from the end (s = 1, gamma = 0) down to the
    // first sample inside the window, then bisect the window edge.
    for (int i = kSamples; i >= 0; --i) {
      const double s = static_cast<double>(i) / kSamples;
      const SeparationLinePoint q = at(b, s);
      if (!inside(q)) continue;
      double low = s, high = std::min(1.0, s + 1.0 / kSamples);
      if (i < kSamples) {
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (low + high);
          if (inside(at(b, mid))) low = mid; else high = mid;
        }
      }
      const SeparationLinePoint best = at(b, low);
      if (best.gamma > result.gamma_worst) {
        result.gamma_worst = best.gamma;
        result.p = best.p;
        result.d = best.d;
        result.branch = b;
      }
      break;
    }
  }
  Require(std::isfinite(result.gamma_worst), kFunction,
          Argument("relative_perturbation"),
          "gives a window around (p0, d0) that holds no separation-line "
          "point");
  return result;
}

}  // namespace balance::delay
