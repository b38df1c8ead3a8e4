#include "core/recovery/savitzky_golay.h"

#include <cmath>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::recovery {

bool SavitzkyGolayOptions::IsValid(std::string* error) const {
  if (!std::isfinite(window_s) || window_s <= 0.0) {
    if (error != nullptr) *error = "window_s must be finite and > 0";
    return false;
  }
  if (polynomial_order < 2 || polynomial_order > 8) {
    if (error != nullptr) *error = "polynomial_order must be in [2, 8]";
    return false;
  }
  return true;
}

int SavitzkyGolayWindowSamples(const SavitzkyGolayOptions& options,
                               double sample_period_s) {
  constexpr const char* kFn = "SavitzkyGolayWindowSamples";
  RequireValid(options, kFn);
  Require(std::isfinite(sample_period_s) && sample_period_s > 0.0, kFn,
          Argument("sample_period_s"), "must be finite and > 0");
  const double half = std::round(0.5 * (options.window_s / sample_period_s - 1.0));
  Require(half < 1e6, kFn, Argument("options.window_s"),
          "is too long for sample_period_s");
  int m = static_cast<int>(std::max(half, 1.0));
  // A least-squares (not interpolating) fit needs W >= order + 2.
  while (2 * m + 1 < options.polynomial_order + 2) ++m;
  return 2 * m + 1;
}

namespace {

// weights[k].row(o): derivative-k weights for evaluation offset o in the
// window (0..w-1).
void BuildWeights(int w, int order, double sample_period_s,
                  Eigen::MatrixXd weights[3]) {
  const int m = (w - 1) / 2;

  // Local abscissa u = (j - m) / m in [-1, 1] keeps the Vandermonde matrix
  // well conditioned; derivatives w.r.t. t carry a factor 1/(m h)^k.
  Eigen::MatrixXd vandermonde(w, order + 1);
  for (int j = 0; j < w; ++j) {
    const double u = static_cast<double>(j - m) / m;
    double power = 1.0;
    for (int c = 0; c <= order; ++c) {
      vandermonde(j, c) = power;
      power *= u;
    }
  }
  // coefficients = pinv(V) * y; pinv via QR (V has full column rank).
  const Eigen::MatrixXd pinv = vandermonde.colPivHouseholderQr().solve(
      Eigen::MatrixXd::Identity(w, w));

  // Weight rows for each evaluation offset o in the window (0..w-1) and each
  // derivative order 0..2.
  const double scale = 1.0 / (m * sample_period_s);
  for (int k = 0; k < 3; ++k) weights[k].resize(w, w);
  for (int o = 0; o < w; ++o) {
    const double u0 = static_cast<double>(o - m) / m;
    Eigen::RowVectorXd basis[3];
    for (int k = 0; k < 3; ++k) basis[k] = Eigen::RowVectorXd::Zero(order + 1);
    for (int c = 0; c <= order; ++c) {
      basis[0](c) = std::pow(u0, c);
      if (c >= 1) basis[1](c) = c * std::pow(u0, c - 1) * scale;
      if (c >= 2) basis[2](c) = c * (c - 1) * std::pow(u0, c - 2) * scale * scale;
    }
    for (int k = 0; k < 3; ++k) weights[k].row(o) = basis[k] * pinv;
  }
}

}  // namespace

Eigen::MatrixXd SavitzkyGolayCentralWeights(const SavitzkyGolayOptions& options,
                                            double sample_period_s) {
  const int w = SavitzkyGolayWindowSamples(options, sample_period_s);
  Eigen::MatrixXd weights[3];
  BuildWeights(w, options.polynomial_order, sample_period_s, weights);
  Eigen::MatrixXd central(3, w);
  for (int k = 0; k < 3; ++k) central.row(k) = weights[k].row((w - 1) / 2);
  return central;
}

SmoothedDerivatives SavitzkyGolayDifferentiate(
    const Eigen::Ref<const Eigen::VectorXd>& samples, double sample_period_s,
    const SavitzkyGolayOptions& options) {
  constexpr const char* kFn = "SavitzkyGolayDifferentiate";
  const int w = SavitzkyGolayWindowSamples(options, sample_period_s);
  const Eigen::Index n = samples.size();
  Require(n >= w, kFn, Argument("samples"),
          "has fewer samples than the smoothing window (", w,
          "); shorten options.window_s or supply a longer recording");
  Require(AllFinite(samples), kFn, Argument("samples"),
          "must be finite (no NaN/Inf)");
  const int m = (w - 1) / 2;
  Eigen::MatrixXd weights[3];
  BuildWeights(w, options.polynomial_order, sample_period_s, weights);

  SmoothedDerivatives out;
  out.value.resize(n);
  out.first.resize(n);
  out.second.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Index start = i - m;
    if (start < 0) start = 0;
    if (start > n - w) start = n - w;
    const int offset = static_cast<int>(i - start);
    const auto segment = samples.segment(start, w);
    out.value(i) = weights[0].row(offset).dot(segment);
    out.first(i) = weights[1].row(offset).dot(segment);
    out.second(i) = weights[2].row(offset).dot(segment);
  }
  return out;
}

}  // namespace balance::recovery
