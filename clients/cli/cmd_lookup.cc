// balance-id lookup --key HEX: a cached result by the cache_key an earlier
// response carried, without resending the request.
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/output.h"

namespace balance::clients {
namespace {

class LookupCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("--key", key_, "metadata.cache_key of the result (32 hex digits)")
        ->required()
        ->check(CLI::Validator(
            [](std::string& v) {
              const bool hex = v.size() == 32 &&
                               v.find_first_not_of("0123456789abcdef") == std::string::npos;
              return hex ? std::string() : std::string("must be 32 lower-case hex digits");
            },
            "HEX32"));
    app.add_option("--method", method_, "the method that produced it")
        ->capture_default_str()
        ->check(CLI::IsMember({"IdentifySystem", "FitDelayedPd", "AnalyzeDelayStability",
                               "AnalyzeStrategies", "FitStrategyObjectives", "DesignLqr",
                               "SimulateTrials"}));
  }
  int Run(Context& context) override {
    v1::LookupResultRequest request;
    request.set_method(method_);
    request.set_cache_key(key_);
    v1::CohortResult response;
    return CallAndPrint(context, "LookupResult", request, &response);
  }

 private:
  std::string key_;
  std::string method_ = "IdentifySystem";
};

}  // namespace

std::unique_ptr<Command> MakeLookupCommand() { return std::make_unique<LookupCommand>(); }

}  // namespace balance::clients
