// Every method over both transports (gRPC and REST JSON give the same
// response), with a numeric check of each against an independent value.
#include <array>
#include <regex>

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include "core/common/eigen_decompositions.h"
#include "server/transport/json_codec.h"
#include "tests/e2e/both_transports_fixture.h"
#include "tests/e2e/test_server.h"

namespace balance::e2e {
namespace {

using google::protobuf::util::MessageDifferencer;
using Stub = balance::v1::BalanceService::Stub;

class MethodsE2e : public BothTransportsTest {};

balance::v1::Matrix Mat(uint32_t rows, uint32_t cols, std::vector<double> data) {
  balance::v1::Matrix m;
  m.set_rows(rows);
  m.set_cols(cols);
  for (double x : data) m.add_data(x);
  return m;
}

TEST_F(MethodsE2e, DesignLqrMatchesScalarRiccatiClosedForms) {
  balance::v1::DesignLqrRequest r;
  *r.mutable_state_matrix() = Mat(1, 1, {0.0});
  *r.mutable_input_matrix() = Mat(1, 1, {1.0});
  *r.mutable_state_weight() = Mat(1, 1, {1.0});
  *r.mutable_input_weight() = Mat(1, 1, {1.0});
  // Continuous: -P^2 + 1 = 0 -> P = 1, K = R^-1 B' P = 1, pole -1.
  auto c = Both(&Stub::DesignLqr, "/v1:designLqr", r);
  EXPECT_NEAR(c.riccati_solution().data(0), 1.0, 1e-12);
  EXPECT_NEAR(c.gain().data(0), 1.0, 1e-12);
  ASSERT_EQ(c.closed_loop_eigenvalues_size(), 1);
  EXPECT_NEAR(c.closed_loop_eigenvalues(0).real(), -1.0, 1e-12);
  // Discrete with A = 1: P = 1 + P - P^2/(1+P) -> P^2 - P - 1 = 0, so P is
  // the golden ratio and K = P/(1+P) = 1/phi.
  *r.mutable_state_matrix() = Mat(1, 1, {1.0});
  r.set_time_domain(balance::v1::TIME_DOMAIN_DISCRETE);
  auto d = Both(&Stub::DesignLqr, "/v1:designLqr", r);
  const double phi = (1 + std::sqrt(5.0)) / 2;
  EXPECT_NEAR(d.riccati_solution().data(0), phi, 1e-12);
  EXPECT_NEAR(d.gain().data(0), 1 / phi, 1e-12);
  EXPECT_LE(d.relative_residual(), 1e-12);

  // The paper's DIP case 1: a 2 x 4 stabilizing gain, Hurwitz closed loop.
  balance::v1::DesignLqrRequest dip;
  dip.set_lqr_case(balance::v1::LQR_CASE_1);
  auto g = Both(&Stub::DesignLqr, "/v1:designLqr", dip);
  EXPECT_EQ(g.gain().rows(), 2u);
  EXPECT_EQ(g.gain().cols(), 4u);
  ASSERT_EQ(g.closed_loop_eigenvalues_size(), 4);
  for (const auto& e : g.closed_loop_eigenvalues()) EXPECT_LT(e.real(), 0);
}

TEST_F(MethodsE2e, SimulateThenIdentifyRecoversTheScalarCoefficient) {
  balance::v1::SimulateTrialsRequest sim;
  sim.mutable_scalar()->set_a(0.6);
  sim.mutable_scalar()->set_process_noise_sd(1.0);
  sim.mutable_scalar()->set_measurement_noise_sd(0.0);
  sim.set_trial_count(5);
  sim.set_samples_per_trial(3000);
  sim.set_seed(12345);
  auto s = Both(&Stub::SimulateTrials, "/v1:simulateTrials", sim);
  ASSERT_EQ(s.recording().trials_size(), 5);
  EXPECT_EQ(s.recording().trials(0).data_size(), 3000);
  EXPECT_EQ(s.true_closed_loop().data(0), 0.6);
  // Same seed, same bytes (the cache is bypassed so this recomputes).
  sim.mutable_options()->set_bypass_cache(true);
  grpc::ClientContext ctx;
  balance::v1::SimulateTrialsResponse again;
  ASSERT_TRUE(stub_->SimulateTrials(&ctx, sim, &again).ok());
  EXPECT_EQ(again.recording().SerializeAsString(), s.recording().SerializeAsString());

  // OLS with sigma_v = 0 is consistent for a (eq. 17 with sigma_r = 0); its
  // SD is sqrt((1 - a^2) / (n_T N)) = 0.0065 here, so 0.03 is > 4 SD.
  balance::v1::IdentifySystemRequest id;
  *id.mutable_recording() = s.recording();
  id.set_estimator(balance::v1::ESTIMATOR_OLS);
  auto e = Both(&Stub::IdentifySystem, "/v1:identifySystem", id);
  EXPECT_NEAR(e.closed_loop().data(0), 0.6, 0.03);
  // MVAR(1) equals OLS (App. 2).
  id.set_estimator(balance::v1::ESTIMATOR_MVAR);
  id.set_max_lag(1);
  auto mv = Both(&Stub::IdentifySystem, "/v1:identifySystem", id);
  EXPECT_NEAR(mv.closed_loop().data(0), e.closed_loop().data(0), 1e-9);
}

TEST_F(MethodsE2e, PendulumSimulationAndControllerGain) {
  balance::v1::SimulateTrialsRequest sim;
  sim.mutable_pendulum()->set_lqr_case(balance::v1::LQR_CASE_1);
  sim.mutable_pendulum()->set_sensory_noise_sd(0.01);
  sim.mutable_pendulum()->set_motor_noise_sd(0.01);
  sim.set_trial_count(5);
  sim.set_samples_per_trial(9000);
  sim.set_seed(7);
  auto s = Both(&Stub::SimulateTrials, "/v1:simulateTrials", sim);
  ASSERT_EQ(s.recording().channel_count(), 4u);

  balance::v1::DesignLqrRequest lqr;
  lqr.set_lqr_case(balance::v1::LQR_CASE_1);
  grpc::ClientContext lctx;
  balance::v1::DesignLqrResponse k_true;
  ASSERT_TRUE(stub_->DesignLqr(&lctx, lqr, &k_true).ok());

  balance::v1::IdentifySystemRequest id;
  *id.mutable_recording() = s.recording();
  id.mutable_plant();  // DIP of Table 1, semi-implicit Euler
  id.set_jackknife(true);
  auto e = Both(&Stub::IdentifySystem, "/v1:identifySystem", id);
  ASSERT_EQ(e.controller_gain().rows(), 2u);
  ASSERT_EQ(e.controller_gain().cols(), 4u);
  ASSERT_EQ(e.controller_gain_standard_error().data_size(), 8);
  // eq. (20): relative spectral error of K-hat; the paper reports ~11%
  // mean for CR at these noise levels (Fig. 4), so 35% bounds a single run
  // generously while still failing for a scrambled or mis-scaled pipeline.
  Eigen::Map<const Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> K(k_true.gain().data().data());
  Eigen::Map<const Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> Kh(e.controller_gain().data().data());
  const double err = (K - Kh).jacobiSvd().singularValues()(0) / K.jacobiSvd().singularValues()(0);
  EXPECT_LT(err, 0.35);
}

// The AnalyzeDelayStability chart: tick labels on both axes with the gains'
// units, shading exactly when a grid was requested, and one label box per
// mark ((p*, d*), (p^, d^), the measured point, the one requested point),
// no two of which overlap.
void ExpectChartReadsLikeAFigure(const std::string& svg, bool shaded) {
  EXPECT_NE(svg.find("class=\"x-tick\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"y-tick\""), std::string::npos);
  EXPECT_NE(svg.find("(1/s\u00b2)"), std::string::npos);
  EXPECT_EQ(svg.find("class=\"shading\"") != std::string::npos, shaded);
  const std::regex box("class=\"label-box\" x=\"([0-9.-]+)\" y=\"([0-9.-]+)\" width=\"([0-9.]+)\" height=\"([0-9.]+)\"");
  std::vector<std::array<double, 4>> boxes;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), box); it != std::sregex_iterator(); ++it) {
    boxes.push_back({std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]), std::stod((*it)[4])});
  }
  ASSERT_EQ(boxes.size(), 4u);
  for (size_t i = 0; i < boxes.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      const auto &a = boxes[i], &b = boxes[j];
      // 0.1 px: coordinates are printed with one decimal.
      const bool overlap = a[0] + 0.1 < b[0] + b[2] && b[0] + 0.1 < a[0] + a[2] && a[1] + 0.1 < b[1] + b[3] &&
                           b[1] + 0.1 < a[1] + a[3];
      EXPECT_FALSE(overlap) << i << " vs " << j;
    }
  }
}

