// balance-id identify FILE...: IdentifySystem on a recording, one file per
// trial (Lee, Zhang & Hogan 2021: CR(m) eq. 9, OLS eq. 21, gains eq. 13).
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"
#include "clients/cli/recording_flags.h"
#include "clients/io/input_error.h"
#include "clients/requests/identify_request.h"

namespace balance::clients {
namespace {

class IdentifyCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("files", files_, "trial files (CSV/TSV, Xsens export, phone CSV)")
        ->check(CLI::ExistingFile);
    recording_.Add(app);
    settings_.AddFlags(app);
    app.add_option("--body-mass-kg", mass_kg_, "with --body-height-m: gains K for this body")
        ->check(PositiveNumber());
    app.add_option("--body-height-m", height_m_, "body height for the gains")->check(PositiveNumber());
    app.add_option("--request-out", request_out_, "also write the request as proto3 JSON here");
  }

  int Run(Context& context) override {
    if (files_.empty() && settings_.request_file.empty()) {
      throw InputError("identify: give trial files or --request");
    }
    const TextRecording recording =
        files_.empty() ? TextRecording{} : ReadRecordingFiles(files_, recording_.Options());
    const v1::IdentifySystemRequest request =
        MakeIdentifyRequest(recording, settings_, mass_kg_, height_m_);
    if (!request_out_.empty()) SaveRequestJson(request_out_, request);
    v1::IdentifySystemResponse response;
    return CallAndPrint(context, "IdentifySystem", request, &response);
  }

 private:
  std::vector<std::string> files_;
  RecordingFlags recording_;
  IdentifySettings settings_;
  double mass_kg_ = 0.0, height_m_ = 0.0;
  std::string request_out_;
};

}  // namespace

std::unique_ptr<Command> MakeIdentifyCommand() { return std::make_unique<IdentifyCommand>(); }

}  // namespace balance::clients
