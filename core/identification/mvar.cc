#include "core/identification/mvar.h"

#include <cmath>
#include <limits>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/identification/pseudo_inverse.h"

namespace balance::identification {
namespace {

struct MvarFit {
  std::vector<Eigen::MatrixXd> coefficients;  // measurement coordinates
  Eigen::MatrixXd noise_covariance;
  double aic = 0.0;
  double condition_number = 0.0;
  int rank = 0;
};

// Yule-Walker solve for order p (Appendix 2).
MvarFit FitOrder(const Autocorrelation& r, int p, double tolerance,
             double total_samples) {
  const Eigen::Index n = r.num_channels;
  Eigen::MatrixXd toeplitz(n * p, n * p);  // \tilde R
  for (int j = 0; j < p; ++j) {
    for (int k = 0; k < p; ++k) {
      toeplitz.block(j * n, k * n, n, n) =
          k >= j ? LagBlock(r.mean, k - j)
                 : Eigen::MatrixXd(LagBlock(r.mean, j - k).transpose());
    }
  }
  const Eigen::MatrixXd r_tilde = r.mean.middleCols(n, n * p);  // [R(1)..R(p)]
  const internal::RightSolve solve =
      internal::SolveRightPseudoInverse(r_tilde, toeplitz, tolerance);
  MvarFit fit;
  fit.condition_number = solve.condition_number;
  fit.rank = solve.rank;
  fit.noise_covariance = LagBlock(r.mean, 0);
  for (int j = 0; j < p; ++j) {
    fit.coefficients.push_back(solve.solution.middleCols(j * n, n));
    // Sigma = R(0) - sum_j A_j R(j)^T (Yule-Walker at lag 0).
    fit.noise_covariance -=
        fit.coefficients.back() * LagBlock(r.mean, j + 1).transpose();
  }
  const double det = fit.noise_covariance.determinant();
  // AIC (Akaike 1974, VAR form): ln det Sigma_p + 2 p n^2 / N.
  fit.aic = det > 0.0 ? std::log(det) + 2.0 * p * n * n / total_samples
                      : std::numeric_limits<double>::infinity();
  return fit;
}

void ThrowIfInvalid(const MvarOptions& options, const char* function) {
  RequireValid(options, function);
}

}  // namespace

bool MvarOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (order < 0) return fail("order must be >= 0 (0 = choose by AIC)");
  if (max_order < 1) return fail("max_order must be >= 1");
  if (!(std::isfinite(pinv_relative_tolerance) &&
        pinv_relative_tolerance >= 0.0 && pinv_relative_tolerance < 1.0)) {
    return fail("pinv_relative_tolerance must be finite and in [0, 1)");
  }
  if (H.size() != 0) {
    if (H.rows() != H.cols()) {
      return fail("H must be square (n_z x n_z) or empty for identity");
    }
    if (!AllFinite(H)) return fail("H must be finite (no NaN or Inf)");
    const Eigen::VectorXd sigma =
        Eigen::JacobiSVD<Eigen::MatrixXd>(H).singularValues();
    if (!(sigma(sigma.size() - 1) > 1e-12 * sigma(0))) {
      return fail("H must be invertible (sigma_min / sigma_max > 1e-12)");
    }
  }
  return true;
}

Eigen::MatrixXd MvarEstimate::Companion() const {
  if (coefficients.empty()) return {};
  const Eigen::Index n = coefficients[0].rows();
  const Eigen::Index p = static_cast<Eigen::Index>(coefficients.size());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n * p, n * p);
  for (Eigen::Index j = 0; j < p; ++j) {
    c.block(0, j * n, n, n) = coefficients[j];
  }
  if (p > 1) c.bottomLeftCorner(n * (p - 1), n * (p - 1)).setIdentity();
  return c;
}

MvarEstimate EstimateMvarFromAutocorrelation(const Autocorrelation& r,
                                             const MvarOptions& options) {
  const char* function = "EstimateMvarFromAutocorrelation";
  ThrowIfInvalid(options, function);
  const int n = r.num_channels;
  Require(n > 0 && r.num_trials() > 0, function, Argument("autocorrelation"),
          "is empty");
  const int largest = options.order > 0 ? options.order : options.max_order;
  Require(r.max_lag >= largest, function, Argument("autocorrelation.max_lag"),
          "must be >= the largest order fitted");
  if (options.H.size() != 0) {
    Require(options.H.rows() == n, function, Argument("options.H"), "is ",
            options.H.rows(), " x ", options.H.cols(), " but the trials have ",
            n, " channels; H must be n_z x n_z");
  }
  double total = 0.0;
  long shortest = std::numeric_limits<long>::max();
  for (long length : r.trial_lengths) {
    total += static_cast<double>(length);
    shortest = std::min(shortest, length);
  }

  MvarEstimate estimate;
  MvarFit best;
  const int first = options.order > 0 ? options.order : 1;
  for (int p = first; p <= largest; ++p) {
    MvarFit fit = FitOrder(r, p, options.pinv_relative_tolerance, total);
    estimate.aic.push_back(fit.aic);
    if (p == first || fit.aic < best.aic) {
      best = std::move(fit);
      estimate.order = p;
    }
  }
  estimate.noise_covariance = best.noise_covariance;
  for (auto& a : best.coefficients) {
    estimate.coefficients.push_back(
        options.H.size() == 0 ? a
                              : Eigen::MatrixXd(options.H.fullPivLu().solve(
                                    a * options.H)));
  }

  EstimateDiagnostics& d = estimate.diagnostics;
  d.method = EstimatorMethod::kMvar;
  d.lags = estimate.order;
  d.lags_chosen_automatically = options.order == 0;
  d.condition_number = best.condition_number;
  d.rank = best.rank;
  d.num_trials = r.num_trials();
  d.total_samples = static_cast<long>(total);
  d.min_trial_samples = static_cast<int>(shortest);
  d.eigenvalues = estimate.Companion().eigenvalues();
  d.spectral_radius = d.eigenvalues.cwiseAbs().maxCoeff();
  const Eigen::MatrixXd ols = LagBlock(r.mean, 1) *
                              LagBlock(r.mean, 0).completeOrthogonalDecomposition().pseudoInverse();
  d.ols_spectral_radius = ols.eigenvalues().cwiseAbs().maxCoeff();
  if (d.spectral_radius >= 1.0) {
    d.warnings.push_back({WarningCode::kUnstableEstimate,
                          "spectral radius of the companion matrix is >= 1"});
  }
  if (!(d.condition_number <= 1e8)) {
    d.warnings.push_back({WarningCode::kIllConditionedLagStack,
                          "condition number of the Yule-Walker matrix exceeds "
                          "1e8"});
  }
  if (d.rank < n * estimate.order) {
    d.warnings.push_back({WarningCode::kRankDeficient,
                          "the Yule-Walker matrix is rank deficient"});
  }
  if (shortest - estimate.order < 10.0 * n * estimate.order) {
    d.warnings.push_back({WarningCode::kFewSamplesForLags,
                          "shortest trial gives fewer than 10 samples per "
                          "unknown (n_z * p)"});
  }
  return estimate;
}

MvarEstimate EstimateMvar(const TrialSet& data, const MvarOptions& options) {
  ThrowIfInvalid(options, "EstimateMvar");
  const int largest = options.order > 0 ? options.order : options.max_order;
  ValidateTrialSet(data, "EstimateMvar", largest + 2);
  return EstimateMvarFromAutocorrelation(
      internal::ComputeAutocorrelationUnchecked(data, largest, options.remove_mean),
      options);
}

}  // namespace balance::identification
