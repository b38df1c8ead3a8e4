// Joint torques (eqs. 11-13) and the steady-state estimator (App. A,
// Sec. V-E).
#include <cmath>
#include <numbers>
#include <iostream>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/angles.h"
#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/control/lyapunov.h"
#include "core/strategy/estimator.h"
#include "core/strategy/gains.h"
#include "core/strategy/joint_torques.h"
#include "tests/strategy/three_link_body.h"

namespace balance::strategy {
namespace {

using testing::MakeThreeLinkModel;

// Independent check of eq. (13): simulate the full 6-state model (11) under
// the computed torques. The knee must stay straight and the ankle/hip
// motion must equal the reduced closed loop of eq. (8).
TEST(JointTorques, FullModelUnderTorquesReproducesReducedLoopWithStraightKnee) {
  const StrategySpace space = MakeStrategySpace();
  const ThreeLinkModel model = MakeThreeLinkModel();
  const StrategyGains g = ComputeStrategyGains(space, 0.99, 1.5);
  const Matrix36 G = JointTorqueFeedback(model, space, g.K_r);
  const Matrix6 A_full = model.A_m - model.B_m * G;
  const Eigen::Matrix4d A_reduced = space.A_r - space.B_r * g.K_r;
  Eigen::Vector4d x_r0(5.0 * kDegree, 10.0 * kDegree, 0.0, 0.0);
  for (double t : {0.1, 0.5, 1.0, 2.0}) {
    const Vector6 x_m = (A_full * t).exp() * ExpandStateWithKnee(x_r0);
    const Eigen::Vector4d x_r = (A_reduced * t).exp() * x_r0;
    EXPECT_NEAR(x_m(1), 0.0, 1e-12);  // knee angle
    EXPECT_NEAR(x_m(4), 0.0, 1e-12);  // knee rate
    EXPECT_LT((ExpandStateWithKnee(x_r) - x_m).norm(), 1e-11) << t;
  }
  // Accelerations from (11) with these torques are b u_r (eq. 12).
  const Eigen::Vector4d x_r(0.05, -0.02, 0.1, 0.3);
  const Eigen::Vector3d u_m = JointTorques(model, space, g.K_r, x_r);
  const Vector6 xdot = model.A_m * ExpandStateWithKnee(x_r) + model.B_m * u_m;
  const Eigen::Vector3d expected = space.basis * (-g.K_r * x_r);
  EXPECT_LT((xdot.tail<3>() - expected).norm(), 1e-10 * expected.norm());
  // Trajectory form agrees sample by sample; zero state needs zero torque.
  Eigen::MatrixXd states(2, 4);
  states << x_r.transpose(), Eigen::RowVector4d::Zero();
  const Eigen::MatrixXd torques = JointTorqueTrajectory(model, space, g.K_r, states);
  EXPECT_LT((torques.row(0).transpose() - u_m).norm(), 1e-12 * u_m.norm());
  EXPECT_TRUE(torques.row(1).isZero(0.0));
  EXPECT_EQ(ExpandGainsWithKnee(g.K_r).col(1), Eigen::Vector2d::Zero());
}

TEST(JointTorques, RejectsSingularModel) {
  const StrategySpace space = MakeStrategySpace();
  ThreeLinkModel model = MakeThreeLinkModel();
  model.B_m.row(4).setZero();
  EXPECT_THROW(JointTorqueFeedback(model, space, Matrix24::Ones()), InvalidInput);
  model = MakeThreeLinkModel();
  model.A_m(3, 0) = NAN;
  EXPECT_THROW(JointTorqueFeedback(model, space, Matrix24::Ones()), InvalidInput);
  EXPECT_THROW(JointTorqueTrajectory(MakeThreeLinkModel(), space, Matrix24::Ones(),
                                     Eigen::MatrixXd::Zero(3, 3)),
               InvalidInput);
}

// Strategy model with angle sensors (ankle, hip) and a vestibular-like
// trunk-angle-rate sensor; process noise on the accelerations.
EstimatorModel MakeSensorModel() {
  const StrategySpace space = MakeStrategySpace();
  EstimatorModel model;
  model.A = space.A_r;
  model.B = space.B_r;
  model.C.resize(3, 4);
  model.C << 1, 0, 0, 0,  //
      0, 1, 0, 0,         //
      0, 0, 1, 1;         // trunk rate = ankle + hip rates
  model.D = Eigen::MatrixXd::Zero(3, 2);
  model.W = Eigen::Matrix4d::Zero();
  model.W.bottomRightCorner<2, 2>() << 0.5, 0.1, 0.1, 2.0;
  model.V = Eigen::Vector3d(1e-4, 2e-4, 1e-3).asDiagonal();
  return model;
}

TEST(Estimator, ContinuousGainSolvesFilterRiccatiAndIsOptimal) {
  const EstimatorModel model = MakeSensorModel();
  const KalmanFilterSolution kf = SteadyStateKalmanFilter(model);
  const Eigen::MatrixXd& P = kf.covariance;
  // Filter ARE, written out here (not the control module's residual).
  const Eigen::MatrixXd res = model.A * P + P * model.A.transpose() -
                              P * model.C.transpose() * model.V.inverse() * model.C * P + model.W;
  EXPECT_LT(res.norm() / P.norm(), 1e-10);
  EXPECT_LT((kf.gain - P * model.C.transpose() * model.V.inverse()).norm(), 1e-10 * kf.gain.norm());
  EXPECT_LT(Eigen::EigenSolver<Eigen::MatrixXd>(kf.estimator_A).eigenvalues().real().maxCoeff(), 0.0);
  // The error e = x - x_hat obeys e' = (A - L C) e + w - L v, whose
  // stationary covariance (Lyapunov) must be P for the optimal L and larger
  // in trace for any other L.
  auto error_covariance = [&](const Eigen::MatrixXd& L) {
    const Eigen::MatrixXd F = model.A - L * model.C;
    return control::SolveContinuousLyapunov(F.transpose(), model.W + L * model.V * L.transpose());
  };
  EXPECT_LT((error_covariance(kf.gain) - P).norm(), 1e-9 * P.norm());
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::MatrixXd dL = kf.gain.unaryExpr([&](double v) { return 0.05 * v * normal(rng); });
    EXPECT_GT(error_covariance(kf.gain + dL).trace(), P.trace());
  }
  // D enters only the estimator input matrix.
  EXPECT_EQ(kf.estimator_B.cols(), 5);
  EXPECT_LT((kf.estimator_B.leftCols(2) - model.B).norm(), 1e-15);
}

// "How much worse does balance get if a sensor is noisier" (Sec. V-E): a
// larger V gives a larger covariance in the Loewner order.
TEST(Estimator, NoisierSensorIncreasesPredictedCovariance) {
  EstimatorModel model = MakeSensorModel();
  const Eigen::MatrixXd P1 = SteadyStateKalmanFilter(model).covariance;
  model.V(2, 2) *= 10.0;  // trunk-rate sensor 10x noisier
  const Eigen::MatrixXd P2 = SteadyStateKalmanFilter(model).covariance;
  const Eigen::MatrixXd P_increase = P2 - P1;
  const Eigen::VectorXd diff_eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P_increase).eigenvalues();
  EXPECT_GT(diff_eig.minCoeff(), -1e-12 * P1.norm());
  EXPECT_GT(P2(2, 2), 1.05 * P1(2, 2));  // velocity uncertainty grows
}

