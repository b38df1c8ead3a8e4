// IdentifySystem with ESTIMATOR_ML and ESTIMATOR_GMM over both transports:
// the served estimate is the core's, and where sensor noise is as large as
// the sway (Lee, Zhang & Hogan 2021, case 1, sigma_v = 0.005) the
// maximum-likelihood gains beat CR(10)'s on the same recording.
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include "core/control/controller_gain.h"
#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/identification/estimators.h"
#include "core/identification/gmm_estimator.h"
#include "core/identification/ml_estimator.h"
#include "tests/e2e/both_transports_fixture.h"
#include "tests/e2e/matrix_message.h"

namespace balance::e2e {
namespace {

using balance::v1::IdentifySystemRequest;
using balance::v1::IdentifySystemResponse;
constexpr char kIdentifyRoute[] = "/v1:identifySystem";

struct NoisyDip {
  control::LeePaperCase paper = control::MakeLeePaperCase(1, 0.01);
  identification::TrialSet data;
  identification::TrialSet states;  // the same trials without sensor noise
  IdentifySystemRequest request;
};

// The paper's 5 trials x 9000 samples of case 1 at sigma_e = 0.01,
// sigma_v = 0.005: the cell where CR(10) is worst.
const NoisyDip& NoisyDipRecording() {
  static const NoisyDip d = [] {
    NoisyDip n;
    control::DipSimulationOptions o;
    o.sensory_noise_sd = 0.01;
    o.motor_noise_sd = 0.01;
    o.measurement_noise_sd = 0.005;
    o.initial_condition = control::InitialCondition::kStationary;
    o.seed = 21;
    n.data.sample_period = o.dt;
    n.data.trials = control::SimulateDip(n.paper.parameters, n.paper.lqr.K, o);
    // The sensor noise v is drawn after e and eta at every step, so the same
    // seed without it gives the same trajectories.
    control::DipSimulationOptions clean = o;
    clean.measurement_noise_sd = 0.0;
    n.states.sample_period = o.dt;
    n.states.trials = control::SimulateDip(n.paper.parameters, n.paper.lqr.K, clean);
    auto* rec = n.request.mutable_recording();
    rec->set_channel_count(4);
    rec->set_sample_period_s(o.dt);
    for (const Eigen::MatrixXd& x : n.data.trials) {
      auto* data = rec->add_trials()->mutable_data();
      for (Eigen::Index t = 0; t < x.rows(); ++t) {
        for (int c = 0; c < 4; ++c) data->Add(x(t, c));
      }
    }
    n.request.mutable_plant();  // Table 1, semi-implicit Euler
    return n;
  }();
  return d;
}

class IterativeE2e : public BothTransportsTest {};

TEST_F(IterativeE2e, MaximumLikelihoodIsTheCoresEstimateAndBeatsCrWhereNoiseIsLarge) {
  const NoisyDip& d = NoisyDipRecording();
  IdentifySystemRequest ml = d.request;
  ml.set_estimator(balance::v1::ESTIMATOR_ML);
  const IdentifySystemResponse out = Both(&Stub::IdentifySystem, kIdentifyRoute, ml);

  // The same estimate as the core called directly with the service's
  // options (structured model because a plant is given, CR(10) start).
  identification::MlOptions o;
  o.compute_standard_errors = false;
  const identification::MlEstimate direct = identification::EstimateMl(d.data, o);
  EXPECT_EQ((ToEigen(out.closed_loop()) - direct.A).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(out.iterative().iterations(), static_cast<uint32_t>(direct.summary.iterations));
  // EM may stop at its iteration limit where the noise is this large (it
  // creeps); then the response says so in a warning.
  EXPECT_EQ(out.iterative().converged(), direct.summary.converged);
  if (!out.iterative().converged()) {
    bool warned = false;
    for (const std::string& w : out.metadata().warnings()) {
      warned = warned || w.rfind("NOT_CONVERGED", 0) == 0;
    }
    EXPECT_TRUE(warned);
  }
  // The estimated sensor noise of the angle channels is the simulated 0.005
  // (position channels are well determined: within 10 %).
  ASSERT_EQ(out.iterative().measurement_noise_sd_size(), 4);
  EXPECT_NEAR(out.iterative().measurement_noise_sd(0), 0.005, 0.0005);
  EXPECT_NEAR(out.iterative().measurement_noise_sd(1), 0.005, 0.0005);

  IdentifySystemRequest cr = d.request;
  grpc::ClientContext ctx;
  IdentifySystemResponse cr_out;
  ASSERT_TRUE(stub_->IdentifySystem(&ctx, cr, &cr_out).ok());
  const double e_ml =
      control::RelativeSpectralError(d.paper.lqr.K, ToEigen(out.controller_gain()));
  const double e_cr =
      control::RelativeSpectralError(d.paper.lqr.K, ToEigen(cr_out.controller_gain()));
  // The floor: OLS on the noise-free states of the same trials.
  identification::EstimatorOptions eo;
  eo.compute_standard_errors = false;
  const double e_floor = control::RelativeSpectralError(
      d.paper.lqr.K, control::EstimateContinuousGainFromDiscrete(
                         d.paper.continuous, identification::EstimateOls(d.states, eo).A, 0.01)
                         .K);
  std::printf("e_K: ML %.4f, CR(10) %.4f, floor (OLS on clean states) %.4f\n", e_ml, e_cr,
              e_floor);
  // Over seeds 1-5 of this cell ML averaged 2.8 % against CR(10)'s 32 % and
  // a 2.5 % floor (docs/identification.md): at least halving CR's error and
  // staying within 3 points of the floor leaves room for one seed's spread.
  EXPECT_LT(e_ml, 0.5 * e_cr);
  EXPECT_LT(e_ml, e_floor + 0.03);
}

TEST_F(IterativeE2e, GmmIsTheCoresEstimate) {
  const NoisyDip& d = NoisyDipRecording();
  IdentifySystemRequest gmm = d.request;
  gmm.set_estimator(balance::v1::ESTIMATOR_GMM);
  gmm.set_jackknife(true);
  const IdentifySystemResponse out = Both(&Stub::IdentifySystem, kIdentifyRoute, gmm);
  identification::GmmOptions o;
  const identification::GmmEstimate direct = identification::EstimateGmm(d.data, o);
  EXPECT_EQ((ToEigen(out.closed_loop()) - direct.A).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(out.iterative().j_statistic(), direct.j_statistic);
  EXPECT_EQ(out.closed_loop_standard_error().data_size(), 16);
  EXPECT_EQ(out.controller_gain_standard_error().data_size(), 8);
}

TEST_F(IterativeE2e, OptionsTheIterativeEstimatorsDoNotTakeNameTheirField) {
  IdentifySystemRequest r = NoisyDipRecording().request;
  r.set_estimator(balance::v1::ESTIMATOR_ML);
  r.set_auto_lag(true);
  ExpectFieldError(&Stub::IdentifySystem, kIdentifyRoute, r, "auto_lag");
  r.set_auto_lag(false);
  auto* h = r.mutable_measurement_matrix();
  h->set_rows(4);
  h->set_cols(4);
  for (int i = 0; i < 16; ++i) h->add_data(i % 5 == 0 ? 2.0 : 0.0);
  ExpectFieldError(&Stub::IdentifySystem, kIdentifyRoute, r, "measurement_matrix");
}

TEST_F(IterativeE2e, CapabilitiesListTheNewEstimators) {
  grpc::ClientContext ctx;
  balance::v1::Capabilities caps;
  ASSERT_TRUE(stub_->GetCapabilities(&ctx, {}, &caps).ok());
  std::set<int> e(caps.estimators().begin(), caps.estimators().end());
  EXPECT_TRUE(e.count(balance::v1::ESTIMATOR_ML));
  EXPECT_TRUE(e.count(balance::v1::ESTIMATOR_GMM));
}

}  // namespace
}  // namespace balance::e2e
