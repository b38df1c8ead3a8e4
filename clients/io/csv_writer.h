// Writes one trial as CSV in the layout recording_reader reads back
// exactly: header "time[s],<name>[<unit>],...", shortest round-trip
// numbers (std::to_chars), time = k * sample_period.
#pragma once

#include <string>
#include <vector>

namespace balance::clients {

/// values: samples x names.size(), row-major. units may be empty (none).
std::string FormatTrialCsv(const std::vector<std::string>& names,
                           const std::vector<std::string>& units, double sample_period_s,
                           const double* values, size_t samples);

}  // namespace balance::clients
