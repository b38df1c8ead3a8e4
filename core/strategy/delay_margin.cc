#include "core/strategy/delay_margin.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <unsupported/Eigen/KroneckerProduct>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::strategy {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool DelayMarginOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(unit_circle_tolerance) || unit_circle_tolerance <= 0.0 ||
      unit_circle_tolerance >= 0.5) {
    return fail("unit_circle_tolerance must be in (0, 0.5)");
  }
  if (frequency_grid_points < 100 || frequency_grid_points > 1000000) {
    return fail("frequency_grid_points must be in [100, 1e6]");
  }
  return true;
}

namespace {

void CheckLoop(const Eigen::Ref<const Eigen::MatrixXd>& A,
               const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& K,
               const DelayMarginOptions& options, const char* fn) {
  RequireValid(options, fn);
  Require(A.rows() > 0 && A.rows() == A.cols(), fn, Argument("A"),
          "must be square and non-empty");
  Require(B.rows() == A.rows() && B.cols() > 0, fn, Argument("B"),
          "must have the rows of A and >= 1 column");
  Require(K.rows() == B.cols() && K.cols() == A.rows(), fn, Argument("K"),
          "must be (columns of B) x (rows of A)");
  Require(AllFinite(A), fn, Argument("A"), "must be finite");
  Require(AllFinite(B), fn, Argument("B"), "must be finite");
  Require(AllFinite(K), fn, Argument("K"), "must be finite");
}

bool IsHurwitz(const Eigen::MatrixXd& M) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().real().maxCoeff() < 0.0;
}

// Eigenvalue of A0 + z A1 closest to `target`.
Complex NearestEigenvalue(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1,
                          Complex z, Complex target) {
  const Eigen::MatrixXcd M = A0.cast<Complex>() + z * A1.cast<Complex>();
  const Eigen::VectorXcd eig = Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(M, false).eigenvalues();
  Eigen::Index best = 0;
  (eig.array() - target).abs().minCoeff(&best);
  return eig(best);
}

// Refines phi (z = e^{i phi}) so that the tracked eigenvalue of A0 + z A1
// lies on the imaginary axis. Returns false if it does not converge.
bool RefineOnUnitCircle(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1,
                        double& phi, Complex& s) {
  s = NearestEigenvalue(A0, A1, std::polar(1.0, phi), s);
  for (int iter = 0; iter < 50; ++iter) {
    const double scale = std::max(1.0, std::abs(s));
    if (std::abs(s.real()) <= 1e-13 * scale) return true;
    const double h = 1e-7;
    const Complex sp = NearestEigenvalue(A0, A1, std::polar(1.0, phi + h), s);
    const Complex sm = NearestEigenvalue(A0, A1, std::polar(1.0, phi - h), s);
    const double slope = (sp.real() - sm.real()) / (2.0 * h);
    if (!(std::abs(slope) > 0.0) || !std::isfinite(slope)) break;
    double step = -s.real() / slope;
    step = std::clamp(step, -0.1, 0.1);
    phi += step;
    s = NearestEigenvalue(A0, A1, std::polar(1.0, phi), s);
  }
  return std::abs(s.real()) <= 1e-10 * std::max(1.0, std::abs(s));
}

}  // namespace

