// balance-id fit-pd FILE...: delayed-PD fits (p, d, tau) of push recoveries,
// one file per trial with a tilt-angle column (rad or deg), and the
// subject summary (Zelei, Milton, Stepan & Insperger 2021).
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"
#include "clients/cli/recording_flags.h"
#include "clients/io/input_error.h"
#include "clients/requests/push_request.h"

namespace balance::clients {
namespace {

class FitPdCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("files", files_, "recovery trials, each with one tilt column (--columns)")
        ->check(CLI::ExistingFile);
    recording_.Add(app);
    app.add_option("--request", request_file_, "FitDelayedPdRequest as proto3 JSON")->check(CLI::ExistingFile);
    fit_.Add(app);
  }

  int Run(Context& context) override {
    v1::FitDelayedPdRequest request;
    if (!request_file_.empty()) LoadRequestJson(request_file_, &request);
    if (files_.empty() && request_file_.empty()) throw InputError("fit-pd: give trial files or --request");
    if (!files_.empty()) SetTiltTrials(files_, recording_.Options(), &request);
    fit_.Apply(&request);
    v1::FitDelayedPdResponse response;
    return CallAndPrint(context, "FitDelayedPd", request, &response);
  }

 private:
  std::vector<std::string> files_;
  RecordingFlags recording_;
  std::string request_file_;
  PushFitFlags fit_;
};

}  // namespace

std::unique_ptr<Command> MakeFitPdCommand() { return std::make_unique<FitPdCommand>(); }

}  // namespace balance::clients
