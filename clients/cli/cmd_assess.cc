// balance-id assess FILE...: AssessBalance on an IMU export or a force-plate
// COP file, one file per trial: classical sway measures (Prieto et al.
// 1996), the CR(m) closed loop (Lee, Zhang & Hogan 2021, eq. 9), gains
// (eq. 13) for two sensors, the per-sensor calibration and the warnings.
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"
#include "clients/report/assess_request.h"
#include "clients/report/assess_table.h"

namespace balance::clients {
namespace {

class AssessCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("files", files_, "trial files: Xsens MT export, phone CSV, CSV/TSV table, BDS force-plate file")
        ->check(CLI::ExistingFile);
    flags_.Add(app);
    app.add_option("--request-out", request_out_, "also write the request as proto3 JSON here");
  }

  int Run(Context& context) override {
    const v1::AssessBalanceRequest request = flags_.MakeRequest(files_);
    if (!request_out_.empty()) SaveRequestJson(request_out_, request);
    v1::AssessBalanceResponse response;
    const CallStatus status = context.client().Call("AssessBalance", request, &response);
    if (!status.ok) {
      PrintCallError(status, "AssessBalance", context.err);
      return ExitStatusFor(status);
    }
    if (context.global.output == OutputFormat::kTable) {
      PrintAssessTable(response, context.out);
    } else {
      PrintMessage(response, context.global.output, context.out);
    }
    return kExitOk;
  }

 private:
  std::vector<std::string> files_;
  AssessFlags flags_;
  std::string request_out_;
};

}  // namespace

std::unique_ptr<Command> MakeAssessCommand() { return std::make_unique<AssessCommand>(); }

}  // namespace balance::clients
