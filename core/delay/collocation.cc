#include "core/delay/collocation.h"

#include <array>
#include <cmath>
#include <memory>
#include <mutex>

#include <Eigen/Eigenvalues>

namespace balance::delay::internal {

CollocationMatrix ChebyshevDifferentiation(int intervals) {
  const int n = intervals;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 65, 1> x(n + 1);
  for (int j = 0; j <= n; ++j) x(j) = std::cos(M_PI * j / n);
  CollocationMatrix diff = CollocationMatrix::Zero(n + 1, n + 1);
  auto weight = [n](int j) {
    return ((j == 0 || j == n) ? 2.0 : 1.0) * ((j % 2 == 0) ? 1.0 : -1.0);
  };
  for (int i = 0; i <= n; ++i) {
    double row_sum = 0.0;
    for (int j = 0; j <= n; ++j) {
      if (i == j) continue;
      diff(i, j) = weight(i) / weight(j) / (x(i) - x(j));
      row_sum += diff(i, j);
    }
    diff(i, i) = -row_sum;  // negative-sum trick: exact on constants
  }
  return 2.0 * diff;  // d/ds = 2 d/dx for s = (x - 1) / 2
}

namespace {

// The differentiation matrix depends only on N: build each once (thread-safe
// lazy initialization; the kernels are called per chart point).
const CollocationMatrix& CachedDifferentiation(int intervals) {
  static std::array<std::once_flag, 65> once;
  static std::array<std::unique_ptr<CollocationMatrix>, 65> cache;
  std::call_once(once[intervals], [intervals] {
    cache[intervals] =
        std::make_unique<CollocationMatrix>(ChebyshevDifferentiation(intervals));
  });
  return *cache[intervals];
}

// Precomputed Hessenberg form of the generator (see header): rows >= 1 of
// H are those of Q^T M0 Q, M0 = M with row 0 zeroed; row 0 of H is
// c0 + a~ ca + p~ cp + d~ cd.
struct HessenbergForm {
  CollocationMatrix h0;
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 65> c0, ca, cp, cd;
};

HessenbergForm MakeHessenbergForm(int n) {
  const CollocationMatrix& diff = CachedDifferentiation(n);
  Eigen::MatrixXd m0 = diff;
  m0.row(0).setZero();
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> reduction(m0);
  const Eigen::MatrixXd q = reduction.matrixQ();
  HessenbergForm form;
  form.h0 = q.transpose() * m0 * q;
  // Exactly Hessenberg (the reduction's rounding below the subdiagonal is
  // ~1e-14 relative; the QR iteration treats those entries as zero anyway).
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j + 1 < i; ++j) form.h0(i, j) = 0.0;
  form.h0.row(0).setZero();
  const double d00 = diff(0, 0);
  form.ca = q.row(0) / d00;
  form.cp = -q.row(n) / d00;
  form.cd = -(diff.row(n) * q) / d00;
  form.c0 = -(diff.block(0, 1, 1, n) * diff.block(1, 0, n, n + 1) * q) / d00;
  return form;
}

const HessenbergForm& CachedHessenbergForm(int intervals) {
  static std::array<std::once_flag, 65> once;
  static std::array<std::unique_ptr<HessenbergForm>, 65> cache;
  std::call_once(once[intervals], [intervals] {
    cache[intervals] = std::make_unique<HessenbergForm>(MakeHessenbergForm(intervals));
  });
  return *cache[intervals];
}

}  // namespace

CollocationMatrix CollocationHessenbergMatrix(double a, double p, double d,
                                              int intervals) {
  const HessenbergForm& form = CachedHessenbergForm(intervals);
  CollocationMatrix h = form.h0;
  h.row(0) = form.c0 + a * form.ca + p * form.cp + d * form.cd;
  return h;
}

CollocationMatrix CollocationGeneratorMatrix(double a, double p, double d,
                                             int intervals) {
  const int n = intervals;
  const CollocationMatrix& diff = CachedDifferentiation(n);
  CollocationMatrix m = diff;  // rows j >= 1
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 65> row0 =
      -d * diff.row(n);
  row0(0) += a;
  row0(n) -= p;
  row0 -= diff.block(0, 1, 1, n) * diff.block(1, 0, n, n + 1);
  m.row(0) = row0 / diff(0, 0);
  return m;
}

}  // namespace balance::delay::internal
