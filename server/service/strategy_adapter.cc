// AnalyzeStrategies -> core/strategy (Kuo 1995): strategy-space LQR gains
// K_r = [sigma K1, sqrt(sigma) K2] (eq. 17), responses from theta_0
// (Figs. 5-6), peak COM acceleration (eq. 20), settling time, the exact
// vs phase-margin delay margins, the joint torques of eq. (13) on a
// caller-supplied three-link body (eq. 11) and the steady-state Kalman-Bucy
// estimator of Appendix A.B. FitStrategyObjectives lives in
// strategy_fit_adapter.cc.
#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "balance/v1/strategy.pb.h"
#include "server/service/method.h"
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

// Rank of m by singular values, relative tolerance 1e-10.
Eigen::Index NumericalRank(const Eigen::MatrixXd& m) {
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(m).singularValues();
  if (sv.size() == 0 || sv(0) == 0.0) return 0;
  return (sv.array() > 1e-10 * sv(0)).count();
}

// A_r of eq. (8): a double integrator per joint (the structure of the
// strategy space, not a body parameter).
Eigen::Matrix4d StrategySpaceA() {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a.topRightCorner<2, 2>().setIdentity();
  return a;
}

bool IsSymmetric(const Eigen::MatrixXd& m) {
  // Same rule as core/strategy/estimator.cc, so what passes here passes there.
  return (m - m.transpose()).norm() <= 1e-12 * std::max(1.0, m.norm());
}

void CheckBodyModel(const balance::v1::ThreeLinkModel& m, Violations* v) {
  const std::string a_field = "body_model.state_matrix", b_field = "body_model.input_matrix";
  if (CheckMatrix(m.state_matrix(), a_field, 6, 6, true, v)) {
    const Eigen::MatrixXd a = ToEigen(m.state_matrix());
    const bool kinematic = a.topLeftCorner(3, 3).isZero(1e-12) &&
                           a.topRightCorner(3, 3).isIdentity(1e-12);
    if (!kinematic) {
      v->Add(a_field, "upper half must be [0 I]: x_m = [angles; rates] (eq. 11)");
    }
  }
  if (CheckMatrix(m.input_matrix(), b_field, 6, 3, true, v)) {
    const Eigen::MatrixXd b = ToEigen(m.input_matrix());
    if (!b.topRows(3).isZero(1e-12)) {
      v->Add(b_field, "upper half must be zero: torques act on the accelerations (eq. 11)");
    } else if (NumericalRank(b.bottomRows(3)) < 3) {
      v->Add(b_field, "lower half B_m2 must be invertible (eq. 13 solves with it)");
    }
  }
}

// Sizes, symmetry and definiteness of the noise model, and the two
// conditions for a stabilizing filter Riccati solution on A_r (all poles at
// 0): (A_r, C) observable and (A_r, W^1/2) controllable. Zero D is dropped
// so that an explicit zero and an absent D share a cache entry.
constexpr int kMaxSensorStates = 12;

