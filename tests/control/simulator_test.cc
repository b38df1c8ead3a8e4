#include "core/common/eigen_decompositions.h"
#include "core/control/dip_simulator.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/control/discretization.h"
#include "core/control/lqr.h"
#include "core/control/lyapunov.h"
#include "core/control/normal_rng.h"
#include "core/control/scalar_simulator.h"

namespace balance::control {
namespace {

using M = Eigen::MatrixXd;

M Case1Gain() {
  const LinearModel lin = LinearizeDipUpright(DipParameters::Table1());
  const LqrWeights w = LeePaperLqrWeights(1);
  return SolveContinuousLqr(lin.A, lin.B, w.Q, w.R).K;
}

std::uint64_t Fnv1a(const M& m) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const auto* bytes = reinterpret_cast<const unsigned char*>(m.data());
  for (std::size_t i = 0; i < sizeof(double) * static_cast<std::size_t>(m.size()); ++i) {
    h = (h ^ bytes[i]) * 0x100000001b3ULL;
  }
  return h;
}

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// 1e6 draws; every check is within 5 standard errors of the N(0,1) value
// (false-alarm probability ~ 1e-6 per check).
TEST(NormalRngTest, MomentsAndCdfMatchStandardNormal) {
  NormalRng rng(12345);
  const int n = 1'000'000;
  std::vector<double> x(n);
  for (double& v : x) v = rng.Next();
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
  for (double v : x) {
    m1 += v;
    m2 += v * v;
    m3 += v * v * v;
    m4 += v * v * v * v;
  }
  m1 /= n, m2 /= n, m3 /= n, m4 /= n;
  EXPECT_NEAR(m1, 0.0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m3, 0.0, 5 * std::sqrt(15.0 / n));
  EXPECT_NEAR(m4, 3.0, 5 * std::sqrt(96.0 / n));
  // Thresholds include the ziggurat's rectangle/wedge seams and the tail
  // (x > 3.4426 uses Marsaglia's tail algorithm).
  for (double t : {-3.6, -2.0, -1.0, -0.3, 0.0, 0.7, 1.5, 2.5, 3.0, 3.5, 4.0}) {
    double below = 0;
    for (double v : x) below += v < t;
    const double p = NormalCdf(t);
    EXPECT_NEAR(below / n, p, 5 * std::sqrt(p * (1 - p) / n) + 1e-7) << t;
  }
}

TEST(NormalRngTest, TrialStreamsAreDistinct) {
  EXPECT_NE(TrialStreamSeed(1, 0), TrialStreamSeed(1, 1));
  EXPECT_NE(TrialStreamSeed(1, 0), TrialStreamSeed(2, 0));
  EXPECT_NE(NormalRng(TrialStreamSeed(7, 0)).Next(), NormalRng(TrialStreamSeed(7, 1)).Next());
}

TEST(DipSimulatorTest, SameSeedSameBytesAndTrialsIndependentOfCount) {
  const M K = Case1Gain();
  DipSimulationOptions o;
  o.num_samples = 500;
  o.num_trials = 5;
  o.seed = 2021;
  const auto a = SimulateDip(DipParameters::Table1(), K, o);
  const auto b = SimulateDip(DipParameters::Table1(), K, o);
  o.num_trials = 3;
  const auto c = SimulateDip(DipParameters::Table1(), K, o);
  ASSERT_EQ(a.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(a[i].rows(), 500);
    ASSERT_EQ(a[i].cols(), 4);
    EXPECT_EQ(std::memcmp(a[i].data(), b[i].data(), sizeof(double) * a[i].size()), 0);
    if (i < 3) EXPECT_EQ(std::memcmp(a[i].data(), c[i].data(), sizeof(double) * a[i].size()), 0);
  }
  EXPECT_NE(Fnv1a(a[0]), Fnv1a(a[1]));
  o.seed = 2022;
  EXPECT_NE(Fnv1a(SimulateDip(DipParameters::Table1(), K, o)[0]), Fnv1a(a[0]));
}

// Regression pin for "same seed -> same bytes on any run": the FNV-1a hash of
// a small scalar run. It changes only if the generator, the stream seeding
// or the draw order changes (all three are documented API behaviour).
TEST(ScalarSimulatorTest, GoldenBytes) {
  ScalarSimulationOptions o;
  o.a = 0.9;
  o.sigma_v = 0.5;
  o.num_samples = 64;
  o.num_trials = 2;
  o.seed = 42;
  const auto z = SimulateScalarSystem(o);
  const auto again = SimulateScalarSystem(o);
  EXPECT_EQ(Fnv1a(z[0]), Fnv1a(again[0]));
  EXPECT_EQ(Fnv1a(z[0]), 0xf65d63f9b0d970daULL) << std::hex << Fnv1a(z[0]);
}

// Noise-free linearised simulation is exactly the App. 4 discrete closed
// loop: z[t] = (A_d - B_d K)^t x0 (round-off only).
TEST(DipSimulatorTest, NoiseFreeLinearizedFollowsDiscreteClosedLoop) {
  const M K = Case1Gain();
  const DipParameters p = DipParameters::Table1();
  const LinearModel d = ContinuousToDiscrete(LinearizeDipUpright(p), 0.01,
                                             DiscretizationMethod::kSemiImplicitEuler);
  const M A_cl = d.A - d.B * K;
  DipSimulationOptions o;
  o.num_samples = 400;
  o.num_trials = 1;
  o.sensory_noise_sd = o.motor_noise_sd = o.measurement_noise_sd = 0.0;
  o.initial_state << 0.02, -0.03, 0.01, 0.05;
  o.dynamics = DipDynamicsModel::kLinearized;
  const M z = SimulateDip(p, K, o)[0];
  Eigen::Vector4d x = o.initial_state;
  double worst = 0;
  for (int t = 0; t < o.num_samples; ++t) {
    worst = std::max(worst, (z.row(t).transpose() - x).norm() / o.initial_state.norm());
    x = A_cl * x;
  }
  EXPECT_LE(worst, 1e-12);
  // The nonlinear model starts on the same trajectory and departs at second
  // order in the amplitude (~3e-2 rad here): relative gap small but nonzero.
  o.dynamics = DipDynamicsModel::kNonlinear;
  const M zn = SimulateDip(p, K, o)[0];
  const double gap = (zn - z).norm() / z.norm();
  EXPECT_GT(gap, 1e-6);
  EXPECT_LT(gap, 0.05);
}

// OLS on a long linearised simulation with sigma_v = 0 recovers the
// discrete closed loop A_d - B_d K: every entry within 5 asymptotic standard
// errors, SE_ij^2 = Sigma_w(i,i) (Gamma_0^-1)(j,j) / N, with Gamma_0 the
// stationary covariance and Sigma_w = B_d (se^2 K K^T + sn^2 I) B_d^T.
TEST(DipSimulatorTest, OlsOnLinearizedSimulationRecoversClosedLoop) {
  const M K = Case1Gain();
  const DipParameters p = DipParameters::Table1();
  const LinearModel d = ContinuousToDiscrete(LinearizeDipUpright(p), 0.01,
                                             DiscretizationMethod::kSemiImplicitEuler);
  const M A_cl = d.A - d.B * K;
  DipSimulationOptions o;
  o.num_samples = 40000;
  o.num_trials = 5;
  o.sensory_noise_sd = 0.02;
  o.motor_noise_sd = 0.01;
  o.measurement_noise_sd = 0.0;
  o.initial_condition = InitialCondition::kStationary;
  o.dynamics = DipDynamicsModel::kLinearized;
  o.seed = 99;
  const auto trials = SimulateDip(p, K, o);
  M R0 = M::Zero(4, 4), R1 = M::Zero(4, 4);
  long count = 0;
  for (const M& z : trials) {
    R0 += z.topRows(z.rows() - 1).transpose() * z.topRows(z.rows() - 1);
    R1 += z.bottomRows(z.rows() - 1).transpose() * z.topRows(z.rows() - 1);
    count += z.rows() - 1;
  }
  const M A_hat = R1 * R0.inverse();
  const M Sw = d.B * (o.sensory_noise_sd * o.sensory_noise_sd * K * K.transpose() +
                      o.motor_noise_sd * o.motor_noise_sd * M::Identity(2, 2)) * d.B.transpose();
  const M Gamma0 = SolveDiscreteLyapunov(A_cl.transpose(), 0.5 * (Sw + Sw.transpose()));
  const M Gi = Gamma0.inverse();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double se = std::sqrt(Sw(i, i) * Gi(j, j) / count);
      EXPECT_NEAR(A_hat(i, j), A_cl(i, j), 5 * se) << i << "," << j;
    }
  }
  // The sample covariance matches Gamma_0 (stationary start, no transient);
  // 10% covers the Monte Carlo error of the slow closed-loop modes.
  EXPECT_LE((R0 / count - Gamma0).norm(), 0.1 * Gamma0.norm());
}

