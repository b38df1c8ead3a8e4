#include "core/imu/accelerometer_tilt.h"

#include <cmath>
#include <numbers>

namespace balance::imu {
namespace {

// out_k = atan(-y_k / x_k) for x_k > 0, branch-free so that the loop vectorises
// (this file is built with -fno-trapping-math, which lets GCC if-convert
// the selects). Cephes' atan (Moshier 1989) on a = |y| / x: reduced to
// |t| <= 0.66 by atan(a) = pi/4 + atan((a - 1)/(a + 1)) above 0.66 and
// pi/2 + atan(-1/a) above tan(3 pi / 8); on the reduced range
// atan(t) = t + t z P(z)/Q(z), z = t^2, with Moshier's degree-4/5 rational
// approximation (Cephes documents a peak relative error of 1.8e-16 on
// [-10, 10]; tests/imu/accelerometer_tilt_test.cc: within 2 ulp of glibc's
// atan2). t is formed from
// |y| and x directly ((|y| - x)/(|y| + x), -x/|y|), which saves the
// division y / x and its rounding. Cloned for AVX-512 and AVX2 (the
// division-bound loop runs ~4x faster in 8-wide vectors than in SSE2's 2);
// the file is built with -ffp-contract=off, so every clone rounds each
// operation as the baseline does and all return the same bits.
// Returns how many k need std::atan2 instead (x_k <= 0, NaN, a result
// that is not finite), counted in the same vectorised pass.
__attribute__((target_clones("avx512f", "avx2", "default"))) Eigen::Index AtanOfMinusRatio(
    const double* __restrict y, const double* __restrict x, double* __restrict out, Eigen::Index n) {
  constexpr double P0 = -8.750608600031904122785e-1, P1 = -1.615753718733365076637e1,
                   P2 = -7.500855792314704667340e1, P3 = -1.228866684490136173410e2,
                   P4 = -6.485021904942025371773e1;
  constexpr double Q0 = 2.485846490142306297962e1, Q1 = 1.650270098316988542046e2,
                   Q2 = 4.328810604912902668951e2, Q3 = 4.853903996359136964868e2,
                   Q4 = 1.945506571482613964425e2;
  constexpr double kTan3PiOver8 = 2.41421356237309504880;
  // pi/4 rounded to double is short by 3.06e-17: added to the small
  // part first, where it is not rounded away (as Cephes does).
  constexpr double kQuarterPi = std::numbers::pi / 4;
  constexpr double kQuarterPiLow = 3.061616997868382943065e-17;
  double unusable = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = std::fabs(y[i]);
    const double mid = a > 0.66 * x[i] ? 1.0 : 0.0;
    const double big = a > kTan3PiOver8 * x[i] ? 1.0 : 0.0;
    const double num = big > 0.0 ? -x[i] : a - mid * x[i];   // |y|, |y| - x or -x
    const double den = big > 0.0 ? a : x[i] + mid * a;       // x, |y| + x or |y|
    const double t = num / den;
    const double z = t * t;
    const double p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4;
    const double q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4;
    const double quarters = mid + big;  // 0, 1 or 2 quarter turns
    const double v = quarters * kQuarterPi + ((t * z * p / q + t) + quarters * kQuarterPiLow);
    out[i] = y[i] < 0.0 ? v : -v;
    // v - v is 0 only for finite v; NaN compares false both ways.
    unusable += (x[i] > 0.0 && v - v == 0.0) ? 0.0 : 1.0;
  }
  return static_cast<Eigen::Index>(unusable);
}

}  // namespace

Eigen::MatrixXd AccelerometerTilt(const Eigen::Ref<const Eigen::MatrixXd>& specific_force) {
  const Eigen::Index n = specific_force.rows();
  Eigen::MatrixXd tilt(n, 2);
  // Ref<const MatrixXd> has contiguous columns: the kernel reads them in place.
  const double* vertical = specific_force.col(2).data();
  for (int plane = 0; plane < 2; ++plane) {
    const double* horizontal = specific_force.col(plane).data();
    if (AtanOfMinusRatio(horizontal, vertical, tilt.col(plane).data(), n) == 0) continue;
    // The kernel holds for f_z > 0 and finite results: every upright
    // sample. The rest (a segment lying down, Inf/Inf) get the library's.
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!(vertical[k] > 0.0) || !std::isfinite(tilt(k, plane))) {
        tilt(k, plane) = std::atan2(-horizontal[k], vertical[k]);
      }
    }
  }
  return tilt;
}

}  // namespace balance::imu
