// One representative function per core module: a rejected input names the
// argument as the function names it, and the rule without the function and
// argument, so the server can map it to the request field.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/control/lqr.h"
#include "core/control/lyapunov.h"
#include "core/delay/plant.h"
#include "core/delay/rightmost_roots.h"
#include "core/identification/estimators.h"
#include "core/recovery/subject_summary.h"
#include "core/strategy/estimator.h"

namespace balance {
namespace {

template <typename Error, typename Call>
Error Catch(Call call) {
  try {
    call();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "expected an exception";
  return Error("none");
}

identification::TrialSet ThreeTrials(int shortest) {
  identification::TrialSet set;
  set.sample_period = 0.01;
  for (int i = 0; i < 3; ++i) {
    const int n = i == 1 ? shortest : 200;
    Eigen::MatrixXd z(n, 2);
    for (int t = 0; t < n; ++t) {
      z(t, 0) = std::sin(0.3 * t + i);
      z(t, 1) = std::cos(0.17 * t * (i + 1));
    }
    set.trials.push_back(z);
  }
  return set;
}

TEST(CoreErrorArguments, IdentificationNamesTheShortTrial) {
  identification::EstimatorOptions options;
  options.m = 10;
  const auto e = Catch<InvalidInput>(
      [&] { identification::EstimateCr(ThreeTrials(8), options); });
  EXPECT_EQ(e.function(), "EstimateCr");
  EXPECT_EQ(e.argument(), "trials[1]");
  EXPECT_EQ(e.rule().rfind("has 8 samples", 0), 0u) << e.rule();
}

TEST(CoreErrorArguments, IdentificationNamesAnIllConditionedH) {
  // H = R diag(1, 1e-13) R': invertible for LU (no zero pivot) but its
  // condition number 1e13 exceeds the core's 1e12 bound.
  const double c = std::cos(0.4), s = std::sin(0.4);
  Eigen::Matrix2d rotation;
  rotation << c, -s, s, c;
  identification::EstimatorOptions options;
  options.H = rotation * Eigen::Vector2d(1.0, 1e-13).asDiagonal() *
              rotation.transpose();
  const auto e = Catch<InvalidInput>(
      [&] { identification::EstimateCr(ThreeTrials(200), options); });
  EXPECT_EQ(e.argument(), "options.H");
  EXPECT_EQ(e.rule().rfind("must be invertible", 0), 0u) << e.rule();
}

TEST(CoreErrorArguments, ControlNamesTheMatrixOfThePair) {
  // x1 is unstable and B cannot reach it: (A, B) is not stabilizable.
  const Eigen::Matrix2d A = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  const Eigen::Vector2d B(0.0, 1.0);
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Ones();
  const auto e = Catch<InvalidInput>([&] {
    control::SolveContinuousLqr(A, B, Eigen::Matrix2d::Identity(), R);
  });
  EXPECT_EQ(e.argument(), "B");
  EXPECT_NE(e.rule().find("stabilizable"), std::string::npos) << e.rule();

  Eigen::Matrix2d asymmetric = Eigen::Matrix2d::Identity();
  asymmetric(0, 1) = 0.5;
  const auto q = Catch<InvalidInput>([&] {
    control::SolveContinuousLqr(A, Eigen::Matrix2d::Identity(), asymmetric,
                                Eigen::Matrix2d::Identity());
  });
  EXPECT_EQ(q.argument(), "Q");
  EXPECT_EQ(q.rule(), "must be symmetric");
}

TEST(CoreErrorArguments, ControlNumericalFailureNamesA) {
  // Eigenvalues 1 and -1 sum to zero: A X + X A' = -Q has no unique X.
  const Eigen::Matrix2d A = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  const auto e = Catch<NumericalFailure>([&] {
    control::SolveContinuousLyapunov(A, Eigen::Matrix2d::Identity());
  });
  EXPECT_EQ(e.argument(), "A");
  EXPECT_EQ(e.rule().rfind("gives a singular equation", 0), 0u) << e.rule();
}

TEST(CoreErrorArguments, DelayNamesThePlantMember) {
  const delay::DelayedPdPlant plant{1.0, -0.1};
  const auto e = Catch<InvalidInput>(
      [&] { delay::ComputeRightmostRoots(plant, 2.0, 1.0); });
  EXPECT_EQ(e.function(), "ComputeRightmostRoots");
  EXPECT_EQ(e.argument(), "plant.tau");
  EXPECT_EQ(e.rule(), "must be > 0");
}

TEST(CoreErrorArguments, RecoveryNamesTheTrialMember) {
  std::vector<recovery::TrialEstimate> trials(3);
  for (auto& t : trials) t = {{}, 0.1, 2.0, 0.5};
  trials[1].tau_s = std::numeric_limits<double>::quiet_NaN();
  const auto e =
      Catch<InvalidInput>([&] { recovery::SummarizeSubject(1.0, trials); });
  EXPECT_EQ(e.argument(), "trials[1].tau_s");
  EXPECT_EQ(e.rule(), "must be finite and >= 0");
}

strategy::EstimatorModel ObservableModel() {
  strategy::EstimatorModel m;
  m.A = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  m.B = Eigen::MatrixXd::Zero(2, 0);
  m.C = Eigen::RowVector2d(1.0, 1.0);
  m.D = Eigen::MatrixXd::Zero(1, 0);
  m.W = Eigen::Matrix2d::Identity();
  m.V = Eigen::MatrixXd::Identity(1, 1);
  return m;
}

TEST(CoreErrorArguments, StrategyNamesTheModelMember) {
  strategy::EstimatorModel m = ObservableModel();
  EXPECT_NO_THROW(strategy::SteadyStateKalmanFilter(m));
  m.W(0, 1) = 0.3;
  const auto w = Catch<InvalidInput>([&] { strategy::SteadyStateKalmanFilter(m); });
  EXPECT_EQ(w.argument(), "model.W");
  EXPECT_EQ(w.rule(), "must be symmetric");
}

TEST(CoreErrorArguments, StrategyNamesCForAnUndetectablePair) {
  // The unstable x1 is invisible to y = x2: (A, C) is not detectable, which
  // the dual CARE reports as (A', C') not stabilizable, i.e. about C.
  strategy::EstimatorModel m = ObservableModel();
  m.C = Eigen::RowVector2d(0.0, 1.0);
  const auto e = Catch<InvalidInput>([&] { strategy::SteadyStateKalmanFilter(m); });
  EXPECT_EQ(e.function(), "SteadyStateKalmanFilter");
  EXPECT_EQ(e.argument(), "model.C");
  EXPECT_NE(e.rule().find("detectable"), std::string::npos) << e.rule();
}

}  // namespace
}  // namespace balance
