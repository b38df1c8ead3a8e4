#include "clients/io/csv_writer.h"

#include <charconv>

namespace balance::clients {

std::string FormatTrialCsv(const std::vector<std::string>& names,
                           const std::vector<std::string>& units, double sample_period_s,
                           const double* values, size_t samples) {
  std::string out = "time[s]";
  for (size_t c = 0; c < names.size(); ++c) {
    out += "," + names[c];
    if (c < units.size() && !units[c].empty()) out += "[" + units[c] + "]";
  }
  out += "\n";
  const size_t channels = names.size();
  out.reserve(out.size() + samples * (channels + 1) * 22);
  char buffer[32];
  for (size_t t = 0; t < samples; ++t) {
    auto end = std::to_chars(buffer, buffer + sizeof(buffer), static_cast<double>(t) * sample_period_s).ptr;
    out.append(buffer, end);
    for (size_t c = 0; c < channels; ++c) {
      out += ',';
      end = std::to_chars(buffer, buffer + sizeof(buffer), values[t * channels + c]).ptr;
      out.append(buffer, end);
    }
    out += '\n';
  }
  return out;
}

}  // namespace balance::clients
