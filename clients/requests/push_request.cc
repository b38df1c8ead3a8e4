#include "clients/requests/push_request.h"

#include "clients/cli/flag_checks.h"
#include "clients/io/input_error.h"

namespace balance::clients {

void SetTiltTrials(const std::vector<std::string>& files, RecordingReadOptions options,
                   v1::FitDelayedPdRequest* request) {
  options.require_units = true;
  const TextRecording recording = ReadRecordingFiles(files, options);
  if (recording.channel_count() != 1) {
    throw InputError(files[0] + ": select exactly one tilt column (--columns)");
  }
  if (recording.channel_units[0] != "rad") {
    throw InputError(files[0] + ": column '" + recording.channel_names[0] + "' must be an angle in rad or deg");
  }
  request->clear_trials();
  request->set_sample_period_s(recording.sample_period_s);
  for (const auto& values : recording.trials) {
    request->add_trials()->mutable_tilt_rad()->Add(values.begin(), values.end());
  }
}

void PushFitFlags::Add(CLI::App& app, const std::string& prefix) {
  const auto flag = [&prefix](const char* name) { return "--" + prefix + name; };
  app.add_option(flag("direction"), direction_, "push direction of every file: pa or ap")
      ->check(CLI::IsMember({"pa", "ap"}));
  t1_ = app.add_option(flag("t1"), t1_s_, "fit window start in s from each trial start (0 = max excursion)")
            ->check(NonNegativeNumber());
  release_ = app.add_option(flag("release-time"), release_s_, "force-release instant in s from each trial start")
                 ->check(PositiveNumber());
  mass_ = app.add_option(flag("body-mass-kg"), mass_kg_, "body mass")->check(PositiveNumber());
  height_ = app.add_option(flag("body-height-m"), height_m_, "body height")->check(PositiveNumber());
  a_ = app.add_option(flag("a-per-s2"), a_value_, "a given directly (overrides the body)");
  window_ = app.add_option(flag("fit-window"), window_s_, "fit window length, s")->check(PositiveNumber());
  app.add_flag(flag("joint-refinement"), joint_, "refine (p, d, tau) jointly on the equation error");
}

void PushFitFlags::Apply(v1::FitDelayedPdRequest* request) const {
  for (auto& trial : *request->mutable_trials()) {
    if (!direction_.empty()) trial.set_direction(direction_ == "pa" ? v1::PUSH_DIRECTION_PA : v1::PUSH_DIRECTION_AP);
    if (t1_->count()) trial.set_t1_s(t1_s_);
    if (release_->count()) trial.set_release_time_s(release_s_);
  }
  if (mass_->count()) request->mutable_body()->set_mass_kg(mass_kg_);
  if (height_->count()) request->mutable_body()->set_height_m(height_m_);
  if (a_->count()) request->set_a_per_s2(a_value_);
  if (window_->count()) request->set_fit_window_s(window_s_);
  if (joint_) request->set_joint_refinement(true);
}

}  // namespace balance::clients
