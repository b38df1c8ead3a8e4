// The readable table of an AssessBalanceResponse: sway measures per trial
// (Prieto et al. 1996), the identified closed-loop eigenvalues, the gains
// K̂ with their jackknife standard errors when present, the per-sensor
// calibration and the warnings.
#pragma once

#include <iosfwd>
#include <string>

#include "balance/v1/assess.pb.h"

namespace balance::clients {

void PrintAssessTable(const v1::AssessBalanceResponse& response, std::ostream& out);

/// "0.9981", "0.99 ± 0.01i" style: `digits` significant digits.
std::string FormatNumber(double value, int digits = 4);

/// "853 ± 133", "0.52 ± 0.11": the value to the SE's second significant
/// digit, both in fixed notation.
std::string FormatWithError(double value, double standard_error);

/// "a + bi" / "a - bi" / "a" for a complex eigenvalue.
std::string FormatComplex(double real, double imag, int digits = 6);

}  // namespace balance::clients
