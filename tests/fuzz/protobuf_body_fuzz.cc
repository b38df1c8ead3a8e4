// Binary protobuf request bodies (REST application/x-protobuf and gRPC
// messages) of every request type (first byte): parsing never crashes, and
// an accepted message survives the JSON encoder and the fast decoder.
#include <cstdint>
#include <cstdlib>

#include <google/protobuf/util/message_differencer.h>

#include "server/transport/json_codec.h"
#include "tests/fuzz/request_types.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  auto request = balance::fuzz::NewRequest(data[0]);
  if (!request->ParseFromArray(data + 1, static_cast<int>(size - 1))) return 0;
  request->DiscardUnknownFields();
  const std::string json = balance::server::EncodeJson(*request);
  auto again = balance::fuzz::NewRequest(data[0]);
  if (!balance::server::DecodeJsonFast(json, again.get()).ok()) return 0;  // e.g. depth limit
  // Values, not bytes: a NaN payload (any binary NaN) becomes JSON's one
  // "NaN", and -0 is read back as 0.
  if (!balance::fuzz::SameValues(*again, *request)) std::abort();
  return 0;
}
