// Kuo 1995 over the API beyond the gains: joint torques (eqs. 11-13), the
// steady-state Kalman-Bucy estimator (App. A.B) and the (mu, sigma) fit
// (Sec. IV-E) - on both transports with byte-identical answers (the cache is
// bypassed so that each transport computes), each checked against an
// independent relation, and every error naming its field path.
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/eigen_decompositions.h"
#include "core/strategy/gains.h"
#include "core/strategy/joint_torques.h"
#include "core/strategy/response.h"
#include "core/strategy/strategy_space.h"
#include "server/service/validation.h"
#include "server/transport/json_codec.h"
#include "tests/e2e/both_transports_fixture.h"
#include "tests/e2e/strategy_requests.h"
#include "tests/e2e/test_server.h"
#include "tests/strategy/three_link_body.h"
#include "core/common/angles.h"
#include "tests/e2e/matrix_message.h"

namespace balance::e2e {
namespace {

using Stub = balance::v1::BalanceService::Stub;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr const char* kAnalyze = "/v1:analyzeStrategies";
constexpr const char* kFit = "/v1:fitStrategyObjectives";

Eigen::MatrixXd Mat(const balance::v1::Matrix& m) {
  return Eigen::Map<const RowMatrix>(m.data().data(), m.rows(), m.cols());
}

// Strategy basis b of eq. (4), typed from the paper (not taken from core).
Eigen::Matrix<double, 3, 2> PaperBasis() {
  Eigen::Matrix<double, 3, 2> b;
  b << 1.0, -7.7, 0.0, 0.0, 0.0, 24.5;
  return b;
}

// The three-link body of tests/strategy (a fixture: the checks below hold
// for any invertible body).
balance::strategy::ThreeLinkModel MakeBody() {
  return balance::strategy::testing::MakeThreeLinkModel();
}

class StrategyE2e : public BothTransportsTest {
 protected:
  void SetUp() override {
    BothTransportsTest::SetUp();
  }
};

balance::v1::AnalyzeStrategiesRequest Analysis(double mu, double sigma, double dt) {
  balance::v1::AnalyzeStrategiesRequest r = KuoFigure78Request(mu, sigma, 3.0);
  r.set_sample_period_s(dt);
  r.mutable_options()->set_bypass_cache(true);  // each transport computes
  return r;
}

balance::v1::AnalyzeStrategiesRequest WithTorques(balance::v1::AnalyzeStrategiesRequest r) {
  const balance::strategy::ThreeLinkModel body = MakeBody();
  r.set_include_joint_torques(true);
  *r.mutable_body_model()->mutable_state_matrix() = ToMatrixMessage(body.A_m);
  *r.mutable_body_model()->mutable_input_matrix() = ToMatrixMessage(body.B_m);
  return r;
}

// Ankle angle, hip angle and trunk angular rate (= ankle + hip rates)
// sensors; process noise on both accelerations.
balance::v1::KalmanEstimatorRequest Sensors() {
  Eigen::MatrixXd C(3, 4);
  C << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1;
  Eigen::Matrix4d W = Eigen::Matrix4d::Zero();
  W.bottomRightCorner<2, 2>() << 0.5, 0.1, 0.1, 2.0;
  const Eigen::Matrix3d V = Eigen::Vector3d(1e-4, 2e-4, 1e-3).asDiagonal();
  balance::v1::KalmanEstimatorRequest e;
  *e.mutable_output_matrix() = ToMatrixMessage(C);
  *e.mutable_process_noise_psd() = ToMatrixMessage(W);
  *e.mutable_sensor_noise_psd() = ToMatrixMessage(V);
  return e;
}

TEST_F(StrategyE2e, JointTorquesMoveTheBodyAlongTheResponseWithTheKneeStraight) {
  const double mu = 0.99, sigma = 2.0, h = 0.001;
  const auto out = Both(&Stub::AnalyzeStrategies, kAnalyze, WithTorques(Analysis(mu, sigma, h)));
  const balance::strategy::ThreeLinkModel body = MakeBody();
  const Eigen::MatrixXd K_r = Mat(out.gain());
  ASSERT_EQ(K_r.rows(), 2);
  ASSERT_EQ(K_r.cols(), 4);
  const auto& rec = out.joint_torques();
  ASSERT_EQ(rec.channel_count(), 3u);
  ASSERT_EQ(rec.channel_names_size(), 3);
  EXPECT_EQ(rec.channel_names(0), "T_ank");
  EXPECT_EQ(rec.channel_names(1), "T_kne");
  EXPECT_EQ(rec.channel_names(2), "T_hip");
  EXPECT_EQ(rec.channel_units(0), "N*m");
  EXPECT_EQ(rec.sample_period_s(), h);
  ASSERT_EQ(rec.trials_size(), 1);
  ASSERT_EQ(out.response().trials_size(), 1);
  const Eigen::MatrixXd T = server::TrialMatrix(rec, 0);
  const Eigen::MatrixXd theta = server::TrialMatrix(out.response(), 0);
  ASSERT_EQ(T.rows(), theta.rows());
  ASSERT_GT(T.rows(), 100);
  const double T_peak = T.cwiseAbs().maxCoeff();
  ASSERT_GT(T_peak, 1.0);  // N*m: tens of N*m for a 73 kg body at 5-10 deg

  // 1. G against eq. (13) rebuilt in the test from the paper's b (eq. 4):
  // G = B_m2^-1 (b K_r^(3) + A_m2), K_r^(3) = K_r with zero knee columns.
  Eigen::Matrix<double, 2, 6> K3 = Eigen::Matrix<double, 2, 6>::Zero();
  K3.col(0) = K_r.col(0);
  K3.col(2) = K_r.col(1);
  K3.col(3) = K_r.col(2);
  K3.col(5) = K_r.col(3);
  const Eigen::Matrix3d B_m2 = body.B_m.bottomRows<3>();
  const Eigen::Matrix<double, 3, 6> G_expected =
      B_m2.lu().solve(PaperBasis() * K3 + body.A_m.bottomRows<3>());
  const Eigen::MatrixXd G = Mat(out.torque_feedback());
  ASSERT_EQ(G.rows(), 3);
  ASSERT_EQ(G.cols(), 6);
  // Both sides are one 3x3 solve of the same well-conditioned matrices:
  // agreement to rounding (1e-12 relative).
  EXPECT_LT((G - G_expected).norm(), 1e-12 * G_expected.norm());

  // 2. Same torques as core JointTorqueTrajectory called here on core's own
  // response (same algorithm; the server is built -O2, this test -O0, so
  // allow rounding: 1e-9 of the peak).
  const strategy::StrategySpace space = strategy::MakeStrategySpace();
  const strategy::StrategyGains g = strategy::ComputeStrategyGains(space, mu, sigma);
  EXPECT_LT((g.K_r - K_r).norm(), 1e-12 * K_r.norm());
  strategy::ResponseOptions ro;
  ro.duration = 3.0;
  ro.time_step = h;
  const strategy::Response resp = strategy::SimulateResponse(
      space, g.K_r, Eigen::Vector2d(5 * kDegree, 10 * kDegree), Eigen::Vector2d(-0.98, -0.23), ro);
  strategy::ThreeLinkModel model{body.A_m, body.B_m};
  const Eigen::MatrixXd T_core = strategy::JointTorqueTrajectory(model, space, g.K_r, resp.states);
  ASSERT_EQ(T_core.rows(), T.rows());
  EXPECT_LT((T_core - T).cwiseAbs().maxCoeff(), 1e-9 * T_peak);

  // 3. Inverse dynamics from the returned angles alone (independent of K_r
  // and of G): central differences give theta', theta'' and eq. (11) gives
  // the torques that produce them, u = B_m2^-1 (theta''(3) - A_m2 x_m),
  // with the knee at rest. The response is a sum of modes e^{lambda t}, so
  // the O(h^2) difference error is ~ (|lambda|_max h)^2 / 6 of the signal;
  // with |lambda|_max < 5 s^-1 here (checked; 2.5 s^-1) and h = 1 ms that
  // is < 4e-6 of the peak torque; rounding in the second difference is
  // eps |theta| / h^2 ~ 1e-10 rad/s^2. Measured 1e-7; tolerance 1e-5.
  const Eigen::Matrix4d A_cl = space.A_r - space.B_r * K_r;
  EXPECT_LT(A_cl.eigenvalues().cwiseAbs().maxCoeff(), 5.0);
  double worst = 0.0;
  for (Eigen::Index k = 1; k + 1 < theta.rows(); ++k) {
    const Eigen::Vector2d rate = (theta.row(k + 1) - theta.row(k - 1)).transpose() / (2 * h);
    const Eigen::Vector2d acc =
        (theta.row(k + 1) - 2 * theta.row(k) + theta.row(k - 1)).transpose() / (h * h);
    Eigen::Matrix<double, 6, 1> x_m;
    x_m << theta(k, 0), 0.0, theta(k, 1), rate(0), 0.0, rate(1);
    const Eigen::Vector3d acc3(acc(0), 0.0, acc(1));
    const Eigen::Vector3d u = B_m2.lu().solve(acc3 - body.A_m.bottomRows<3>() * x_m);
    worst = std::max(worst, (u - T.row(k).transpose()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-5 * T_peak);

  // 4. Physics (Newton on the body): the full 6-state model of eq. (11)
  // under u_m = -G x_m, from the released posture, keeps the knee straight
  // and follows the returned ankle-hip response (exact propagation with
  // expm on both sides: 1e-10 rad).
  const Eigen::Matrix<double, 6, 6> A_full = body.A_m - body.B_m * G;
  Eigen::Matrix<double, 6, 1> x0;
  x0 << 5 * kDegree, 0, 10 * kDegree, 0, 0, 0;
  for (Eigen::Index k : {Eigen::Index{0}, Eigen::Index{250}, Eigen::Index{1000},
                         Eigen::Index{2500}}) {
    ASSERT_LT(k, theta.rows());
    const Eigen::Matrix<double, 6, 1> x = (A_full * (k * h)).exp() * x0;
    EXPECT_NEAR(x(1), 0.0, 1e-10) << k;  // knee angle
    EXPECT_NEAR(x(4), 0.0, 1e-10) << k;  // knee rate
    EXPECT_NEAR(x(0), theta(k, 0), 1e-10) << k;
    EXPECT_NEAR(x(2), theta(k, 1), 1e-10) << k;
  }
}

TEST_F(StrategyE2e, KalmanEstimatorSolvesTheFilterRiccatiEquation) {
  auto request = Analysis(0.99, 1.0, 0.005);
  request.clear_initial_angles_rad();  // the estimator needs no response
  *request.mutable_estimator() = Sensors();
  const auto out = Both(&Stub::AnalyzeStrategies, kAnalyze, request);
  ASSERT_TRUE(out.has_estimator());
  const auto& e = out.estimator();
  const Eigen::MatrixXd A = Mat(e.state_matrix()), B = Mat(e.input_matrix());
  const Eigen::MatrixXd C = Mat(request.estimator().output_matrix());
  const Eigen::MatrixXd W = Mat(request.estimator().process_noise_psd());
  const Eigen::MatrixXd V = Mat(request.estimator().sensor_noise_psd());
  // The model the server used is eq. (8) with the paper's b: A_r = [0 I; 0 0],
  // B_r = [0; B_r2], B_r2 = ankle and hip rows of b (eq. 10).
  Eigen::Matrix4d A_r = Eigen::Matrix4d::Zero();
  A_r.topRightCorner<2, 2>().setIdentity();
  Eigen::Matrix<double, 4, 2> B_r = Eigen::Matrix<double, 4, 2>::Zero();
  B_r.row(2) = PaperBasis().row(0);
  B_r.row(3) = PaperBasis().row(2);
  ASSERT_EQ(A.rows(), 4);
  ASSERT_EQ(B.cols(), 2);
  EXPECT_TRUE(A == Eigen::MatrixXd(A_r)) << A;
  EXPECT_TRUE(B == Eigen::MatrixXd(B_r)) << B;

  const Eigen::MatrixXd P = Mat(e.covariance()), L = Mat(e.gain());
  ASSERT_EQ(P.rows(), 4);
  ASSERT_EQ(L.rows(), 4);
  ASSERT_EQ(L.cols(), 3);
  EXPECT_LT((P - P.transpose()).norm(), 1e-14 * P.norm());
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(P).info(), Eigen::Success);  // P > 0
  // Filter Riccati equation A P + P A' - P C' V^-1 C P + W = 0 evaluated
  // here from the returned P (doubles survive JSON exactly). The CARE solve
  // reports ~1e-15 (relative_residual); 1e-10 relative to the size of the
  // terms leaves room for the conditioning of P's small entries.
  const Eigen::MatrixXd Vinv = V.inverse();
  const Eigen::MatrixXd quad = P * C.transpose() * Vinv * C * P;
  const Eigen::MatrixXd residual = A * P + P * A.transpose() - quad + W;
  const double scale = (A * P).norm() + (P * A.transpose()).norm() + quad.norm() + W.norm();
  EXPECT_LT(residual.norm(), 1e-10 * scale);
  EXPECT_LT(e.relative_residual(), 1e-10);
  // L = P C' V^-1 and the estimator x_hat' = (A - L C) x_hat + [B, L] [u; y].
  const Eigen::MatrixXd L_expected = P * C.transpose() * Vinv;
  EXPECT_LT((L - L_expected).norm(), 1e-12 * L_expected.norm());
  const Eigen::MatrixXd Ae = Mat(e.estimator_state_matrix());
  EXPECT_LT((Ae - (A - L * C)).norm(), 1e-12 * Ae.norm());
  const Eigen::MatrixXd Be = Mat(e.estimator_input_matrix());
  ASSERT_EQ(Be.cols(), 5);
  EXPECT_LT((Be.leftCols(2) - B).norm(), 1e-12 * B.norm());  // D = 0
  EXPECT_TRUE(Be.rightCols(3) == L);
  // Stabilizing solution: the error dynamics A - L C are Hurwitz.
  EXPECT_LT(Ae.eigenvalues().real().maxCoeff(), 0.0);

  // Scaling both PSDs by alpha scales P by alpha and leaves L unchanged
  // (substitute alpha P into the Riccati equation); a feed-through D
  // changes only the first block of estimator_input_matrix to B - L D.
  const double alpha = 4.0;
  auto scaled = request;
  *scaled.mutable_estimator()->mutable_process_noise_psd() = ToMatrixMessage(alpha * W);
  *scaled.mutable_estimator()->mutable_sensor_noise_psd() = ToMatrixMessage(alpha * V);
  Eigen::MatrixXd D(3, 2);
  D << 0.0, 0.0, 0.0, 0.0, 0.3, -0.2;
  *scaled.mutable_estimator()->mutable_feedthrough_matrix() = ToMatrixMessage(D);
  const auto s = Both(&Stub::AnalyzeStrategies, kAnalyze, scaled).estimator();
  EXPECT_LT((Mat(s.covariance()) - alpha * P).norm(), 1e-9 * alpha * P.norm());
  EXPECT_LT((Mat(s.gain()) - L).norm(), 1e-9 * L.norm());
  const Eigen::MatrixXd Bs = Mat(s.estimator_input_matrix());
  EXPECT_LT((Bs.leftCols(2) - (B - Mat(s.gain()) * D)).norm(), 1e-12 * B.norm());
}

// Sensor dynamics (eqs. A.1-A.2): both angle sensors behind 50 ms
// first-order lags. The server's model is the augmented [A_r 0; B_s A_s],
// [B_r; 0] built here; its P solves the filter Riccati equation with
// C = [D_s C_s], and the error dynamics A - L C are stable.
TEST_F(StrategyE2e, KalmanEstimatorWithSensorDynamicsUsesTheAugmentedModel) {
  auto request = Analysis(0.99, 1.0, 0.005);
  request.clear_initial_angles_rad();
  const double lag = 0.05;
  Eigen::MatrixXd A_s = -Eigen::MatrixXd::Identity(2, 2) / lag;
  Eigen::MatrixXd B_s = Eigen::MatrixXd::Zero(2, 4);
  B_s(0, 0) = B_s(1, 1) = 1.0 / lag;
  const Eigen::MatrixXd C_s = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(6, 6);
  W.block<2, 2>(2, 2) << 0.5, 0.1, 0.1, 2.0;
  const Eigen::MatrixXd V = Eigen::Vector2d(1e-4, 2e-4).asDiagonal();
  auto* e = request.mutable_estimator();
  *e->mutable_sensor_dynamics()->mutable_state_matrix() = ToMatrixMessage(A_s);
  *e->mutable_sensor_dynamics()->mutable_input_matrix() = ToMatrixMessage(B_s);
  *e->mutable_sensor_dynamics()->mutable_output_matrix() = ToMatrixMessage(C_s);
  *e->mutable_process_noise_psd() = ToMatrixMessage(W);
  *e->mutable_sensor_noise_psd() = ToMatrixMessage(V);
  const auto out = Both(&Stub::AnalyzeStrategies, kAnalyze, request).estimator();
  const Eigen::MatrixXd A = Mat(out.state_matrix()), B = Mat(out.input_matrix());
  ASSERT_EQ(A.rows(), 6);
  Eigen::MatrixXd A_expected = Eigen::MatrixXd::Zero(6, 6);
  A_expected.block<2, 2>(0, 2).setIdentity();
  A_expected.block<2, 4>(4, 0) = B_s;
  A_expected.block<2, 2>(4, 4) = A_s;
  EXPECT_TRUE(A == A_expected) << A;
  Eigen::MatrixXd B_expected = Eigen::MatrixXd::Zero(6, 2);
  B_expected.row(2) = PaperBasis().row(0);
  B_expected.row(3) = PaperBasis().row(2);
  EXPECT_TRUE(B == B_expected) << B;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(2, 6);
  C.rightCols(2) = C_s;  // [D_s C_s] with D_s = 0
  const Eigen::MatrixXd P = Mat(out.covariance()), L = Mat(out.gain());
  ASSERT_EQ(P.rows(), 6);
  const Eigen::MatrixXd quad = P * C.transpose() * V.inverse() * C * P;
  const Eigen::MatrixXd residual = A * P + P * A.transpose() - quad + W;
  const double scale = 2 * (A * P).norm() + quad.norm() + W.norm();
  EXPECT_LT(residual.norm(), 1e-10 * scale);
  EXPECT_LT((L - P * C.transpose() * V.inverse()).norm(), 1e-9 * L.norm());
  EXPECT_LT((A - L * C).eigenvalues().real().maxCoeff(), 0.0);

  auto both = request;
  *both.mutable_estimator()->mutable_output_matrix() = ToMatrixMessage(Eigen::MatrixXd::Identity(4, 4));
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, both, "estimator.output_matrix");
  auto small_w = request;
  *small_w.mutable_estimator()->mutable_process_noise_psd() = ToMatrixMessage(Eigen::MatrixXd::Identity(4, 4));
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, small_w, "estimator.process_noise_psd");
}

// The sampled filter: A_d = expm(A_r T) exactly (A_r^2 = 0, so expm is
// I + A_r T), W_d by the closed form of int_0^T expm(A s) W expm(A' s) ds
// for this nilpotent A, V_d = V / T; the returned P solves the DARE
// evaluated here; and as T -> 0 the predicted covariance tends to the
// continuous P (the discrete filter converges to Kalman-Bucy; error O(T)).
TEST_F(StrategyE2e, DiscreteKalmanFilterSolvesTheSampledDare) {
  auto request = Analysis(0.99, 1.0, 0.005);
  request.clear_initial_angles_rad();
  *request.mutable_estimator() = Sensors();
  const double T = 0.01;
  request.mutable_estimator()->set_sample_period_s(T);
  const auto out = Both(&Stub::AnalyzeStrategies, kAnalyze, request).estimator();
  ASSERT_TRUE(out.has_discrete());
  const auto& d = out.discrete();
  const Eigen::MatrixXd A = Mat(out.state_matrix());
  const Eigen::MatrixXd C = Mat(request.estimator().output_matrix());
  const Eigen::MatrixXd W = Mat(request.estimator().process_noise_psd());
  const Eigen::MatrixXd V = Mat(request.estimator().sensor_noise_psd());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(4, 4);
  const Eigen::MatrixXd Ad = Mat(d.state_matrix());
  EXPECT_LT((Ad - (I + A * T)).norm(), 1e-14);
  // expm(A s) = I + A s: W_d = W T + (A W + W A') T^2/2 + A W A' T^3/3.
  const Eigen::MatrixXd Wd_expected =
      W * T + (A * W + W * A.transpose()) * T * T / 2 + A * W * A.transpose() * T * T * T / 3;
  EXPECT_LT((Mat(d.process_noise_covariance()) - Wd_expected).norm(), 1e-12 * Wd_expected.norm());
  EXPECT_LT((Mat(d.sensor_noise_covariance()) - V / T).norm(), 1e-12 * (V / T).norm());

  const Eigen::MatrixXd P = Mat(d.predicted_covariance());
  const Eigen::MatrixXd Wd = Mat(d.process_noise_covariance());
  const Eigen::MatrixXd Vd = Mat(d.sensor_noise_covariance());
  const Eigen::MatrixXd S = C * P * C.transpose() + Vd;
  EXPECT_LT((Mat(d.innovation_covariance()) - S).norm(), 1e-10 * S.norm());
  const Eigen::MatrixXd M = P * C.transpose() * S.inverse();
  EXPECT_LT((Mat(d.filter_gain()) - M).norm(), 1e-9 * M.norm());
  EXPECT_LT((Mat(d.predictor_gain()) - Ad * M).norm(), 1e-9 * (Ad * M).norm());
  // DARE residual relative to its terms (the solver reports ~1e-15).
  const Eigen::MatrixXd quad = Ad * P * C.transpose() * S.inverse() * C * P * Ad.transpose();
  const Eigen::MatrixXd residual = Ad * P * Ad.transpose() - quad + Wd - P;
  EXPECT_LT(residual.norm(), 1e-9 * ((Ad * P * Ad.transpose()).norm() + quad.norm() + Wd.norm()));
  EXPECT_LT((Mat(d.filtered_covariance()) - (P - M * C * P)).norm(), 1e-9 * P.norm());
  // Convergence to Kalman-Bucy: error shrinks ~linearly with T.
  auto gap = [&](double period) {
    auto r = request;
    r.mutable_estimator()->set_sample_period_s(period);
    r.mutable_options()->set_bypass_cache(true);
    grpc::ClientContext ctx;
    balance::v1::AnalyzeStrategiesResponse resp;
    EXPECT_TRUE(stub_->AnalyzeStrategies(&ctx, r, &resp).ok());
    const Eigen::MatrixXd Pc = Mat(resp.estimator().covariance());
    return (Mat(resp.estimator().discrete().predicted_covariance()) - Pc).norm() / Pc.norm();
  };
  const double g1 = gap(1e-3), g2 = gap(1e-4);
  EXPECT_LT(g1, 0.05);
  EXPECT_LT(g2, 0.3 * g1);  // O(T): a tenfold smaller T cuts the gap >= 3x

  auto bad = request;
  bad.mutable_estimator()->set_sample_period_s(2.0);
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, bad, "estimator.sample_period_s");
}

