#include "clients/transport/methods.h"

namespace balance::clients {

const MethodRoute* FindMethod(const std::string& name) {
  static const MethodRoute kMethods[] = {
      {"GetCapabilities", "/v1/capabilities", true},
      {"IdentifySystem", "/v1:identifySystem"},
      {"DesignLqr", "/v1:designLqr"},
      {"SimulateTrials", "/v1:simulateTrials"},
      {"FitDelayedPd", "/v1:fitDelayedPd"},
      {"AnalyzeDelayStability", "/v1:analyzeDelayStability"},
      {"AnalyzeStrategies", "/v1:analyzeStrategies"},
      {"FitStrategyObjectives", "/v1:fitStrategyObjectives"},
      {"LookupResult", "/v1:lookupResult"},
      {"AssessBalance", "/v1:assessBalance"},
  };
  for (const MethodRoute& m : kMethods) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

}  // namespace balance::clients
