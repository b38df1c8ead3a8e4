// Inputs that pass every adapter check and are rejected by the core: the
// core's argument reaches the client as the request field path and its rule
// as the violation's description, with the same code on both transports.
// One or more cases per method; the rules are the core's texts.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "core/recovery/dde_simulator.h"
#include "server/service/argument_map.h"
#include "server/service/qualified_call.h"
#include "tests/e2e/both_transports_fixture.h"
#include "tests/e2e/strategy_requests.h"
#include "tests/e2e/matrix_message.h"

namespace balance::e2e {
namespace {

using Stub = balance::v1::BalanceService::Stub;


class CoreErrorsE2e : public BothTransportsTest {
 protected:
  // Expects INVALID_ARGUMENT (HTTP 400) with exactly one field violation
  // {field, rule} on both transports.
  template <class Req, class Resp>
  void ExpectCoreError(grpc::Status (Stub::*method)(grpc::ClientContext*, const Req&, Resp*),
                       const std::string& route, const Req& request, const std::string& field,
                       const std::string& rule) {
    SCOPED_TRACE(route + " " + field);
    grpc::ClientContext ctx;
    Resp out;
    const grpc::Status gs = (stub_.get()->*method)(&ctx, request, &out);
    EXPECT_EQ(gs.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << gs.error_message();
    const auto gv = GrpcFieldViolations(gs);
    ASSERT_EQ(gv.size(), 1u) << gs.error_message();
    EXPECT_EQ(gv[0].first, field) << gv[0].second;
    EXPECT_EQ(gv[0].second, rule);
    auto res = rest_->Post(route, server::EncodeJson(request), "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400) << res->body.substr(0, 400);
    EXPECT_EQ(RestErrorStatus(res->body), "INVALID_ARGUMENT");
    const auto rv = RestFieldViolations(res->body);
    ASSERT_EQ(rv.size(), 1u) << res->body.substr(0, 400);
    EXPECT_EQ(rv[0].first, field);
    EXPECT_EQ(rv[0].second, rule);
  }
};

balance::v1::IdentifySystemRequest Identify(const Eigen::MatrixXd& A) {
  balance::v1::IdentifySystemRequest r;
  *r.mutable_recording() = SimulateAr1(A, 3, 200, 3);
  return r;
}

TEST_F(CoreErrorsE2e, IdentifySystemIllConditionedHNamesTheMeasurementMatrix) {
  // H = R diag(1, 1e-13) R': no zero pivot for an LU factorization, but its
  // condition number 1e13 exceeds the core's bound sigma_min / sigma_max >
  // 1e-12 (the rotation keeps the small singular value off the diagonal).
  const double c = std::cos(0.6), s = std::sin(0.6);
  Eigen::Matrix2d rotation;
  rotation << c, -s, s, c;
  const Eigen::Matrix2d H =
      rotation * Eigen::Vector2d(1.0, 1e-13).asDiagonal() * rotation.transpose();
  ASSERT_GT(std::abs(H.determinant()), 0.0);
  auto r = Identify(0.5 * Eigen::Matrix2d::Identity());
  *r.mutable_measurement_matrix() = ToMatrixMessage(H);
  ExpectCoreError(&Stub::IdentifySystem, "/v1:identifySystem", r, "measurement_matrix",
                  "must be invertible (sigma_min / sigma_max > 1e-12); the method needs as "
                  "many independent measurements as states");
}

TEST_F(CoreErrorsE2e, IdentifySystemShortTrialAndBodyNameTheirFields) {
  auto r = Identify(0.5 * Eigen::Matrix2d::Identity());
  r.set_max_lag(150);  // CR(150) needs N_i >= m + 2 = 152 samples
  r.mutable_recording()->mutable_trials(1)->mutable_data()->Truncate(2 * 100);
  ExpectCoreError(&Stub::IdentifySystem, "/v1:identifySystem", r, "recording.trials[1].data",
                  "has 100 samples; at least 152 are needed for the lags requested");

  auto gains = Identify(0.9 * Eigen::Matrix4d::Identity());
  auto* body = gains.mutable_plant()->mutable_double_pendulum();
  body->set_body_mass_kg(500.0);  // de Leva scaling is for 10 to 400 kg
  body->set_body_height_m(1.8);
  ExpectCoreError(&Stub::IdentifySystem, "/v1:identifySystem", gains,
                  "plant.double_pendulum.body_mass_kg", "must be in [10, 400]");
}

TEST_F(CoreErrorsE2e, DesignLqrNamesTheMatrixTheRiccatiEquationRejects) {
  // x1' = x1 is unstable and B = [0; 1] cannot reach it.
  balance::v1::DesignLqrRequest r;
  *r.mutable_state_matrix() = ToMatrixMessage(Eigen::Vector2d(1.0, -1.0).asDiagonal().toDenseMatrix());
  *r.mutable_input_matrix() = ToMatrixMessage(Eigen::Vector2d(0.0, 1.0));
  *r.mutable_state_weight() = ToMatrixMessage(Eigen::Matrix2d::Identity());
  *r.mutable_input_weight() = ToMatrixMessage(Eigen::MatrixXd::Identity(1, 1));
  ExpectCoreError(&Stub::DesignLqr, "/v1:designLqr", r, "input_matrix",
                  "must make (A, B) stabilizable (PBH rank test failed for a mode in the "
                  "closed right half-plane)");

  auto asymmetric = r;
  Eigen::Matrix2d Q = Eigen::Matrix2d::Identity();
  Q(0, 1) = 0.5;
  *asymmetric.mutable_state_weight() = ToMatrixMessage(Q);
  ExpectCoreError(&Stub::DesignLqr, "/v1:designLqr", asymmetric, "state_weight",
                  "must be symmetric");

  auto mis_sized = r;  // R must be n_u x n_u
  *mis_sized.mutable_input_weight() = ToMatrixMessage(Eigen::Matrix2d::Identity());
  ExpectCoreError(&Stub::DesignLqr, "/v1:designLqr", mis_sized, "input_weight",
                  "must be n_u x n_u (n_u = columns of B)");
}

TEST_F(CoreErrorsE2e, SimulateTrialsNamesTheModelField) {
  balance::v1::SimulateTrialsRequest r;
  r.set_trial_count(2);
  r.set_samples_per_trial(100);
  r.mutable_scalar()->set_a(1.5);  // eq. (14) is stationary only for |a| < 1
  r.mutable_scalar()->set_process_noise_sd(1.0);
  ExpectCoreError(&Stub::SimulateTrials, "/v1:simulateTrials", r, "scalar.a",
                  "must satisfy |a| < 1");

  balance::v1::SimulateTrialsRequest pendulum;
  pendulum.set_trial_count(1);
  pendulum.set_samples_per_trial(100);
  *pendulum.mutable_pendulum()->mutable_gain() = ToMatrixMessage(Eigen::MatrixXd::Ones(3, 4));
  ExpectCoreError(&Stub::SimulateTrials, "/v1:simulateTrials", pendulum, "pendulum.gain",
                  "must be 2 x 4");
  pendulum.mutable_pendulum()->clear_gain();
  pendulum.mutable_pendulum()->set_motor_noise_sd(-0.1);
  ExpectCoreError(&Stub::SimulateTrials, "/v1:simulateTrials", pendulum,
                  "pendulum.motor_noise_sd", "must be finite and >= 0");
}

TEST_F(CoreErrorsE2e, AnalyzeDelayStabilityNamesThePlantAndThePoint) {
  balance::v1::AnalyzeDelayStabilityRequest r;
  r.set_a_per_s2(1.0);
  r.set_tau_s(2.0);  // a tau^2 = 4 >= 2 (Zelei et al. 2021)
  ExpectCoreError(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r, "tau_s",
                  "a * tau^2 must be < 2, otherwise no (p, d) stabilizes it");
  r.set_tau_s(0.0);
  ExpectCoreError(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r, "tau_s",
                  "must be > 0");

  r.set_tau_s(0.2);
  auto* ok = r.add_points();
  ok->set_p_per_s2(2.0);
  ok->set_d_per_s(1.0);
  auto* bad = r.add_points();
  bad->set_p_per_s2(std::numeric_limits<double>::quiet_NaN());
  bad->set_d_per_s(1.0);
  ExpectCoreError(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r,
                  "points[1].p_per_s2", "must be finite");

  r.clear_points();
  r.set_sensitivity_fraction(0.95);
  ExpectCoreError(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r,
                  "sensitivity_fraction", "must be in (0, 0.9]");
}

balance::v1::FitDelayedPdRequest Recovery() {
  recovery::DdeSimulationOptions o;
  o.output_start_s = -1.0;
  o.duration_s = 20.0;
  o.sample_rate_hz = 120.0;
  const auto sim = recovery::SimulateDelayedPd({0.75, 5.4, 3.6, 0.2}, recovery::LinearHistory(0, 0),
                                               recovery::SmoothPulse(1.0, 0.0, 0.3), o);
  balance::v1::FitDelayedPdRequest r;
  r.set_sample_period_s(1.0 / 120.0);
  r.set_a_per_s2(0.75);
  auto* t = r.add_trials();
  for (Eigen::Index i = 0; i < sim.clean_theta_rad.size(); ++i) t->add_tilt_rad(sim.clean_theta_rad(i));
  return r;
}

TEST_F(CoreErrorsE2e, FitDelayedPdNamesTheTrialTheBodyAndTheWindow) {
  auto nan_tilt = Recovery();
  nan_tilt.mutable_trials(0)->set_tilt_rad(300, std::numeric_limits<double>::quiet_NaN());
  ExpectCoreError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", nan_tilt, "trials[0].tilt_rad",
                  "must be finite (no NaN/Inf)");

  auto no_body = Recovery();  // a = 0: computed from the body (eq. 4)
  no_body.set_a_per_s2(0);
  no_body.mutable_body()->set_height_m(1.75);
  ExpectCoreError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", no_body, "body.mass_kg",
                  "must be finite and > 0");

