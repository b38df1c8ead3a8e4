// NDJSON ScoreCohort bodies: every line is decoded as a CohortRequest the
// way the REST stream does (blank lines skipped, a trailing '\r' dropped).
#include <cstdint>
#include <string_view>

#include "balance/v1/balance.pb.h"
#include "server/transport/json_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view body(reinterpret_cast<const char*>(data), size);
  while (!body.empty()) {
    const size_t end = body.find('\n');
    std::string_view line = body.substr(0, end);
    body = end == std::string_view::npos ? std::string_view() : body.substr(end + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    balance::v1::CohortRequest item;
    (void)balance::server::DecodeJson(line, &item);
  }
  return 0;
}
