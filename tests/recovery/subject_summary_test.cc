#include "core/recovery/subject_summary.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/recovery/pendulum_model.h"
#include "core/recovery/recovery_fit.h"
#include "synthetic_recovery.h"

namespace balance::recovery {
namespace {

using testing::MakeSyntheticRecovery;
using testing::SyntheticTrial;

// A simulated subject in the layout of Zelei et al. 2021: 10 PA + 10 AP recoveries
// with (tau, p, d) drawn around Table 1 (noise-free recordings so the fits
// reproduce the draws; fit accuracy itself is tested in recovery_fit_test).
struct SimulatedSubject {
  double a = 0.0;
  std::vector<TrialEstimate> truth;
  std::vector<TrialEstimate> fitted;
};

SimulatedSubject Simulate(std::uint64_t seed, double ap_p_shift) {
  SimulatedSubject s;
  s.a = ComputeInvertedPendulum({95.0, 1.92, std::nullopt}).a;  // subject 9
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    TrialEstimate t;
    t.direction = i < 10 ? PerturbationDirection::kPosteroAnterior
                         : PerturbationDirection::kAnteroPosterior;
    // Delays on the 5 ms grid so that noise-free fits are exact to the grid.
    t.tau_s = 0.005 * std::round((0.155 + 0.04 * u(engine)) / 0.005);
    t.p = 5.4 + 0.8 * u(engine) + (i >= 10 ? ap_p_shift : 0.0);
    t.d = 3.6 + 0.4 * u(engine);
    s.truth.push_back(t);
    SyntheticTrial trial;
    trial.a = s.a;
    trial.tau = t.tau_s;
    trial.p = t.p;
    trial.d = t.d;
    trial.noise_sd_rad = 0.0;
    trial.duration_s = 20.0;
    trial.push_direction = i < 10 ? 1.0 : -1.0;
    const RecoveryFit fit = FitRecovery(MakeSyntheticRecovery(trial), s.a);
    s.fitted.push_back({t.direction, fit.tau_s, fit.p, fit.d});
  }
  return s;
}

TEST(SubjectSummaryTest, ReproducesTable1And2Layout) {
  const SimulatedSubject subject = Simulate(5, 0.0);
  const SubjectSummary s = SummarizeSubject(subject.a, subject.fitted);
  // Table 1: PA, AP and both columns for tau, p, d.
  for (const DirectionalStats* row : {&s.tau_s, &s.p, &s.d}) {
    ASSERT_TRUE(row->pa.has_value());
    ASSERT_TRUE(row->ap.has_value());
    EXPECT_EQ(row->pa->count, 10);
    EXPECT_EQ(row->ap->count, 10);
    EXPECT_EQ(row->both.count, 20);
    EXPECT_GT(row->both.sd, 0.0);
    EXPECT_GT(row->both.iqr, 0.0);
  }
  // The fits reproduce the drawn parameters: means within 1% / 1 ms.
  double tau = 0, p = 0, d = 0;
  for (const TrialEstimate& t : subject.truth) {
    tau += t.tau_s / 20.0;
    p += t.p / 20.0;
    d += t.d / 20.0;
  }
  EXPECT_NEAR(s.tau_s.both.mean, tau, 0.001);
  EXPECT_NEAR(s.p.both.mean, p, 0.01 * p);
  EXPECT_NEAR(s.d.both.mean, d, 0.01 * d);
  // Chart landmarks at the mean delay; gamma* against the closed form
  // (-2 + sqrt(2 + a tau^2)) / tau computed here independently.
  EXPECT_DOUBLE_EQ(s.plant_at_mean_delay.tau, s.tau_s.both.mean);
  const double t = s.tau_s.both.mean;
  EXPECT_NEAR(s.fastest.gamma, (-2.0 + std::sqrt(2.0 + subject.a * t * t)) / t, 1e-10);
  EXPECT_TRUE(s.mean_stable);
  EXPECT_LT(s.gamma1_at_mean, 0.0);
  // Table 2: each test is the one-sample t-test against the landmark.
  Eigen::VectorXd p_all(20), d_all(20);
  for (int i = 0; i < 20; ++i) {
    p_all(i) = subject.fitted[i].p;
    d_all(i) = subject.fitted[i].d;
  }
  // t = (mean - mu) / (sd / sqrt(n)) by hand.
  const double t_h2 = (s.p.both.mean - s.fastest.p) / (s.p.both.sd / std::sqrt(20.0));
  EXPECT_NEAR(s.h2_p.statistic, t_h2, 1e-9 * std::abs(t_h2));
  EXPECT_NEAR(s.h2_p.p_value, StudentTTwoSidedPValue(t_h2, 19.0), 1e-12);
  EXPECT_NEAR(s.h1_p.p_value, OneSampleTTest(p_all, s.closest.p).p_value, 1e-15);
  EXPECT_NEAR(s.h1_d.p_value, OneSampleTTest(d_all, s.closest.d).p_value, 1e-15);
  // H2 rejected as in the paper: the draws sit well above (p*, d*).
  EXPECT_GT(s.p.both.mean, s.fastest.p);
  EXPECT_TRUE(s.h2_p.reject);
  // H3 consistency: the branch agrees with the inequalities of the paper.
  EXPECT_EQ(s.h3_upper_branch, s.closest.p > s.fastest.p && s.closest.d > s.fastest.d);
  // PA vs AP from the same distribution.
  ASSERT_TRUE(s.pa_vs_ap_p.has_value());
  ASSERT_TRUE(s.pa_vs_ap_d.has_value());
  ASSERT_TRUE(s.pa_vs_ap_tau.has_value());
  const std::string report = s.FullReport();
  EXPECT_NE(report.find("Table 1"), std::string::npos);
  EXPECT_NE(report.find("Table 2"), std::string::npos);
}

// A subject whose AP gains are 3 s^-2 higher: the Welch test must see it.
TEST(SubjectSummaryTest, WelchDetectsDirectionDifference) {
  const SimulatedSubject subject = Simulate(6, 3.0);
  const SubjectSummary s = SummarizeSubject(subject.a, subject.fitted);
  ASSERT_TRUE(s.pa_vs_ap_p.has_value());
  EXPECT_TRUE(s.pa_vs_ap_p->reject);
  EXPECT_LT(s.pa_vs_ap_p->mean_difference, 0.0);
}

TEST(SubjectSummaryTest, SingleDirectionAndInvalidInput) {
  std::vector<TrialEstimate> pa_only = {
      {PerturbationDirection::kPosteroAnterior, 0.15, 5.0, 3.5},
      {PerturbationDirection::kPosteroAnterior, 0.16, 5.5, 3.7},
      {PerturbationDirection::kPosteroAnterior, 0.14, 6.0, 3.4}};
  const SubjectSummary s = SummarizeSubject(0.75, pa_only);
  EXPECT_FALSE(s.tau_s.ap.has_value());
  EXPECT_FALSE(s.pa_vs_ap_p.has_value());
  EXPECT_THROW(SummarizeSubject(0.75, {pa_only[0]}), InvalidInput);
  std::vector<TrialEstimate> bad = pa_only;
  bad[1].p = NAN;
  EXPECT_THROW(SummarizeSubject(0.75, bad), InvalidInput);
  EXPECT_THROW(SummarizeSubject(-1.0, pa_only), InvalidInput);
  std::vector<TrialEstimate> long_delay = pa_only;
  for (auto& t : long_delay) t.tau_s = 3.0;  // a tau^2 >= 2
  EXPECT_THROW(SummarizeSubject(0.75, long_delay), InvalidInput);
}

}  // namespace
}  // namespace balance::recovery