// The sampled-data filter (DARE dual) converges to the continuous filter
// (CARE dual) as dt -> 0. For x' = w, y = x + v the DARE gives exactly
// P(dt) = sqrt(q r) + q dt / 2 + O(dt^2): the gap is first order, so halving
// dt must halve it (ratio 0.5 +- 0.1) and Richardson extrapolation
// 2 P(dt/2) - P(dt) must remove most of it (< 1/4 of the smallest gap).
TEST(Estimator, DiscreteDualConvergesToContinuousDual) {
  const EstimatorModel model = MakeSensorModel();
  const Eigen::MatrixXd Pc = SteadyStateKalmanFilter(model).covariance;
  std::vector<Eigen::MatrixXd> Pd;
  std::vector<double> gaps;
  for (double dt : {4e-3, 2e-3, 1e-3}) {
    const SampledNoiseModel s = SampleNoiseModel(model.A, model.W, model.V, dt);
    const DiscreteKalmanFilterSolution d = SteadyStateDiscreteKalmanFilter(s.A, model.C, s.W, s.V);
    // DARE fixed point, written out here.
    const Eigen::MatrixXd& P = d.predicted_covariance;
    const Eigen::MatrixXd Sinv = (model.C * P * model.C.transpose() + s.V).inverse();
    const Eigen::MatrixXd res = s.A * P * s.A.transpose() -
                                s.A * P * model.C.transpose() * Sinv * model.C * P * s.A.transpose() +
                                s.W - P;
    EXPECT_LT(res.norm() / P.norm(), 1e-10);
    EXPECT_LT((d.filter_gain - P * model.C.transpose() * Sinv).norm(), 1e-10 * d.filter_gain.norm());
    Pd.push_back(P);
    gaps.push_back((P - Pc).norm() / Pc.norm());
  }
  EXPECT_NEAR(gaps[1] / gaps[0], 0.5, 0.1);
  EXPECT_NEAR(gaps[2] / gaps[1], 0.5, 0.1);
  const double extrapolated = (2.0 * Pd[2] - Pd[1] - Pc).norm() / Pc.norm();
  EXPECT_LT(extrapolated, 0.25 * gaps[2]);
  std::cout << "DARE-CARE relative gap at dt=1e-3: " << gaps[2]
            << ", after Richardson: " << extrapolated << "\n";
}

