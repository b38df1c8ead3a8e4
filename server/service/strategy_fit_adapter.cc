// FitStrategyObjectives -> core/strategy (Kuo 1995, Sec. IV-E, Fig. 6): the
// objective parameters (mu, sigma) of eq. (16) fitted by Ceres to one
// measured ankle-hip recovery from a released posture x_r(0) = [theta_0, 0],
// and the gain K_r (eq. 17) at the fit. Normalize checks proto shapes,
// limits and fills defaults; theta_0, phi and the fit options are the
// core's checks, mapped by FitArguments().
#include <algorithm>
#include <cmath>
#include <string>

#include "balance/v1/strategy.pb.h"
#include "server/service/method.h"
#include "server/service/validation.h"

#include "core/strategy/fit.h"
#include "core/strategy/gains.h"
#include "core/strategy/strategy_space.h"

namespace balance::server {
namespace {

using balance::v1::FitStrategyObjectivesRequest;
using balance::v1::FitStrategyObjectivesResponse;

// Each cost evaluation re-simulates the whole recovery (one CARE + one
// propagation), and a fit takes ~25 starts + ~5 evaluations per
// Levenberg-Marquardt iteration: 120000 samples (2 min at 1 kHz, far longer
// than a push recovery) keep a fit near a second (measured 1.2 s over REST
// JSON, 0.16 s for 20000 samples).
constexpr int kMaxSamples = 120000;
constexpr int kMinSamples = 3;  // core FitObjectiveParameters
constexpr double kDefaultMu = 0.99;  // core FitOptions defaults
constexpr double kDefaultSigma = 1.0;
constexpr uint32_t kDefaultIterations = 100;
constexpr uint32_t kMaxIterations = 1000;

void CheckChannels(const balance::v1::Recording& rec, Violations* v) {
  if (rec.channel_names_size() == 2 &&
      (rec.channel_names(0) != "theta_ank" || rec.channel_names(1) != "theta_hip")) {
    v->Add("recording.channel_names", "must be [\"theta_ank\", \"theta_hip\"] (this order)");
  }
  if (rec.channel_units_size() == 2 &&
      (rec.channel_units(0) != "rad" || rec.channel_units(1) != "rad")) {
    v->Add("recording.channel_units", "must be [\"rad\", \"rad\"]");
  }
}

Status Normalize(FitStrategyObjectivesRequest* r, const ServiceLimits& limits) {
  Violations v;
  const auto& rec = r->recording();
  if (!r->has_recording()) {
    v.Add("recording", "is required (one trial: theta_ank, theta_hip in rad)");
    return v.ToStatus();
  }
  if (rec.channel_count() != 2) {
    v.Add("recording.channel_count", "must be 2 (theta_ank, theta_hip)");
    return v.ToStatus();
  }
  if (rec.trials_size() != 1) {
    v.Add("recording.trials", "must hold exactly one trial (one recovery)");
    return v.ToStatus();
  }
  CheckRecording(rec, "recording", limits, kMinSamples, &v);
  CheckChannels(rec, &v);
  if (!v.empty()) return v.ToStatus();
  if (rec.trials(0).data_size() / 2 > kMaxSamples) {
    v.Add("recording.trials[0].data", "must hold at most " + std::to_string(kMaxSamples) +
                                          " samples (each fit evaluation re-simulates them)");
  }
  if (r->initial_angles_rad_size() == 0) {  // default: the first sample
    r->add_initial_angles_rad(rec.trials(0).data(0));
    r->add_initial_angles_rad(rec.trials(0).data(1));
  }
  if (r->initial_angles_rad_size() != 2) {
    v.Add("initial_angles_rad", "must be empty (first sample) or [ankle, hip]");
  }
  auto* fit = r->mutable_fit();
  if (fit->initial_mu() == 0) fit->set_initial_mu(kDefaultMu);  // 0 = default
  if (fit->initial_sigma() == 0) fit->set_initial_sigma(kDefaultSigma);
  if (fit->max_iterations() == 0) fit->set_max_iterations(kDefaultIterations);
  if (fit->max_iterations() > kMaxIterations) {
    v.Add("fit.max_iterations", "must be <= " + std::to_string(kMaxIterations));
  }
  return v.ToStatus();
}

namespace st = balance::strategy;

Status Compute(const FitStrategyObjectivesRequest& r, FitStrategyObjectivesResponse* out,
               const CallContext&) {
  const st::StrategySpace space = st::MakeStrategySpace();
  st::FitOptions fo;
  fo.initial_mu = r.fit().initial_mu();
  fo.initial_sigma = r.fit().initial_sigma();
  fo.multi_start = !r.fit().single_start();
  fo.max_iterations = static_cast<int>(r.fit().max_iterations());
  fo.gains.objective.phi = r.phi_rad();
  const Eigen::MatrixXd angles = TrialMatrix(r.recording(), 0);
  const double dt = r.recording().sample_period_s();
  Eigen::VectorXd time(angles.rows());
  for (Eigen::Index k = 0; k < time.size(); ++k) time(k) = static_cast<double>(k) * dt;
  const Eigen::Vector2d theta0(r.initial_angles_rad(0), r.initial_angles_rad(1));
  const st::FitSummary fit = st::FitObjectiveParameters(space, time, angles, theta0, fo);
  out->set_mu(fit.mu);
  out->set_sigma(fit.sigma);
  out->set_residual_rms_rad(fit.residual_rms);
  out->set_residual_max_rad(fit.residual_max);
  out->set_iterations(static_cast<uint32_t>(std::max(fit.iterations, 0)));
  out->set_converged(fit.converged);
  out->set_termination(fit.termination);
  out->set_initial_cost_rad2(fit.initial_cost);
  out->set_final_cost_rad2(fit.final_cost);
  out->add_initial_angles_rad(theta0(0));
  out->add_initial_angles_rad(theta0(1));
  const st::StrategyGains g = st::ComputeStrategyGains(space, fit.mu, fit.sigma, fo.gains);
  FromEigen(g.K_r, out->mutable_gain());
  if (!fit.converged) {
    out->mutable_metadata()->add_warnings(
        "converged: Ceres stopped before convergence (see termination); "
        "raise fit.max_iterations or try another start");
  }
  return Status::Ok();
}

// FitObjectiveParameters names its options ("options.initial_mu", ...,
// "options.gains.objective.phi") and the series; ComputeStrategyGains at the
// fit names its own options ("options.objective.phi").
ArgumentMap FitArguments() {
  return ArgumentMap{
      {"options.initial_mu", "fit.initial_mu"},
      {"options.initial_sigma", "fit.initial_sigma"},
      {"options.max_iterations", "fit.max_iterations"},
      {"options.gains.objective.phi", "phi_rad"},
      {"options.objective.phi", "phi_rad"},
      {"theta0", "initial_angles_rad"},
      {"angles", "recording.trials[0].data"},
      {"time", "recording.sample_period_s"},
  };
}

}  // namespace

MethodSpec FitStrategyObjectivesMethod() {
  MethodSpec m = MakeMethod<FitStrategyObjectivesRequest, FitStrategyObjectivesResponse>(
      "FitStrategyObjectives", "core/strategy",
      "recording", &Normalize, &Compute);
  m.arguments = FitArguments();
  return m;
}

}  // namespace balance::server
