// The AssessBalance CSV/TSV upload (server/service/assess_csv.cc). The
// input is "query\nbody": the first line holds the query parameters as
// k=v&k=v, so the fuzzer explores column mappings too.
#include <cstdint>
#include <string>
#include <string_view>

#include "balance/v1/assess.pb.h"
#include "server/service/assess_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const size_t newline = input.find('\n');
  const std::string_view query = input.substr(0, newline);
  const std::string_view body =
      newline == std::string_view::npos ? std::string_view() : input.substr(newline + 1);
  balance::server::QueryParams params;
  for (size_t begin = 0; begin <= query.size();) {
    size_t end = query.find('&', begin);
    if (end == std::string_view::npos) end = query.size();
    const std::string_view pair = query.substr(begin, end - begin);
    const size_t eq = pair.find('=');
    if (eq != std::string_view::npos) {
      params.emplace(std::string(pair.substr(0, eq)), std::string(pair.substr(eq + 1)));
    }
    begin = end + 1;
  }
  balance::v1::AssessBalanceRequest request;
  (void)balance::server::DecodeAssessCsv(body, params, &request);
  return 0;
}
