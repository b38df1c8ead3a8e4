// Mean, SD, median and IQR as in Table 1 of Zelei et al. 2021.
#pragma once

#include <Eigen/Core>

namespace balance::recovery {

/// Percentile convention for the median and the quartiles.
enum class QuantileMethod {
  /// MATLAB prctile / iqr (the paper's tool, Matlab 2017b): sorted sample i
  /// (1-based) sits at percentile 100 (i - 0.5) / n, linear interpolation in
  /// between, clamped to the extremes (Hyndman & Fan type 5).
  kMatlab,
  /// Linear interpolation at position 1 + (n - 1) q (Hyndman & Fan type 7,
  /// the default of R and NumPy).
  kLinear,
};
const char* ToString(QuantileMethod method);

struct DescriptiveStats {
  int count = 0;
  double mean = 0.0;
  double sd = 0.0;      ///< sample SD (n - 1 denominator)
  double median = 0.0;
  double iqr = 0.0;     ///< Q3 - Q1
};

/// Quantile q in [0, 1] of the samples. Throws InvalidInput for empty or
/// non-finite samples or q outside [0, 1].
double Quantile(const Eigen::Ref<const Eigen::VectorXd>& samples, double q,
                QuantileMethod method = QuantileMethod::kMatlab);

/// Throws InvalidInput unless there are >= 2 finite samples.
DescriptiveStats Describe(const Eigen::Ref<const Eigen::VectorXd>& samples,
                          QuantileMethod method = QuantileMethod::kMatlab);

}  // namespace balance::recovery
