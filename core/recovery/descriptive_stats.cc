#include "core/recovery/descriptive_stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/common/check.h"

namespace balance::recovery {

const char* ToString(QuantileMethod method) {
  switch (method) {
    case QuantileMethod::kMatlab:
      return "matlab";
    case QuantileMethod::kLinear:
      return "linear";
  }
  return "unknown";
}

namespace {

double SortedQuantile(const std::vector<double>& x, double q,
                      QuantileMethod method) {
  const double n = static_cast<double>(x.size());
  // 0-based fractional position in the sorted samples.
  double position = method == QuantileMethod::kMatlab ? n * q - 0.5
                                                      : (n - 1.0) * q;
  position = std::clamp(position, 0.0, n - 1.0);
  const std::size_t lo = static_cast<std::size_t>(std::floor(position));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  const double f = position - static_cast<double>(lo);
  return x[lo] + f * (x[hi] - x[lo]);
}

std::vector<double> SortedCopy(const Eigen::Ref<const Eigen::VectorXd>& s,
                               const char* fn) {
  Require(s.size() >= 1, fn, Argument("samples"), "must not be empty");
  Require(AllFinite(s), fn, Argument("samples"), "must be finite (no NaN/Inf)");
  std::vector<double> x(s.data(), s.data() + s.size());
  std::sort(x.begin(), x.end());
  return x;
}

}  // namespace

double Quantile(const Eigen::Ref<const Eigen::VectorXd>& samples, double q,
                QuantileMethod method) {
  constexpr const char* kFn = "Quantile";
  Require(std::isfinite(q) && q >= 0.0 && q <= 1.0, kFn, Argument("q"),
          "must be in [0, 1]");
  return SortedQuantile(SortedCopy(samples, kFn), q, method);
}

DescriptiveStats Describe(const Eigen::Ref<const Eigen::VectorXd>& samples,
                          QuantileMethod method) {
  constexpr const char* kFn = "Describe";
  Require(samples.size() >= 2, kFn, Argument("samples"),
          "must hold at least 2 values");
  const std::vector<double> x = SortedCopy(samples, kFn);
  DescriptiveStats s;
  s.count = static_cast<int>(x.size());
  s.mean = samples.mean();
  s.sd = std::sqrt((samples.array() - s.mean).square().sum() /
                   static_cast<double>(samples.size() - 1));
  s.median = SortedQuantile(x, 0.5, method);
  s.iqr = SortedQuantile(x, 0.75, method) - SortedQuantile(x, 0.25, method);
  return s;
}

}  // namespace balance::recovery
