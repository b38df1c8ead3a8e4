#include "core/delay/separation_line.h"

#include <cmath>
#include <complex>
#include <limits>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/delay/characteristic_function.h"
#include "core/delay/fastest_decay.h"
#include "tests/delay/test_plant.h"

namespace balance::delay {
namespace {


std::complex<double> D(const SeparationLinePoint& q, std::complex<double> z) {
  return EvaluateCharacteristicFunction(kTestPlant.a, kTestPlant.tau, q.p, q.d, z);
}

// dD/dlambda by a central difference (step 1e-5: truncation ~1e-10,
// rounding ~1e-11).
std::complex<double> DPrime(const SeparationLinePoint& q, double x) {
  const double h = 1e-5;
  return (D(q, x + h) - D(q, x - h)) / (2 * h);
}

// The defining equations of each branch hold on eq. (6) itself.
TEST(SeparationPointAt, SatisfiesBranchEquations) {
  const double gamma_star = ComputeFastestDecayPoint(kTestPlant).gamma;
  for (double f : {0.01, 0.25, 0.5, 0.75, 0.99}) {
    const SeparationLinePoint low =
        SeparationPointAt(kTestPlant, SeparationBranch::kLower, f * gamma_star);
    EXPECT_LT(std::abs(D(low, low.gamma)), 1e-13);
    EXPECT_LT(std::abs(DPrime(low, low.gamma)), 1e-9);
    const SeparationLinePoint up =
        SeparationPointAt(kTestPlant, SeparationBranch::kUpper, f * gamma_star);
    EXPECT_GT(up.omega, 0.0);
    EXPECT_LT(std::abs(D(up, up.gamma)), 1e-12);
    EXPECT_LT(std::abs(D(up, {up.gamma, up.omega})), 1e-12);
    // H3's description of the branches: the upper one has p > p*, d > d*
    // except near its top end, where it bends back to p = a < p*.
    const FastestDecayPoint star = ComputeFastestDecayPoint(kTestPlant);
    if (f >= 0.25) {
      EXPECT_GT(up.p, star.p);
    }
    EXPECT_GT(up.d, star.d);
    EXPECT_LT(low.p, star.p);
    EXPECT_LT(low.d, star.d);
  }
}

// Branch end points: at gamma = 0 the lower branch reaches the lower corner
// (a, a tau) of the D-shaped region and the upper branch reaches p = a on the
// Hopf curve (p(w), d(w)) of Methods; at gamma* both meet (p*, d*).
TEST(ComputeSeparationLine, EndsAtTheCornersAndMeetsAtFastestPoint) {
  const SeparationLine line = ComputeSeparationLine(kTestPlant, 51);
  ASSERT_EQ(line.lower.size(), 51u);
  ASSERT_EQ(line.upper.size(), 51u);
  const FastestDecayPoint star = ComputeFastestDecayPoint(kTestPlant);
  EXPECT_NEAR(line.lower.front().p, star.p, 1e-12);
  EXPECT_NEAR(line.lower.front().d, star.d, 1e-12);
  EXPECT_NEAR(line.upper.front().p, star.p, 1e-12);
  EXPECT_NEAR(line.upper.front().d, star.d, 1e-12);
  EXPECT_NEAR(line.lower.back().p, kTestPlant.a, 1e-13);
  EXPECT_NEAR(line.lower.back().d, kTestPlant.a * kTestPlant.tau, 1e-13);
  const SeparationLinePoint top = line.upper.back();
  EXPECT_NEAR(top.p, kTestPlant.a, 1e-12);
  const double w = top.omega;
  EXPECT_NEAR(top.p, (w * w + kTestPlant.a) * std::cos(w * kTestPlant.tau), 1e-12);
  EXPECT_NEAR(top.d, (w * w + kTestPlant.a) * std::sin(w * kTestPlant.tau) / w, 1e-12);
  // The upper branch is continuous: neighbouring vertices are close.
  for (size_t i = 1; i < line.upper.size(); ++i) {
    EXPECT_LT(std::hypot(line.upper[i].p - line.upper[i - 1].p,
                         line.upper[i].d - line.upper[i - 1].d),
              1.0);
  }
}

// Brute force over 20001 vertices per branch in the dimensionless plane.
TEST(FindClosestSeparationPoint, MatchesBruteForce) {
  const SeparationLine line = ComputeSeparationLine(kTestPlant, 20001);
  const FastestDecayPoint star = ComputeFastestDecayPoint(kTestPlant);
  const double t2 = kTestPlant.tau * kTestPlant.tau;
  for (const auto& [pb, db] : std::vector<std::pair<double, double>>{
           {5.4, 3.6}, {3.0, 2.0}, {1.2, 1.5}, {2.0, 0.3}, {8.0, 6.0},
           {star.p, star.d}}) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto* branch : {&line.lower, &line.upper})
      for (const auto& q : *branch)
        best = std::min(best, std::hypot((q.p - pb) * t2, (q.d - db) * kTestPlant.tau));
    const ClosestSeparationPoint c = FindClosestSeparationPoint(kTestPlant, pb, db);
    // Vertex spacing ~1e-4 dimensionless: brute force overestimates the
    // distance by at most spacing^2 / (2 distance) + spacing for a point at
    // the curve; the refined answer may only be smaller, by < 1e-4.
    EXPECT_LE(c.distance_dimensionless, best + 1e-12);
    EXPECT_GT(c.distance_dimensionless, best - 1e-4);
    EXPECT_NEAR(std::hypot((c.p - pb) * t2, (c.d - db) * kTestPlant.tau),
                c.distance_dimensionless, 1e-12);
    EXPECT_EQ(c.h3_upper, c.p > star.p && c.d > star.d);
    // For these points the structural branch and H3's criterion agree.
    EXPECT_EQ(c.branch == SeparationBranch::kUpper, c.h3_upper)
        << pb << "," << db;
  }
  EXPECT_EQ(FindClosestSeparationPoint(kTestPlant, 5.4, 3.6).branch,
            SeparationBranch::kUpper);
  EXPECT_EQ(FindClosestSeparationPoint(kTestPlant, 1.2, 1.0).branch,
            SeparationBranch::kLower);
}

TEST(SeparationBranch, ToString) {
  EXPECT_STREQ(ToString(SeparationBranch::kLower), "lower");
  EXPECT_STREQ(ToString(SeparationBranch::kUpper), "upper");
}

TEST(SeparationLine, RejectsBadInput) {
  EXPECT_THROW(ComputeSeparationLine(kTestPlant, 1), InvalidInput);
  EXPECT_THROW(ComputeSeparationLine({60.0, 0.2}, 10), InvalidInput);
  EXPECT_THROW(SeparationPointAt(kTestPlant, SeparationBranch::kLower, 0.1),
               InvalidInput);
  EXPECT_THROW(SeparationPointAt(kTestPlant, SeparationBranch::kLower, -100.0),
               InvalidInput);
  EXPECT_THROW(FindClosestSeparationPoint(kTestPlant, NAN, 1.0), InvalidInput);
}

}  // namespace
}  // namespace balance::delay