DelayMarginResult ExactDelayMargin(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                   const Eigen::Ref<const Eigen::MatrixXd>& B,
                                   const Eigen::Ref<const Eigen::MatrixXd>& K,
                                   const DelayMarginOptions& options) {
  const char* fn = "ExactDelayMargin";
  CheckLoop(A, B, K, options, fn);
  DelayMarginResult result;
  const Eigen::MatrixXd A0 = A;
  const Eigen::MatrixXd A1 = -B * K;
  result.stable_without_delay = IsHurwitz(A0 + A1);
  if (!result.stable_without_delay) {
    result.delay_margin = 0.0;
    return result;
  }
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  // z^2 P2 + z P1 + P0 singular at every crossing (Kronecker sum).
  const Eigen::MatrixXd P2 = Eigen::kroneckerProduct(A1, I);
  const Eigen::MatrixXd P1 = Eigen::kroneckerProduct(A0, I) + Eigen::kroneckerProduct(I, A0);
  const Eigen::MatrixXd P0 = Eigen::kroneckerProduct(I, A1);
  const Eigen::Index nn = n * n;
  Eigen::MatrixXd L0 = Eigen::MatrixXd::Zero(2 * nn, 2 * nn);
  Eigen::MatrixXd L1 = Eigen::MatrixXd::Zero(2 * nn, 2 * nn);
  L0.topRightCorner(nn, nn).setIdentity();  // companion linearization
  L0.bottomLeftCorner(nn, nn) = -P0;
  L0.bottomRightCorner(nn, nn) = -P1;
  L1.topLeftCorner(nn, nn).setIdentity();
  L1.bottomRightCorner(nn, nn) = P2;
  // Shift-invert instead of QZ: L1 and the constant term are singular
  // (A1 = -B K has rank m), so the pencil has infinite and zero eigenvalues;
  // with a real shift c that is not an eigenvalue,
  // (L0 - c L1)^{-1} L1 w = nu w, z = c + 1 / nu, and the unit-circle roots
  // (|z - c| >= 1 - |c|) map to well-separated, bounded nu.
  std::vector<Complex> candidates;
  bool factored = false;
  for (double shift : {0.3719, -0.4127, 0.1553}) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(L0 - shift * L1);
    const double rcond = lu.rcond();
    if (!(rcond > 1e-12)) continue;
    const Eigen::MatrixXd N = lu.solve(L1);
    Eigen::EigenSolver<Eigen::MatrixXd> eig(N, false);
    if (eig.info() != Eigen::Success) continue;
    for (Eigen::Index k = 0; k < eig.eigenvalues().size(); ++k) {
      const Complex nu = eig.eigenvalues()(k);
      if (std::abs(nu) <= 1e-12 * N.norm()) continue;  // z = infinity
      candidates.push_back(shift + 1.0 / nu);
    }
    factored = true;
    break;
  }
  if (!factored) {
    throw NumericalFailure("ExactDelayMargin: Kronecker pencil could not be shift-inverted");
  }
  const double scale = std::max({1.0, A0.norm(), A1.norm()});
  for (const Complex& z : candidates) {
    if (std::abs(std::abs(z) - 1.0) > options.unit_circle_tolerance) continue;
    // Several roots of A0 + z A1 may sit on the axis at the same z (in
    // Kuo's model every mode has the same phase margin, so all modes cross
    // at one z): refine each eigenvalue near the axis separately.
    const Eigen::MatrixXcd M = A0.cast<Complex>() + z * A1.cast<Complex>();
    const Eigen::VectorXcd eig = Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(M, false).eigenvalues();
    for (Eigen::Index i = 0; i < eig.size(); ++i) {
      Complex s = eig(i);
      if (!(s.imag() > 0.0) || std::abs(s.real()) > 1e-3 * std::abs(s)) continue;
      double phi = std::arg(z);
      if (!RefineOnUnitCircle(A0, A1, phi, s)) continue;
      const double w = s.imag();
      if (!(w > 1e-12 * scale)) continue;  // the conjugate z gives w > 0
      // z = e^{-i w tau}  =>  tau = (-phi mod 2 pi) / w.
      double tau = std::fmod(-phi, kTwoPi);
      if (tau < 0.0) tau += kTwoPi;
      tau /= w;
      const bool duplicate = std::any_of(
          result.crossings.begin(), result.crossings.end(), [&](const DelayCrossing& c) {
            return std::abs(c.frequency - w) <= 1e-8 * w &&
                   std::abs(c.delay - tau) <= 1e-8 * (1.0 + tau);
          });
      if (!duplicate) result.crossings.push_back({w, tau});
    }
  }
  std::sort(result.crossings.begin(), result.crossings.end(),
            [](const DelayCrossing& a, const DelayCrossing& b) { return a.delay < b.delay; });
  if (!result.crossings.empty()) {
    result.delay_margin = result.crossings.front().delay;
    result.crossing_frequency = result.crossings.front().frequency;
  }
  return result;
}