TEST_F(StrategyE2e, FitRecoversTheObjectiveOfAnAnalyzedResponse) {
  // Off the multi-start grid (mu 0.985, sigma 2.5) and with phi != 0, so
  // the fit must move and phi must reach the model on both methods.
  const double mu = 0.985, sigma = 2.5, phi = 0.1;
  auto analysis = Analysis(mu, sigma, 0.01);
  analysis.set_phi_rad(phi);
  const auto truth = Both(&Stub::AnalyzeStrategies, kAnalyze, analysis);
  ASSERT_EQ(truth.response().trials_size(), 1);

  balance::v1::FitStrategyObjectivesRequest fit;
  *fit.mutable_recording() = truth.response();  // theta_ank, theta_hip, rad
  fit.set_phi_rad(phi);
  fit.mutable_options()->set_bypass_cache(true);
  const auto out = Both(&Stub::FitStrategyObjectives, kFit, fit);
  // Noise-free data made by the same forward model (exact expm propagation
  // at the same sample times): the residual vanishes at the truth, so the
  // minimizer is the truth and only Levenberg-Marquardt's stopping rule
  // (relative step 1e-12 in log(1 - mu), log sigma; cost change 1e-15)
  // and rounding limit the answer. Measured relative error 8e-14 in 1 - mu
  // and 4e-14 in sigma (4 iterations); tolerance 1e-9 relative keeps four
  // orders of margin for rounding differences, far finer than any
  // physiological resolution of (mu, sigma).
  EXPECT_TRUE(out.converged()) << out.termination();
  EXPECT_NEAR(out.mu(), mu, 1e-9 * (1 - mu));
  EXPECT_NEAR(out.sigma(), sigma, 1e-9 * sigma);
  EXPECT_LT(out.residual_rms_rad(), 1e-9);
  EXPECT_LT(out.residual_max_rad(), 1e-8);
  EXPECT_LE(out.final_cost_rad2(), out.initial_cost_rad2());
  EXPECT_GE(out.iterations(), 1u);
  ASSERT_EQ(out.initial_angles_rad_size(), 2);  // default: the first sample
  EXPECT_EQ(out.initial_angles_rad(0), truth.response().trials(0).data(0));
  EXPECT_EQ(out.initial_angles_rad(1), truth.response().trials(0).data(1));
  // K_r at the fit is the analysis gain (smooth in (mu, sigma), with
  // d K / d(1 - mu) of order K / (1 - mu): relative error ~ that of 1 - mu).
  EXPECT_LT((Mat(out.gain()) - Mat(truth.gain())).norm(), 1e-8 * Mat(truth.gain()).norm());

  // Fitting with the wrong phi cannot reproduce the response: the residual
  // (measured 0.032 rad) is far above the data's rounding (guards against
  // phi being ignored by either method).
  fit.set_phi_rad(0.0);
  const auto wrong = Both(&Stub::FitStrategyObjectives, kFit, fit);
  EXPECT_GT(wrong.residual_rms_rad(), 1e-6);
}

