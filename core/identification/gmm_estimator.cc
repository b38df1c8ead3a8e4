#include "core/identification/gmm_estimator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/identification/pseudo_inverse.h"
#include "core/identification/spectral_radius.h"

namespace balance::identification {
namespace {

constexpr const char* kEstimateGmm = "EstimateGmm";

// R(p) for p in [-(max_lag), max_lag] from the stacked [R(0)..R(L)].
Eigen::MatrixXd LagAt(const Eigen::MatrixXd& stacked, int p) {
  return p >= 0 ? Eigen::MatrixXd(LagBlock(stacked, p))
                : Eigen::MatrixXd(LagBlock(stacked, -p).transpose());
}

using internal::SpectralRadius;

struct StepTwo {
  Eigen::MatrixXd A;
  double objective = 0.0;  // g^T C^{-1} g
  bool regularized = false;
  bool failed = false;
};

// One GMM solve from a stacked autocorrelation [R(0)..R(L+1)].
StepTwo SolveWeighted(const Eigen::MatrixXd& stacked, int lags,
                      const Eigen::MatrixXd& a1, const GmmOptions& options) {
  const Eigen::Index n = stacked.rows();
  const Eigen::MatrixXd r0 = LagAt(stacked, 0), r1 = LagAt(stacked, 1),
                        r2 = LagAt(stacked, 2);
  // Residual autocovariances of eps_{t+1} = z_{t+1} - A z_t (header).
  const Eigen::MatrixXd g0 = r0 - a1 * r1.transpose() - r1 * a1.transpose() +
                             a1 * r0 * a1.transpose();
  const Eigen::MatrixXd g1 =
      r1 - r2 * a1.transpose() - a1 * r0 + a1 * r1 * a1.transpose();
  const Eigen::MatrixXd gamma[3] = {g1.transpose(), 0.5 * (g0 + g0.transpose()),
                                    g1};  // m = -1, 0, 1
  const Eigen::Index q = n * n;
  const Eigen::Index dim = q * lags;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(dim, dim);
  for (int k = 0; k < lags; ++k) {
    for (int l = k; l < lags; ++l) {
      Eigen::MatrixXd block = Eigen::MatrixXd::Zero(q, q);
      for (int m = -1; m <= 1; ++m) {
        const Eigen::MatrixXd r = LagAt(stacked, l - k + m);
        // Kronecker product R (x) Gamma(m), written out (q = n^2 is small).
        for (Eigen::Index i = 0; i < n; ++i) {
          for (Eigen::Index j = 0; j < n; ++j) {
            block.block(i * n, j * n, n, n) += r(i, j) * gamma[m + 1];
          }
        }
      }
      c.block(k * q, l * q, q, q) = block;
      if (l != k) c.block(l * q, k * q, q, q) = block.transpose();
    }
  }
  StepTwo out;
  // C estimated from finite data need not be positive definite, and the
  // slowly decaying DIP autocorrelations make neighbouring lag blocks nearly
  // equal: clamp the spectrum at min_weight_rcond * lambda_max.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
  if (eig.info() != Eigen::Success) {
    out.failed = true;
    return out;
  }
  const double top = eig.eigenvalues().maxCoeff();
  if (!(top > 0.0)) {
    out.failed = true;
    return out;
  }
  const double floor = options.min_weight_rcond * top;
  out.regularized = eig.eigenvalues().minCoeff() < floor;
  const Eigen::VectorXd inv_sqrt =
      eig.eigenvalues().cwiseMax(floor).cwiseSqrt().cwiseInverse();
  // W^{1/2} = diag(lambda^{-1/2}) V^T, so W = (W^{1/2})^T W^{1/2}.
  const Eigen::MatrixXd half = inv_sqrt.asDiagonal() * eig.eigenvectors().transpose();
  // Moments vec(Y - A X) = vec(Y) - G^T vec(A), G^T = X^T (x) I.
  const Eigen::MatrixXd x = stacked.middleCols(n, lags * n);
  const Eigen::MatrixXd y = stacked.middleCols(2 * n, lags * n);
  Eigen::MatrixXd gt = Eigen::MatrixXd::Zero(dim, q);
  for (Eigen::Index col = 0; col < x.cols(); ++col) {
    for (Eigen::Index row = 0; row < n; ++row) {
      // Row block of column `col` of X^T (x) I: x(row, col) I_n at (col, row).
      gt.block(col * n, row * n, n, n).diagonal().setConstant(x(row, col));
    }
  }
  const Eigen::Map<const Eigen::VectorXd> vec_y(y.data(), y.size());
  const Eigen::MatrixXd h_gt = half * gt;
  const Eigen::VectorXd h_y = half * vec_y;
  const Eigen::VectorXd vec_a = h_gt.colPivHouseholderQr().solve(h_y);
  if (!AllFinite(vec_a)) {
    out.failed = true;
    return out;
  }
  out.A = Eigen::Map<const Eigen::MatrixXd>(vec_a.data(), n, n);
  const Eigen::VectorXd g = vec_y - gt * vec_a;
  out.objective = (half * g).squaredNorm();
  return out;
}

struct GmmFit {
  Eigen::MatrixXd A, first_step;
  double objective = 0.0;
  bool regularized = false, fell_back = false;
};

// n_eff = n_T^2 / sum_i 1/N_i over the trials kept (all but `left_out`).
double EffectiveSamples(const Autocorrelation& r, int left_out) {
  double inverse_lengths = 0.0;
  int kept = 0;
  for (int i = 0; i < r.num_trials(); ++i) {
    if (i == left_out) continue;
    inverse_lengths += 1.0 / static_cast<double>(r.trial_lengths[i]);
    ++kept;
  }
  return static_cast<double>(kept) * kept / inverse_lengths;
}

GmmFit Fit(const Eigen::MatrixXd& stacked, double n_eff,
           const GmmOptions& options) {
  const Eigen::Index n = stacked.rows();
  const int lags = options.lags;
  GmmFit fit;
  // Step one: CR(L), eq. (9) (identity weight), same pseudo-inverse as CR.
  fit.first_step = internal::SolveRightPseudoInverse(
                       stacked.middleCols(2 * n, lags * n),
                       stacked.middleCols(n, lags * n), 1e-12)
                       .solution;
  const StepTwo two = SolveWeighted(stacked, lags, fit.first_step, options);
  fit.regularized = two.regularized;
  fit.objective = two.objective;
  // Hansen's J far above its degrees of freedom means the weight (or the
  // model) is wrong for these data; on the DIP that is when step two breaks.
  const double dof = static_cast<double>(n * n) * (lags - 1);
  const bool implausible_j =
      lags > 1 && n_eff * two.objective > options.max_j_per_dof * dof;
  if (two.failed || implausible_j ||
      (SpectralRadius(two.A) >= 1.0 && SpectralRadius(fit.first_step) < 1.0)) {
    fit.A = fit.first_step;
    fit.fell_back = true;
    return fit;
  }
  fit.A = two.A;
  return fit;
}

}  // namespace

bool GmmOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (lags < 1 || lags > 200) return fail("lags must be in [1, 200]");
  if (!(std::isfinite(max_j_per_dof) && max_j_per_dof > 0.0)) {
    return fail("max_j_per_dof must be finite and > 0");
  }
  if (!(std::isfinite(min_weight_rcond) && min_weight_rcond >= 0.0 &&
        min_weight_rcond < 1.0)) {
    return fail("min_weight_rcond must be finite and in [0, 1)");
  }
  return true;
}

