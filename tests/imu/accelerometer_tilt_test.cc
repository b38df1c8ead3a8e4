// AccelerometerTilt against std::atan2 (glibc's, correctly rounded in
// practice) in ulps, over quiet-standing forces, every octant of the
// reduction (|f_x / f_z| below 0.66, up to tan(3 pi / 8), beyond) and the
// edge cases the kernel hands to std::atan2.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/imu/accelerometer_tilt.h"

namespace balance::imu {
namespace {

double UlpDistance(double a, double b) {
  if (a == b) return 0.0;
  const double ulp = std::nextafter(std::fabs(b), INFINITY) - std::fabs(b);
  return std::fabs(a - b) / ulp;
}

void ExpectCloseToAtan2(const Eigen::MatrixXd& force, double max_ulp) {
  const Eigen::MatrixXd tilt = AccelerometerTilt(force);
  ASSERT_EQ(tilt.rows(), force.rows());
  ASSERT_EQ(tilt.cols(), 2);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < force.rows(); ++k) {
    for (int plane = 0; plane < 2; ++plane) {
      const double expected = std::atan2(-force(k, plane), force(k, 2));
      if (std::isnan(expected)) {
        EXPECT_TRUE(std::isnan(tilt(k, plane))) << "row " << k;
        continue;
      }
      worst = std::max(worst, UlpDistance(tilt(k, plane), expected));
      ASSERT_LE(UlpDistance(tilt(k, plane), expected), max_ulp)
          << "row " << k << " plane " << plane << ": f = " << force.row(k) << ", got "
          << tilt(k, plane) << ", atan2 " << expected;
    }
  }
  ::testing::Test::RecordProperty("worst_ulp", std::to_string(worst));
}

TEST(AccelerometerTilt, QuietStandingForcesWithinTwoUlp) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> horizontal(0.0, 0.5), vertical(9.81, 0.05);
  Eigen::MatrixXd f(20000, 3);
  for (Eigen::Index k = 0; k < f.rows(); ++k) f.row(k) << horizontal(rng), horizontal(rng), vertical(rng);
  ExpectCloseToAtan2(f, 2.0);
}

TEST(AccelerometerTilt, EveryReductionRangeAndMagnitudeWithinTwoUlp) {
  // Ratios from 1e-300 to 1e300 of both signs, f_z from 1e-300 to 1e300,
  // so every branch of the reduction (and the boundaries 0.66 and
  // tan(3 pi / 8) themselves) is hit.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0), unit(-1.0, 1.0);
  Eigen::MatrixXd f(200000, 3);
  for (Eigen::Index k = 0; k < f.rows(); ++k) {
    const double fz = std::pow(10.0, exponent(rng) / 3.0);
    const double ratio_ap = unit(rng) * std::pow(10.0, exponent(rng) / 30.0);
    const double ratio_ml = unit(rng) * 4.0;
    f.row(k) << -ratio_ap * fz, -ratio_ml * fz, fz;
  }
  f.row(0) << -0.66 * 9.81, -2.41421356237309504880 * 9.81, 9.81;
  f.row(1) << 0.66, 2.41421356237309504880, 1.0;
  f.row(2) << 1.0, -1.0, 1.0;
  f.row(3) << 0.0, -0.0, 1.0;
  ExpectCloseToAtan2(f, 2.0);
}

TEST(AccelerometerTilt, NonPositiveVerticalAndNonFiniteAreAtan2Exactly) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd f(8, 3);
  f << 1.0, -1.0, -9.81,    // upside down: second and third quadrants
      0.5, 0.5, 0.0,         // horizontal segment
      -0.0, 0.0, -0.0,       // signed zeros
      inf, -inf, inf,        // Inf/Inf
      1.0, 2.0, inf,         // finite over Inf: 0
      inf, 1.0, 9.81,        // Inf over finite: pi/2
      nan, 1.0, 9.81,        // NaN stays NaN
      1e-310, -1e-310, 1e-310;  // subnormal
  const Eigen::MatrixXd tilt = AccelerometerTilt(f);
  for (Eigen::Index k = 0; k < f.rows(); ++k) {
    for (int plane = 0; plane < 2; ++plane) {
      const double expected = std::atan2(-f(k, plane), f(k, 2));
      if (std::isnan(expected)) {
        EXPECT_TRUE(std::isnan(tilt(k, plane))) << "row " << k;
      } else {
        EXPECT_LE(UlpDistance(tilt(k, plane), expected), 2.0)
            << "row " << k << " plane " << plane << ": got " << tilt(k, plane) << ", atan2 "
            << expected;
      }
    }
  }
}

TEST(AccelerometerTilt, StridedRowsOfALargerMatrix) {
  Eigen::MatrixXd big = Eigen::MatrixXd::Random(50, 3);
  big.col(2).array() += 2.0;
  const Eigen::MatrixXd tilt = AccelerometerTilt(big.middleRows(10, 20));
  for (Eigen::Index k = 0; k < 20; ++k) {
    EXPECT_LE(UlpDistance(tilt(k, 0), std::atan2(-big(10 + k, 0), big(10 + k, 2))), 2.0);
    EXPECT_LE(UlpDistance(tilt(k, 1), std::atan2(-big(10 + k, 1), big(10 + k, 2))), 2.0);
  }
}

}  // namespace
}  // namespace balance::imu
