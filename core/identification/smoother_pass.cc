#include "core/identification/smoother_pass.h"

#include <cstring>

#include "core/common/check.h"

namespace balance::identification {
namespace {

// Four doubles; GCC lowers each operation to two SSE2 instructions in the
// baseline clone and to one in the AVX clones. Lane-wise IEEE arithmetic
// only, so the clones agree bit for bit (this file is built with
// -ffp-contract=off: no FMA).
typedef double V4 __attribute__((vector_size(32)));

struct Columns {
  V4 c[4];
};

inline __attribute__((always_inline)) V4 Load(const double* p) {
  V4 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

inline __attribute__((always_inline)) void Store(double* p, V4 v) {
  std::memcpy(p, &v, sizeof(v));
}

inline __attribute__((always_inline)) V4 Splat(V4 v, int lane) {
  const double s = v[lane];
  return V4{s, s, s, s};
}

Columns ColumnsOf(const Eigen::Matrix4d& m) {
  Columns out;
  for (int j = 0; j < 4; ++j) out.c[j] = Load(m.data() + 4 * j);
  return out;
}

// M v, summed as a balanced tree: the forward and backward chains carry one
// product each, and the tree halves their latency against a left-to-right sum.
inline __attribute__((always_inline)) V4 Times(const Columns& m, V4 v) {
  return (m.c[0] * Splat(v, 0) + m.c[1] * Splat(v, 1)) +
         (m.c[2] * Splat(v, 2) + m.c[3] * Splat(v, 3));
}

// acc_j += u v_j: the four columns of acc += u v^T.
inline __attribute__((always_inline)) void AddOuter(Columns& acc, V4 u, V4 v) {
  for (int j = 0; j < 4; ++j) acc.c[j] += u * Splat(v, j);
}

// Writes the columns into a column-major 4 x 4 matrix.
inline __attribute__((always_inline)) void StoreColumns(double* m, const Columns& c) {
  for (int j = 0; j < 4; ++j) Store(m + 4 * j, c.c[j]);
}

inline __attribute__((always_inline)) void Pass(const Columns& phi,
                                                const Columns& a_gain,
                                                const Columns& gain,
                                                const Columns& jgain,
                                                const Columns& smooth,
                                                const double* z, long len,
                                                double* filtered,
                                                SmootherPassSums4& out) {
  V4 predicted{};
  Columns innovations{};
  for (long t = 0; t < len; ++t) {
    const V4 zt = Load(z + 4 * t);
    const V4 e = zt - predicted;
    AddOuter(innovations, e, e);
    Store(filtered + 4 * t, predicted + Times(gain, e));
    predicted = Times(a_gain, zt) + Times(phi, predicted);
  }
  V4 next = Load(filtered + 4 * (len - 1));  // x_{N-1|N} = x_{N-1|N-1}
  V4 d = Load(z + 4 * (len - 1)) - next;
  V4 residual = d * d;
  Columns s00{}, s10{};
  Store(out.last.data(), next);
  for (long t = len - 2; t >= 0; --t) {
    const V4 xs = Times(smooth, Load(filtered + 4 * t)) + Times(jgain, next);
    AddOuter(s00, xs, xs);
    AddOuter(s10, next, xs);
    d = Load(z + 4 * t) - xs;
    residual += d * d;
    next = xs;
  }
  Store(out.first.data(), next);
  StoreColumns(out.s00.data(), s00);
  StoreColumns(out.s10.data(), s10);
  StoreColumns(out.innovations.data(), innovations);
  Store(out.residual.data(), residual);
}

// One function per instruction set; flatten compiles the inlined pass for
// the function's target.
#define BID_SMOOTHER_PASS_CLONE(name, attributes)                        \
  attributes void name(const Columns* m, const double* z, long len,      \
                       double* filtered, SmootherPassSums4& out) {       \
    Pass(m[0], m[1], m[2], m[3], m[4], z, len, filtered, out);           \
  }
BID_SMOOTHER_PASS_CLONE(PassBaseline, __attribute__((flatten)))
BID_SMOOTHER_PASS_CLONE(PassAvx2, __attribute__((target("avx2"), flatten)))
BID_SMOOTHER_PASS_CLONE(PassAvx512,
                        __attribute__((target("avx512f"), flatten)))
#undef BID_SMOOTHER_PASS_CLONE

}  // namespace

SmootherPassSums4 SmootherPass4(const SmootherGains4& gains,
                                const Eigen::MatrixXd& z,
                                Eigen::MatrixXd& filtered, SimdIsa isa) {
  constexpr const char* kFunction = "SmootherPass4";
  Require(z.rows() == 4 && z.cols() >= 1, kFunction, Argument("z"),
          "must be 4 x N with N >= 1, got ", z.rows(), " x ", z.cols());
  Require(SimdIsaSupported(isa), kFunction, Argument("isa"),
          "is not supported by this CPU");
  if (filtered.rows() != 4 || filtered.cols() < z.cols()) {
    filtered.resize(4, z.cols());
  }
  const Columns m[5] = {ColumnsOf(gains.phi), ColumnsOf(gains.a_gain),
                        ColumnsOf(gains.gain), ColumnsOf(gains.jgain),
                        ColumnsOf(gains.smooth)};
  SmootherPassSums4 sums;
  const long len = static_cast<long>(z.cols());
  switch (isa) {
    case SimdIsa::kBaseline:
      PassBaseline(m, z.data(), len, filtered.data(), sums);
      break;
    case SimdIsa::kAvx2:
      PassAvx2(m, z.data(), len, filtered.data(), sums);
      break;
    case SimdIsa::kAvx512:
      PassAvx512(m, z.data(), len, filtered.data(), sums);
      break;
  }
  return sums;
}

}  // namespace balance::identification
