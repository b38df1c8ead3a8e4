#include "core/delay/decay_rate_grid.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/delay/rightmost_roots.h"
#include "core/delay/stability_boundary.h"
#include "tests/delay/test_plant.h"

namespace balance::delay {
namespace {


// Warm-started grid values equal independent cold solves at every point
// (the chart crosses the separation line, the boundary and the unstable
// region, where warm starts from the neighbour fail and must be caught).
TEST(ComputeDecayRateGrid, EqualsPointwiseColdSolves) {
  const Eigen::VectorXd p = Eigen::VectorXd::LinSpaced(17, 0.0, 14.0);
  const Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(13, 0.0, 8.0);
  const DecayRateGrid grid = ComputeDecayRateGrid(kTestPlant, p, d);
  EXPECT_EQ(grid.uncertified, 0);
  EXPECT_LT(grid.cold_starts, 17 * 13);
  for (int i = 0; i < d.size(); ++i)
    for (int j = 0; j < p.size(); ++j) {
      const RightmostRoots r = ComputeRightmostRoots(kTestPlant, p(j), d(i));
      // Same roots polished the same way; 1e-9 allows a different member of
      // a (rounding-split) cluster to be reached.
      EXPECT_NEAR(grid.gamma1(i, j), r.gamma1, 1e-9) << p(j) << "," << d(i);
    }
  DecayRateGridOptions two;
  two.threads = 2;
  const DecayRateGrid parallel = ComputeDecayRateGrid(kTestPlant, p, d, two);
  EXPECT_LT((parallel.gamma1 - grid.gamma1).cwiseAbs().maxCoeff(), 1e-9);
}

// should_stop is polled before each row: stopping after k polls leaves
// rows k.. unsolved (NaN) and the rows before equal to the full grid; never
// stopping changes nothing. Two workers stop too.
TEST(ComputeDecayRateGrid, StopsBetweenRowsWhenAsked) {
  const Eigen::VectorXd p = Eigen::VectorXd::LinSpaced(9, 0.0, 14.0);
  const Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(7, 0.0, 8.0);
  const DecayRateGrid full = ComputeDecayRateGrid(kTestPlant, p, d);
  EXPECT_FALSE(full.stopped);
  DecayRateGridOptions options;
  int polls = 0;
  options.should_stop = [&polls] { return ++polls > 3; };
  const DecayRateGrid part = ComputeDecayRateGrid(kTestPlant, p, d, options);
  EXPECT_TRUE(part.stopped);
  EXPECT_EQ(polls, 4);
  EXPECT_EQ(part.gamma1.topRows(3), full.gamma1.topRows(3));
  EXPECT_TRUE(part.gamma1.bottomRows(4).array().isNaN().all());
  options.should_stop = [] { return false; };
  const DecayRateGrid unstopped = ComputeDecayRateGrid(kTestPlant, p, d, options);
  EXPECT_FALSE(unstopped.stopped);
  EXPECT_EQ(unstopped.gamma1, full.gamma1);
  options.threads = 2;
  options.should_stop = [] { return true; };
  const DecayRateGrid none = ComputeDecayRateGrid(kTestPlant, p, d, options);
  EXPECT_TRUE(none.stopped);
  EXPECT_TRUE(none.gamma1.array().isNaN().all());
}

// Marching squares on a field with known level sets: a circle.
TEST(ExtractContourLines, TracesACircle) {
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(81, -2.0, 2.0);
  Eigen::MatrixXd v(81, 81);
  for (int i = 0; i < 81; ++i)
    for (int j = 0; j < 81; ++j) v(i, j) = x(j) * x(j) + x(i) * x(i);
  const std::vector<Polyline> lines = ExtractContourLines(x, x, v, 1.0);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_GT(lines[0].size(), 100u);
  for (const ChartPoint& q : lines[0])
    // Linear interpolation of r^2 across a cell of h = 0.05: |r - 1| <= h^2.
    EXPECT_NEAR(std::hypot(q.p, q.d), 1.0, 2.5e-3);
  EXPECT_NEAR(lines[0].front().p, lines[0].back().p, 1e-12);  // closed
}

// The gamma_1 = 0 contour of the chart follows the D-subdivision boundary.
TEST(ExtractContourLines, ZeroLevelFollowsStabilityBoundary) {
  const Eigen::VectorXd p = Eigen::VectorXd::LinSpaced(41, 0.2, 14.0);
  const Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(31, 0.05, 8.5);
  const DecayRateGrid grid = ComputeDecayRateGrid(kTestPlant, p, d);
  const std::vector<Polyline> lines =
      ExtractContourLines(p, d, grid.gamma1, 0.0);
  const StabilityBoundary b = ComputeStabilityBoundary(kTestPlant, 4000);
  ASSERT_FALSE(lines.empty());
  for (const Polyline& line : lines)
    for (const ChartPoint& q : line) {
      double best = std::fabs(q.p - kTestPlant.a);  // distance to p = a
      if (q.d < b.static_segment[0].d || q.d > b.static_segment[1].d)
        best = 1e9;
      for (const ChartPoint& c : b.hopf_curve)
        best = std::min(best, std::hypot(q.p - c.p, q.d - c.d));
      // Grid spacing ~0.3: interpolation of a smooth field is within a
      // fraction of a cell (corners of the D are excluded by the bound).
      EXPECT_LT(best, 0.3) << q.p << "," << q.d;
    }
}

// Fig. 3 contours gamma_1 = gamma*/3 and 2 gamma*/3: re-solving gamma_1 at
// every contour vertex returns the level up to the linear-interpolation
// error of the grid (spacing ~0.1 in p and d; gamma_1 has a kink on the
// separation line, so the bound is loose: 8 % of |gamma*|).
TEST(ExtractContourLines, Figure3ContoursHoldTheirLevel) {
  const double gamma_star = (-2.0 + std::sqrt(2.0 + kTestPlant.a * kTestPlant.tau * kTestPlant.tau)) / kTestPlant.tau;
  const Eigen::VectorXd p = Eigen::VectorXd::LinSpaced(81, 0.5, 9.0);
  const Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(61, 0.5, 6.5);
  const DecayRateGrid grid = ComputeDecayRateGrid(kTestPlant, p, d);
  for (double f : {1.0 / 3.0, 2.0 / 3.0}) {
    const std::vector<Polyline> lines =
        ExtractContourLines(p, d, grid.gamma1, f * gamma_star);
    ASSERT_FALSE(lines.empty());
    size_t vertices = 0;
    for (const Polyline& line : lines)
      for (size_t k = 0; k < line.size(); k += 7, ++vertices)
        EXPECT_NEAR(ComputeRightmostRoots(kTestPlant, line[k].p, line[k].d).gamma1,
                    f * gamma_star, 0.08 * std::fabs(gamma_star));
    EXPECT_GT(vertices, 10u);
  }
}

TEST(ComputeDecayRateGrid, RejectsBadInput) {
  Eigen::VectorXd ok = Eigen::VectorXd::LinSpaced(3, 1.0, 2.0);
  Eigen::VectorXd one(1);
  one << 1.0;
  Eigen::VectorXd bad = ok;
  bad(1) = NAN;
  Eigen::VectorXd decreasing = -ok;
  EXPECT_THROW(ComputeDecayRateGrid(kTestPlant, one, ok), InvalidInput);
  EXPECT_THROW(ComputeDecayRateGrid(kTestPlant, ok, bad), InvalidInput);
  EXPECT_THROW(ComputeDecayRateGrid(kTestPlant, decreasing, ok), InvalidInput);
  EXPECT_THROW(ComputeDecayRateGrid(kTestPlant, Eigen::VectorXd::LinSpaced(5000, 0, 1), ok),
               InvalidInput);
  DecayRateGridOptions o;
  o.threads = 0;
  EXPECT_THROW(ComputeDecayRateGrid(kTestPlant, ok, ok, o), InvalidInput);
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_THROW(ExtractContourLines(ok, ok, v, 0.0), InvalidInput);
}

}  // namespace
}  // namespace balance::delay
