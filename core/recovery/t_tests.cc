#include "core/recovery/t_tests.h"

#include <cmath>

#include <boost/math/distributions/students_t.hpp>

#include "core/common/check.h"

namespace balance::recovery {

namespace {

void CheckSample(const Eigen::Ref<const Eigen::VectorXd>& x, const char* fn,
                 const char* name) {
  Require(x.size() >= 2, fn, Argument(name), "must hold at least 2 samples");
  Require(AllFinite(x), fn, Argument(name), "must be finite (no NaN/Inf)");
}

double SampleVariance(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const double mean = x.mean();
  return (x.array() - mean).square().sum() / static_cast<double>(x.size() - 1);
}

void CheckAlpha(double alpha, const char* fn) {
  Require(std::isfinite(alpha) && alpha > 0.0 && alpha < 1.0, fn,
          Argument("alpha"), "must be in (0, 1)");
}

}  // namespace

double StudentTTwoSidedPValue(double t, double degrees_of_freedom) {
  constexpr const char* kFn = "StudentTTwoSidedPValue";
  Require(!std::isnan(t), kFn, Argument("t"), "must not be NaN");
  Require(std::isfinite(degrees_of_freedom) && degrees_of_freedom > 0.0, kFn,
          Argument("degrees_of_freedom"), "must be finite and > 0");
  if (std::isinf(t)) return 0.0;
  const boost::math::students_t dist(degrees_of_freedom);
  // Upper tail via complement: accurate for small p (no 1 - F cancellation).
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(t)));
}

TTestResult OneSampleTTest(const Eigen::Ref<const Eigen::VectorXd>& x,
                           double hypothesized_mean, double alpha) {
  constexpr const char* kFn = "OneSampleTTest";
  CheckSample(x, kFn, "x");
  CheckAlpha(alpha, kFn);
  Require(std::isfinite(hypothesized_mean), kFn, Argument("hypothesized_mean"),
          "must be finite");
  const double n = static_cast<double>(x.size());
  const double variance = SampleVariance(x);
  Require(variance > 0.0, kFn, Argument("x"),
          "has zero variance; the t statistic is undefined");
  TTestResult r;
  r.mean_difference = x.mean() - hypothesized_mean;
  r.statistic = r.mean_difference / std::sqrt(variance / n);
  r.degrees_of_freedom = n - 1.0;
  r.p_value = StudentTTwoSidedPValue(r.statistic, r.degrees_of_freedom);
  r.reject = r.p_value < alpha;
  return r;
}

TTestResult WelchTTest(const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& y,
                       double alpha) {
  constexpr const char* kFn = "WelchTTest";
  CheckSample(x, kFn, "x");
  CheckSample(y, kFn, "y");
  CheckAlpha(alpha, kFn);
  const double nx = static_cast<double>(x.size());
  const double ny = static_cast<double>(y.size());
  const double sx = SampleVariance(x) / nx;
  const double sy = SampleVariance(y) / ny;
  Require(sx + sy > 0.0, kFn, Argument("y"),
          "has zero variance, as has x; the t statistic is undefined");
  TTestResult r;
  r.mean_difference = x.mean() - y.mean();
  r.statistic = r.mean_difference / std::sqrt(sx + sy);
  // Welch-Satterthwaite degrees of freedom.
  r.degrees_of_freedom =
      (sx + sy) * (sx + sy) / (sx * sx / (nx - 1.0) + sy * sy / (ny - 1.0));
  r.p_value = StudentTTwoSidedPValue(r.statistic, r.degrees_of_freedom);
  r.reject = r.p_value < alpha;
  return r;
}

}  // namespace balance::recovery
