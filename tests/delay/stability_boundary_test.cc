#include "core/delay/stability_boundary.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/delay/rightmost_roots.h"
#include "tests/delay/test_plant.h"

namespace balance::delay {
namespace {


TEST(ComputeStabilityBoundary, VerticesAreOnTheImaginaryAxisCrossing) {
  const StabilityBoundary b = ComputeStabilityBoundary(kTestPlant, 40);
  ASSERT_EQ(b.hopf_curve.size(), 40u);
  const double w = b.omega_crossing;
  // omega_c closes the D: p(omega_c) = a (Methods, transition curves).
  EXPECT_NEAR((w * w + kTestPlant.a) * std::cos(w * kTestPlant.tau), kTestPlant.a, 1e-12);
  EXPECT_NEAR(b.hopf_curve.front().p, kTestPlant.a, 1e-12);
  EXPECT_NEAR(b.hopf_curve.front().d, kTestPlant.a * kTestPlant.tau, 1e-12);
  EXPECT_EQ(b.static_segment.size(), 2u);
  EXPECT_DOUBLE_EQ(b.static_segment.back().d, b.hopf_curve.back().d);
  // Independent check: the root finder puts gamma_1 = 0 on the curve (the
  // crossing pair is rightmost there); skip the two corners (double roles).
  for (size_t i = 1; i + 1 < b.hopf_curve.size(); i += 3) {
    const RightmostRoots r =
        ComputeRightmostRoots(kTestPlant, b.hopf_curve[i].p, b.hopf_curve[i].d);
    EXPECT_NEAR(r.gamma1, 0.0, 1e-11) << i;
    EXPECT_GT(r.omega1, 0.0);
  }
}

// Just inside the D every root decays; just outside one does not.
TEST(ComputeStabilityBoundary, SeparatesStableFromUnstable) {
  const StabilityBoundary b = ComputeStabilityBoundary(kTestPlant, 60);
  for (size_t i = 5; i + 5 < b.hopf_curve.size(); i += 10) {
    const ChartPoint q = b.hopf_curve[i];
    // Inward normal direction: towards the segment's midpoint.
    const double pm = kTestPlant.a, dm = 0.5 * (b.static_segment[0].d + b.static_segment[1].d);
    const double dp = pm - q.p, dd = dm - q.d, n = std::hypot(dp, dd);
    EXPECT_TRUE(IsStable(kTestPlant, q.p + 1e-3 * dp / n, q.d + 1e-3 * dd / n));
    EXPECT_FALSE(IsStable(kTestPlant, q.p - 1e-3 * dp / n, q.d - 1e-3 * dd / n));
  }
  EXPECT_FALSE(IsStable(kTestPlant, kTestPlant.a - 1e-3, 2.0));
  EXPECT_TRUE(IsStable(kTestPlant, kTestPlant.a + 1e-3, 2.0));
}

TEST(ComputeStabilityBoundary, RejectsBadInput) {
  EXPECT_THROW(ComputeStabilityBoundary(kTestPlant, 1), InvalidInput);
  EXPECT_THROW(ComputeStabilityBoundary({60.0, 0.2}, 10), InvalidInput);
  EXPECT_THROW(ComputeStabilityBoundary({0.7, -0.2}, 10), InvalidInput);
}

}  // namespace
}  // namespace balance::delay