TEST_F(MethodsE2e, DelayStabilityMatchesPublishedRootAndClosedForm) {
  balance::v1::AnalyzeDelayStabilityRequest r;
  r.set_a_per_s2(0.7);
  r.set_tau_s(0.2);
  auto* pt = r.add_points();
  pt->set_p_per_s2(3);
  pt->set_d_per_s(2);
  r.mutable_measured()->set_p_per_s2(5.4);
  r.mutable_measured()->set_d_per_s(3.6);
  r.set_include_svg(true);
  auto out = Both(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r);
  ASSERT_EQ(out.point_roots_size(), 1);
  ASSERT_GE(out.point_roots(0).roots_size(), 1);
  // Reference: rightmost root -1.06068323 +- 1.67880574i (8 digits given).
  EXPECT_NEAR(out.point_roots(0).roots(0).real(), -1.06068323, 1e-8);
  EXPECT_NEAR(std::abs(out.point_roots(0).roots(0).imag()), 1.67880574, 1e-8);
  // gamma* = (-2 + sqrt(2 + a tau^2)) / tau.
  const double gamma_star = (-2 + std::sqrt(2 + 0.7 * 0.04)) / 0.2;
  EXPECT_NEAR(out.fastest().gamma_per_s(), gamma_star, 1e-10);
  EXPECT_GE(out.fastest().worst_gamma_per_s(), out.fastest().gamma_per_s());
  EXPECT_TRUE(out.has_closest());
  EXPECT_GT(out.closest().distance_dimensionless(), 0);
  EXPECT_EQ(out.stability_boundary_size(), 2);
  EXPECT_GT(out.separation_lower().x_size(), 2);
  EXPECT_EQ(out.svg().rfind("<svg", 0), 0u);
  ExpectChartReadsLikeAFigure(out.svg(), false);
  // With a grid: gamma_1 shading and its colour bar (core/plot draws it).
  r.mutable_grid()->set_p_min_per_s2(0);
  r.mutable_grid()->set_p_max_per_s2(16);
  r.mutable_grid()->set_p_count(40);
  r.mutable_grid()->set_d_min_per_s(0);
  r.mutable_grid()->set_d_max_per_s(9);
  r.mutable_grid()->set_d_count(30);
  const auto shaded = Both(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r);
  ExpectChartReadsLikeAFigure(shaded.svg(), true);

  // Validation: a tau^2 >= 2 cannot be stabilized.
  balance::v1::AnalyzeDelayStabilityRequest bad;
  bad.set_a_per_s2(100);
  bad.set_tau_s(0.2);
  grpc::ClientContext ctx;
  balance::v1::AnalyzeDelayStabilityResponse o;
  auto st = stub_->AnalyzeDelayStability(&ctx, bad, &o);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  auto v = GrpcFieldViolations(st);
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v[0].first, "tau_s");
}

