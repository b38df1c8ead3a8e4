#include "core/identification/lag_products.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include "core/common/check.h"
#include "core/common/simd_isa.h"

namespace balance::identification {
namespace {

// Register-blocked kernel, one source for every x86-64 instruction set.
//
// A tile accumulates S(k)(a, b) for kA channels a, kK lags k and one channel
// b: per step of W samples it loads kA "current" vectors z_a[t..t+W) and kK
// "lagged" vectors z_b[t-k..t-k+W) and does kA * kK multiply-adds. The tile
// must keep its kA * kK accumulators, the kK lagged vectors and the current
// vector (plus, without FMA, one product temporary) in vector registers, so
// its shape depends on the register file of each instruction set:
//
//   clone     W  registers  tile   live vectors
//   baseline  2  16 xmm     4 x 2  8 + 2 + 1 + 1 (mul, add: no FMA) = 12
//   avx2      4  16 ymm     4 x 3  12 + 3 + 1 = 16
//   avx512    8  32 zmm     4 x 6  24 + 6 + 1 = 31
//
// A tile shaped for 32 registers in a 16-register clone spills accumulators
// to the stack every step and runs at load/store speed (measured: slower
// than one GEMM per lag). In the generated code the AVX2 and AVX-512 inner
// loops touch no stack (objdump -d of lag_products.cc.o); the SSE2 one,
// with two-operand mulpd, keeps every accumulator in registers but
// round-trips one operand copy through the stack (GCC 12).

template <int W>
struct Simd {
  typedef double Vector __attribute__((vector_size(W * sizeof(double))));
};

template <int W>
inline typename Simd<W>::Vector Load(const double* p) {
  typename Simd<W>::Vector v;
  std::memcpy(&v, p, sizeof(v));  // unaligned: shifted views of a column
  return v;
}

template <int W>
inline double Sum(const typename Simd<W>::Vector& v) {
  double s = 0.0;
  for (int j = 0; j < W; ++j) s += v[j];
  return s;
}

// Column-major N x n input and the n x n(max_lag+1) output [S(0) ... S(L)].
struct Problem {
  const double* z;
  Eigen::Index n_samples;
  Eigen::Index n_channels;
  double* out;

