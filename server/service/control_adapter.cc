// DesignLqr and SimulateTrials -> core/control (DIP model of Table 1 /
// de Leva scaling, App. 4 discretizations, CARE/DARE with verified
// residual, seeded simulators of eq. (14) and of the nonlinear DIP).
// Normalize checks proto shapes, limits, enum values and option
// combinations; the numerical preconditions (sizes relative to each other,
// symmetry and definiteness of the weights, stabilizability, ranges of the
// body and simulation parameters) are the core's, mapped to the request
// fields by LqrArguments() / SimulateArguments().
#include <cmath>

#include "balance/v1/control.pb.h"
#include "server/service/method.h"
#include "server/service/control_adapter.h"
#include "server/service/validation.h"

#include "core/control/controller_gain.h"
#include "core/control/discretization.h"
#include "core/control/dip_model.h"
#include "core/control/dip_simulator.h"
#include "core/control/lqr.h"
#include "core/control/scalar_simulator.h"

namespace balance::server {

using balance::v1::DesignLqrRequest;
using balance::v1::DesignLqrResponse;
using balance::v1::SimulateTrialsRequest;
using balance::v1::SimulateTrialsResponse;

void CheckPendulumParameters(const balance::v1::DoublePendulumParameters& p,
                             const std::string& field, Violations* v) {
  const bool mass = p.body_mass_kg() != 0, height = p.body_height_m() != 0;
  if (mass != height) {
    v->Add(field, "body_mass_kg and body_height_m go together (both 0 = Table 1)");
  }
}

namespace {

constexpr int kMaxStates = 64;
constexpr double kDefaultDt = 0.01;  // the paper's 100 Hz

Status NormalizeLqr(DesignLqrRequest* r, const ServiceLimits&) {
  Violations v;
  if (r->time_domain() == balance::v1::TIME_DOMAIN_UNSPECIFIED) {
    r->set_time_domain(balance::v1::TIME_DOMAIN_CONTINUOUS);
  }
  if (!balance::v1::TimeDomain_IsValid(r->time_domain())) v.Add("time_domain", "unknown enum value");
  if (!balance::v1::LqrCase_IsValid(r->lqr_case())) v.Add("lqr_case", "unknown enum value");
  if (!balance::v1::Discretization_IsValid(r->discretization())) {
    v.Add("discretization", "unknown enum value");
  }
  if (!v.empty()) return v.ToStatus();
  const bool custom_plant = !IsEmpty(r->state_matrix()) || !IsEmpty(r->input_matrix());
  const bool discrete = r->time_domain() == balance::v1::TIME_DOMAIN_DISCRETE;
  if (custom_plant) {
    if (r->has_double_pendulum()) v.Add("double_pendulum", "give either a plant or double_pendulum, not both");
    if (r->lqr_case() != balance::v1::LQR_CASE_UNSPECIFIED) {
      v.Add("lqr_case", "only applies to the double pendulum");
    }
    if (r->sample_period_s() != 0 || r->discretization() != 0) {
      v.Add(r->sample_period_s() != 0 ? "sample_period_s" : "discretization",
            "only applies to the double pendulum (give a discrete plant directly)");
    }
    if (!CheckMatrix(r->state_matrix(), "state_matrix", -1, -1, true, &v)) return v.ToStatus();
    if (r->state_matrix().rows() > kMaxStates || r->state_matrix().cols() > kMaxStates) {
      v.Add("state_matrix", "must be at most 64 x 64");
      return v.ToStatus();
    }
    CheckMatrix(r->input_matrix(), "input_matrix", -1, -1, true, &v);
  } else {
    CheckPendulumParameters(r->double_pendulum(), "double_pendulum", &v);
    if (discrete) {
      if (r->sample_period_s() == 0) r->set_sample_period_s(kDefaultDt);
      if (r->discretization() == balance::v1::DISCRETIZATION_UNSPECIFIED) {
        r->set_discretization(balance::v1::DISCRETIZATION_SEMI_IMPLICIT_EULER);
      }
    } else if (r->sample_period_s() != 0) {
      v.Add("sample_period_s", "only applies to a discrete design");
    }
  }
  const bool preset = r->lqr_case() != balance::v1::LQR_CASE_UNSPECIFIED;
  if (preset) {
    if (!IsEmpty(r->state_weight()) || !IsEmpty(r->input_weight())) {
      v.Add("lqr_case", "give either lqr_case or state_weight/input_weight");
    }
  } else {
    CheckMatrix(r->state_weight(), "state_weight", -1, -1, true, &v);
    CheckMatrix(r->input_weight(), "input_weight", -1, -1, true, &v);
  }
  return v.ToStatus();
}

namespace ctl = balance::control;

ctl::DiscretizationMethod Method(balance::v1::Discretization d) {
  return d == balance::v1::DISCRETIZATION_ZERO_ORDER_HOLD
             ? ctl::DiscretizationMethod::kZeroOrderHold
             : ctl::DiscretizationMethod::kSemiImplicitEuler;
}

ctl::DipParameters Parameters(const balance::v1::DoublePendulumParameters& p) {
  if (p.body_mass_kg() > 0) {
    return ctl::DipParameters::FromBodyMassAndHeight(p.body_mass_kg(), p.body_height_m());
  }
  return ctl::DipParameters::Table1();
}

void AddEigenvalues(const Eigen::VectorXcd& ev,
                    google::protobuf::RepeatedPtrField<balance::v1::Complex>* out) {
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    auto* c = out->Add();
    c->set_real(ev(i).real());
    c->set_imag(ev(i).imag());
  }
}

Status ComputeLqr(const DesignLqrRequest& r, DesignLqrResponse* out,
                  const CallContext&) {
  const bool discrete = r.time_domain() == balance::v1::TIME_DOMAIN_DISCRETE;
  Eigen::MatrixXd A, B;
  if (!IsEmpty(r.state_matrix())) {
    A = ToEigen(r.state_matrix());
    B = ToEigen(r.input_matrix());
  } else {
    ctl::LinearModel model = ctl::LinearizeDipUpright(Parameters(r.double_pendulum()));
    if (discrete) {
      model = ctl::ContinuousToDiscrete(model, r.sample_period_s(), Method(r.discretization()));
    }
    A = model.A;
    B = model.B;
  }
  Eigen::MatrixXd Q, R;
  if (r.lqr_case() != balance::v1::LQR_CASE_UNSPECIFIED) {
    const ctl::LqrWeights w =
        ctl::LeePaperLqrWeights(r.lqr_case() == balance::v1::LQR_CASE_1 ? 1 : 2);
    Q = w.Q;
    R = w.R;
  } else {
    Q = ToEigen(r.state_weight());
    R = ToEigen(r.input_weight());
  }
  const ctl::LqrSolution s = discrete ? ctl::SolveDiscreteLqr(A, B, Q, R)
                                      : ctl::SolveContinuousLqr(A, B, Q, R);
  FromEigen(s.K, out->mutable_gain());
  FromEigen(s.P, out->mutable_riccati_solution());
  AddEigenvalues(s.closed_loop_eigenvalues, out->mutable_closed_loop_eigenvalues());
  out->set_relative_residual(s.relative_residual);
  FromEigen(A, out->mutable_state_matrix());
  FromEigen(B, out->mutable_input_matrix());
  return Status::Ok();
}

Status NormalizeSimulate(SimulateTrialsRequest* r, const ServiceLimits& limits) {
  Violations v;
  if (r->model_case() == SimulateTrialsRequest::MODEL_NOT_SET) {
    v.Add("model", "one of scalar or pendulum is required");
    return v.ToStatus();
  }
  // Stricter than the simulators' num_samples >= 1: a recording needs two
  // samples to identify anything.
  if (r->samples_per_trial() < 2) v.Add("samples_per_trial", "must be >= 2");
  if (r->sample_period_s() == 0) r->set_sample_period_s(kDefaultDt);
  // The scalar simulator has no time step, so its period is checked here.
  if (r->has_scalar()) CheckPositive(r->sample_period_s(), "sample_period_s", &v);
  const uint64_t channels = r->has_scalar() ? 1 : 4;
  // trial_count * samples_per_trial fits in 64 bits (both are 32-bit), the
  // product with the channels may not: compare against the limit / channels.
  const uint64_t samples = uint64_t{r->trial_count()} * r->samples_per_trial();
  if (samples > limits.max_simulated_values / channels) {
    v.Add("samples_per_trial", "trial_count * samples_per_trial * channels = " +
                                   std::to_string(samples) + " * " + std::to_string(channels) +
                                   " exceeds " + std::to_string(limits.max_simulated_values));
  }
  if (r->has_scalar()) {
    // Stricter than the simulator's sigma_w >= 0: without process noise
    // the stationary series is identically zero.
    CheckPositive(r->scalar().process_noise_sd(), "scalar.process_noise_sd", &v);
  } else {
    auto* p = r->mutable_pendulum();
    CheckPendulumParameters(p->double_pendulum(), "pendulum.double_pendulum", &v);
    if (!balance::v1::LqrCase_IsValid(p->lqr_case())) v.Add("pendulum.lqr_case", "unknown enum value");
    if (!IsEmpty(p->gain())) {
      CheckMatrix(p->gain(), "pendulum.gain", -1, -1, false, &v);
      if (p->lqr_case() != balance::v1::LQR_CASE_UNSPECIFIED) {
        v.Add("pendulum.lqr_case", "give either gain or lqr_case");
      }
    } else if (p->lqr_case() == balance::v1::LQR_CASE_UNSPECIFIED) {
      p->set_lqr_case(balance::v1::LQR_CASE_1);
    }
  }
  return v.ToStatus();
}

void ToRecording(const std::vector<Eigen::MatrixXd>& trials, double dt,
                 const std::vector<const char*>& names,
                 const std::vector<const char*>& units, balance::v1::Recording* out) {
  out->set_channel_count(static_cast<uint32_t>(names.size()));
  out->set_sample_period_s(dt);
  for (const char* n : names) out->add_channel_names(n);
  for (const char* u : units) out->add_channel_units(u);
  for (const Eigen::MatrixXd& t : trials) {
    auto* data = out->add_trials()->mutable_data();
    data->Resize(static_cast<int>(t.size()), 0.0);
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        data->mutable_data(), t.rows(), t.cols()) = t;
  }
}

