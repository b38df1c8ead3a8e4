// Francis QR eigenvalues (hessenberg_eigenvalues.h) against an independent
// solver (Eigen::EigenSolver, Hessenberg reduction + its own real Schur
// iteration) and against closed forms; and the precomputed Hessenberg form of
// the collocation matrix against the generator matrix itself.
#include "core/common/eigen_decompositions.h"
#include "core/delay/hessenberg_eigenvalues.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/delay/collocation.h"

namespace balance::delay::internal {
namespace {

using C = std::complex<double>;

std::vector<C> Ours(const CollocationMatrix& m) {
  CollocationMatrix h = m;
  std::vector<C> values(static_cast<size_t>(m.rows()));
  EXPECT_TRUE(HessenbergEigenvalues(&h, values.data()));
  return values;
}

std::vector<C> Reference(const CollocationMatrix& m) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(Eigen::MatrixXd(m), false);
  EXPECT_EQ(solver.info(), Eigen::Success);
  const Eigen::VectorXcd v = solver.eigenvalues();
  return std::vector<C>(v.data(), v.data() + v.size());
}

// Every value of `a` has a distinct partner in `b` within tol(|value|).
template <typename Tolerance>
void ExpectSameSpectrum(const std::vector<C>& a, std::vector<C> b, Tolerance tol) {
  ASSERT_EQ(a.size(), b.size());
  for (const C& x : a) {
    auto best = std::min_element(b.begin(), b.end(), [&](C u, C v) {
      return std::abs(u - x) < std::abs(v - x);
    });
    EXPECT_LE(std::abs(*best - x), tol(std::abs(x))) << x;
    b.erase(best);
  }
}

CollocationMatrix RandomHessenberg(int n, std::mt19937* rng) {
  std::normal_distribution<double> g;
  CollocationMatrix h = CollocationMatrix::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - 1); j < n; ++j) h(i, j) = g(*rng);
  return h;
}

// Random matrices: both solvers are backward stable, eigenvalues of a
// random O(1) matrix are well conditioned (condition numbers ~1e2 at
// n = 65), so 1e-9 absolute is ~1e5 eps times the condition.
TEST(HessenbergEigenvalues, MatchesEigenOnRandomMatrices) {
  std::mt19937 rng(11);
  for (int n : {1, 2, 3, 4, 5, 9, 17, 33, 65}) {
    for (int trial = 0; trial < 5; ++trial) {
      const CollocationMatrix h = RandomHessenberg(n, &rng);
      ExpectSameSpectrum(Ours(h), Reference(h), [](double) { return 1e-9; });
    }
  }
}

// The cyclic shift matrix (subdiagonal ones, h(0, n-1) = 1) is the classic
// case where the plain Francis shift stalls (all Ritz values zero); the
// exceptional shifts must resolve it: eigenvalues are the n-th roots of 1.
// Also a matrix already split (zero subdiagonal) and a triangular one.
TEST(HessenbergEigenvalues, ExceptionalShiftsAndSplitMatrices) {
  for (int n : {4, 7, 9}) {
    CollocationMatrix h = CollocationMatrix::Zero(n, n);
    for (int i = 1; i < n; ++i) h(i, i - 1) = 1.0;
    h(0, n - 1) = 1.0;
    std::vector<C> roots;
    for (int k = 0; k < n; ++k) roots.push_back(std::polar(1.0, 2.0 * M_PI * k / n));
    ExpectSameSpectrum(Ours(h), roots, [](double) { return 1e-12; });
  }
  CollocationMatrix t = CollocationMatrix::Zero(5, 5);
  for (int i = 0; i < 5; ++i)
    for (int j = i; j < 5; ++j) t(i, j) = 1.0 + i + 0.5 * j;
  std::vector<C> diagonal;
  for (int i = 0; i < 5; ++i) diagonal.push_back({t(i, i), 0.0});
  ExpectSameSpectrum(Ours(t), diagonal, [](double) { return 1e-14; });
  std::mt19937 rng(5);
  CollocationMatrix split = RandomHessenberg(8, &rng);
  split(4, 3) = 0.0;
  ExpectSameSpectrum(Ours(split), Reference(split), [](double) { return 1e-10; });
}

// The Hessenberg form is similar to the generator: the same eigenvalues
// within the resolution radius |mu| <= 0.9 N used for seeds. Both solvers
// are backward stable (error ~ eps |M| cond); the Chebyshev generator is
// non-normal and its eigenvalue condition numbers grow with N, so the
// tolerance is 1e4 eps |M|_F (1 + |mu|) (measured worst: 5 eps |M|_F at
// N = 4, 82 at 8, 320 at 16, 2300 at 64).
TEST(CollocationHessenbergMatrix, SameSpectrumAsGenerator) {
  const double gains[][3] = {{0.028, 0.12, 0.4}, {0.7 * 0.04, 3.0 * 0.04, 2.0 * 0.2},
                             {0.03, 0.5, 0.0}, {0.02, -0.3, 1.5}, {0.05, 4.0, 3.0}};
  for (int n : {4, 8, 16, 64}) {
    for (const auto& g : gains) {
      const CollocationMatrix m = CollocationGeneratorMatrix(g[0], g[1], g[2], n);
      const CollocationMatrix h = CollocationHessenbergMatrix(g[0], g[1], g[2], n);
      for (int i = 2; i <= n; ++i)
        for (int j = 0; j + 1 < i; ++j) ASSERT_EQ(h(i, j), 0.0);
      std::vector<C> ours, reference;
      for (const C& x : Ours(h))
        if (std::abs(x) <= 0.9 * n) ours.push_back(x);
      for (const C& x : Reference(m))
        if (std::abs(x) <= 0.9 * n + 1e-6) reference.push_back(x);
      ASSERT_EQ(ours.size(), reference.size()) << "N = " << n;
      SCOPED_TRACE(n);
      const double scale = 1e4 * 2.22e-16 * m.norm();
      ExpectSameSpectrum(ours, reference, [scale](double r) { return scale * (1.0 + r); });
    }
  }
}

}  // namespace
}  // namespace balance::delay::internal
