// FitDelayedPd (core/recovery) and AnalyzeStrategies (core/strategy) end to
// end: gRPC and REST JSON give byte-identical answers, each checked against an
// independent value; error cases name the field; the delay-sensitivity modes
// of AnalyzeDelayStability (paper's Fig. 4 reading vs the gain box).
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include "core/recovery/dde_simulator.h"
#include "server/transport/json_codec.h"
#include "tests/e2e/both_transports_fixture.h"
#include "tests/e2e/strategy_requests.h"
#include "tests/e2e/test_server.h"
#include "core/common/angles.h"

namespace balance::e2e {
namespace {

using Stub = balance::v1::BalanceService::Stub;

class RecoveryStrategyE2e : public BothTransportsTest {};

// A noise-free push recovery of eq. (3) simulated with core/recovery's DDE
// integrator (RK4, error ~1e-12 rad): quiet standing, a smooth 0.3 s push at
// t = 0 scaled to a 3.87 deg peak (Zelei et al.'s mean excursion), 120 Hz from
// t = -1 s to 20 s.
balance::v1::RecoveryTrial SimulatedRecovery(double a, double p, double d, double tau,
                                             double sign, balance::v1::PushDirection dir) {
  const recovery::DelayedPdParameters prm{a, p, d, tau};
  recovery::DdeSimulationOptions o;
  o.output_start_s = -1.0;
  o.duration_s = 20.0;
  o.sample_rate_hz = 120.0;
  const auto unit = recovery::SimulateDelayedPd(prm, recovery::LinearHistory(0, 0),
                                                recovery::SmoothPulse(1.0, 0.0, 0.3), o);
  const double scale = sign * 3.87 * kDegree / unit.clean_theta_rad.cwiseAbs().maxCoeff();
  balance::v1::RecoveryTrial t;
  for (Eigen::Index i = 0; i < unit.clean_theta_rad.size(); ++i) {
    t.add_tilt_rad(scale * unit.clean_theta_rad(i));  // linear model: scaling is exact
  }
  t.set_direction(dir);
  return t;
}

struct Truth {
  double p, d, tau;
};

TEST_F(RecoveryStrategyE2e, FitDelayedPdRecoversSimulatedParameters) {
  const double a = 0.75;  // s^-2, a subject of Zelei et al.'s size (eq. 4)
  // Two trials near the paper's Table 1 means, one per direction.
  const Truth truth[] = {{5.4, 3.6, 0.20}, {6.0, 3.9, 0.15}};
  balance::v1::FitDelayedPdRequest r;
  r.set_sample_period_s(1.0 / 120.0);
  r.set_a_per_s2(a);
  *r.add_trials() = SimulatedRecovery(a, truth[0].p, truth[0].d, truth[0].tau, 1.0,
                                      balance::v1::PUSH_DIRECTION_PA);
  *r.add_trials() = SimulatedRecovery(a, truth[1].p, truth[1].d, truth[1].tau, -1.0,
                                      balance::v1::PUSH_DIRECTION_AP);
  const auto out = Both(&Stub::FitDelayedPd, "/v1:fitDelayedPd", r);
  EXPECT_EQ(out.a_per_s2(), a);
  ASSERT_EQ(out.fits_size(), 2);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    // Acceptance (issue brief): tau within 5 ms, p, d within 2 %. Noise-free,
    // so only the Savitzky-Golay derivative error remains; the output-error
    // stage fits theta itself.
    EXPECT_NEAR(out.fits(i).tau_s(), truth[i].tau, 0.005);
    EXPECT_NEAR(out.fits(i).p_per_s2(), truth[i].p, 0.02 * truth[i].p);
    EXPECT_NEAR(out.fits(i).d_per_s(), truth[i].d, 0.02 * truth[i].d);
    EXPECT_GT(out.fits(i).r_squared(), 0.99);
    EXPECT_FALSE(out.fits(i).outside_stable_region());
  }
  ASSERT_TRUE(out.has_summary());
  const auto& s = out.summary();
  // Table 1 means are the plain means of the per-trial fits.
  EXPECT_NEAR(s.tau_s().mean(), (out.fits(0).tau_s() + out.fits(1).tau_s()) / 2, 1e-12);
  EXPECT_NEAR(s.p_per_s2().mean(), (out.fits(0).p_per_s2() + out.fits(1).p_per_s2()) / 2, 1e-12);
  // (p*, d*) at the mean delay: gamma* = (-2 + sqrt(2 + a tau^2)) / tau
  // (closed form, docs/delay.md).
  const double tau = s.tau_s().mean();
  EXPECT_NEAR(s.fastest().gamma_per_s(), (-2 + std::sqrt(2 + a * tau * tau)) / tau, 1e-9);
  // H3 is the paper's criterion p^ > p* and d^ > d*, reported beside the
  // root-structure branch.
  const auto& c = s.closest();
  const bool h3 = c.point().p_per_s2() > s.fastest().point().p_per_s2() &&
                  c.point().d_per_s() > s.fastest().point().d_per_s();
  EXPECT_EQ(c.h3_upper(), h3);
  EXPECT_NE(c.branch(), balance::v1::SEPARATION_BRANCH_UNSPECIFIED);
  for (double pv : {s.h1_p_value_p(), s.h1_p_value_d(), s.h2_p_value_p(), s.h2_p_value_d()}) {
    EXPECT_GE(pv, 0.0);
    EXPECT_LE(pv, 1.0);
  }
}

// Markers instead of tilt (eqs. 9-10): a straight body at angle theta with
// the markers at 0.5, 0.95, 1.45 and 1.7 m along it from an ankle at
// (0.05, 0.08) m gives atan((x_i - x_0) / (z_i - z_0)) = theta for every
// segment, so the fit from markers equals the fit from the tilt up to the
// rounding of atan(tan theta) (~1e-16 rad; 1e-9 relative on p, d, tau).
TEST_F(RecoveryStrategyE2e, FitDelayedPdFromMarkersEqualsFitFromTilt) {
  balance::v1::FitDelayedPdRequest from_tilt;
  from_tilt.set_sample_period_s(1.0 / 120.0);
  from_tilt.set_a_per_s2(0.75);
  *from_tilt.add_trials() = SimulatedRecovery(0.75, 5.4, 3.6, 0.2, 1.0, balance::v1::PUSH_DIRECTION_PA);
  from_tilt.mutable_options()->set_bypass_cache(true);
  balance::v1::FitDelayedPdRequest from_markers = from_tilt;
  auto* trial = from_markers.mutable_trials(0);
  const double along[] = {0.0, 0.5, 0.95, 1.45, 1.7};
  for (double theta : from_tilt.trials(0).tilt_rad()) {
    for (double l : along) {
      trial->mutable_markers()->add_x(0.05 + l * std::sin(theta));
      trial->mutable_markers()->add_z(0.08 + l * std::cos(theta));
    }
  }
  trial->clear_tilt_rad();
  const auto a = Both(&Stub::FitDelayedPd, "/v1:fitDelayedPd", from_tilt);
  const auto b = Both(&Stub::FitDelayedPd, "/v1:fitDelayedPd", from_markers);
  ASSERT_EQ(a.fits_size(), 1);
  ASSERT_EQ(b.fits_size(), 1);
  EXPECT_NEAR(b.fits(0).tau_s(), a.fits(0).tau_s(), 1e-9 * a.fits(0).tau_s());
  EXPECT_NEAR(b.fits(0).p_per_s2(), a.fits(0).p_per_s2(), 1e-9 * a.fits(0).p_per_s2());
  EXPECT_NEAR(b.fits(0).d_per_s(), a.fits(0).d_per_s(), 1e-9 * a.fits(0).d_per_s());

  // A shoulder below the ankle, a ragged set, both kinds at once: named.
  balance::v1::FitDelayedPdRequest bad = from_markers;
  bad.mutable_trials(0)->mutable_markers()->set_z(3, 0.0);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", bad, "trials[0].markers.z");
  bad = from_markers;
  bad.mutable_trials(0)->mutable_markers()->mutable_x()->RemoveLast();
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", bad, "trials[0].markers.z");
  bad = from_markers;
  bad.mutable_trials(0)->add_tilt_rad(0.0);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", bad, "trials[0].markers");
}

// The force-release protocol of Zelei et al. 2021 over both transports: a still 3.87 deg lean held
// against a force released at t0 = 1.0037 s (between two 120 Hz frames),
// the controller regulating the lean until t0 + tau (eq. 3 plus the input
// p theta_s on [t0, t0 + tau), simulated independently by core/recovery's
// DDE integrator at 1 ms). With release_time_s the noise-free fit recovers
// tau = 0.10 s, where the maximum-excursion fit cannot (Cramer-Rao SD
// >= 400 ms at 0.02 deg): 0.2 ms / 0.2 % bounds the integrator and SG
// history errors (measured 0.03-0.09 ms, core test
// ForceReleaseFitTest.NoiseFreeRecoversParametersAndLean).
TEST_F(RecoveryStrategyE2e, FitDelayedPdFromForceRelease) {
  const double a = 0.75, p = 5.4, d = 3.6, tau = 0.10, lean = -3.87 * kDegree;
  const double phase = 0.0037;  // release between samples
  recovery::DdeSimulationOptions o;
  o.output_start_s = -1.0 - phase;  // sample k at t = -1.0037 + k / 120, release at 0
  o.duration_s = 14.0;
  const auto sim = recovery::SimulateDelayedPd(
      {a, p, d, tau}, recovery::LinearHistory(lean, 0.0),
      [=](double t) { return t < tau * (1.0 - 1e-12) ? p * lean : 0.0; }, o);
  balance::v1::FitDelayedPdRequest r;
  r.set_sample_period_s(1.0 / 120.0);
  r.set_a_per_s2(a);
  auto* trial = r.add_trials();
  for (Eigen::Index i = 0; i < sim.clean_theta_rad.size(); ++i) trial->add_tilt_rad(sim.clean_theta_rad(i));
  trial->set_release_time_s(1.0 + phase);  // trial clock starts at the first sample
  trial->set_direction(balance::v1::PUSH_DIRECTION_AP);
  const auto out = Both(&Stub::FitDelayedPd, "/v1:fitDelayedPd", r);
  ASSERT_EQ(out.fits_size(), 1);
  EXPECT_NEAR(out.fits(0).tau_s(), tau, 2e-4);
  EXPECT_NEAR(out.fits(0).p_per_s2(), p, 2e-3 * p);
  EXPECT_NEAR(out.fits(0).d_per_s(), d, 2e-3 * d);
  EXPECT_NEAR(out.fits(0).held_reference_rad(), lean, 2e-3 * std::abs(lean));

  auto both = r;  // one start per trial
  both.mutable_trials(0)->set_t1_s(2.0);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", both, "trials[0].release_time_s");
  auto joint = r;
  joint.set_joint_refinement(true);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", joint, "trials[0].release_time_s");
  auto negative = r;
  negative.mutable_trials(0)->set_release_time_s(-1.0);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", negative, "trials[0].release_time_s");
  auto too_early = r;  // 0.2 s of history: less than the 0.4 s delay range
  too_early.mutable_trials(0)->set_release_time_s(0.2);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", too_early, "trials[0].release_time_s");
  auto too_late = r;  // 6 s + the 10 s window > the 15 s recording
  too_late.mutable_trials(0)->set_release_time_s(6.0);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", too_late, "trials[0].release_time_s");

  // A wrong trigger (0.3 s early, inside the still lean) is not an error,
  // but its misfit is reported: the noise-free fit above leaves < 2e-6 rad.
  auto has_misfit_warning = [](const balance::v1::FitDelayedPdResponse& response) {
    for (const auto& w : response.metadata().warnings()) {
      if (w.find("trials[0].tilt_rad: the model leaves a residual") != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_FALSE(has_misfit_warning(out));
  auto early_trigger = r;
  early_trigger.mutable_trials(0)->set_release_time_s(0.7037);
  EXPECT_TRUE(has_misfit_warning(Both(&Stub::FitDelayedPd, "/v1:fitDelayedPd", early_trigger)));
}

TEST_F(RecoveryStrategyE2e, FitDelayedPdErrorsNameTheField) {
  balance::v1::FitDelayedPdRequest good;
  good.set_sample_period_s(1.0 / 120.0);
  good.set_a_per_s2(0.75);
  *good.add_trials() = SimulatedRecovery(0.75, 5.4, 3.6, 0.2, 1.0, balance::v1::PUSH_DIRECTION_PA);

  auto nan_tilt = good;
  nan_tilt.mutable_trials(0)->set_tilt_rad(100, std::numeric_limits<double>::quiet_NaN());
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", nan_tilt, "trials[0].tilt_rad");

  auto too_short = good;  // 10 samples: below the adapter's 16-sample floor
  too_short.mutable_trials(0)->mutable_tilt_rad()->Truncate(10);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", too_short, "trials[0].tilt_rad");

  auto short_for_window = good;  // 2 s: the 10 s fit window exceeds the data (core check)
  short_for_window.mutable_trials(0)->mutable_tilt_rad()->Truncate(240);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", short_for_window,
                   "trials[0].tilt_rad");

  auto no_trials = good;
  no_trials.clear_trials();
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", no_trials, "trials");

  auto bad_period = good;
  bad_period.set_sample_period_s(-1);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", bad_period, "sample_period_s");

  auto no_body = good;  // a = 0 and no body: a cannot be computed (eq. 4)
  no_body.set_a_per_s2(0);
  ExpectFieldError(&Stub::FitDelayedPd, "/v1:fitDelayedPd", no_body, "body.mass_kg");
}

balance::v1::AnalyzeStrategiesRequest Strategies(double mu, double sigma) {
  balance::v1::AnalyzeStrategiesRequest r = KuoFigure78Request(mu, sigma, 4.0);
  r.set_include_delay_margin(true);
  return r;
}

TEST_F(RecoveryStrategyE2e, AnalyzeStrategiesGainIdentityAndDelayMargin) {
  const double mu = 0.99, sigma = 4.0;
  const auto out = Both(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", Strategies(mu, sigma));
  ASSERT_EQ(out.gain().rows(), 2u);
  ASSERT_EQ(out.gain().cols(), 4u);
  ASSERT_EQ(out.k1().data_size(), 4);
  ASSERT_EQ(out.k2().data_size(), 4);
  // Eq. (17): K_r = [sigma K1, sqrt(sigma) K2], K1, K2 at sigma = 1 (row-major).
  // K_r is the CARE solution at sigma, K1/K2 its decomposition: the identity
  // holds to the Riccati residual (measured ~1e-15 in core tests).
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(out.gain().data(4 * i + j), sigma * out.k1().data(2 * i + j), 1e-9);
      EXPECT_NEAR(out.gain().data(4 * i + 2 + j), std::sqrt(sigma) * out.k2().data(2 * i + j),
                  1e-9);
    }
  }
  // Kuo's LQR loop has phase margin atan(sqrt(2 (1 + sqrt 2))) for every mu,
  // sigma (closed form from (B.4), docs/strategy.md); the estimate
  // PM / w_c then equals the exact margin (single cross-over: valid).
  const double pm = std::atan(std::sqrt(2 * (1 + std::sqrt(2.0))));
  EXPECT_NEAR(out.phase_margin_rad(), pm, 1e-6);
  EXPECT_TRUE(std::isfinite(out.delay_margin_s()));
  EXPECT_NEAR(out.delay_margin_phase_estimate_s(), out.delay_margin_s(),
              1e-6 * out.delay_margin_s());
  // At the exact crossing, w tau* is the phase margin.
  EXPECT_NEAR(out.delay_margin_s() * out.delay_margin_crossing_frequency_rad_per_s(), pm, 1e-6);
  // Time scaling: the sigma response is the sigma = 1 one in time sqrt(sigma) t,
  // so margin and settling time scale exactly as 1 / sqrt(sigma).
  const auto unit = Both(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", Strategies(mu, 1.0));
  EXPECT_NEAR(out.delay_margin_s(), unit.delay_margin_s() / std::sqrt(sigma),
              1e-6 * unit.delay_margin_s());
  // Settling time: last sample above 10 % on the 5 ms grid, then bisection
  // to ~1e-14 s within that step (core/strategy response.cc); 1e-4 s allows
  // for the matrix-exponential rounding only.
  EXPECT_NEAR(out.settling_time_s(), unit.settling_time_s() / std::sqrt(sigma), 1e-4);
  // Response: 2 channels, starts at theta_0.
  ASSERT_EQ(out.response().trials_size(), 1);
  ASSERT_GE(out.response().trials(0).data_size(), 4);
  EXPECT_NEAR(out.response().trials(0).data(0), 5 * kDegree, 1e-12);
  EXPECT_NEAR(out.response().trials(0).data(1), 10 * kDegree, 1e-12);
  EXPECT_GT(out.peak_com_acceleration_m_per_s2(), 0.0);
}

TEST_F(RecoveryStrategyE2e, AnalyzeStrategiesErrorsNameTheField) {
  ExpectFieldError(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", Strategies(1.0, 1.0), "mu");
  ExpectFieldError(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", Strategies(0.99, 0.0),
                   "sigma");
  ExpectFieldError(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", Strategies(0.99, -2.0),
                   "sigma");
  auto bad_angles = Strategies(0.99, 1.0);
  bad_angles.add_initial_angles_rad(0.1);
  ExpectFieldError(&Stub::AnalyzeStrategies, "/v1:analyzeStrategies", bad_angles,
                   "initial_angles_rad");
}

// Zelei et al. 2021, Fig. 4, subject 9: gamma* = -2.98 -> -1.84 at (p*, d*) under
// +-10 % (read along the node-spiral line, window on d). a from Table 3
// (95 kg, 1.92 m, h = 0.55 l) by eq. (4); tau inverted from gamma* = -2.98
// (docs/delay.md). The paper prints 2 decimals: tolerance 0.01.
TEST_F(RecoveryStrategyE2e, DelaySensitivityDefaultsToThePapersFigure4) {
  const double l = 1.92, h = 0.55 * l, g = 9.81;
  const double a = 0.09 * g * h / (0.05 * l * l + h * h);
  const double gs = -2.98, qa = gs * gs - a, qb = 4 * gs;
  const double tau = (-qb - std::sqrt(qb * qb - 8 * qa)) / (2 * qa);
  balance::v1::AnalyzeDelayStabilityRequest r;
  r.set_a_per_s2(a);
  r.set_tau_s(tau);
  const auto line = Both(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r);
  EXPECT_NEAR(line.fastest().gamma_per_s(), -2.98, 1e-9);
  EXPECT_NEAR(line.fastest().worst_gamma_per_s(), -1.84, 0.01);
  // The explicit mode equals the default (and shares its cache entry).
  r.set_sensitivity_mode(balance::v1::SENSITIVITY_MODE_SEPARATION_LINE_D);
  const auto explicit_line = Both(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r);
  EXPECT_EQ(explicit_line.fastest().worst_gamma_per_s(), line.fastest().worst_gamma_per_s());
  EXPECT_EQ(explicit_line.metadata().cache(), balance::v1::CACHE_STATUS_HIT);
  // The gain box contains (p*, d*) itself, so its worst gamma_1 is >= gamma*;
  // it is the more pessimistic reading here (docs/delay.md: about -1.0).
  r.set_sensitivity_mode(balance::v1::SENSITIVITY_MODE_BOX);
  const auto box = Both(&Stub::AnalyzeDelayStability, "/v1:analyzeDelayStability", r);
  EXPECT_GE(box.fastest().worst_gamma_per_s(), box.fastest().gamma_per_s());
  EXPECT_GT(box.fastest().worst_gamma_per_s(), line.fastest().worst_gamma_per_s() + 0.3);
  // Unknown enum value.
  r.set_sensitivity_mode(static_cast<balance::v1::SensitivityMode>(7));
  grpc::ClientContext ctx;
  balance::v1::AnalyzeDelayStabilityResponse o;
  const auto st = stub_->AnalyzeDelayStability(&ctx, r, &o);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  const auto v = GrpcFieldViolations(st);
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v[0].first, "sensitivity_mode");
}

}  // namespace
}  // namespace balance::e2e