// eq. (A.2) inputs: shapes and finiteness here, detectability of the
// augmented pair by the core's CARE (reported on `estimator`).
void CheckSensorEstimator(balance::v1::KalmanEstimatorRequest* e, Violations* v) {
  const std::string f = "estimator.sensor_dynamics";
  const auto& s = e->sensor_dynamics();
  if (!IsEmpty(e->output_matrix())) {
    v->Add("estimator.output_matrix", "must be empty when sensor_dynamics is set (use its output_matrix)");
  }
  if (!IsEmpty(e->feedthrough_matrix())) {
    v->Add("estimator.feedthrough_matrix", "must be empty when sensor_dynamics is set");
  }
  const bool a_ok = CheckMatrix(s.state_matrix(), f + ".state_matrix", -1, -1, true, v) &&
                    s.state_matrix().rows() == s.state_matrix().cols();
  if (!a_ok || s.state_matrix().rows() > static_cast<uint32_t>(kMaxSensorStates)) {
    v->Add(f + ".state_matrix", "must be square, 1 to 12 sensor states");
    return;
  }
  const int q = static_cast<int>(s.state_matrix().rows());
  CheckMatrix(s.input_matrix(), f + ".input_matrix", q, 4, true, v);
  const bool c_ok = CheckMatrix(s.output_matrix(), f + ".output_matrix", -1, q, true, v);
  if (!c_ok || s.output_matrix().rows() > static_cast<uint32_t>(kMaxSensors)) {
    if (c_ok) v->Add(f + ".output_matrix", "must have at most 16 rows (sensors)");
    return;
  }
  const int p = static_cast<int>(s.output_matrix().rows());
  if (!IsEmpty(s.feedthrough_matrix())) {
    CheckMatrix(s.feedthrough_matrix(), f + ".feedthrough_matrix", p, 4, false, v);
  }
  const std::string w_field = "estimator.process_noise_psd";
  if (CheckMatrix(e->process_noise_psd(), w_field, 4 + q, 4 + q, true, v)) {
    const Eigen::MatrixXd W = ToEigen(e->process_noise_psd());
    if (!IsSymmetric(W) ||
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(W, Eigen::EigenvaluesOnly).eigenvalues()(0) <
            -1e-12 * std::max(1.0, W.norm())) {
      v->Add(w_field, "must be symmetric positive semi-definite ((4 + q) x (4 + q) over [x_r; x_s])");
    }
  }
  const std::string v_field = "estimator.sensor_noise_psd";
  if (CheckMatrix(e->sensor_noise_psd(), v_field, p, p, true, v)) {
    const Eigen::MatrixXd V = ToEigen(e->sensor_noise_psd());
    if (!IsSymmetric(V) || Eigen::LLT<Eigen::MatrixXd>(V).info() != Eigen::Success) {
      v->Add(v_field, "must be symmetric positive definite");
    }
  }
}

void CheckEstimator(balance::v1::KalmanEstimatorRequest* e, Violations* v) {
  if (!std::isfinite(e->sample_period_s()) || e->sample_period_s() < 0 ||
      e->sample_period_s() > 1.0) {
    v->Add("estimator.sample_period_s", "must be 0 (continuous only) or in (0, 1] s");
  }
  if (e->has_sensor_dynamics()) {
    CheckSensorEstimator(e, v);
    return;
  }
  const std::string c_field = "estimator.output_matrix";
  const std::string d_field = "estimator.feedthrough_matrix";
  const std::string w_field = "estimator.process_noise_psd";
  const std::string v_field = "estimator.sensor_noise_psd";
  const Eigen::Matrix4d A = StrategySpaceA();
  const bool c_ok = CheckMatrix(e->output_matrix(), c_field, -1, 4, true, v);
  if (c_ok && e->output_matrix().rows() > static_cast<uint32_t>(kMaxSensors)) {
    v->Add(c_field, "must have at most 16 rows (sensors)");
    return;
  }
  const int p = c_ok ? static_cast<int>(e->output_matrix().rows()) : -1;
  if (c_ok) {
    const Eigen::MatrixXd C = ToEigen(e->output_matrix());
    Eigen::MatrixXd obs(2 * p, 4);  // A_r^2 = 0: [C; C A_r] spans the rest
    obs << C, C * A;
    if (NumericalRank(obs) < 4) {
      v->Add(c_field, "(A_r, C) must be observable: [C; C A_r] must have rank 4 "
                      "(A_r has all poles at s = 0, so every state must be sensed)");
    }
  }
  if (!IsEmpty(e->feedthrough_matrix()) &&
      CheckMatrix(e->feedthrough_matrix(), d_field, p, 2, false, v) &&
      ToEigen(e->feedthrough_matrix()).isZero(0.0)) {
    e->clear_feedthrough_matrix();
  }
  if (CheckMatrix(e->process_noise_psd(), w_field, 4, 4, true, v)) {
    const Eigen::MatrixXd W = ToEigen(e->process_noise_psd());
    const double w_min =
        IsSymmetric(W)
            ? Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(W, Eigen::EigenvaluesOnly)
                  .eigenvalues()(0)
            : -1.0;
    if (!IsSymmetric(W) || w_min < -1e-12 * std::max(1.0, W.norm())) {
      v->Add(w_field, "must be symmetric positive semi-definite");
    } else {
      Eigen::MatrixXd ctrb(4, 8);  // range [W, A_r W] = range [G, A_r G], G G' = W
      ctrb << W, A * W;
      if (NumericalRank(ctrb) < 4) {
        v->Add(w_field, "must excite every mode: [W, A_r W] must have rank 4 "
                        "(e.g. noise on both joint accelerations)");
      }
    }
  }
  if (CheckMatrix(e->sensor_noise_psd(), v_field, p, p, true, v) && c_ok) {
    const Eigen::MatrixXd V = ToEigen(e->sensor_noise_psd());
    if (!IsSymmetric(V) || Eigen::LLT<Eigen::MatrixXd>(V).info() != Eigen::Success) {
      v->Add(v_field, "must be symmetric positive definite");
    }
  }
}

