// balance-id fit-pd FILE...: delayed-PD fits (p, d, tau) of push recoveries,
// one file per trial with a tilt-angle column (rad or deg), and the
// subject summary (Zelei, Milton, Stepan & Insperger 2021).
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"
#include "clients/cli/recording_flags.h"
#include "clients/io/input_error.h"

namespace balance::clients {
namespace {

class FitPdCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("files", files_, "recovery trials, each with one tilt column (--columns)")
        ->check(CLI::ExistingFile);
    recording_.Add(app);
    app.add_option("--request", request_file_, "FitDelayedPdRequest as proto3 JSON")->check(CLI::ExistingFile);
    app.add_option("--direction", direction_, "push direction of every file: pa or ap")
        ->check(CLI::IsMember({"pa", "ap"}));
    t1_ = app.add_option("--t1", t1_s_, "fit window start in s from each trial start (0 = max excursion)")
              ->check(NonNegativeNumber());
    release_ = app.add_option("--release-time", release_s_, "force-release instant in s from each trial start")
                   ->check(PositiveNumber());
    mass_ = app.add_option("--body-mass-kg", mass_kg_, "body mass")->check(PositiveNumber());
    height_ = app.add_option("--body-height-m", height_m_, "body height")->check(PositiveNumber());
    a_ = app.add_option("--a-per-s2", a_value_, "a given directly (overrides the body)");
    window_ = app.add_option("--fit-window", window_s_, "fit window length, s")->check(PositiveNumber());
    app.add_flag("--joint-refinement", joint_, "refine (p, d, tau) jointly on the equation error");
  }

  int Run(Context& context) override {
    v1::FitDelayedPdRequest request;
    if (!request_file_.empty()) LoadRequestJson(request_file_, &request);
    if (files_.empty() && request_file_.empty()) throw InputError("fit-pd: give trial files or --request");
    if (!files_.empty()) {
      RecordingReadOptions options = recording_.Options();
      options.require_units = true;
      const TextRecording recording = ReadRecordingFiles(files_, options);
      if (recording.channel_count() != 1) {
        throw InputError(files_[0] + ": select exactly one tilt column (--columns)");
      }
      if (recording.channel_units[0] != "rad") {
        throw InputError(files_[0] + ": column '" + recording.channel_names[0] + "' must be an angle in rad or deg");
      }
      request.clear_trials();
      request.set_sample_period_s(recording.sample_period_s);
      for (const auto& values : recording.trials) {
        auto* trial = request.add_trials();
        trial->mutable_tilt_rad()->Add(values.begin(), values.end());
      }
    }
    for (auto& trial : *request.mutable_trials()) {
      if (!direction_.empty()) trial.set_direction(direction_ == "pa" ? v1::PUSH_DIRECTION_PA : v1::PUSH_DIRECTION_AP);
      if (t1_->count()) trial.set_t1_s(t1_s_);
      if (release_->count()) trial.set_release_time_s(release_s_);
    }
    if (mass_->count()) request.mutable_body()->set_mass_kg(mass_kg_);
    if (height_->count()) request.mutable_body()->set_height_m(height_m_);
    if (a_->count()) request.set_a_per_s2(a_value_);
    if (window_->count()) request.set_fit_window_s(window_s_);
    if (joint_) request.set_joint_refinement(true);
    v1::FitDelayedPdResponse response;
    return CallAndPrint(context, "FitDelayedPd", request, &response);
  }

 private:
  std::vector<std::string> files_;
  RecordingFlags recording_;
  std::string request_file_, direction_;
  double t1_s_ = 0, release_s_ = 0, mass_kg_ = 0, height_m_ = 0, a_value_ = 0, window_s_ = 0;
  bool joint_ = false;
  CLI::Option *t1_ = nullptr, *release_ = nullptr, *mass_ = nullptr, *height_ = nullptr, *a_ = nullptr,
              *window_ = nullptr;
};

}  // namespace

std::unique_ptr<Command> MakeFitPdCommand() { return std::make_unique<FitPdCommand>(); }

}  // namespace balance::clients