// The same round trip with 0.1 deg white measurement noise (fixed seed), the
// resolution of good motion capture: at the least-squares optimum the
// residual RMS estimates the noise SD (2 parameters out of 602 residuals:
// bias sqrt(600/602) - 1 = -0.2 %; sampling SD of an RMS of 602 Gaussians
// 1/sqrt(2 * 602) = 2.9 %), so it must be within 10 % (> 3 SD) of 0.1 deg;
// (mu, sigma) within core/strategy's acceptance for this noise, 5 % in
// 1 - mu and in sigma (docs/strategy.md: 0.02-0.2 % there). Measured here:
// RMS 0.970 of the noise SD, 1 - mu and sigma errors 0.12 % and 0.13 %.
TEST_F(StrategyE2e, FitOfANoisyAnalyzedResponseLeavesTheNoise) {
  const double mu = 0.99, sigma = 1.5, noise = 0.1 * kDegree;
  const auto truth = Both(&Stub::AnalyzeStrategies, kAnalyze, Analysis(mu, sigma, 0.01));
  balance::v1::FitStrategyObjectivesRequest fit;
  *fit.mutable_recording() = truth.response();
  ASSERT_EQ(fit.recording().trials(0).data_size(), 602);
  std::mt19937 rng(20261213);
  std::normal_distribution<double> gauss(0.0, noise);
  auto* data = fit.mutable_recording()->mutable_trials(0)->mutable_data();
  for (int i = 2; i < data->size(); ++i) (*data)[i] += gauss(rng);  // theta_0 exact
  fit.add_initial_angles_rad(5 * kDegree);  // the released posture is known
  fit.add_initial_angles_rad(10 * kDegree);
  fit.mutable_options()->set_bypass_cache(true);
  const auto out = Both(&Stub::FitStrategyObjectives, kFit, fit);
  EXPECT_TRUE(out.converged()) << out.termination();
  EXPECT_NEAR(out.residual_rms_rad(), noise, 0.1 * noise);
  EXPECT_NEAR(1 - out.mu(), 1 - mu, 0.05 * (1 - mu));
  EXPECT_NEAR(out.sigma(), sigma, 0.05 * sigma);
}

