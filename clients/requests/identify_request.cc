#include "clients/requests/identify_request.h"

#include "clients/cli/flag_checks.h"
#include "clients/io/input_error.h"

namespace balance::clients {

void IdentifySettings::AddFlags(CLI::App& app) {
  const std::string group = "Identification";
  app.add_option("--estimator", estimator, "cr (CR(m), Lee 2021 eq. 9; default), ols (eq. 21), mvar, cr-single-lag")
      ->check(CLI::IsMember({"cr", "ols", "mvar", "cr-single-lag"}))
      ->group(group);
  app.add_option("--lag", max_lag, "lag m / MVAR order p (default: the server's)")
      ->check(CLI::Range(0u, 100000u))
      ->group(group);
  app.add_flag("--auto-lag", auto_lag, "choose the lag from the data")->group(group);
  app.add_flag("--keep-mean", keep_mean, "do not remove each trial's mean")->group(group);
  app.add_flag("--jackknife", jackknife, "jackknife standard errors over trials")->group(group);
  app.add_flag("--poincare", poincare_sections, "Floquet multipliers from Poincare sections")->group(group);
  app.add_flag("--bypass-cache", bypass_cache, "neither read nor write the server's result cache")
      ->group(group);
  app.add_option("--request", request_file,
                 "base IdentifySystemRequest as proto3 JSON (plant, measurement_matrix, ...)")
      ->check(CLI::ExistingFile)
      ->group(group);
}

void CopyRecording(const TextRecording& recording, v1::Recording* out) {
  out->Clear();
  out->set_channel_count(static_cast<uint32_t>(recording.channel_count()));
  for (const std::string& name : recording.channel_names) out->add_channel_names(name);
  bool any_unit = false;
  for (const std::string& unit : recording.channel_units) any_unit |= !unit.empty();
  if (any_unit) {
    for (const std::string& unit : recording.channel_units) out->add_channel_units(unit);
  }
  out->set_sample_period_s(recording.sample_period_s);
  for (const auto& trial : recording.trials) {
    out->add_trials()->mutable_data()->Add(trial.begin(), trial.end());
  }
}

v1::IdentifySystemRequest MakeIdentifyRequest(const TextRecording& recording,
                                              const IdentifySettings& settings,
                                              double body_mass_kg, double body_height_m) {
  v1::IdentifySystemRequest request;
  if (!settings.request_file.empty()) LoadRequestJson(settings.request_file, &request);
  if (settings.estimator.empty()) {
    if (request.estimator() == v1::ESTIMATOR_UNSPECIFIED) request.set_estimator(v1::ESTIMATOR_CR);
  } else if (settings.estimator == "cr") {
    request.set_estimator(v1::ESTIMATOR_CR);
  } else if (settings.estimator == "ols") {
    request.set_estimator(v1::ESTIMATOR_OLS);
  } else if (settings.estimator == "mvar") {
    request.set_estimator(v1::ESTIMATOR_MVAR);
  } else if (settings.estimator == "cr-single-lag") {
    request.set_estimator(v1::ESTIMATOR_CR_SINGLE_LAG);
  } else {
    throw InputError("--estimator must be one of cr, ols, mvar, cr-single-lag");
  }
  if (settings.max_lag > 0) request.set_max_lag(settings.max_lag);
  if (settings.auto_lag) request.set_auto_lag(true);
  if (settings.keep_mean) request.set_keep_mean(true);
  if (settings.jackknife) request.set_jackknife(true);
  if (settings.poincare_sections) request.set_poincare_sections(true);
  if (settings.bypass_cache) request.mutable_options()->set_bypass_cache(true);
  if (body_mass_kg > 0.0 || body_height_m > 0.0) {
    auto* body = request.mutable_plant()->mutable_double_pendulum();
    if (body_mass_kg > 0.0) body->set_body_mass_kg(body_mass_kg);
    if (body_height_m > 0.0) body->set_body_height_m(body_height_m);
  }
  if (!recording.trials.empty()) CopyRecording(recording, request.mutable_recording());
  return request;
}

}  // namespace balance::clients
