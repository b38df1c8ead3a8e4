// Student t-tests of Zelei et al. 2021, Table 2 and "No difference between PA and AP":
// MATLAB ttest(x, m) (one sample, two-sided) and ttest2(x, y, 'Vartype',
// 'unequal') (Welch, Satterthwaite degrees of freedom). The t distribution
// is Boost.Math's students_t (regularized incomplete beta), not hand-rolled.
#pragma once

#include <Eigen/Core>

namespace balance::recovery {

struct TTestResult {
  double statistic = 0.0;           ///< t
  double degrees_of_freedom = 0.0;  ///< nu (non-integer for Welch)
  double p_value = 0.0;             ///< two-sided, v_p of Table 2
  /// h of Table 2: 1 when p_value < alpha (difference shown), else 0.
  bool reject = false;
  double mean_difference = 0.0;     ///< mean(x) - m, or mean(x) - mean(y)
};

/// One-sample two-sided t-test of H0: E[x] = hypothesized_mean.
/// Throws InvalidInput for < 2 samples, NaN/Inf, alpha outside (0, 1) or
/// zero sample variance (t undefined).
TTestResult OneSampleTTest(const Eigen::Ref<const Eigen::VectorXd>& x,
                           double hypothesized_mean, double alpha = 0.05);

/// Welch two-sample two-sided t-test of H0: E[x] = E[y] (unequal variances).
TTestResult WelchTTest(const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& y,
                       double alpha = 0.05);

/// Two-sided p-value 2 (1 - F_nu(|t|)) of Student's t with nu > 0 dof.
double StudentTTwoSidedPValue(double t, double degrees_of_freedom);

}  // namespace balance::recovery