Status ComputeSimulate(const SimulateTrialsRequest& r, SimulateTrialsResponse* out,
                       const CallContext&) {
  if (r.has_scalar()) {
    ctl::ScalarSimulationOptions o;
    o.a = r.scalar().a();
    o.sigma_w = r.scalar().process_noise_sd();
    o.sigma_v = r.scalar().measurement_noise_sd();
    o.num_samples = static_cast<int>(r.samples_per_trial());
    o.num_trials = static_cast<int>(r.trial_count());
    o.seed = r.seed();
    ToRecording(ctl::SimulateScalarSystem(o), r.sample_period_s(), {"z"}, {"1"},
                out->mutable_recording());
    Eigen::MatrixXd a(1, 1);
    a(0, 0) = o.a;
    FromEigen(a, out->mutable_true_closed_loop());
    return Status::Ok();
  }
  const auto& p = r.pendulum();
  const ctl::DipParameters params = Parameters(p.double_pendulum());
  const ctl::LinearModel lin = ctl::LinearizeDipUpright(params);
  Eigen::MatrixXd K;
  if (!IsEmpty(p.gain())) {
    K = ToEigen(p.gain());
  } else {
    const ctl::LqrWeights w =
        ctl::LeePaperLqrWeights(p.lqr_case() == balance::v1::LQR_CASE_2 ? 2 : 1);
    K = ctl::SolveContinuousLqr(lin.A, lin.B, w.Q, w.R).K;
  }
  ctl::DipSimulationOptions o;
  o.dt = r.sample_period_s();
  o.num_samples = static_cast<int>(r.samples_per_trial());
  o.num_trials = static_cast<int>(r.trial_count());
  o.sensory_noise_sd = p.sensory_noise_sd();
  o.motor_noise_sd = p.motor_noise_sd();
  o.measurement_noise_sd = p.measurement_noise_sd();
  o.seed = r.seed();
  ToRecording(ctl::SimulateDip(params, K, o), o.dt, {"q1", "q2", "dq1", "dq2"},
              {"rad", "rad", "rad/s", "rad/s"}, out->mutable_recording());
  // The linearized closed loop the data come from, discretized like the
  // simulator integrates (semi-implicit Euler).
  const ctl::LinearModel d = ctl::ContinuousToDiscrete(
      lin, o.dt, ctl::DiscretizationMethod::kSemiImplicitEuler);
  FromEigen(d.A - d.B * K, out->mutable_true_closed_loop());
  return Status::Ok();
}

