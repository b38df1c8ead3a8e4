// Every instruction-set clone of the lag-product kernel that this CPU can
// run, against the literal triple loop LagProductSumsNaive.
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/identification/lag_products.h"

namespace balance::identification {
namespace {

Eigen::MatrixXd RandomTrial(int rows, int cols, double offset,
                            std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd z(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int t = 0; t < rows; ++t) z(t, j) = offset * (j + 1) + normal(rng);
  return z;
}

// Both results are dot products of the same n = N - k pairs summed in
// different orders (the naive one left to right, a clone in W lanes with
// fused multiply-adds and a final lane sum). Each is within
// gamma_n |x|^T |y| of the exact value, gamma_n = n u / (1 - n u) with
// u = eps / 2 (Higham, Accuracy and Stability of Numerical Algorithms,
// eq. 3.5), so they differ by at most 2 gamma_n |x|^T |y| ~= n eps |x|^T|y|;
// the factor 1.01 absorbs the 1 / (1 - n u) for n << 1 / u. |x|^T |y| per
// lag and channel pair is the naive sum of |z|, exact enough for a bound.
void ExpectWithinRoundingOfNaive(const Eigen::MatrixXd& z, int max_lag,
                                 SimdIsa isa) {
  const Eigen::MatrixXd fast = LagProductSums(z, max_lag, isa);
  const Eigen::MatrixXd naive = LagProductSumsNaive(z, max_lag);
  const Eigen::MatrixXd magnitude =
      LagProductSumsNaive(z.cwiseAbs(), max_lag);
  const Eigen::Index n = z.cols();
  ASSERT_EQ(fast.rows(), n);
  ASSERT_EQ(fast.cols(), n * (max_lag + 1));
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  for (int k = 0; k <= max_lag; ++k) {
    const double terms = static_cast<double>(z.rows() - k);
    for (Eigen::Index a = 0; a < n; ++a) {
      for (Eigen::Index b = 0; b < n; ++b) {
        const Eigen::Index col = k * n + b;
        const double bound = 1.01 * terms * kEps * magnitude(a, col);
        ASSERT_LE(std::abs(fast(a, col) - naive(a, col)), bound)
            << SimdIsaName(isa) << " lag " << k << " (" << a << ", "
            << b << ") N=" << z.rows() << " channels=" << n;
      }
    }
  }
}

TEST(SimdIsa, EverySupportedCloneMatchesNaiveSums) {
  // Channel counts 1..9 cover every channel-tile remainder (tiles of 4),
  // max_lag 0..13 every lag-tile remainder (tiles of 2, 3, 6), and the row
  // counts N shorter than one AVX-512 vector and not a multiple of any
  // vector width.
  for (SimdIsa isa : SupportedSimdIsas()) {
    for (int channels = 1; channels <= 9; ++channels) {
      for (int max_lag : {0, 1, 2, 3, 5, 6, 7, 11, 13}) {
        for (int rows : {max_lag + 1, max_lag + 6, 37, 1001, 4099}) {
          ExpectWithinRoundingOfNaive(
              RandomTrial(rows, channels, 0.3, 97 * rows + channels), max_lag,
              isa);
        }
      }
    }
  }
}

TEST(SimdIsa, SumsCarryAcrossCacheBlocks) {
  // The kernel walks the samples in blocks of 256 kB (32768 samples of one
  // channel); these trials span two to four blocks, the last one partial.
  for (SimdIsa isa : SupportedSimdIsas()) {
    for (int channels : {1, 2, 5}) {
      ExpectWithinRoundingOfNaive(RandomTrial(70001, channels, 0.3, channels),
                                  4, isa);
    }
  }
}

TEST(SimdIsa, CloneStaysWithinBoundOnOffsetData) {
  // Uncentred data with a large mean: the sums are dominated by the mean
  // and the bound scales with them; the DIP setting's size (N = 9000, four
  // channels, m + 1 = 11 lags).
  for (SimdIsa isa : SupportedSimdIsas()) {
    ExpectWithinRoundingOfNaive(RandomTrial(9000, 4, 1e3, 5), 11, isa);
  }
}

TEST(SimdIsa, BoundDetectsAMissingProduct) {
  // The tolerance must be far below one product, or a kernel that drops the
  // first or last sample of a lag would pass: with N = 9000 standard normal
  // samples the bound is ~ 9000^2 eps ~ 2e-8 of |x|^T|y| ~ 9000 * 0.8.
  const Eigen::MatrixXd z = RandomTrial(9000, 2, 0.0, 11);
  const Eigen::MatrixXd magnitude = LagProductSumsNaive(z.cwiseAbs(), 3);
  const double bound = 1.01 * 9000 *
                       std::numeric_limits<double>::epsilon() *
                       magnitude.maxCoeff();
  EXPECT_LT(bound, 1e-3 * std::abs(z(0, 0) * z(0, 1)));
}

TEST(SimdIsa, DefaultEntryRunsTheActiveClone) {
  const SimdIsa active = ActiveSimdIsa();
  bool listed = false;
  for (SimdIsa isa : SupportedSimdIsas()) listed |= isa == active;
  EXPECT_TRUE(listed) << SimdIsaName(active);
  // Same clone, same summation order: bitwise identical.
  const Eigen::MatrixXd z = RandomTrial(777, 5, 0.1, 3);
  EXPECT_TRUE((LagProductSums(z, 7).array() ==
               LagProductSums(z, 7, active).array()).all());
}

TEST(SimdIsa, BaselineIsAlwaysSupportedAndNamed) {
  const auto isas = SupportedSimdIsas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), SimdIsa::kBaseline);
  EXPECT_EQ(std::string(SimdIsaName(SimdIsa::kBaseline)), "sse2");
  EXPECT_EQ(std::string(SimdIsaName(SimdIsa::kAvx2)), "avx2");
  EXPECT_EQ(std::string(SimdIsaName(SimdIsa::kAvx512)), "avx512");
}

TEST(SimdIsa, RejectsBadArguments) {
  const Eigen::MatrixXd z = RandomTrial(5, 2, 0.0, 1);
  try {
    LagProductSums(z, 5, SimdIsa::kBaseline);
    FAIL() << "N = 5 samples cannot give lag 5";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.argument(), "trial");
  }
  try {
    LagProductSums(z, -1, SimdIsa::kBaseline);
    FAIL() << "negative lag";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.argument(), "max_lag");
  }
}

}  // namespace
}  // namespace balance::identification
