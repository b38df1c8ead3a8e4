// The fast JSON decoder (server/transport/json_fast.cc) on any body, for
// every request type (first byte). Differential: when both the fast and the
// reference decoder (protobuf's JsonStringToMessage) accept a body they
// must produce the same message.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <google/protobuf/util/message_differencer.h>

#include "server/transport/json_codec.h"
#include "tests/fuzz/request_types.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string_view body(reinterpret_cast<const char*>(data) + 1, size - 1);
  auto fast = balance::fuzz::NewRequest(data[0]);
  auto reference = balance::fuzz::NewRequest(data[0]);
  const bool fast_ok = balance::server::DecodeJsonFast(body, fast.get()).ok();
  const bool reference_ok = balance::server::DecodeJsonReference(body, reference.get()).ok();
  if (fast_ok && reference_ok && !balance::fuzz::SameValues(*fast, *reference)) {
    std::abort();  // the two decoders disagree on an accepted body
  }
  if (fast_ok) {
    // What the server echoes back must decode to the same message.
    auto again = balance::fuzz::NewRequest(data[0]);
    if (!balance::server::DecodeJsonFast(balance::server::EncodeJson(*fast), again.get()).ok() ||
        !balance::fuzz::SameValues(*fast, *again)) {
      std::abort();
    }
  }
  return 0;
}