// Normalization fills the defaults before the cache key is taken: a fit
// without theta_0 and one that spells out the first sample share one entry,
// as do an estimator without D and one with an explicit zero D.
TEST_F(StrategyE2e, DefaultsSpelledOutHitTheSameCacheEntry) {
  const auto truth = Both(&Stub::AnalyzeStrategies, kAnalyze, Analysis(0.99, 1.5, 0.01));
  balance::v1::FitStrategyObjectivesRequest fit;
  *fit.mutable_recording() = truth.response();
  balance::v1::FitStrategyObjectivesResponse first, second;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub_->FitStrategyObjectives(&ctx, fit, &first).ok());
  }
  EXPECT_EQ(first.metadata().cache(), balance::v1::CACHE_STATUS_MISS);
  auto spelled = fit;
  spelled.add_initial_angles_rad(truth.response().trials(0).data(0));
  spelled.add_initial_angles_rad(truth.response().trials(0).data(1));
  spelled.mutable_fit()->set_initial_mu(0.99);
  spelled.mutable_fit()->set_max_iterations(100);
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub_->FitStrategyObjectives(&ctx, spelled, &second).ok());
  }
  EXPECT_EQ(second.metadata().cache(), balance::v1::CACHE_STATUS_HIT);
  EXPECT_EQ(second.mu(), first.mu());
  EXPECT_EQ(second.sigma(), first.sigma());

  auto est = Analysis(0.99, 1.0, 0.005);
  est.clear_options();
  *est.mutable_estimator() = Sensors();
  balance::v1::AnalyzeStrategiesResponse a, b;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub_->AnalyzeStrategies(&ctx, est, &a).ok());
  }
  EXPECT_EQ(a.metadata().cache(), balance::v1::CACHE_STATUS_MISS);
  *est.mutable_estimator()->mutable_feedthrough_matrix() = ToMatrixMessage(Eigen::MatrixXd::Zero(3, 2));
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub_->AnalyzeStrategies(&ctx, est, &b).ok());
  }
  EXPECT_EQ(b.metadata().cache(), balance::v1::CACHE_STATUS_HIT);
  EXPECT_EQ(b.estimator().SerializeAsString(), a.estimator().SerializeAsString());
}

