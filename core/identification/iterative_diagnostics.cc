#include "core/identification/iterative_diagnostics.h"

#include <utility>

namespace balance::identification {

const char* ToString(IterativeWarningCode code) {
  switch (code) {
    case IterativeWarningCode::kNotConverged: return "NOT_CONVERGED";
    case IterativeWarningCode::kUnstableEstimate: return "UNSTABLE_ESTIMATE";
    case IterativeWarningCode::kWeightRegularized: return "WEIGHT_REGULARIZED";
    case IterativeWarningCode::kWeightFallback: return "WEIGHT_FALLBACK";
    case IterativeWarningCode::kJackknifeNotConverged:
      return "JACKKNIFE_NOT_CONVERGED";
  }
  return "UNKNOWN";
}

bool IterativeDiagnostics::HasWarning(IterativeWarningCode code) const {
  for (const auto& w : warnings) {
    if (w.code == code) return true;
  }
  return false;
}

void IterativeDiagnostics::AddWarning(IterativeWarningCode code,
                                      std::string message) {
  warnings.push_back({code, std::move(message)});
}

}  // namespace balance::identification