// Monte-Carlo: run the actual discrete filter on simulated noisy data; the
// sample covariance of the one-step prediction error over N independent
// replicas must match the predicted P. For Gaussian e, the sample
// covariance entry has variance (P_ij^2 + P_ii P_jj) / N; we allow 4.5
// standard errors per entry (10 distinct entries: family-wise false alarm
// < 1e-4). The fixed seed makes the outcome deterministic.
TEST(Estimator, MonteCarloCovarianceMatchesPrediction) {
  const EstimatorModel model = MakeSensorModel();
  const double dt = 0.01;
  const SampledNoiseModel s = SampleNoiseModel(model.A, model.W, model.V, dt);
  const DiscreteKalmanFilterSolution d = SteadyStateDiscreteKalmanFilter(s.A, model.C, s.W, s.V);
  // W is singular (no noise on positions): factor its non-zero block.
  Eigen::Matrix4d w_factor = Eigen::Matrix4d::Zero();
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s.W);
    w_factor = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  const Eigen::Vector3d v_sd = s.V.diagonal().cwiseSqrt();
  const int replicas = 6000, steps = 400;  // 400 steps = 4 s >> filter time constant (< 0.2 s)
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal;
  Eigen::Matrix4d sum = Eigen::Matrix4d::Zero();
  const Eigen::Matrix4d A = s.A;
  const Eigen::Matrix<double, 4, 3> K = d.predictor_gain;
  const Eigen::Matrix<double, 3, 4> C = model.C;
  for (int r = 0; r < replicas; ++r) {
    Eigen::Vector4d x = Eigen::Vector4d::Zero(), xhat = Eigen::Vector4d::Zero();
    for (int k = 0; k < steps; ++k) {
      Eigen::Vector3d v;
      for (int i = 0; i < 3; ++i) v(i) = v_sd(i) * normal(rng);
      const Eigen::Vector3d y = C * x + v;
      xhat = A * xhat + K * (y - C * xhat);  // x_hat_{k+1|k}
      Eigen::Vector4d w;
      for (int i = 0; i < 4; ++i) w(i) = normal(rng);
      x = A * x + w_factor * w;
    }
    const Eigen::Vector4d e = x - xhat;
    sum += e * e.transpose();
  }
  const Eigen::Matrix4d sample = sum / replicas;
  const Eigen::MatrixXd& P = d.predicted_covariance;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j <= i; ++j) {
      const double se = std::sqrt((P(i, j) * P(i, j) + P(i, i) * P(j, j)) / replicas);
      EXPECT_NEAR(sample(i, j), P(i, j), 4.5 * se) << i << "," << j;
    }
  }
}

TEST(Estimator, SensorAugmentationFollowsA2) {
  const StrategySpace space = MakeStrategySpace();
  // First-order sensor lag on the two angles: x_s' = -5 x_s + 5 theta.
  Eigen::MatrixXd A_s = -5.0 * Eigen::Matrix2d::Identity();
  Eigen::MatrixXd B_s = Eigen::MatrixXd::Zero(2, 4);
  B_s.leftCols(2) = 5.0 * Eigen::Matrix2d::Identity();
  Eigen::MatrixXd C_s = Eigen::Matrix2d::Identity();
  Eigen::MatrixXd D_s = Eigen::MatrixXd::Zero(2, 4);
  D_s(1, 3) = 1.0;  // plus a direct hip-rate channel
  const SensorAugmentedSystem sys = AugmentWithSensorDynamics(space.A_r, space.B_r, A_s, B_s, C_s, D_s);
  ASSERT_EQ(sys.A.rows(), 6);
  EXPECT_EQ(sys.A.topLeftCorner(4, 4), Eigen::MatrixXd(space.A_r));
  EXPECT_EQ(sys.A.bottomLeftCorner(2, 4), B_s);
  EXPECT_EQ(sys.A.bottomRightCorner(2, 2), A_s);
  EXPECT_TRUE(sys.A.topRightCorner(4, 2).isZero(0.0));
  EXPECT_EQ(sys.B.topRows(4), Eigen::MatrixXd(space.B_r));
  EXPECT_TRUE(sys.B.bottomRows(2).isZero(0.0));
  EXPECT_EQ(sys.C.leftCols(4), D_s);
  EXPECT_EQ(sys.C.rightCols(2), C_s);
  EXPECT_TRUE(sys.D.isZero(0.0));
  EXPECT_THROW(AugmentWithSensorDynamics(space.A_r, space.B_r, A_s, B_s.leftCols(3), C_s, D_s),
               InvalidInput);
}

TEST(Estimator, RejectsBadNoiseModels) {
  EstimatorModel model = MakeSensorModel();
  model.V(0, 0) = -1.0;
  try {
    SteadyStateKalmanFilter(model);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("V must be positive definite"), std::string::npos);
  }
  model = MakeSensorModel();
  model.W(0, 1) = 1.0;  // asymmetric
  EXPECT_THROW(SteadyStateKalmanFilter(model), InvalidInput);
  model = MakeSensorModel();
  model.D = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_THROW(SteadyStateKalmanFilter(model), InvalidInput);
  model = MakeSensorModel();
  model.C(0, 0) = INFINITY;
  EXPECT_THROW(SteadyStateKalmanFilter(model), InvalidInput);
  EXPECT_THROW(SampleNoiseModel(model.A, model.W, model.V, 0.0), InvalidInput);
}

}  // namespace
}  // namespace balance::strategy
