#include "core/delay/rightmost_roots.h"

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/delay/characteristic_function.h"
#include "core/delay/fastest_decay.h"
#include "core/delay/root_counting.h"
#include "core/delay/separation_line.h"
#include "tests/delay/reference_rightmost.h"
#include "tests/delay/test_plant.h"

namespace balance::delay {
namespace {


// The module's acceptance root, quoted to 8 decimals (tolerance half a unit of the
// 8th decimal).
TEST(ComputeRightmostRoots, MatchesPublishedAcceptanceRoot) {
  const RightmostRoots r = ComputeRightmostRoots(kTestPlant, 3.0, 2.0);
  ASSERT_FALSE(r.roots.empty());
  EXPECT_TRUE(r.certified);
  EXPECT_NEAR(r.gamma1, -1.06068323, 5e-9);
  EXPECT_NEAR(r.omega1, 1.67880574, 5e-9);
  EXPECT_NEAR(r.roots[0].real(), -1.06068323, 5e-9);
}

// Every returned root is a root of eq. (6): |D| is at rounding level relative
// to the size of its terms, and the list is sorted by real part.
TEST(ComputeRightmostRoots, ReturnsSortedRootsOfD) {
  for (const auto& [p, d] : std::vector<std::pair<double, double>>{
           {3.0, 2.0}, {5.4, 3.6}, {10.0, 5.0}, {1.0, 0.5}, {20.0, 1.0}}) {
    const RightmostRoots r = ComputeRightmostRoots(kTestPlant, p, d);
    ASSERT_GE(r.roots.size(), 1u);
    for (size_t i = 0; i < r.roots.size(); ++i) {
      const std::complex<double> z = r.roots[i];
      const double scale = std::norm(z) + kTestPlant.a +
                           (std::fabs(p) + std::fabs(d) * std::abs(z)) *
                               std::exp(-z.real() * kTestPlant.tau);
      EXPECT_LT(std::abs(EvaluateCharacteristicFunction(kTestPlant.a, kTestPlant.tau,
                                                        p, d, z)),
                1e-13 * scale)
          << "p=" << p << " d=" << d << " root " << i;
      EXPECT_GE(z.imag(), 0.0);
      if (i > 0) {
        EXPECT_LE(z.real(), r.roots[i - 1].real());
      }
    }
    // No root was skipped between the first two: the count right of their
    // midline is the multiplicity of roots[0] (2 for a pair, 1 if real).
    if (r.roots.size() >= 2 && r.roots[0].real() - r.roots[1].real() > 1e-3) {
      const double mid = 0.5 * (r.roots[0].real() + r.roots[1].real());
      EXPECT_EQ(CountRootsRightOf(kTestPlant, p, d, mid).count,
                r.roots[0].imag() > 0.0 ? 2 : 1);
    }
  }
}

struct AgreementPoint {
  const char* label;
  double p;
  double d;
  double expected_gamma;  // analytic gamma_1 when known, else NAN
  double analytic_tolerance;
};

// >= 20 points: interior, unstable, the stability boundary (gamma_1 = 0 from
// the D-subdivision curves of Methods), both branches of the node-spiral
// line (gamma_1 = gamma by construction) and (p*, d*).
std::vector<AgreementPoint> AgreementPoints() {
  std::vector<AgreementPoint> points = {
      {"acceptance", 3.0, 2.0, NAN, 0},
      {"paper mean", 5.4, 3.6, NAN, 0},
      {"interior", 10.0, 5.0, NAN, 0},
      {"interior low", 1.5, 1.0, NAN, 0},
      {"unstable p<a", 0.5, 1.0, NAN, 0},
      {"unstable high p", 20.0, 1.0, NAN, 0},
      {"unstable high d", 2.0, 12.0, NAN, 0},
      {"negative gains", -1.0, -0.5, NAN, 0},
  };
  // Static boundary p = a: D(0) = p - a = 0 exactly in floating point.
  for (double d : {0.5, 2.0, 4.0})
    points.push_back({"boundary p=a", kTestPlant.a, d, 0.0, 1e-12});
  // Hopf boundary, eq. below (6): p(w) = (w^2 + a) cos(w tau),
  // d(w) = (w^2 + a) sin(w tau) / w. Rounding p, d moves the simple root
  // i w by ~1e-15.
  for (double w : {1.0, 3.0, 5.0}) {
    const double k = w * w + kTestPlant.a;
    points.push_back({"boundary hopf", k * std::cos(w * kTestPlant.tau),
                      k * std::sin(w * kTestPlant.tau) / w, 0.0, 1e-12});
  }
  const FastestDecayPoint star = ComputeFastestDecayPoint(kTestPlant);
  for (double f : {0.05, 0.3, 0.6, 0.9}) {
    for (SeparationBranch b :
         {SeparationBranch::kLower, SeparationBranch::kUpper}) {
      const SeparationLinePoint q = SeparationPointAt(kTestPlant, b, f * star.gamma);
      // Double root on kLower: rounding p, d (relative 1e-16) splits it by
      // sqrt(2 dD / D'') ~ 5e-8 / tau; simple roots on kUpper.
      points.push_back({b == SeparationBranch::kLower ? "lower" : "upper",
                        q.p, q.d, q.gamma,
                        b == SeparationBranch::kLower ? 1e-6 : 1e-11});
    }
  }
  // Triple root: cube root of the rounding, see fastest_decay_test.
  points.push_back({"fastest", star.p, star.d, star.gamma, 1e-4});
  return points;
}

TEST(ComputeRightmostRoots, AgreesWithArgumentPrincipleReference) {
  const std::vector<AgreementPoint> points = AgreementPoints();
  ASSERT_GE(points.size(), 20u);
  for (const AgreementPoint& pt : points) {
    const RightmostRoots r = ComputeRightmostRoots(kTestPlant, pt.p, pt.d);
    EXPECT_TRUE(r.certified) << pt.label;
    const testing::ReferenceGamma ref = testing::ReferenceRightmostRealPart(
        kTestPlant, pt.p, pt.d, -20.0, 1e-12);
    ASSERT_TRUE(std::isfinite(ref.Mid())) << pt.label;
    // The reference bracket holds gamma_1 exactly (up to the count); the
    // acceptance tolerance is 1e-9 on top of the bracket width.
    EXPECT_LE(r.gamma1, ref.high + 1e-9) << pt.label;
    EXPECT_GE(r.gamma1, ref.low - 1e-9) << pt.label;
    EXPECT_LT(ref.Width(), 1e-9) << pt.label;
    if (std::isfinite(pt.expected_gamma)) {
      EXPECT_NEAR(r.gamma1, pt.expected_gamma, pt.analytic_tolerance)
          << pt.label;
    }
  }
}

TEST(IsStable, ClassifiesAgainstTheDShapedRegion) {
  EXPECT_TRUE(IsStable(kTestPlant, 3.0, 2.0));
  EXPECT_TRUE(IsStable(kTestPlant, 5.4, 3.6));
  EXPECT_FALSE(IsStable(kTestPlant, 0.5, 1.0));   // p < a: real root > 0
  EXPECT_FALSE(IsStable(kTestPlant, 20.0, 1.0));  // beyond the Hopf curve
}

TEST(ComputeRightmostRoots, RejectsBadInput) {
  EXPECT_THROW(ComputeRightmostRoots({0.7, 0.0}, 3, 2), InvalidInput);
  EXPECT_THROW(ComputeRightmostRoots({0.7, -1.0}, 3, 2), InvalidInput);
  EXPECT_THROW(ComputeRightmostRoots({NAN, 0.2}, 3, 2), InvalidInput);
  EXPECT_THROW(ComputeRightmostRoots({0.7, INFINITY}, 3, 2), InvalidInput);
  EXPECT_THROW(ComputeRightmostRoots(kTestPlant, NAN, 2), InvalidInput);
  EXPECT_THROW(ComputeRightmostRoots(kTestPlant, 3, INFINITY), InvalidInput);
  RootOptions options;
  options.num_roots = 0;
  EXPECT_THROW(ComputeRightmostRoots(kTestPlant, 3, 2, options), InvalidInput);
  options = RootOptions{};
  options.collocation_intervals = 1000;
  EXPECT_THROW(ComputeRightmostRoots(kTestPlant, 3, 2, options), InvalidInput);
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("collocation_intervals"), std::string::npos);
}

}  // namespace
}  // namespace balance::delay

