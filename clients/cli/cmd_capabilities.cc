// balance-id capabilities: server version, limits and methods.
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/output.h"

namespace balance::clients {
namespace {

class CapabilitiesCommand final : public Command {
 public:
  void AddOptions(CLI::App&) override {}
  int Run(Context& context) override {
    v1::Capabilities response;
    return CallAndPrint(context, "GetCapabilities", v1::GetCapabilitiesRequest{}, &response);
  }
};

}  // namespace

std::unique_ptr<Command> MakeCapabilitiesCommand() { return std::make_unique<CapabilitiesCommand>(); }

}  // namespace balance::clients