// DesignLqr: SolveContinuousLqr / SolveDiscreteLqr name A, B, Q, R; the DIP
// path adds FromBodyMassAndHeight and ContinuousToDiscrete (dt, method).
ArgumentMap LqrArguments() {
  return ArgumentMap{
      {"A", "state_matrix"},
      {"B", "input_matrix"},
      {"Q", "state_weight"},
      {"R", "input_weight"},
      {"mass_kg", "double_pendulum.body_mass_kg"},
      {"height_m", "double_pendulum.body_height_m"},
      {"dt", "sample_period_s"},
      {"method", "discretization"},
  };
}

// SimulateTrials: SimulateScalarSystem and SimulateDip name their options
// (distinct members but for num_samples / num_trials, which mean the same
// field) and the gain K; FromBodyMassAndHeight the body.
ArgumentMap SimulateArguments() {
  return ArgumentMap{
      {"options.a", "scalar.a"},
      {"options.sigma_w", "scalar.process_noise_sd"},
      {"options.sigma_v", "scalar.measurement_noise_sd"},
      {"options.num_samples", "samples_per_trial"},
      {"options.num_trials", "trial_count"},
      {"options.dt", "sample_period_s"},
      {"options.sensory_noise_sd", "pendulum.sensory_noise_sd"},
      {"options.motor_noise_sd", "pendulum.motor_noise_sd"},
      {"options.measurement_noise_sd", "pendulum.measurement_noise_sd"},
      {"K", "pendulum.gain"},
      {"mass_kg", "pendulum.double_pendulum.body_mass_kg"},
      {"height_m", "pendulum.double_pendulum.body_height_m"},
  };
}

}  // namespace

MethodSpec DesignLqrMethod() {
  MethodSpec m = MakeMethod<DesignLqrRequest, DesignLqrResponse>(
      "DesignLqr", "core/control", "state_matrix",
      &NormalizeLqr, &ComputeLqr);
  m.arguments = LqrArguments();
  return m;
}

MethodSpec SimulateTrialsMethod() {
  MethodSpec m = MakeMethod<SimulateTrialsRequest, SimulateTrialsResponse>(
      "SimulateTrials", "core/control", "model",
      &NormalizeSimulate, &ComputeSimulate);
  m.arguments = SimulateArguments();
  return m;
}

}  // namespace balance::server
