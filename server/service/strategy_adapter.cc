// AnalyzeStrategies -> core/strategy (Kuo 1995): strategy-space LQR gains
// K_r = [sigma K1, sqrt(sigma) K2] (eq. 17), responses from theta_0
// (Figs. 5-6), peak COM acceleration (eq. 20), settling time, the exact
// vs phase-margin delay margins, the joint torques of eq. (13) on a
// caller-supplied three-link body (eq. 11) and the steady-state Kalman-Bucy
// estimator of Appendix A.B. FitStrategyObjectives lives in
// strategy_fit_adapter.cc.
#include <cmath>

#include "balance/v1/strategy.pb.h"
#include "server/service/method.h"
#include "server/service/qualified_call.h"
#include "server/service/validation.h"

#include "core/common/check.h"
#include "core/strategy/delay_margin.h"
#include "core/strategy/estimator.h"
#include "core/strategy/gains.h"
#include "core/strategy/joint_torques.h"
#include "core/strategy/objectives.h"
#include "core/strategy/response.h"
#include "core/strategy/strategy_space.h"

namespace balance::server {
namespace {

using balance::v1::AnalyzeStrategiesRequest;
using balance::v1::AnalyzeStrategiesResponse;

constexpr double kDefaultStep = 0.005;  // core default: 200 Hz
constexpr int kMaxSensors = 16;

// The proto shape of the body model: ThreeLinkModel holds fixed-size 6 x 6
// and 6 x 3 matrices. Its structure (eq. 11) and an invertible B_m2 are
// JointTorqueFeedback's checks.
void CheckBodyModel(const balance::v1::ThreeLinkModel& m, Violations* v) {
  CheckMatrix(m.state_matrix(), "body_model.state_matrix", 6, 6, true, v);
  CheckMatrix(m.input_matrix(), "body_model.input_matrix", 6, 3, true, v);
}

constexpr int kMaxSensorStates = 12;

// eq. (A.2) inputs: presence, proto shapes and the size limits here; sizes
// relative to each other, symmetry and definiteness of the noise PSDs and
// detectability of the augmented pair are the core's
// (AugmentWithSensorDynamics, SteadyStateKalmanFilter).
void CheckSensorEstimator(const balance::v1::KalmanEstimatorRequest& e, Violations* v) {
  const std::string f = "estimator.sensor_dynamics";
  const auto& s = e.sensor_dynamics();
  if (!IsEmpty(e.output_matrix())) {
    v->Add("estimator.output_matrix", "must be empty when sensor_dynamics is set (use its output_matrix)");
  }
  if (!IsEmpty(e.feedthrough_matrix())) {
    v->Add("estimator.feedthrough_matrix", "must be empty when sensor_dynamics is set");
  }
  if (CheckMatrix(s.state_matrix(), f + ".state_matrix", -1, -1, true, v) &&
      (s.state_matrix().rows() > static_cast<uint32_t>(kMaxSensorStates) ||
       s.state_matrix().cols() > static_cast<uint32_t>(kMaxSensorStates))) {
    v->Add(f + ".state_matrix", "must have at most 12 sensor states");
  }
  CheckMatrix(s.input_matrix(), f + ".input_matrix", -1, -1, true, v);
  if (CheckMatrix(s.output_matrix(), f + ".output_matrix", -1, -1, true, v) &&
      s.output_matrix().rows() > static_cast<uint32_t>(kMaxSensors)) {
    v->Add(f + ".output_matrix", "must have at most 16 rows (sensors)");
  }
  if (!IsEmpty(s.feedthrough_matrix())) {
    CheckMatrix(s.feedthrough_matrix(), f + ".feedthrough_matrix", -1, -1, false, v);
  }
  CheckMatrix(e.process_noise_psd(), "estimator.process_noise_psd", -1, -1, true, v);
  CheckMatrix(e.sensor_noise_psd(), "estimator.sensor_noise_psd", -1, -1, true, v);
}

// Presence, proto shapes, limits and the defaults here; the sizes of C, D,
// W, V against the strategy space, symmetry and definiteness of W and V,
// (A_r, C) detectable and (A_r, W) free of uncontrollable imaginary-axis
// modes are SteadyStateKalmanFilter's checks.
void CheckEstimator(balance::v1::KalmanEstimatorRequest* e, Violations* v) {
  // 0 = continuous only; the 1 s bound is a service limit (SampleNoiseModel
  // checks dt > 0).
  if (!std::isfinite(e->sample_period_s()) || e->sample_period_s() < 0 ||
      e->sample_period_s() > 1.0) {
    v->Add("estimator.sample_period_s", "must be 0 (continuous only) or in (0, 1] s");
  }
  if (e->has_sensor_dynamics()) {
    CheckSensorEstimator(*e, v);
    return;
  }
  const std::string c_field = "estimator.output_matrix";
  if (CheckMatrix(e->output_matrix(), c_field, -1, -1, true, v) &&
      e->output_matrix().rows() > static_cast<uint32_t>(kMaxSensors)) {
    v->Add(c_field, "must have at most 16 rows (sensors)");
  }
  // An explicit zero D and an absent D share a cache entry.
  if (!IsEmpty(e->feedthrough_matrix()) &&
      CheckMatrix(e->feedthrough_matrix(), "estimator.feedthrough_matrix", -1, -1, false, v) &&
      ToEigen(e->feedthrough_matrix()).isZero(0.0)) {
    e->clear_feedthrough_matrix();
  }
  CheckMatrix(e->process_noise_psd(), "estimator.process_noise_psd", -1, -1, true, v);
  CheckMatrix(e->sensor_noise_psd(), "estimator.sensor_noise_psd", -1, -1, true, v);
}

Status Normalize(AnalyzeStrategiesRequest* r, const ServiceLimits&) {
  // mu, sigma, phi, theta_0, duration and time step are the core's checks
  // (StrategyArguments()); the limits on the response length are the
  // service's.
  Violations v;
  if (r->initial_angles_rad_size() != 0 && r->initial_angles_rad_size() != 2) {
    v.Add("initial_angles_rad", "must be empty or [ankle, hip]");
  }
  if (r->duration_s() > 600) v.Add("duration_s", "must be <= 600 s");
  if (r->sample_period_s() == 0) r->set_sample_period_s(kDefaultStep);
  if (v.empty() && r->duration_s() / r->sample_period_s() > 1e6) {
    v.Add("sample_period_s", "duration_s / sample_period_s must be <= 1e6 samples");
  }
  if (r->include_joint_torques()) {
    if (!r->has_body_model()) {
      v.Add("body_model", "is required when include_joint_torques is true "
                          "(the paper prints no segment data; give A_m, B_m of eq. 11)");
    } else {
      CheckBodyModel(r->body_model(), &v);
    }
    if (r->initial_angles_rad_size() != 2) {
      v.Add("initial_angles_rad", "is required when include_joint_torques is true "
                                  "(torques are given along the response)");
    }
  } else if (r->has_body_model()) {
    v.Add("body_model", "only applies when include_joint_torques is true");
  }
  if (r->has_estimator()) CheckEstimator(r->mutable_estimator(), &v);
  return v.ToStatus();
}

namespace st = balance::strategy;

void SetJointTorques(const Eigen::MatrixXd& torques, double dt, balance::v1::Recording* rec) {
  rec->set_channel_count(3);
  for (const char* name : {"T_ank", "T_kne", "T_hip"}) {
    rec->add_channel_names(name);
    rec->add_channel_units("N*m");
  }
  rec->set_sample_period_s(dt);
  auto* data = rec->add_trials()->mutable_data();
  data->Reserve(static_cast<int>(torques.size()));
  for (Eigen::Index i = 0; i < torques.rows(); ++i) {
    for (Eigen::Index j = 0; j < 3; ++j) data->Add(torques(i, j));
  }
}

Status ComputeEstimator(const balance::v1::KalmanEstimatorRequest& e,
                        const st::StrategySpace& space,
                        balance::v1::KalmanEstimatorResponse* out) {
  st::EstimatorModel model;  // designed on eq. (8) (App. A.B)
  if (e.has_sensor_dynamics()) {
    const auto& sd = e.sensor_dynamics();
    const Eigen::MatrixXd C_s = ToEigen(sd.output_matrix());
    const Eigen::MatrixXd D_s = IsEmpty(sd.feedthrough_matrix())
                                    ? Eigen::MatrixXd::Zero(C_s.rows(), 4)
                                    : ToEigen(sd.feedthrough_matrix());
    const st::SensorAugmentedSystem aug =
        QualifiedCall(PrefixedOr("estimator.sensor_dynamics", {"A_s", "B_s", "C_s", "D_s"},
                                 "estimator.sensor_dynamics"),
                      [&] {
          return st::AugmentWithSensorDynamics(space.A_r, space.B_r, ToEigen(sd.state_matrix()),
                                               ToEigen(sd.input_matrix()), C_s, D_s);  // eq. (A.2)
        });
    model.A = aug.A;
    model.B = aug.B;
    model.C = aug.C;
    model.D = aug.D;
  } else {
    model.A = space.A_r;
    model.B = space.B_r;
    model.C = ToEigen(e.output_matrix());
    model.D = IsEmpty(e.feedthrough_matrix())
                  ? Eigen::MatrixXd::Zero(model.C.rows(), model.B.cols())
                  : ToEigen(e.feedthrough_matrix());
  }
  model.W = ToEigen(e.process_noise_psd());
  model.V = ToEigen(e.sensor_noise_psd());
  // The filter's "model.*" clash with the body model's: qualified
  // "estimator.*", or "estimator.augmented.*" when C, D and A come from the
  // sensor dynamics.
  const st::KalmanFilterSolution k = QualifiedCall(
      e.has_sensor_dynamics()
          ? PrefixedOr("estimator.augmented", {"model.W", "model.V"}, "estimator.sensor_dynamics")
          : PrefixedOr("estimator", {"model.C", "model.D", "model.W", "model.V"}, "estimator"),
      [&] { return st::SteadyStateKalmanFilter(model); });
  FromEigen(k.gain, out->mutable_gain());
  FromEigen(k.covariance, out->mutable_covariance());
  FromEigen(k.estimator_A, out->mutable_estimator_state_matrix());
  FromEigen(k.estimator_B, out->mutable_estimator_input_matrix());
  out->set_relative_residual(k.relative_residual);
  FromEigen(model.A, out->mutable_state_matrix());
  FromEigen(model.B, out->mutable_input_matrix());
  if (e.sample_period_s() > 0) {
    auto* d = out->mutable_discrete();
    // Everything the sampled filter sees derives from the continuous inputs
    // accepted above and the period, so what it rejects is the period.
    const auto sampled_step = [](const std::string&) { return std::string("estimator.sampled"); };
    const st::SampledNoiseModel sampled = QualifiedCall(sampled_step, [&] {
      return st::SampleNoiseModel(model.A, model.W, model.V, e.sample_period_s());
    });
    const st::DiscreteKalmanFilterSolution dk = QualifiedCall(sampled_step, [&] {
      return st::SteadyStateDiscreteKalmanFilter(sampled.A, model.C, sampled.W, sampled.V);
    });
    FromEigen(sampled.A, d->mutable_state_matrix());
    FromEigen(sampled.W, d->mutable_process_noise_covariance());
    FromEigen(sampled.V, d->mutable_sensor_noise_covariance());
    FromEigen(dk.predicted_covariance, d->mutable_predicted_covariance());
    FromEigen(dk.filtered_covariance, d->mutable_filtered_covariance());
    FromEigen(dk.innovation_covariance, d->mutable_innovation_covariance());
    FromEigen(dk.filter_gain, d->mutable_filter_gain());
    FromEigen(dk.predictor_gain, d->mutable_predictor_gain());
    d->set_relative_residual(dk.relative_residual);
  }
  return Status::Ok();
}

Status Compute(const AnalyzeStrategiesRequest& r, AnalyzeStrategiesResponse* out,
               const CallContext&) {
  const st::StrategySpace space = st::MakeStrategySpace();
  st::GainOptions go;
  go.objective.phi = r.phi_rad();
  const st::StrategyGains g = st::ComputeStrategyGains(space, r.mu(), r.sigma(), go);
  FromEigen(g.K_r, out->mutable_gain());
  FromEigen(g.K1, out->mutable_k1());
  FromEigen(g.K2, out->mutable_k2());
  if (r.initial_angles_rad_size() == 2) {
    const Eigen::Vector2d theta0(r.initial_angles_rad(0), r.initial_angles_rad(1));
    st::ResponseOptions ro;
    ro.duration = r.duration_s();
    ro.time_step = r.sample_period_s();
    const st::Response resp = st::SimulateResponse(space, g.K_r, theta0, go.objective.c_cm, ro);
    auto* rec = out->mutable_response();
    rec->set_channel_count(2);
    rec->add_channel_names("theta_ank");
    rec->add_channel_names("theta_hip");
    rec->add_channel_units("rad");
    rec->add_channel_units("rad");
    rec->set_sample_period_s(ro.time_step);
    auto* data = rec->add_trials()->mutable_data();
    for (Eigen::Index i = 0; i < resp.states.rows(); ++i) {
      data->Add(resp.states(i, 0));
      data->Add(resp.states(i, 1));
    }
    out->set_peak_com_acceleration_m_per_s2(
        st::PeakComAcceleration(space, g, theta0, go.objective.c_cm));
    out->set_settling_time_s(resp.settling_time);
    if (r.include_joint_torques()) {  // Normalize: body_model is given
      st::ThreeLinkModel body;
      body.A_m = ToEigen(r.body_model().state_matrix());
      body.B_m = ToEigen(r.body_model().input_matrix());
      // "model.*" of the torques is the body model ("body.model.A_m").
      QualifiedCall(PrefixedOr("body", {"model.A_m", "model.B_m"}, "body"), [&] {
        FromEigen(st::JointTorqueFeedback(body, space, g.K_r), out->mutable_torque_feedback());
        SetJointTorques(st::JointTorqueTrajectory(body, space, g.K_r, resp.states),
                        ro.time_step, out->mutable_joint_torques());
      });
    }
  }
  if (r.include_delay_margin()) {
    const st::DelayMarginResult exact = st::ExactDelayMargin(space.A_r, space.B_r, g.K_r);
    out->set_delay_margin_s(exact.delay_margin);
    const st::PhaseMarginEstimate pm = st::EstimateDelayFromPhaseMargin(space.A_r, space.B_r, g.K_r);
    out->set_delay_margin_phase_estimate_s(pm.delay);
    out->set_delay_margin_crossing_frequency_rad_per_s(exact.crossing_frequency);
    out->set_phase_margin_rad(pm.phase_margin);
    out->set_crossover_frequency_rad_per_s(pm.crossover_frequency);
    if (!pm.valid) {
      out->mutable_metadata()->add_warnings(
          "delay_margin_phase_estimate_s: the phase-margin estimate is not valid for this loop");
    }
  }
  if (r.has_estimator()) return ComputeEstimator(r.estimator(), space, out->mutable_estimator());
  return Status::Ok();
}

// ComputeStrategyGains, SimulateResponse and PeakComAcceleration name
// their scalars and options; the torques ("body.*"), the filter
// ("estimator.*", "estimator.augmented.*", "estimator.sensor_dynamics.*")
// and the sampled filter ("estimator.sampled") are qualified in Compute,
// where arguments the adapter derived name their request block.
ArgumentMap StrategyArguments() {
  return ArgumentMap{
      {"mu", "mu"},
      {"sigma", "sigma"},
      {"options.objective.phi", "phi_rad"},
      {"theta0", "initial_angles_rad"},
      {"x0", "initial_angles_rad"},
      {"options.duration", "duration_s"},
      {"options.time_step", "sample_period_s"},
      {"body", "body_model"},
      {"body.model.A_m", "body_model.state_matrix"},
      {"body.model.B_m", "body_model.input_matrix"},
      {"estimator", "estimator"},
      {"estimator.model.C", "estimator.output_matrix"},
      {"estimator.model.D", "estimator.feedthrough_matrix"},
      {"estimator.model.W", "estimator.process_noise_psd"},
      {"estimator.model.V", "estimator.sensor_noise_psd"},
      {"estimator.augmented.model.W", "estimator.process_noise_psd"},
      {"estimator.augmented.model.V", "estimator.sensor_noise_psd"},
      {"estimator.sensor_dynamics", "estimator.sensor_dynamics"},
      {"estimator.sensor_dynamics.A_s", "estimator.sensor_dynamics.state_matrix"},
      {"estimator.sensor_dynamics.B_s", "estimator.sensor_dynamics.input_matrix"},
      {"estimator.sensor_dynamics.C_s", "estimator.sensor_dynamics.output_matrix"},
      {"estimator.sensor_dynamics.D_s", "estimator.sensor_dynamics.feedthrough_matrix"},
      {"estimator.sampled", "estimator.sample_period_s"},
  };
}

}  // namespace

MethodSpec AnalyzeStrategiesMethod() {
  MethodSpec m = MakeMethod<AnalyzeStrategiesRequest, AnalyzeStrategiesResponse>(
      "AnalyzeStrategies", "core/strategy", "mu",
      &Normalize, &Compute);
  m.arguments = StrategyArguments();
  return m;
}

}  // namespace balance::server