TEST_F(StrategyE2e, AnalyzeStrategiesTorqueAndEstimatorErrorsNameTheField) {
  const auto good = WithTorques(Analysis(0.99, 1.0, 0.005));
  auto no_body = good;
  no_body.clear_body_model();
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, no_body, "body_model");
  auto no_angles = good;
  no_angles.clear_initial_angles_rad();
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, no_angles, "initial_angles_rad");
  auto unused_body = good;
  unused_body.set_include_joint_torques(false);
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, unused_body, "body_model");
  auto singular = good;  // B_m2 with a zero row (hip torque acts on nothing)
  Eigen::MatrixXd B = Mat(good.body_model().input_matrix());
  B.row(5).setZero();
  *singular.mutable_body_model()->mutable_input_matrix() = ToMatrixMessage(B);
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, singular, "body_model.input_matrix");
  auto wrong_shape = good;
  wrong_shape.mutable_body_model()->mutable_state_matrix()->set_rows(5);
  wrong_shape.mutable_body_model()->mutable_state_matrix()->mutable_data()->Truncate(30);
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, wrong_shape, "body_model.state_matrix");
  auto not_kinematic = good;
  not_kinematic.mutable_body_model()->mutable_state_matrix()->set_data(3, 0.5);
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, not_kinematic, "body_model.state_matrix");

  auto est = Analysis(0.99, 1.0, 0.005);
  *est.mutable_estimator() = Sensors();
  auto indefinite_v = est;
  indefinite_v.mutable_estimator()->mutable_sensor_noise_psd()->set_data(0, -1e-4);
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, indefinite_v, "estimator.sensor_noise_psd");
  auto wrong_v = est;  // p x p with p = 3 sensors
  *wrong_v.mutable_estimator()->mutable_sensor_noise_psd() = ToMatrixMessage(Eigen::Matrix2d::Identity());
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, wrong_v, "estimator.sensor_noise_psd");
  auto wrong_c = est;
  *wrong_c.mutable_estimator()->mutable_output_matrix() = ToMatrixMessage(Eigen::Matrix3d::Identity());
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, wrong_c, "estimator.output_matrix");
  auto rates_only = est;  // angles unobservable from rate sensors
  Eigen::MatrixXd C(2, 4);
  C << 0, 0, 1, 0, 0, 0, 0, 1;
  *rates_only.mutable_estimator()->mutable_output_matrix() = ToMatrixMessage(C);
  *rates_only.mutable_estimator()->mutable_sensor_noise_psd() = ToMatrixMessage(Eigen::Matrix2d::Identity());
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, rates_only, "estimator.output_matrix");
  auto no_noise = est;  // W = 0: no stabilizing filter on the double integrator
  *no_noise.mutable_estimator()->mutable_process_noise_psd() = ToMatrixMessage(Eigen::Matrix4d::Zero());
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, no_noise, "estimator.process_noise_psd");
  auto nan_w = est;
  nan_w.mutable_estimator()->mutable_process_noise_psd()->set_data(15, std::nan(""));
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, nan_w, "estimator.process_noise_psd.data");
  auto missing_w = est;
  missing_w.mutable_estimator()->clear_process_noise_psd();
  ExpectFieldError(&Stub::AnalyzeStrategies, kAnalyze, missing_w, "estimator.process_noise_psd");
}

