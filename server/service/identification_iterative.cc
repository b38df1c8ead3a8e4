#include "server/service/identification_iterative.h"

#include "core/identification/gmm_estimator.h"
#include "core/identification/ml_estimator.h"

namespace balance::server {
namespace {

namespace id = balance::identification;

void FillDiagnostics(const id::IterativeDiagnostics& d, uint32_t lags,
                     balance::v1::IdentifySystemResponse* out) {
  auto* diag = out->mutable_diagnostics();
  for (Eigen::Index i = 0; i < d.eigenvalues.size(); ++i) {
    auto* c = diag->add_eigenvalues();
    c->set_real(d.eigenvalues(i).real());
    c->set_imag(d.eigenvalues(i).imag());
  }
  diag->set_spectral_radius(d.spectral_radius);
  diag->set_lag_used(lags);
  diag->set_sample_count(static_cast<uint64_t>(d.total_samples));
  for (const id::IterativeWarning& w : d.warnings) {
    out->mutable_metadata()->add_warnings(std::string(id::ToString(w.code)) + ": " + w.message);
  }
}

}  // namespace

IterativeFit FitIterative(const balance::v1::IdentifySystemRequest& r, const id::TrialSet& data,
                          balance::v1::IdentifySystemResponse* out) {
  IterativeFit fit;
  auto* summary = out->mutable_iterative();
  if (r.estimator() == balance::v1::ESTIMATOR_ML) {
    id::MlOptions o;
    o.structure = r.has_plant() ? id::MlStructure::kSemiImplicitEuler : id::MlStructure::kGeneral;
    o.start_lags = static_cast<int>(r.max_lag());
    o.remove_mean = !r.keep_mean();
    o.compute_standard_errors = r.jackknife();
    id::MlEstimate e = id::EstimateMl(data, o);
    summary->set_log_likelihood(e.summary.log_likelihood);
    summary->set_iterations(static_cast<uint32_t>(e.summary.iterations));
    summary->set_converged(e.summary.converged);
    for (Eigen::Index i = 0; i < e.summary.measurement_noise_sd.size(); ++i) {
      summary->add_measurement_noise_sd(e.summary.measurement_noise_sd(i));
    }
    FillDiagnostics(e.diagnostics, r.max_lag(), out);
    fit.A = std::move(e.A);
    fit.standard_errors = std::move(e.standard_errors);
    fit.replicates = std::move(e.jackknife_replicates);
  } else {
    id::GmmOptions o;
    o.lags = static_cast<int>(r.max_lag());
    o.remove_mean = !r.keep_mean();
    o.compute_standard_errors = r.jackknife();
    id::GmmEstimate e = id::EstimateGmm(data, o);
    summary->set_j_statistic(e.j_statistic);
    FillDiagnostics(e.diagnostics, r.max_lag(), out);
    fit.A = std::move(e.A);
    fit.standard_errors = std::move(e.standard_errors);
    fit.replicates = std::move(e.jackknife_replicates);
  }
  return fit;
}

}  // namespace balance::server