namespace balance::delay {
namespace {

// Randomized sweep (fixed seed) over plants and gains far beyond the chart,
// including negative and large gains: every answer is certified and a
// sample agrees with the counting reference to 1e-9. (A 20000-point version
// of this sweep, run while developing, had no failure.)
TEST(ComputeRightmostRoots, RandomSweepIsCertifiedAndAgreesWithReference) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> a_dist(0.1, 5.0), tau_dist(0.05, 0.5),
      p_dist(-1e3, 1e4), d_dist(-1e2, 1e3), unit(0.0, 1.0);
  for (int i = 0; i < 400; ++i) {
    const double a = a_dist(rng);
    const double tau = tau_dist(rng);
    double p = p_dist(rng), d = d_dist(rng);
    if (i % 2 == 0) {  // near the D-shaped region
      p = a * (1.0 + 3.0 * unit(rng));
      d = (0.2 + 2.0 * unit(rng)) / tau;
    }
    const DelayedPdPlant plant{a, tau};
    const RightmostRoots r = ComputeRightmostRoots(plant, p, d);
    EXPECT_TRUE(r.certified) << a << " " << tau << " " << p << " " << d;
    if (i % 40 == 0) {
      const testing::ReferenceGamma ref = testing::ReferenceRightmostRealPart(
          plant, p, d, r.gamma1 - 5.0 / tau, 1e-11);
      EXPECT_LE(r.gamma1, ref.high + 1e-9);
      EXPECT_GE(r.gamma1, ref.low - 1e-9);
    }
  }
}

}  // namespace
}  // namespace balance::delay