TEST_F(StrategyE2e, FitStrategyObjectivesErrorsNameTheField) {
  balance::v1::FitStrategyObjectivesRequest good;
  auto* rec = good.mutable_recording();
  rec->set_channel_count(2);
  rec->set_sample_period_s(0.01);
  auto* data = rec->add_trials()->mutable_data();
  for (int k = 0; k < 50; ++k) {  // a decaying posture, shape irrelevant here
    data->Add(0.08 * std::exp(-0.1 * k));
    data->Add(0.17 * std::exp(-0.1 * k));
  }
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, balance::v1::FitStrategyObjectivesRequest{},
                   "recording");
  auto three = good;
  three.mutable_recording()->set_channel_count(3);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, three, "recording.channel_count");
  auto two_trials = good;
  *two_trials.mutable_recording()->add_trials() = good.recording().trials(0);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, two_trials, "recording.trials");
  auto nan = good;
  nan.mutable_recording()->mutable_trials(0)->set_data(7, std::nan(""));
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, nan, "recording.trials[0].data");
  auto too_short = good;
  too_short.mutable_recording()->mutable_trials(0)->mutable_data()->Truncate(4);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, too_short, "recording.trials[0].data");
  auto ragged = good;
  ragged.mutable_recording()->mutable_trials(0)->mutable_data()->Truncate(99);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, ragged, "recording.trials[0].data");
  auto swapped = good;
  swapped.mutable_recording()->add_channel_names("theta_hip");
  swapped.mutable_recording()->add_channel_names("theta_ank");
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, swapped, "recording.channel_names");
  auto no_period = good;
  no_period.mutable_recording()->set_sample_period_s(0);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, no_period, "recording.sample_period_s");
  auto upright = good;
  upright.add_initial_angles_rad(0);
  upright.add_initial_angles_rad(0);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, upright, "initial_angles_rad");
  auto one_angle = good;
  one_angle.add_initial_angles_rad(0.1);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, one_angle, "initial_angles_rad");
  auto too_long = good;  // 120001 samples: above the fit's bound
  too_long.mutable_recording()->mutable_trials(0)->mutable_data()->Resize(2 * 120001, 0.01);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, too_long, "recording.trials[0].data");
  auto iterations = good;
  iterations.mutable_fit()->set_max_iterations(5000);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, iterations, "fit.max_iterations");
  auto start = good;
  start.mutable_fit()->set_initial_mu(1.5);
  ExpectFieldError(&Stub::FitStrategyObjectives, kFit, start, "fit.initial_mu");
}

TEST_F(StrategyE2e, CapabilitiesListTheFitRoute) {
  grpc::ClientContext ctx;
  balance::v1::Capabilities caps;
  ASSERT_TRUE(stub_->GetCapabilities(&ctx, {}, &caps).ok());
  bool found = false;
  for (const auto& m : caps.methods()) {
    if (m.name() != "FitStrategyObjectives") continue;
    found = true;
    EXPECT_EQ(m.rest_route(), "POST /v1:fitStrategyObjectives");
    EXPECT_TRUE(m.available());
    EXPECT_EQ(m.core_module(), "core/strategy");
  }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace balance::e2e