Status Normalize(AnalyzeStrategiesRequest* r, const ServiceLimits&) {
  Violations v;
  if (!std::isfinite(r->mu()) || r->mu() < 0 || r->mu() >= 1) v.Add("mu", "must be in [0, 1)");
  CheckPositive(r->sigma(), "sigma", &v);
  CheckFinite(r->phi_rad(), "phi_rad", &v);
  if (r->initial_angles_rad_size() != 0 && r->initial_angles_rad_size() != 2) {
    v.Add("initial_angles_rad", "must be empty or [ankle, hip]");
  }
  for (double x : r->initial_angles_rad()) {
    if (!std::isfinite(x)) v.Add("initial_angles_rad", "must be finite");
  }
  CheckNonNegative(r->duration_s(), "duration_s", &v);
  if (r->duration_s() > 600) v.Add("duration_s", "must be <= 600 s");
  if (r->sample_period_s() == 0) r->set_sample_period_s(kDefaultStep);
  CheckPositive(r->sample_period_s(), "sample_period_s", &v);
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

// Runs f; a core InvalidInput becomes INVALID_ARGUMENT on `field` (the
// method's primary field "mu" would name the wrong part of the request).
template <class F>
Status OnField(const std::string& field, F&& f) {
  try {
    f();
    return Status::Ok();
  } catch (const balance::InvalidInput& e) {
    return Status(Code::kInvalidArgument, field + ": " + e.what(),
                  {FieldViolation{field, e.what()}});
  }
}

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
    st::SensorAugmentedSystem aug;
    Status s = OnField("estimator.sensor_dynamics", [&] {
      aug = st::AugmentWithSensorDynamics(space.A_r, space.B_r, ToEigen(sd.state_matrix()),
                                          ToEigen(sd.input_matrix()), C_s, D_s);  // eq. (A.2)
    });
    if (!s.ok()) return s;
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
  st::KalmanFilterSolution k;
  Status s = OnField("estimator", [&] { k = st::SteadyStateKalmanFilter(model); });
  if (!s.ok()) return s;
  FromEigen(k.gain, out->mutable_gain());
  FromEigen(k.covariance, out->mutable_covariance());
  FromEigen(k.estimator_A, out->mutable_estimator_state_matrix());
  FromEigen(k.estimator_B, out->mutable_estimator_input_matrix());
  out->set_relative_residual(k.relative_residual);
  FromEigen(model.A, out->mutable_state_matrix());
  FromEigen(model.B, out->mutable_input_matrix());
  if (e.sample_period_s() > 0) {
    auto* d = out->mutable_discrete();
    st::SampledNoiseModel sampled;
    st::DiscreteKalmanFilterSolution dk;
    s = OnField("estimator.sample_period_s", [&] {
      sampled = st::SampleNoiseModel(model.A, model.W, model.V, e.sample_period_s());
      dk = st::SteadyStateDiscreteKalmanFilter(sampled.A, model.C, sampled.W, sampled.V);
    });
    if (!s.ok()) return s;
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
      Status s = OnField("body_model", [&] {
        FromEigen(st::JointTorqueFeedback(body, space, g.K_r), out->mutable_torque_feedback());
        SetJointTorques(st::JointTorqueTrajectory(body, space, g.K_r, resp.states),
                        ro.time_step, out->mutable_joint_torques());
      });
      if (!s.ok()) return s;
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

}  // namespace

MethodSpec AnalyzeStrategiesMethod() {
  return MakeMethod<AnalyzeStrategiesRequest, AnalyzeStrategiesResponse>(
      "AnalyzeStrategies", "core/strategy", "mu",
      &Normalize, &Compute);
}

}  // namespace balance::server