GmmEstimate EstimateGmmFromAutocorrelation(const Autocorrelation& r,
                                           const GmmOptions& options) {
  std::string error;
  Require(options.IsValid(&error), kEstimateGmm, Argument("options"), error);
  Require(r.max_lag >= options.lags + 1, kEstimateGmm,
          Argument("autocorrelation.max_lag"), "must be >= options.lags + 1");
  Require(r.num_trials() > 0 && r.num_channels > 0, kEstimateGmm,
          Argument("autocorrelation"), "is empty");
  if (!AllFinite(r.mean)) {
    throw NumericalFailure(kEstimateGmm, "autocorrelation",
                           "overflowed; rescale the data");
  }
  // Only lags 0..L+1 enter.
  const Eigen::Index cols = r.num_channels * (options.lags + 2);
  const double n_eff = EffectiveSamples(r, -1);
  const GmmFit fit = Fit(r.mean.leftCols(cols), n_eff, options);
  GmmEstimate estimate;
  estimate.A = fit.A;
  estimate.first_step_A = fit.first_step;
  long total = 0;
  long shortest = r.trial_lengths.empty() ? 0 : r.trial_lengths[0];
  for (long length : r.trial_lengths) {
    total += length;
    shortest = std::min(shortest, length);
  }
  estimate.j_statistic = n_eff * fit.objective;

  IterativeDiagnostics& d = estimate.diagnostics;
  d.eigenvalues = estimate.A.eigenvalues();
  d.spectral_radius = d.eigenvalues.cwiseAbs().maxCoeff();
  d.num_trials = r.num_trials();
  d.total_samples = total;
  d.min_trial_samples = static_cast<int>(shortest);
  if (fit.regularized) {
    d.AddWarning(IterativeWarningCode::kWeightRegularized,
                 "the moment covariance was ill-conditioned: eigenvalues "
                 "below min_weight_rcond * lambda_max were raised to it");
  }
  if (fit.fell_back) {
    d.AddWarning(IterativeWarningCode::kWeightFallback,
                 "the weighted (step-two) estimate was not usable (weight not "
                 "positive definite, Hansen's J above max_j_per_dof times its "
                 "degrees of freedom, or estimate unstable); CR(L) is "
                 "returned");
  }
  if (d.spectral_radius >= 1.0) {
    d.AddWarning(IterativeWarningCode::kUnstableEstimate,
                 "spectral radius of the estimate is >= 1: the fitted system "
                 "is unstable, contradicting the stationarity assumed");
  }
  if (options.compute_standard_errors && r.num_trials() >= 2) {
    for (int j = 0; j < r.num_trials(); ++j) {
      estimate.jackknife_replicates.push_back(
          Fit(r.MeanWithout(j).leftCols(cols), EffectiveSamples(r, j), options)
              .A);
    }
    Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(fit.A.rows(), fit.A.cols());
    for (const auto& a : estimate.jackknife_replicates) mean += a;
    const double n = static_cast<double>(r.num_trials());
    mean /= n;
    Eigen::MatrixXd sum_sq = Eigen::MatrixXd::Zero(mean.rows(), mean.cols());
    for (const auto& a : estimate.jackknife_replicates) {
      sum_sq += (a - mean).array().square().matrix();
    }
    estimate.standard_errors = ((n - 1.0) / n * sum_sq).cwiseSqrt();
  }
  return estimate;
}

GmmEstimate EstimateGmm(const TrialSet& data, const GmmOptions& options) {
  std::string error;
  Require(options.IsValid(&error), kEstimateGmm, Argument("options"), error);
  ValidateTrialSet(data, kEstimateGmm, options.lags + 3);
  const Autocorrelation r = internal::ComputeAutocorrelationUnchecked(
      data, options.lags + 1, options.remove_mean);
  return EstimateGmmFromAutocorrelation(r, options);
}

}  // namespace balance::identification
