#include "core/delay/sensitivity.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/delay/fastest_decay.h"
#include "core/delay/rightmost_roots.h"
#include "core/delay/separation_line.h"
#include "tests/delay/test_plant.h"

namespace balance::delay {
namespace {


// The worst case dominates every perturbation in the set (checked directly
// on a coarse independent sample, including the corners) and is attained.
TEST(WorstCaseDecayRate, DominatesTheBoxAndIsAttained) {
  const SensitivityResult s = WorstCaseDecayRate(kTestPlant, 5.4, 3.6);
  EXPECT_NEAR(s.gamma_nominal, ComputeRightmostRoots(kTestPlant, 5.4, 3.6).gamma1,
              1e-14);
  for (double ep : {-0.1, -0.05, 0.0, 0.037, 0.1})
    for (double ed : {-0.1, -0.023, 0.0, 0.06, 0.1})
      EXPECT_GE(s.gamma_worst + 1e-12,
                ComputeRightmostRoots(kTestPlant, 5.4 * (1 + ep), 3.6 * (1 + ed))
                    .gamma1);
  EXPECT_LE(std::fabs(s.eps_p), 0.1 + 1e-15);
  EXPECT_LE(std::fabs(s.eps_d), 0.1 + 1e-15);
  EXPECT_NEAR(ComputeRightmostRoots(kTestPlant, 5.4 * (1 + s.eps_p),
                                    3.6 * (1 + s.eps_d)).gamma1,
              s.gamma_worst, 1e-14);
}

// Fig. 4's message: the fastest point (p*, d*) loses much more decay rate
// under +-10 % than a point on the upper branch, in both readings.
TEST(WorstCaseDecayRate, FastestPointIsFragileUpperBranchIsRobust) {
  const FastestDecayPoint star = ComputeFastestDecayPoint(kTestPlant);
  const SeparationLinePoint up =
      SeparationPointAt(kTestPlant, SeparationBranch::kUpper, 0.87 * star.gamma);
  const SensitivityResult at_star = WorstCaseDecayRate(kTestPlant, star.p, star.d);
  const SensitivityResult at_up = WorstCaseDecayRate(kTestPlant, up.p, up.d);
  EXPECT_GT(at_star.gamma_worst - at_star.gamma_nominal,
            1.5 * (at_up.gamma_worst - at_up.gamma_nominal));
  SensitivityOptions separate;
  separate.set = PerturbationSet::kSeparate;
  const SensitivityResult axes = WorstCaseDecayRate(kTestPlant, star.p, star.d, separate);
  EXPECT_LE(axes.gamma_worst, at_star.gamma_worst + 1e-12);  // subset of box
  EXPECT_TRUE(axes.eps_p == 0.0 || axes.eps_d == 0.0);
  const auto line_star =
      WorstCaseAlongSeparationLine(kTestPlant, star.p, star.d, GainAxis::kD);
  const auto line_up = WorstCaseAlongSeparationLine(kTestPlant, up.p, up.d, GainAxis::kD);
  EXPECT_GT(line_star.gamma_worst - star.gamma,
            3.0 * (line_up.gamma_worst - up.gamma));
}

// The window edge: the worst line point has d exactly 10 % away from d0 (or
// is the end of a branch), and it is a real point of the line (gamma_1 there
// equals the reported gamma).
TEST(WorstCaseAlongSeparationLine, WorstPointIsOnTheWindowEdge) {
  const FastestDecayPoint star = ComputeFastestDecayPoint(kTestPlant);
  const auto w = WorstCaseAlongSeparationLine(kTestPlant, star.p, star.d, GainAxis::kD);
  EXPECT_NEAR(std::fabs(w.d / star.d - 1.0), 0.1, 1e-9);
  const RightmostRoots r = ComputeRightmostRoots(kTestPlant, w.p, w.d);
  EXPECT_NEAR(r.gamma1, w.gamma_worst, 1e-6);  // double root: sqrt(rounding)
  EXPECT_THROW(WorstCaseAlongSeparationLine(kTestPlant, 100.0, 100.0, GainAxis::kBoth),
               InvalidInput);
}

// Published numbers (Fig. 4, subject 9): gamma* = -2.98 -> -1.84 at (p*, d*)
// and -2.59 -> -2.38 at (p^, d^) under +-10 %. Subject 9's a follows from
// Table 3 (95 kg, 1.92 m) with eq. (4), J_G = 0.6 m l^2 / 12, k_t = 0.91 m g h
// and h = 0.55 l (an anthropometric default; the paper does not state h):
// a = 0.09 g h / (0.05 l^2 + h^2) = 0.7175 1/s^2. tau is not tabulated; it is
// the delay for which gamma* = -2.98 (closed form, inverted). The results
// vary by < 0.01 for a in [0.5, 1.0] (docs/delay.md), so the paper's two
// printed decimals are the tolerance (+-0.005 plus 0.005 for the unknown h).
TEST(WorstCaseAlongSeparationLine, ReproducesFigure4Subject9) {
  const double l = 1.92, h = 0.55 * l, g = 9.81;
  const double a = 0.09 * g * h / (0.05 * l * l + h * h);
  // Invert gamma* = (-2 + sqrt(2 + a tau^2)) / tau: with x = gamma* tau,
  // (gamma*^2 - a) tau^2 + 4 gamma* tau + 2 = 0.
  const double gs = -2.98, qa = gs * gs - a, qb = 4 * gs;
  const double tau = (-qb - std::sqrt(qb * qb - 8 * qa)) / (2 * qa);
  const DelayedPdPlant plant{a, tau};
  const FastestDecayPoint star = ComputeFastestDecayPoint(plant);
  ASSERT_NEAR(star.gamma, -2.98, 1e-12);
  const auto at_star = WorstCaseAlongSeparationLine(plant, star.p, star.d, GainAxis::kD);
  EXPECT_NEAR(at_star.gamma_worst, -1.84, 0.01);
  const SeparationLinePoint hat =
      SeparationPointAt(plant, SeparationBranch::kUpper, -2.59);
  const auto at_hat = WorstCaseAlongSeparationLine(plant, hat.p, hat.d, GainAxis::kD);
  EXPECT_NEAR(at_hat.gamma_worst, -2.38, 0.01);
}

TEST(WorstCaseDecayRate, RejectsBadInput) {
  SensitivityOptions o;
  o.relative_perturbation = 0.0;
  EXPECT_THROW(WorstCaseDecayRate(kTestPlant, 3, 2, o), InvalidInput);
  o = SensitivityOptions{};
  o.samples = 2;
  EXPECT_THROW(WorstCaseDecayRate(kTestPlant, 3, 2, o), InvalidInput);
  EXPECT_THROW(WorstCaseDecayRate(kTestPlant, NAN, 2), InvalidInput);
  EXPECT_STREQ(ToString(PerturbationSet::kBox), "box");
  EXPECT_STREQ(ToString(PerturbationSet::kSeparate), "separate");
}

}  // namespace
}  // namespace balance::delay
