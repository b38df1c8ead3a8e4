// balance-id fit-strategy FILE: fit Kuo 1995's objective parameters
// (mu, sigma) to one ankle-hip recovery recorded from release.
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"
#include "clients/cli/recording_flags.h"
#include "clients/io/input_error.h"
#include "clients/requests/identify_request.h"

namespace balance::clients {
namespace {

class FitStrategyCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("file", file_, "recovery: ankle and hip angle columns (rad or deg) from release")
        ->check(CLI::ExistingFile);
    recording_.Add(app);
    app.add_option("--request", request_file_, "FitStrategyObjectivesRequest as proto3 JSON")
        ->check(CLI::ExistingFile);
    angles_ = app.add_option("--initial-angles-rad", angles_text_, "released posture ankle,hip, rad");
    phi_ = app.add_option("--phi-rad", phi_value_, "rotation of the weight, rad");
    mu0_ = app.add_option("--initial-mu", mu0_value_, "starting mu in (0, 1)")->check(CLI::Range(0.0, 1.0));
    sigma0_ = app.add_option("--initial-sigma", sigma0_value_, "starting sigma > 0")->check(PositiveNumber());
    app.add_flag("--single-start", single_start_, "start only from the initial point");
    iterations_ = app.add_option("--max-iterations", iterations_value_, "iteration limit")->check(CLI::Range(1u, 1000u));
  }

  int Run(Context& context) override {
    v1::FitStrategyObjectivesRequest request;
    if (!request_file_.empty()) LoadRequestJson(request_file_, &request);
    if (file_.empty() && request_file_.empty()) throw InputError("fit-strategy: give a file or --request");
    if (!file_.empty()) {
      RecordingReadOptions options = recording_.Options();
      options.require_units = true;
      TextRecording recording = ReadRecordingFiles({file_}, options);
      if (recording.channel_count() != 2) {
        throw InputError(file_ + ": select exactly two columns, ankle then hip (--columns)");
      }
      for (size_t c = 0; c < 2; ++c) {
        if (recording.channel_units[c] != "rad") {
          throw InputError(file_ + ": column '" + recording.channel_names[c] + "' must be an angle in rad or deg");
        }
      }
      // The method names its channels; the columns are ankle, then hip.
      recording.channel_names = {"theta_ank", "theta_hip"};
      CopyRecording(recording, request.mutable_recording());
    }
    if (angles_->count()) {
      request.clear_initial_angles_rad();
      for (double a : ParseNumberList(angles_text_, "--initial-angles-rad", 2)) request.add_initial_angles_rad(a);
    }
    if (phi_->count()) request.set_phi_rad(phi_value_);
    if (mu0_->count()) request.mutable_fit()->set_initial_mu(mu0_value_);
    if (sigma0_->count()) request.mutable_fit()->set_initial_sigma(sigma0_value_);
    if (single_start_) request.mutable_fit()->set_single_start(true);
    if (iterations_->count()) request.mutable_fit()->set_max_iterations(iterations_value_);
    v1::FitStrategyObjectivesResponse response;
    return CallAndPrint(context, "FitStrategyObjectives", request, &response);
  }

 private:
  std::string file_, request_file_, angles_text_;
  RecordingFlags recording_;
  double phi_value_ = 0, mu0_value_ = 0, sigma0_value_ = 0;
  bool single_start_ = false;
  uint32_t iterations_value_ = 0;
  CLI::Option *angles_ = nullptr, *phi_ = nullptr, *mu0_ = nullptr, *sigma0_ = nullptr,
              *iterations_ = nullptr;
};

}  // namespace

std::unique_ptr<Command> MakeFitStrategyCommand() { return std::make_unique<FitStrategyCommand>(); }

}  // namespace balance::clients