namespace {

// Eigenvalues of L(i w) = K (i w I - A)^{-1} B sorted by magnitude.
Eigen::VectorXcd SortedLoci(const Eigen::MatrixXcd& A, const Eigen::MatrixXcd& B,
                            const Eigen::MatrixXcd& K, double w) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXcd resolvent_B =
      (Complex(0.0, w) * Eigen::MatrixXcd::Identity(n, n) - A).partialPivLu().solve(B);
  const Eigen::MatrixXcd L = K * resolvent_B;
  Eigen::VectorXcd eig = Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(L, false).eigenvalues();
  std::sort(eig.data(), eig.data() + eig.size(),
            [](const Complex& a, const Complex& b) { return std::abs(a) < std::abs(b); });
  return eig;
}

}  // namespace

PhaseMarginEstimate EstimateDelayFromPhaseMargin(
    const Eigen::Ref<const Eigen::MatrixXd>& A,
    const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& K,
    const DelayMarginOptions& options) {
  const char* fn = "EstimateDelayFromPhaseMargin";
  CheckLoop(A, B, K, options, fn);
  if (!IsHurwitz(A - B * K)) {
    throw NumericalFailure(fn, "K",
                           "does not make A - B K Hurwitz; no phase margin");
  }
  const Eigen::MatrixXcd Ac = A.cast<Complex>();
  const Eigen::MatrixXcd Bc = B.cast<Complex>();
  const Eigen::MatrixXcd Kc = K.cast<Complex>();
  const Eigen::Index m = K.rows();
  // Above w_max, |lambda_j| <= ||K|| ||B|| / (w - ||A||) < 1.
  const double w_max = 2.0 * (A.norm() + K.norm() * B.norm()) + 1.0;
  const double w_min = w_max * 1e-9;
  const int points = options.frequency_grid_points;
  auto grid = [&](int i) { return w_min * std::pow(w_max / w_min, double(i) / (points - 1)); };

  PhaseMarginEstimate estimate;
  estimate.valid = true;
  std::vector<int> per_locus(m, 0);
  Eigen::VectorXd previous = SortedLoci(Ac, Bc, Kc, grid(0)).cwiseAbs().array().log();
  for (int i = 1; i < points; ++i) {
    const Eigen::VectorXd current = SortedLoci(Ac, Bc, Kc, grid(i)).cwiseAbs().array().log();
    for (Eigen::Index j = 0; j < m; ++j) {
      if ((previous(j) > 0.0) == (current(j) > 0.0)) continue;
      // The j-th smallest |lambda| is continuous in w: bisect in log w.
      double lo = std::log(grid(i - 1)), hi = std::log(grid(i));
      const bool lo_above = previous(j) > 0.0;
      for (int it = 0; it < 100 && hi - lo > 1e-15 * std::abs(hi) + 1e-300; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double g = std::log(std::abs(SortedLoci(Ac, Bc, Kc, std::exp(mid))(j)));
        ((g > 0.0) == lo_above ? lo : hi) = mid;
      }
      const double wc = std::exp(0.5 * (lo + hi));
      const Complex lambda = SortedLoci(Ac, Bc, Kc, wc)(j);
      // Phase margin: angle from -1 to lambda, wrapped to (-pi, pi].
      double pm = std::numbers::pi + std::arg(lambda);
      if (pm > std::numbers::pi) pm -= kTwoPi;
      ++per_locus[j];
      ++estimate.crossover_count;
      if (!(pm > 0.0)) estimate.valid = false;
      const double tau = pm / wc;
      if (pm > 0.0 && tau < estimate.delay) {
        estimate.delay = tau;
        estimate.phase_margin = pm;
        estimate.crossover_frequency = wc;
      }
    }
    previous = current;
  }
  for (int count : per_locus) {
    if (count > 1) estimate.valid = false;
  }
  return estimate;
}

}  // namespace balance::strategy
