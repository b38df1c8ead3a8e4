// Input validation: every bad input is an InvalidInput naming the field and
// the rule, never a crash and never a sample value in the message.
#include <cmath>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/identification/estimators.h"
#include "core/identification/trials.h"

namespace balance::identification {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TrialSet ThreeTrials() {
  TrialSet set;
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd z(50, 2);
    for (int t = 0; t < 50; ++t) {
      z(t, 0) = std::sin(0.3 * t + i);
      z(t, 1) = std::cos(0.17 * t * (i + 1));
    }
    set.trials.push_back(z);
  }
  return set;
}

std::string CrError(const TrialSet& set, const EstimatorOptions& options) {
  try {
    EstimateCr(set, options);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "no exception";
}

TEST(TrialValidation, EmptySet) {
  EXPECT_THAT(CrError(TrialSet{}, {}),
              HasSubstr("EstimateCr: trials is empty"));
}

TEST(TrialValidation, EmptyTrialIsNamed) {
  TrialSet set = ThreeTrials();
  set.trials[2] = Eigen::MatrixXd(0, 2);
  EXPECT_THAT(CrError(set, {}), HasSubstr("trials[2] is empty"));
}

TEST(TrialValidation, RaggedChannelCounts) {
  TrialSet set = ThreeTrials();
  set.trials[1] = Eigen::MatrixXd::Ones(50, 3);
  EXPECT_THAT(CrError(set, {}), HasSubstr("trials[1] has 3 channels"));
}

TEST(TrialValidation, NanAndInfNamedWithoutValues) {
  TrialSet set = ThreeTrials();
  set.trials[1](7, 1) = std::numeric_limits<double>::quiet_NaN();
  const std::string nan_error = CrError(set, {});
  EXPECT_THAT(nan_error, HasSubstr("trials[1] contains NaN or Inf"));
  set.trials[1](7, 1) = 0.0;
  set.trials[0](3, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(CrError(set, {}), HasSubstr("trials[0] contains NaN or Inf"));
  // A sample value must never leak into a message.
  set.trials[0](3, 0) = 12345.678;
  set.trials[2] = Eigen::MatrixXd::Constant(5, 2, 12345.678);
  EXPECT_THAT(CrError(set, {}), Not(HasSubstr("12345")));
}

TEST(TrialValidation, TooFewSamplesForLagsIsAnError) {
  TrialSet set = ThreeTrials();
  set.trials[1] = set.trials[1].topRows(11).eval();  // N = m + 1 with m = 10
  EXPECT_THAT(CrError(set, {}),
              HasSubstr("trials[1] has 11 samples; at least 12"));
  set.trials[1] = ThreeTrials().trials[1].topRows(12).eval();  // N = m + 2: ok
  EXPECT_EQ(CrError(set, {}), "no exception");
}

TEST(TrialValidation, NegativeMAndBadOptions) {
  EstimatorOptions options;
  options.m = -1;
  EXPECT_THAT(CrError(ThreeTrials(), options), HasSubstr("options.m must be"));
  options = {};
  options.pinv_relative_tolerance = std::nan("");
  EXPECT_THAT(CrError(ThreeTrials(), options),
              HasSubstr("options.pinv_relative_tolerance"));
  std::string error;
  EXPECT_TRUE(EstimatorOptions{}.IsValid(&error));
}

TEST(TrialValidation, SingularOrMisSizedH) {
  EstimatorOptions options;
  options.H = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_THAT(CrError(ThreeTrials(), options),
              HasSubstr("options.H is 3 x 3 but the trials have 2 channels"));
  options.H = Eigen::MatrixXd::Ones(2, 3);
  EXPECT_THAT(CrError(ThreeTrials(), options),
              HasSubstr("options.H must be square"));
  options.H = (Eigen::MatrixXd(2, 2) << 1, 2, 2, 4).finished();
  EXPECT_THAT(CrError(ThreeTrials(), options),
              HasSubstr("options.H must be invertible"));
  options.H = (Eigen::MatrixXd(2, 2) << 1, std::nan(""), 0, 1).finished();
  EXPECT_THAT(CrError(ThreeTrials(), options),
              HasSubstr("options.H must be finite"));
}

TEST(TrialValidation, OverflowingProductsAreANumericalFailure) {
  TrialSet set = ThreeTrials();
  for (auto& trial : set.trials) trial *= 1e200;  // finite, squares are Inf
  EXPECT_THROW(EstimateCr(set, {}), NumericalFailure);
  EXPECT_THROW(EstimateOls(set, {}), NumericalFailure);
}

TEST(TrialValidation, ConstantTrialsAreRefused) {
  // After mean removal every R(k) is 0: nothing to identify. Refused as
  // invalid input on the autocorrelation, not answered with A = 0.
  TrialSet set;
  set.trials = {Eigen::MatrixXd::Constant(40, 2, 3.0),
                Eigen::MatrixXd::Constant(30, 2, -1.0)};
  EXPECT_THROW(EstimateCr(set, {}), InvalidInput);
  EXPECT_THROW(EstimateOls(set, {}), InvalidInput);
}

TEST(TrialValidation, InconsistentAutocorrelationIsRejected) {
  Autocorrelation r = ComputeAutocorrelation(ThreeTrials(), 3, true);
  r.trial_lengths.pop_back();
  EXPECT_THROW(
      EstimateFromAutocorrelation(r, EstimatorMethod::kCr, 2, {}), InvalidInput);
  r = ComputeAutocorrelation(ThreeTrials(), 3, true);
  EXPECT_THROW(  // lag 3 + 1 not available
      EstimateFromAutocorrelation(r, EstimatorMethod::kCr, 3, {}), InvalidInput);
  EXPECT_NO_THROW(EstimateFromAutocorrelation(r, EstimatorMethod::kCr, 2, {}));
}

TEST(TrialValidation, BadSamplePeriod) {
  TrialSet set = ThreeTrials();
  set.sample_period = 0.0;
  EXPECT_THAT(CrError(set, {}), HasSubstr("sample_period must be finite"));
}

TEST(Trials, RemoveTrialMeansCentersEachTrialSeparately) {
  TrialSet set = ThreeTrials();
  set.trials[0].array() += 5.0;
  set.trials[2].col(1).array() -= 2.0;
  const TrialSet centered = RemoveTrialMeans(set);
  for (std::size_t i = 0; i < set.trials.size(); ++i) {
    EXPECT_LT(centered.trials[i].colwise().mean().cwiseAbs().maxCoeff(), 1e-14);
    // Only a constant per column was removed.
    const Eigen::MatrixXd shift = set.trials[i] - centered.trials[i];
    EXPECT_LT((shift.rowwise() - shift.row(0)).cwiseAbs().maxCoeff(), 1e-13);
  }
  EXPECT_EQ(TotalSamples(set), 150);
  EXPECT_EQ(MinTrialLength(set), 50);
  EXPECT_EQ(NumChannels(set), 2);
}

}  // namespace
}  // namespace balance::identification