TEST(DipSimulatorTest, MeasurementNoiseIsAddedToRecordedStateOnly) {
  const M K = Case1Gain();
  DipSimulationOptions o;
  o.num_samples = 3000;
  o.num_trials = 1;
  o.seed = 5;
  o.measurement_noise_sd = 0.0;
  const M clean = SimulateDip(DipParameters::Table1(), K, o)[0];
  o.measurement_noise_sd = 0.004;
  const M noisy = SimulateDip(DipParameters::Table1(), K, o)[0];
  // Same streams: the state path is identical, z differs by v alone, whose
  // sample SD over 12000 draws is 0.004 within 5 SE (0.004 * 5 / sqrt(24000)).
  const M v = noisy - clean;
  const double sd = std::sqrt(v.squaredNorm() / v.size());
  EXPECT_NEAR(sd, 0.004, 5 * 0.004 / std::sqrt(2.0 * v.size()));
}

TEST(DipSimulatorTest, FallingAndInvalidInputsAreReported) {
  DipSimulationOptions o;
  o.num_samples = 2000;
  o.num_trials = 1;
  EXPECT_THROW(SimulateDip(DipParameters::Table1(), M::Zero(2, 4), o), NumericalFailure);
  o.initial_condition = InitialCondition::kStationary;
  EXPECT_THROW(SimulateDip(DipParameters::Table1(), M::Zero(2, 4), o), InvalidInput);
  o = DipSimulationOptions{};
  EXPECT_THROW(SimulateDip(DipParameters::Table1(), M::Zero(2, 3), o), InvalidInput);
  M nan = Case1Gain();
  nan(0, 0) = std::nan("");
  EXPECT_THROW(SimulateDip(DipParameters::Table1(), nan, o), InvalidInput);
  o.dt = 0.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("dt"), std::string::npos);
  o = DipSimulationOptions{};
  o.num_samples = 0;
  EXPECT_THROW(SimulateDip(DipParameters::Table1(), Case1Gain(), o), InvalidInput);
  o = DipSimulationOptions{};
  o.measurement_noise_sd = -1;
  EXPECT_FALSE(o.IsValid(nullptr));
  DipParameters bad;
  bad.m2 = 0;
  EXPECT_THROW(SimulateDip(bad, Case1Gain(), DipSimulationOptions{}), InvalidInput);
}