// Every kind of cohort item reaches its method: each oneof field of
// CohortRequest has a served method of that request type and a CohortResult
// field of the same name holding that method's response type.
TEST_F(MethodsE2e, EveryCohortItemKindHasItsMethodAndResultField) {
  const auto* oneof = balance::v1::CohortRequest::descriptor()->FindOneofByName("request");
  ASSERT_NE(oneof, nullptr);
  for (int k = 0; k < oneof->field_count(); ++k) {
    const auto* field = oneof->field(k);
    SCOPED_TRACE(field->name());
    const auto* method =
        server_->app().service().FindMethodByRequestType(field->message_type());
    ASSERT_NE(method, nullptr);
    const auto* result =
        balance::v1::CohortResult::descriptor()->FindFieldByName(field->name());
    ASSERT_NE(result, nullptr);
    EXPECT_EQ(result->message_type(), method->response_prototype->GetDescriptor());
    EXPECT_EQ(result->containing_oneof()->name(), "result");
  }
}

// A mixed cohort (LQR design, strategy analysis and its fit, an empty item)
// over the stream answers each item exactly as the unary call does.
TEST_F(MethodsE2e, MixedCohortStreamMatchesUnaryCalls) {
  balance::v1::DesignLqrRequest lqr;
  lqr.set_lqr_case(balance::v1::LQR_CASE_1);
  balance::v1::AnalyzeStrategiesRequest strategies;
  strategies.set_mu(0.99);
  strategies.set_sigma(1.0);
  strategies.add_initial_angles_rad(0.05);
  strategies.add_initial_angles_rad(-0.03);
  strategies.set_duration_s(2.0);
  strategies.set_sample_period_s(0.02);
  grpc::ClientContext uctx1, uctx2;
  balance::v1::DesignLqrResponse lqr_unary;
  ASSERT_TRUE(stub_->DesignLqr(&uctx1, lqr, &lqr_unary).ok());
  balance::v1::AnalyzeStrategiesResponse strategies_unary;
  ASSERT_TRUE(stub_->AnalyzeStrategies(&uctx2, strategies, &strategies_unary).ok());
  // The analysed response as a recording to fit (mu, sigma) back from.
  balance::v1::FitStrategyObjectivesRequest fit;
  *fit.mutable_recording() = strategies_unary.response();
  grpc::ClientContext uctx3;
  balance::v1::FitStrategyObjectivesResponse fit_unary;
  ASSERT_TRUE(stub_->FitStrategyObjectives(&uctx3, fit, &fit_unary).ok());
  EXPECT_NEAR(fit_unary.mu(), 0.99, 1e-6);  // exact model: solver tolerance only

  grpc::ClientContext ctx;
  auto stream = stub_->ScoreCohort(&ctx);
  balance::v1::CohortRequest item;
  *item.mutable_design_lqr() = lqr;
  ASSERT_TRUE(stream->Write(item));
  item.Clear();
  *item.mutable_analyze_strategies() = strategies;
  ASSERT_TRUE(stream->Write(item));
  item.Clear();
  *item.mutable_fit_strategy_objectives() = fit;
  ASSERT_TRUE(stream->Write(item));
  item.Clear();
  item.set_correlation_id("empty");
  ASSERT_TRUE(stream->Write(item));
  std::vector<balance::v1::CohortResult> results;
  ASSERT_TRUE(FinishCohort(stream.get(), &results).ok());
  ASSERT_EQ(results.size(), 4u);
  auto same = [](auto a, auto b) {
    a.mutable_metadata()->clear_cache();
    b.mutable_metadata()->clear_cache();
    return a.SerializeAsString() == b.SerializeAsString();
  };
  ASSERT_TRUE(results[0].has_design_lqr());
  EXPECT_TRUE(same(results[0].design_lqr(), lqr_unary));
  ASSERT_TRUE(results[1].has_analyze_strategies());
  EXPECT_TRUE(same(results[1].analyze_strategies(), strategies_unary));
  ASSERT_TRUE(results[2].has_fit_strategy_objectives());
  EXPECT_TRUE(same(results[2].fit_strategy_objectives(), fit_unary));
  ASSERT_TRUE(results[3].has_error());
  EXPECT_EQ(results[3].correlation_id(), "empty");
  EXPECT_EQ(results[3].error().code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_NE(results[3].error().message().find("fit_strategy_objectives"), std::string::npos);
}

}  // namespace
}  // namespace balance::e2e
