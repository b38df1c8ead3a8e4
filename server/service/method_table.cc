// The method table. Adding a method: write its adapter (one file in
// server/service/ defining `MethodSpec <Name>Method()`), declare it below
// and add one line to the table; docs/ARCHITECTURE.md has the recipe.
// tests/e2e checks that the table and the proto service list the same
// methods with the same message types.
#include "server/service/method_table.h"

namespace balance::server {

// Adapters of the core modules (server/service/*_adapter.cc).
MethodSpec IdentifySystemMethod();
MethodSpec DesignLqrMethod();
MethodSpec SimulateTrialsMethod();
MethodSpec FitDelayedPdMethod();
MethodSpec AnalyzeDelayStabilityMethod();
MethodSpec AnalyzeStrategiesMethod();
MethodSpec FitStrategyObjectivesMethod();
MethodSpec AssessBalanceMethod();
// Served by the service itself (server/service/service_methods.cc).
MethodSpec GetCapabilitiesMethod(BalanceService& service);
MethodSpec ScoreCohortMethod(BalanceService& service);
MethodSpec LookupResultMethod(BalanceService& service);

std::vector<MethodSpec> MethodTable(BalanceService& service) {
  std::vector<MethodSpec> table;
  table.push_back(GetCapabilitiesMethod(service));
  table.push_back(IdentifySystemMethod());
  table.push_back(DesignLqrMethod());
  table.push_back(SimulateTrialsMethod());
  table.push_back(FitDelayedPdMethod());
  table.push_back(AnalyzeDelayStabilityMethod());
  table.push_back(AnalyzeStrategiesMethod());
  table.push_back(FitStrategyObjectivesMethod());
  table.push_back(ScoreCohortMethod(service));
  table.push_back(LookupResultMethod(service));
  table.push_back(AssessBalanceMethod());
  return table;
}

}  // namespace balance::server
