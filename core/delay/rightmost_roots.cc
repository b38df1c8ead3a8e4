#include "core/delay/rightmost_roots.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/delay/characteristic_function.h"
#include "core/delay/collocation.h"
#include "core/delay/hessenberg_eigenvalues.h"
#include "core/delay/root_polishing.h"
#include "core/delay/root_counting.h"

namespace balance::delay {

bool RootOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (num_roots < 1 || num_roots > 20) return fail("num_roots must be in [1, 20]");
  if (collocation_intervals < 4 || collocation_intervals > 64)
    return fail("collocation_intervals must be in [4, 64]");
  if (!(certificate_margin > 0.0 && certificate_margin <= 1e-2))
    return fail("certificate_margin must be in (0, 1e-2]");
  if (!(cluster_threshold > 0.0 && cluster_threshold <= 0.1))
    return fail("cluster_threshold must be in (0, 0.1]");
  return true;
}

std::string RightmostRoots::BriefReport() const {
  std::ostringstream out;
  out.precision(10);
  out << "gamma1 = " << gamma1 << " 1/s, omega1 = " << omega1 << " rad/s, "
      << roots.size() << " roots, "
      << (certified ? "certified" : "NOT certified")
      << (cluster_refined ? ", cluster refined in quad precision" : "");
  return out.str();
}

namespace internal {
namespace {

using C = std::complex<double>;

std::vector<C> CollocationSeeds(double a, double p, double d, int intervals,
                                int count) {
  // Francis QR on the precomputed Hessenberg form (hessenberg_eigenvalues.h);
  // Eigen's solver on the generator only if it does not converge.
  CollocationMatrix hessenberg = CollocationHessenbergMatrix(a, p, d, intervals);
  Eigen::Matrix<C, Eigen::Dynamic, 1, 0, 65, 1> values(intervals + 1);
  if (!HessenbergEigenvalues(&hessenberg, values.data())) {
    Eigen::EigenSolver<CollocationMatrix> solver(
        CollocationGeneratorMatrix(a, p, d, intervals), false);
    if (solver.info() != Eigen::Success) return {};
    values = solver.eigenvalues();
  }
  std::vector<C> eig;
  for (int i = 0; i < values.size(); ++i) {
    const C e = values[i];
    // A degree-N polynomial resolves e^{mu s} on [-1, 0] only for |mu|
    // below ~N; beyond, the scalar collocation has spurious eigenvalues
    // (even with Re > 0), so they are not used as seeds. A rightmost root
    // beyond the radius fails the certificate and N is doubled.
    if (e.imag() >= 0.0 && std::isfinite(e.real()) &&
        std::isfinite(e.imag()) && std::abs(e) <= 0.9 * intervals)
      eig.push_back(e);
  }
  std::sort(eig.begin(), eig.end(),
            [](C x, C y) { return x.real() > y.real(); });
  if (static_cast<int>(eig.size()) > count) eig.resize(count);
  return eig;
}

bool Certify(double a, double p, double d, const std::vector<C>& roots,
             double margin, bool quad) {
  const double c = roots.front().real() + margin * (1.0 + std::fabs(roots.front().real()));
  // Deflate the found roots near the line (see root_counting.h): the count
  // then needs few evaluations even though the line is within the margin.
  C near[20];
  int n = 0;
  for (const C& r : roots)
    if (r.real() > c - 1.0 && n < 20) near[n++] = r;
  RootCount count = CountRootsRightOfDimensionless(a, p, d, c, quad, near, n);
  if (count.count < 0 && !quad)
    count = CountRootsRightOfDimensionless(a, p, d, c, true, near, n);
  return count.count == 0;
}

}  // namespace

RightmostRoots RightmostRootsDimensionless(
    double a, double p, double d, const RootOptions& options,
    const std::vector<std::complex<double>>* warm_start) {
  RightmostRoots result;
  const int wanted = options.num_roots;
  auto finish = [&](std::vector<C> roots, bool refined, int intervals) {
    if (static_cast<int>(roots.size()) > wanted) roots.resize(wanted);
    result.roots = std::move(roots);
    result.gamma1 = result.roots.front().real();
    result.omega1 = result.roots.front().imag();
    result.cluster_refined = refined;
    result.collocation_intervals_used = intervals;
  };
  if (warm_start != nullptr && !warm_start->empty()) {
    std::vector<C> roots;
    bool refined = false;
    if (PolishRoots(a, p, d, *warm_start, options.cluster_threshold, &roots,
                  &refined) &&
        Certify(a, p, d, roots, options.certificate_margin, refined)) {
      finish(std::move(roots), refined, 0);
      result.certified = true;
      return result;
    }
  }
  int intervals = options.collocation_intervals;
  for (int attempt = 0; attempt < 3; ++attempt, intervals = std::min(64, 2 * intervals)) {
    std::vector<C> seeds = CollocationSeeds(a, p, d, intervals, wanted + 4);
    std::vector<C> roots;
    bool refined = false;
    if (seeds.empty() || !PolishRoots(a, p, d, seeds, options.cluster_threshold,
                                    &roots, &refined))
      continue;
    // Fewer distinct roots than asked: the others lie beyond the resolution
    // radius of N; one finer collocation supplies their seeds.
    if (static_cast<int>(roots.size()) < wanted && intervals < 64) {
      std::vector<C> more =
          CollocationSeeds(a, p, d, std::min(64, 2 * intervals), wanted + 4);
      more.insert(more.end(), roots.begin(), roots.end());
      std::vector<C> merged;
      bool refined_more = false;
      if (PolishRoots(a, p, d, more, options.cluster_threshold, &merged,
                    &refined_more)) {
        roots = std::move(merged);
        refined = refined || refined_more;
      }
    }
    const bool certified =
        !options.certify ||
        Certify(a, p, d, roots, options.certificate_margin, refined);
    if (certified || attempt == 2) {
      finish(std::move(roots), refined, intervals);
      result.certified = certified && options.certify;
      return result;
    }
  }
  throw NumericalFailure(
      "ComputeRightmostRoots: collocation eigenvalues did not converge");
}

}  // namespace internal

RightmostRoots ComputeRightmostRoots(const DelayedPdPlant& plant, double p,
                                     double d, const RootOptions& options) {
  constexpr const char* kFunction = "ComputeRightmostRoots";
  internal::RequireValidPlant(plant, kFunction);
  internal::RequireFiniteGain(p, kFunction, "p");
  internal::RequireFiniteGain(d, kFunction, "d");
  RequireValid(options, kFunction);
  const DimensionlessCoefficients k =
      MakeDimensionless(plant.a, plant.tau, p, d);
  Require(std::fabs(k.p) <= 1e8, kFunction, Argument("p"),
          "times tau^2 must be within [-1e8, 1e8]");
  Require(std::fabs(k.d) <= 1e8, kFunction, Argument("d"),
          "times tau must be within [-1e8, 1e8]");
  RightmostRoots result =
      internal::RightmostRootsDimensionless(k.a, k.p, k.d, options, nullptr);
  for (auto& r : result.roots) r /= plant.tau;  // mu = lambda tau
  result.gamma1 /= plant.tau;
  result.omega1 /= plant.tau;
  return result;
}

bool IsStable(const DelayedPdPlant& plant, double p, double d) {
  RootOptions options;
  options.num_roots = 1;  // only gamma_1 matters
  const RightmostRoots roots = ComputeRightmostRoots(plant, p, d, options);
  return roots.gamma1 < 0.0;
}

}  // namespace balance::delay