  auto window = Recovery();
  window.set_fit_window_s(-1.0);
  ExpectCoreError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", window, "fit_window_s",
                  "must be finite and > 0");
}

TEST_F(CoreErrorsE2e, AnalyzeStrategiesNamesWeightsEstimatorAndBody) {
  const auto base = KuoFigure78Request(0.99, 1.0, 2.0);
  auto mu = base;
  mu.set_mu(1.0);
  ExpectCoreError(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", mu, "mu",
                  "must satisfy 0 <= mu < 1 (eq. 16)");

  // Kalman filter on A_r (a double integrator per joint, eq. 8).
  auto est = base;
  auto* e = est.mutable_estimator();
  Eigen::MatrixXd C(2, 4);
  C << 1, 0, 0, 0, 0, 1, 0, 0;
  *e->mutable_output_matrix() = ToMatrixMessage(C);
  Eigen::Matrix4d W = Eigen::Matrix4d::Zero();
  W.bottomRightCorner<2, 2>() << 0.5, 0.1, 0.2, 2.0;  // W(2,3) != W(3,2)
  *e->mutable_process_noise_psd() = ToMatrixMessage(W);
  *e->mutable_sensor_noise_psd() = ToMatrixMessage(1e-3 * Eigen::Matrix2d::Identity());
  ExpectCoreError(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", est,
                  "estimator.process_noise_psd", "must be symmetric");

  W(3, 2) = 0.1;  // symmetric again
  *e->mutable_process_noise_psd() = ToMatrixMessage(W);
  C << 0, 0, 1, 0, 0, 0, 0, 1;  // rates only: the angles are unobservable
  *e->mutable_output_matrix() = ToMatrixMessage(C);
  ExpectCoreError(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", est,
                  "estimator.output_matrix",
                  "must make (A, C) detectable (PBH rank test of the dual Riccati equation "
                  "failed)");

  // A body model whose upper half is not [0 I] (eq. 11).
  auto torques = base;
  torques.set_include_joint_torques(true);
  Eigen::MatrixXd A_m = Eigen::MatrixXd::Zero(6, 6);
  A_m.topRightCorner(3, 3).setIdentity();
  A_m(0, 3) = 0.5;
  Eigen::MatrixXd B_m = Eigen::MatrixXd::Zero(6, 3);
  B_m.bottomRows(3).setIdentity();
  *torques.mutable_body_model()->mutable_state_matrix() = ToMatrixMessage(A_m);
  *torques.mutable_body_model()->mutable_input_matrix() = ToMatrixMessage(B_m);
  ExpectCoreError(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", torques,
                  "body_model.state_matrix",
                  "upper half must be [0 I]: x_m = [angles; rates] (eq. 11)");
}

TEST_F(CoreErrorsE2e, FitStrategyObjectivesNamesTheStartAndTheOptions) {
  balance::v1::FitStrategyObjectivesRequest r;
  auto* rec = r.mutable_recording();
  rec->set_channel_count(2);
  rec->set_sample_period_s(0.01);
  auto* data = rec->add_trials()->mutable_data();
  for (int k = 0; k < 50; ++k) {
    data->Add(0.05 * std::exp(-0.1 * k));
    data->Add(-0.02 * std::exp(-0.1 * k));
  }
  r.add_initial_angles_rad(0.0);
  r.add_initial_angles_rad(0.0);
  ExpectCoreError(&Stub::FitStrategyObjectives, "/v1:fitStrategyObjectives", r,
                  "initial_angles_rad", "must not be zero (no recovery to fit)");

  r.clear_initial_angles_rad();  // default: the first sample
  r.mutable_fit()->set_initial_mu(1.5);
  ExpectCoreError(&Stub::FitStrategyObjectives, "/v1:fitStrategyObjectives", r, "fit.initial_mu",
                  "must satisfy 0 <= initial_mu < 1");
}

// The mapping itself: longest prefix on component boundaries, remainder
// kept, fallback; and the qualified renames the adapters use.
TEST(ArgumentMapTest, LongestPrefixOnComponentBoundaries) {
  const server::ArgumentMap map{
      {"trials", "recording.trials", ".data"},
      {"options", "options"},
      {"options.H", "measurement_matrix"},
      {"estimator", "estimator"},
      {"estimator.model.W", "estimator.process_noise_psd"},
  };
  EXPECT_EQ(map.ToRequestPath("trials[2]", "x"), "recording.trials[2].data");
  EXPECT_EQ(map.ToRequestPath("trialsX", "x"), "x");
  EXPECT_EQ(map.ToRequestPath("options.H", "x"), "measurement_matrix");
  EXPECT_EQ(map.ToRequestPath("options.Hx", "x"), "options.Hx");
  EXPECT_EQ(map.ToRequestPath("estimator.model.W", "x"), "estimator.process_noise_psd");
  EXPECT_EQ(map.ToRequestPath("estimator", "x"), "estimator");
  EXPECT_EQ(map.ToRequestPath("", "recording"), "recording");

  const auto rename = server::PrefixedOr("estimator", {"model.W"}, "estimator");
  EXPECT_EQ(rename("model.W"), "estimator.model.W");
  EXPECT_EQ(rename("model.A"), "estimator");
  EXPECT_EQ(server::Prefixed("plant")("mass_kg"), "plant.mass_kg");
  EXPECT_EQ(server::Prefixed("plant")(""), "plant");
}

}  // namespace
}  // namespace balance::e2e
