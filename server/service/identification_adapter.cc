// IdentifySystem -> core/identification (CR(m) eq. 9, CR at lag k eq. 8,
// OLS eq. 21). Normalize checks what the core cannot know (proto shapes,
// limits, enum values, option combinations) and fills defaults; every
// numerical precondition (H invertible, trials long enough, ...) is the
// core's, reported on the request field through IdentificationArguments().
#include <algorithm>
#include <iterator>

#include "balance/v1/identification.pb.h"
#include "server/service/identification_iterative.h"
#include "server/service/method.h"
#include "server/service/qualified_call.h"
#include "server/service/validation.h"

#include "server/service/control_adapter.h"

#include "core/identification/estimators.h"
#include "core/identification/floquet.h"
#include "core/identification/mvar.h"
#include "core/control/controller_gain.h"
#include "core/control/dip_model.h"
#include "server/service/cr_defaults.h"

namespace balance::server {
namespace {

using balance::v1::IdentifySystemRequest;
using balance::v1::IdentifySystemResponse;

constexpr uint32_t kMaxLags = 200;

// The estimators Compute implements (GetCapabilities lists these).
constexpr balance::v1::Estimator kEstimators[] = {
    balance::v1::ESTIMATOR_CR, balance::v1::ESTIMATOR_CR_SINGLE_LAG,
    balance::v1::ESTIMATOR_OLS, balance::v1::ESTIMATOR_MVAR,
    balance::v1::ESTIMATOR_ML,  balance::v1::ESTIMATOR_GMM};

bool IsIterative(balance::v1::Estimator e) {
  return e == balance::v1::ESTIMATOR_ML || e == balance::v1::ESTIMATOR_GMM;
}

bool IsIdentity(const balance::v1::Matrix& m) {
  if (m.rows() != m.cols()) return false;
  for (uint32_t i = 0; i < m.rows(); ++i) {
    for (uint32_t j = 0; j < m.cols(); ++j) {
      if (m.data(i * m.cols() + j) != (i == j ? 1.0 : 0.0)) return false;
    }
  }
  return true;
}

Status Normalize(IdentifySystemRequest* r, const ServiceLimits& limits) {
  Violations v;
  if (r->estimator() == balance::v1::ESTIMATOR_UNSPECIFIED) {
    r->set_estimator(balance::v1::ESTIMATOR_CR);
  }
  if (std::find(std::begin(kEstimators), std::end(kEstimators), r->estimator()) ==
      std::end(kEstimators)) {
    v.Add("estimator", "unknown enum value or not offered by this server");
    return v.ToStatus();
  }
  switch (r->estimator()) {
    case balance::v1::ESTIMATOR_CR:
      if (r->auto_lag()) {
        if (r->max_lag() != 0) v.Add("max_lag", "must be 0 when auto_lag is true");
      } else {
        if (r->max_lag() == 0) r->set_max_lag(kDefaultCrLags);
      }
      break;
    case balance::v1::ESTIMATOR_CR_SINGLE_LAG:
      if (r->max_lag() == 0) v.Add("max_lag", "must be >= 1 (the lag k of eq. 8)");
      if (r->auto_lag()) v.Add("auto_lag", "only applies to ESTIMATOR_CR");
      break;
    case balance::v1::ESTIMATOR_OLS:
      if (r->max_lag() != 0) r->clear_max_lag();  // unused: same key
      if (r->auto_lag()) v.Add("auto_lag", "only applies to ESTIMATOR_CR");
      break;
    case balance::v1::ESTIMATOR_MVAR:
      // max_lag = fixed order p; 0 (or auto_lag) = AIC over p in [1, max].
      if (r->max_lag() == 0) {
        r->set_auto_lag(true);
        r->set_max_lag(kDefaultCrLags);
      }
      if (r->jackknife()) v.Add("jackknife", "not offered for ESTIMATOR_MVAR");
      break;
    case balance::v1::ESTIMATOR_ML:
    case balance::v1::ESTIMATOR_GMM:
      // max_lag: the lags of the CR start (ML) or the lag equations (GMM).
      if (r->max_lag() == 0) r->set_max_lag(kDefaultCrLags);
      if (r->auto_lag()) v.Add("auto_lag", "only applies to ESTIMATOR_CR");
      if (r->poincare_sections()) v.Add("poincare_sections", "uses ESTIMATOR_CR");
      break;
    default:
      break;
  }
  if (r->max_lag() > kMaxLags) {
    v.Add("max_lag", "must be <= " + std::to_string(kMaxLags));
  }
  if (!r->has_recording()) {
    v.Add("recording", "is required");
    return v.ToStatus();
  }
  // Trial lengths against the lags are the core's check (trials[i] ->
  // recording.trials[i].data).
  CheckRecording(r->recording(), "recording", limits, 1, &v);
  const int nz = static_cast<int>(r->recording().channel_count());
  // H is n_z x n_z here because an identity H is normalized away (it must
  // be the identity of the recording's channels); its invertibility
  // (sigma_min / sigma_max) is the core's check (options.H).
  if (r->has_measurement_matrix() && IsIterative(r->estimator()) &&
      !IsIdentity(r->measurement_matrix())) {
    v.Add("measurement_matrix", "ESTIMATOR_ML and ESTIMATOR_GMM need the states themselves (H = I)");
  }
  if (r->has_measurement_matrix()) {
    if (CheckMatrix(r->measurement_matrix(), "measurement_matrix", nz, nz,
                    false, &v)) {
      if (IsIdentity(r->measurement_matrix())) {
        r->clear_measurement_matrix();  // identity is the default: same key
      }
    } else if (IsEmpty(r->measurement_matrix())) {
      r->clear_measurement_matrix();
    }
  }
  if (r->has_plant()) {
    if (nz != 4) v.Add("recording.channel_count", "must be 4 ([q1, q2, dq1, dq2]) when plant is set");
    if (r->estimator() == balance::v1::ESTIMATOR_MVAR) {
      v.Add("plant", "controller gains need a first-order estimator (CR or OLS), not MVAR");
    }
    CheckPendulumParameters(r->plant().double_pendulum(), "plant.double_pendulum", &v);
    if (!balance::v1::Discretization_IsValid(r->plant().discretization())) {
      v.Add("plant.discretization", "unknown enum value");
    } else if (r->plant().discretization() == balance::v1::DISCRETIZATION_UNSPECIFIED) {
      r->mutable_plant()->set_discretization(balance::v1::DISCRETIZATION_SEMI_IMPLICIT_EULER);
    }
  }
  if (r->poincare_sections() && r->estimator() != balance::v1::ESTIMATOR_CR) {
    v.Add("poincare_sections", "the Floquet multiplier (App. 5) uses ESTIMATOR_CR");
  }
  if (r->jackknife() && r->recording().trials_size() < 2) {
    v.Add("jackknife", "needs at least 2 trials");
  }
  return v.ToStatus();
}

namespace id = balance::identification;

void FillDiagnostics(const id::EstimateDiagnostics& diag, IdentifySystemResponse* out) {
  auto* d = out->mutable_diagnostics();
  for (Eigen::Index i = 0; i < diag.eigenvalues.size(); ++i) {
    auto* c = d->add_eigenvalues();
    c->set_real(diag.eigenvalues(i).real());
    c->set_imag(diag.eigenvalues(i).imag());
  }
  d->set_spectral_radius(diag.spectral_radius);
  d->set_condition_number(diag.condition_number);
  d->set_lag_used(static_cast<uint32_t>(diag.lags));
  d->set_sample_count(static_cast<uint64_t>(diag.total_samples));
  for (const id::EstimateWarning& w : diag.warnings) {
    out->mutable_metadata()->add_warnings(std::string(id::ToString(w.code)) + ": " +
                                          w.message);
  }
}

// eq. (13) on the continuous closed loop d2c(A) (App. 4), and its jackknife
// standard errors.
Status ComputeGains(const IdentifySystemRequest& r, const id::Estimate& e,
                    IdentifySystemResponse* out, const CallContext& ctx) {
  namespace ctl = balance::control;
  const auto& pp = r.plant().double_pendulum();
  const ctl::DipParameters params =
      pp.body_mass_kg() > 0
          ? ctl::DipParameters::FromBodyMassAndHeight(pp.body_mass_kg(), pp.body_height_m())
          : ctl::DipParameters::Table1();
  const ctl::LinearModel lin = ctl::LinearizeDipUpright(params);
  const ctl::DiscretizationMethod method =
      r.plant().discretization() == balance::v1::DISCRETIZATION_ZERO_ORDER_HOLD
          ? ctl::DiscretizationMethod::kZeroOrderHold
          : ctl::DiscretizationMethod::kSemiImplicitEuler;
  const double dt = r.recording().sample_period_s();
  // eq. (13) on the continuous closed loop d2c(A) (App. 4).
  FromEigen(ctl::EstimateContinuousGainFromDiscrete(lin, e.A, dt, method).K,
            out->mutable_controller_gain());
  if (r.jackknife() && e.jackknife_replicates.size() >= 2) {
    std::vector<Eigen::MatrixXd> gains;
    for (const Eigen::MatrixXd& rep : e.jackknife_replicates) {
      if (ctx.IsCancelled()) return Status(Code::kCancelled, "cancelled");
      gains.push_back(ctl::EstimateContinuousGainFromDiscrete(lin, rep, dt, method).K);
    }
    FromEigen(id::JackknifeStandardErrors(gains),
              out->mutable_controller_gain_standard_error());
  }
  return Status::Ok();
}

Status Compute(const IdentifySystemRequest& r, IdentifySystemResponse* out,
               const CallContext& ctx) {
  id::TrialSet data;
  data.sample_period = r.recording().sample_period_s();
  data.trials.reserve(r.recording().trials_size());
  for (int i = 0; i < r.recording().trials_size(); ++i) {
    data.trials.push_back(TrialMatrix(r.recording(), i));
  }
  if (ctx.IsCancelled()) return Status(Code::kCancelled, "cancelled");
  id::EstimatorOptions options;
  options.m = r.auto_lag() ? 0 : static_cast<int>(r.max_lag());
  options.remove_mean = !r.keep_mean();
  if (r.has_measurement_matrix()) options.H = ToEigen(r.measurement_matrix());
  options.compute_standard_errors = r.jackknife();
  // "trials" as a whole (too short to choose m) is the request's trial list;
  // an element "trials[i]" maps to its data through IdentificationArguments.
  const auto whole_set = [](const std::string& a) {
    return a == "trials" ? std::string("recording.trials") : a;
  };

  if (r.estimator() == balance::v1::ESTIMATOR_MVAR) {
    id::MvarOptions mo;
    mo.order = r.auto_lag() ? 0 : static_cast<int>(r.max_lag());
    mo.max_order = static_cast<int>(r.max_lag());
    mo.remove_mean = options.remove_mean;
    mo.H = options.H;
    const id::MvarEstimate m =
        QualifiedCall(whole_set, [&] { return id::EstimateMvar(data, mo); });
    FromEigen(m.Companion(), out->mutable_closed_loop());
    for (const Eigen::MatrixXd& a : m.coefficients) FromEigen(a, out->add_mvar_coefficients());
    FillDiagnostics(m.diagnostics, out);
    return Status::Ok();
  }
  id::Estimate e;
  switch (r.estimator()) {
    case balance::v1::ESTIMATOR_CR:
      if (r.poincare_sections()) {
        // App. 5: the CR(m) return map and its largest-modulus eigenvalue.
        id::FloquetResult f = QualifiedCall(
            whole_set, [&] { return id::EstimateFloquetMultiplier(data, options); });
        auto* fm = out->mutable_floquet();
        fm->mutable_multiplier()->set_real(f.multiplier.real());
        fm->mutable_multiplier()->set_imag(f.multiplier.imag());
        fm->set_modulus(f.modulus);
        fm->set_modulus_standard_error(f.modulus_standard_error);
        fm->set_orbitally_stable(f.modulus < 1.0);
        e = std::move(f.map);
      } else {
        e = QualifiedCall(whole_set, [&] { return id::EstimateCr(data, options); });
      }
      break;
    case balance::v1::ESTIMATOR_CR_SINGLE_LAG:
      e = QualifiedCall(whole_set, [&] {
        return id::EstimateCrAtLag(data, static_cast<int>(r.max_lag()), options);
      });
      break;
    case balance::v1::ESTIMATOR_OLS:
      e = QualifiedCall(whole_set, [&] { return id::EstimateOls(data, options); });
      break;
    case balance::v1::ESTIMATOR_ML:
    case balance::v1::ESTIMATOR_GMM: {
      IterativeFit fit = QualifiedCall(whole_set, [&] { return FitIterative(r, data, out); });
      FromEigen(fit.A, out->mutable_closed_loop());
      if (r.jackknife() && fit.standard_errors.size() > 0) {
        FromEigen(fit.standard_errors, out->mutable_closed_loop_standard_error());
      }
      if (!r.has_plant()) return Status::Ok();
      e.A = std::move(fit.A);
      e.jackknife_replicates = std::move(fit.replicates);
      return QualifiedCall(Prefixed("plant"), [&] { return ComputeGains(r, e, out, ctx); });
    }
    default:
      return Status(Code::kUnimplemented, "estimator not available");
  }
  FromEigen(e.A, out->mutable_closed_loop());
  if (r.jackknife() && e.standard_errors.size() > 0) {
    FromEigen(e.standard_errors, out->mutable_closed_loop_standard_error());
  }
  FillDiagnostics(e.diagnostics, out);
  if (r.has_plant()) {
    // The gain step's core arguments (mass_kg, A_d, A_cl_hat, replicates)
    // are qualified "plant.*" so they cannot clash with the estimator's.
    return QualifiedCall(Prefixed("plant"),
                         [&] { return ComputeGains(r, e, out, ctx); });
  }
  return Status::Ok();
}

// Core argument -> request field. EstimateCr/CrAtLag/Ols/Mvar and the
// Floquet map name the trial set and the options; the gain step is
// qualified "plant.*" in Compute.
ArgumentMap IdentificationArguments() {
  return ArgumentMap{
      {"sample_period", "recording.sample_period_s"},
      {"trials", "recording.trials", ".data"},
      {"recording", "recording"},
      {"autocorrelation", "recording.trials"},
      {"options.H", "measurement_matrix"},
      {"options.m", "max_lag"},
      {"options.max_automatic_m", "max_lag"},
      {"options.order", "max_lag"},
      {"options.max_order", "max_lag"},
      {"options.start_lags", "max_lag"},
      {"options.lags", "max_lag"},
      {"options.structure", "recording.channel_count"},
      {"k", "max_lag"},
      {"lags", "max_lag"},
      {"plant.mass_kg", "plant.double_pendulum.body_mass_kg"},
      {"plant.height_m", "plant.double_pendulum.body_height_m"},
      {"plant.dt", "recording.sample_period_s"},
      {"plant.method", "plant.discretization"},
      // d2c of the estimate: no real ZOH logarithm (App. 4).
      {"plant.A_d", "plant.discretization"},
      {"plant.replicates", "jackknife"},
  };
}

}  // namespace

MethodSpec IdentifySystemMethod() {
  MethodSpec m = MakeMethod<IdentifySystemRequest, IdentifySystemResponse>(
      "IdentifySystem", "core/identification", "recording", &Normalize, &Compute);
  m.arguments = IdentificationArguments();
  m.describe = [](balance::v1::Capabilities* caps) {
    for (balance::v1::Estimator e : kEstimators) caps->add_estimators(e);
  };
  return m;
}

}  // namespace balance::server
