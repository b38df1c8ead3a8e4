// Method-table entries, one per core module adapter. Each adapter file
// compiles whether or not its core module is in the build (CMake defines
// BID_HAVE_<MODULE>); without it the entry is marked unavailable and the
// method answers UNIMPLEMENTED.
#pragma once

#include <vector>

#include "server/service/method.h"

namespace balance::server {

/// IdentifySystem (core/identification [+ core/control for gains]).
std::vector<MethodSpec> IdentificationMethods();
/// DesignLqr, SimulateTrials (core/control).
std::vector<MethodSpec> ControlMethods();
/// AnalyzeDelayStability (core/delay).
std::vector<MethodSpec> DelayMethods();
/// FitDelayedPd (core/recovery + core/delay).
std::vector<MethodSpec> RecoveryMethods();
/// AnalyzeStrategies and, via StrategyFitMethods, FitStrategyObjectives
/// (core/strategy).
std::vector<MethodSpec> StrategyMethods();
/// FitStrategyObjectives (core/strategy), appended by StrategyMethods.
std::vector<MethodSpec> StrategyFitMethods();

}  // namespace balance::server