// Long scalar data reproduce the population ratios of eqs. (17)-(18):
// R(1)/R(0) = a / (1 + (1 - a^2) sigma_v^2 / sigma_w^2), R(2)/R(1) = a.
// 1e6 samples give SE ~ 2e-3 on the ratios; 0.01 is the tolerance.
TEST(ScalarSimulatorTest, AutocorrelationRatiosMatchEquations17And18) {
  for (double a : {0.3, 0.9}) {
    ScalarSimulationOptions o;
    o.a = a;
    o.sigma_w = 1.0;
    o.sigma_v = 1.0;
    o.num_samples = 200000;
    o.num_trials = 5;
    o.initial_condition = InitialCondition::kStationary;
    o.seed = 17;
    const auto trials = SimulateScalarSystem(o);
    double r[3] = {0, 0, 0};
    for (const M& z : trials) {
      const Eigen::VectorXd x = z.col(0);
      const long n = x.size();
      for (int k = 0; k < 3; ++k) r[k] += x.tail(n - k).dot(x.head(n - k)) / (n - k) / trials.size();
    }
    EXPECT_NEAR(r[1] / r[0], a / (1.0 + (1.0 - a * a)), 0.01) << a;
    EXPECT_NEAR(r[2] / r[1], a, 0.01 + (a < 0.5 ? 0.01 : 0.0)) << a;
    EXPECT_NEAR(r[0], 1.0 / (1.0 - a * a) + 1.0, 0.05 * r[0]) << a;
  }
}

TEST(ScalarSimulatorTest, StationaryStartHasStationaryVariance) {
  ScalarSimulationOptions o;
  o.a = 0.95;
  o.num_samples = 1;
  o.num_trials = 20000;
  o.initial_condition = InitialCondition::kStationary;
  const auto trials = SimulateScalarSystem(o);
  double s2 = 0;
  for (const M& z : trials) s2 += z(0, 0) * z(0, 0);
  s2 /= trials.size();
  const double p = 1.0 / (1.0 - 0.95 * 0.95);
  EXPECT_NEAR(s2, p, 5 * p * std::sqrt(2.0 / trials.size()));
  o.initial_condition = InitialCondition::kZero;
  EXPECT_EQ(SimulateScalarSystem(o)[0](0, 0), 0.0);
}

TEST(ScalarSimulatorTest, RejectsInvalidOptions) {
  ScalarSimulationOptions o;
  o.a = 1.0;
  EXPECT_THROW(SimulateScalarSystem(o), InvalidInput);
  o = ScalarSimulationOptions{};
  o.sigma_v = -0.1;
  EXPECT_THROW(SimulateScalarSystem(o), InvalidInput);
  o = ScalarSimulationOptions{};
  o.num_trials = 0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("num_trials"), std::string::npos);
}

}  // namespace
}  // namespace balance::control