  const double* Column(Eigen::Index c) const { return z + c * n_samples; }
  double& Out(int lag, Eigen::Index a, Eigen::Index b) const {
    return out[(static_cast<Eigen::Index>(lag) * n_channels + b) * n_channels +
               a];
  }
};

// The lagged vector of lag k0 + j (0 <= j < W) at step t is
// z_b[t-k0-j .. t-k0-j+W): the last j elements of `previous` (the block of
// W before z_b[t-k0]) followed by the first W-j of `next` (z_b[t-k0 ..]).
template <int W, int j>
inline typename Simd<W>::Vector Shifted(const typename Simd<W>::Vector& previous,
                                        const typename Simd<W>::Vector& next) {
  if constexpr (j == 0) {
    return next;
  } else {
    return [&]<int... i>(std::integer_sequence<int, i...>) {
      return __builtin_shufflevector(previous, next, (W - j + i)...);
    }(std::make_integer_sequence<int, W>{});
  }
}

// Adds sum_{u in [begin, end)} z_a[u] z_b[u - k] to S(k)(a, b) for the tile's
// channels a0..a0+kA-1 and lags k0..k0+kK-1. Requires begin >= k0 + kK - 1 so
// that every lagged index is >= 0.
//
// kShift: the kK lagged vectors of a step come from one load of z_b and the
// previous step's, shifted in registers (kK <= W), instead of kK unaligned
// loads. That trades loads (two ports, and a load crossing a cache line
// costs two) for shuffles on a port the 256-bit FMAs do not use; in the AVX2
// 4 x 3 tile it takes the loads per step from 10 to 5 (GCC re-loads one
// lagged vector per FMA as a memory operand otherwise). With AVX-512 on
// Intel the shuffle port also runs 512-bit FMAs, so that clone loads.
template <int W, int kA, int kK, bool kShift>
inline void Tile(const Problem& p, int a0, int b, int k0, Eigen::Index begin,
                 Eigen::Index end) {
  using Vector = typename Simd<W>::Vector;
  static_assert(!kShift || kK <= W, "shifted lags come from two vectors");
  const double* zb = p.Column(b);
  Vector acc[kA][kK];
  for (int a = 0; a < kA; ++a)
    for (int k = 0; k < kK; ++k) acc[a][k] = Vector{};
  Eigen::Index t = begin;
  Vector previous{};
  if constexpr (kShift) {
    // Only its last kK - 1 elements are used; those before z_b[0] stay 0.
    for (int i = 0; i < W; ++i) {
      const Eigen::Index u = t - k0 - W + i;
      previous[i] = u >= 0 ? zb[u] : 0.0;
    }
  }
  for (; t + W <= end; t += W) {
    Vector lagged[kK];
    if constexpr (kShift) {
      const Vector next = Load<W>(zb + t - k0);
      [&]<int... k>(std::integer_sequence<int, k...>) {
        ((lagged[k] = Shifted<W, k>(previous, next)), ...);
      }(std::make_integer_sequence<int, kK>{});
      previous = next;
    } else {
      for (int k = 0; k < kK; ++k) lagged[k] = Load<W>(zb + t - (k0 + k));
    }
    for (int a = 0; a < kA; ++a) {
      const Vector current = Load<W>(p.Column(a0 + a) + t);
      for (int k = 0; k < kK; ++k) acc[a][k] += current * lagged[k];
    }
  }
  for (int a = 0; a < kA; ++a) {
    const double* za = p.Column(a0 + a);
    for (int k = 0; k < kK; ++k) {
      const int lag = k0 + k;
      double s = Sum<W>(acc[a][k]);
      for (Eigen::Index u = t; u < end; ++u) s += za[u] * zb[u - lag];
      p.Out(lag, a0 + a, b) += s;
    }
  }
}

// Picks the tile for the remaining lags (< kK) at compile time.
template <int W, int kA, int kK, bool kShift>
inline void TileLags(const Problem& p, int a0, int b, int k0, int lags,
                     Eigen::Index begin, Eigen::Index end) {
  if constexpr (kK > 1) {
    if (lags < kK) {
      return TileLags<W, kA, kK - 1, kShift>(p, a0, b, k0, lags, begin, end);
    }
  }
  Tile<W, kA, kK, kShift>(p, a0, b, k0, begin, end);
}

template <int W, int kA, int kK, bool kShift>
inline void TileChannels(const Problem& p, int a0, int channels, int b, int k0,
                         int lags, Eigen::Index begin, Eigen::Index end) {
  if constexpr (kA > 1) {
    if (channels < kA) {
      return TileChannels<W, kA - 1, kK, kShift>(p, a0, channels, b, k0, lags,
                                                 begin, end);
    }
  }
  TileLags<W, kA, kK, kShift>(p, a0, b, k0, lags, begin, end);
}

// Samples per cache block: the block of all channels stays in the L2
// cache while every (b, lag tile, channel tile) pass reads it. Smaller,
// L1-sized blocks (16 kB) measured 5% slower: the kernel is bound by FMA
// throughput, not by L2 bandwidth, and each block adds a horizontal sum
// per accumulator.
constexpr Eigen::Index kBlockBytes = 256 * 1024;

template <int W, int kA, int kK, bool kShift>
inline void Kernel(const Problem& p, int max_lag) {
  std::fill(p.out, p.out + p.n_channels * p.n_channels * (max_lag + 1), 0.0);
  const int channels = static_cast<int>(p.n_channels);
  // The first max_lag products of each lag would need negative lagged
  // indices in a tile; they are summed here once, scalar.
  for (int k = 0; k <= max_lag; ++k)
    for (int b = 0; b < channels; ++b)
      for (int a = 0; a < channels; ++a) {
        const double* za = p.Column(a);
        const double* zb = p.Column(b);
        double s = 0.0;
        for (Eigen::Index u = k; u < max_lag; ++u) s += za[u] * zb[u - k];
        p.Out(k, a, b) = s;
      }
  const Eigen::Index block = std::max<Eigen::Index>(
      8 * W, kBlockBytes / (sizeof(double) * p.n_channels) / W * W);
  for (Eigen::Index begin = max_lag; begin < p.n_samples; begin += block) {
    const Eigen::Index end = std::min(p.n_samples, begin + block);
    for (int b = 0; b < channels; ++b) {
      for (int k0 = 0; k0 <= max_lag; k0 += kK) {
        const int lags = std::min(kK, max_lag + 1 - k0);
        for (int a0 = 0; a0 < channels; a0 += kA) {
          TileChannels<W, kA, kK, kShift>(p, a0, std::min(kA, channels - a0),
                                          b, k0, lags, begin, end);
        }
      }
    }
  }
}

#ifndef BID_SHIFT_SSE2
#define BID_SHIFT_SSE2 0
#endif
#ifndef BID_SHIFT_AVX2
#define BID_SHIFT_AVX2 1
#endif
#ifndef BID_SHIFT_AVX512
#define BID_SHIFT_AVX512 0
#endif
constexpr bool kShiftBaseline = BID_SHIFT_SSE2;
constexpr bool kShiftAvx2 = BID_SHIFT_AVX2;
constexpr bool kShiftAvx512 = BID_SHIFT_AVX512;

// One function per instruction set; flatten inlines the templates so that
// they are compiled for the function's target too.
__attribute__((flatten)) void KernelBaseline(const Problem& p, int max_lag) {
  Kernel<2, 4, 2, kShiftBaseline>(p, max_lag);
}

__attribute__((target("avx2,fma"), flatten)) void KernelAvx2(const Problem& p,
                                                             int max_lag) {
  Kernel<4, 4, 3, kShiftAvx2>(p, max_lag);
}

__attribute__((target("avx512f"), flatten)) void KernelAvx512(
    const Problem& p, int max_lag) {
  Kernel<8, 4, 6, kShiftAvx512>(p, max_lag);
}

void CheckArguments(const char* function, Eigen::Index rows, int max_lag) {
  Require(max_lag >= 0, function, Argument("max_lag"), "must be >= 0");
  Require(rows > max_lag, function, Argument("trial"), "has ", rows,
          " samples; lag ", max_lag, " needs at least ", max_lag + 1);
}

}  // namespace

Eigen::MatrixXd LagProductSums(const Eigen::Ref<const Eigen::MatrixXd>& trial,
                               int max_lag) {
  return LagProductSums(trial, max_lag, ActiveSimdIsa());
}

Eigen::MatrixXd LagProductSums(const Eigen::Ref<const Eigen::MatrixXd>& trial,
                               int max_lag, SimdIsa isa) {
  constexpr const char* kFunction = "LagProductSums";
  CheckArguments(kFunction, trial.rows(), max_lag);
  Require(SimdIsaSupported(isa), kFunction, Argument("isa"),
          "is not supported by this CPU");
  const Eigen::Index n = trial.cols();
  Eigen::MatrixXd out(n, n * (max_lag + 1));
  Eigen::MatrixXd contiguous;
  const double* z = trial.data();
  if (trial.outerStride() != trial.rows()) {
    contiguous = trial;
    z = contiguous.data();
  }
  const Problem problem{z, trial.rows(), n, out.data()};
  switch (isa) {
    case SimdIsa::kBaseline: KernelBaseline(problem, max_lag); break;
    case SimdIsa::kAvx2: KernelAvx2(problem, max_lag); break;
    case SimdIsa::kAvx512: KernelAvx512(problem, max_lag); break;
  }
  return out;
}

Eigen::MatrixXd LagProductSumsNaive(
    const Eigen::Ref<const Eigen::MatrixXd>& trial, int max_lag) {
  CheckArguments("LagProductSumsNaive", trial.rows(), max_lag);
  const Eigen::Index n = trial.cols();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, n * (max_lag + 1));
  for (int k = 0; k <= max_lag; ++k) {
    for (Eigen::Index a = 0; a < n; ++a) {
      for (Eigen::Index b = 0; b < n; ++b) {
        double s = 0.0;
        for (Eigen::Index t = k; t < trial.rows(); ++t) {
          s += trial(t, a) * trial(t - k, b);
        }
        out(a, k * n + b) = s;
      }
    }
  }
  return out;
}

}  // namespace balance::identification
