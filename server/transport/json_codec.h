// Canonical proto3 JSON <-> messages for the REST transport.
//
// Encoding: see EncodeJson below.
//
// Decoding has two paths that must agree (tests/e2e/json_codec_test.cc):
//  * DecodeJsonFast: a schema-driven simdjson (DOM parser) decoder that
//    parses packed `repeated double` arrays at ~1 GB/s straight into the
//    message's RepeatedField — the REST ingest path;
//  * DecodeJsonReference: google::protobuf::util::JsonStringToMessage,
//    the reference implementation of the mapping (~100 MB/s on numbers).
// Both accept the proto3 JSON mapping: lowerCamelCase or original field
// names, numbers or strings for numeric fields ("NaN", "Infinity",
// "-Infinity" for doubles — rejected later by validation with a field
// path), enum names or numbers, null as default. Unknown fields and a field
// given twice (by either name) are errors.
#pragma once

#include <string>
#include <string_view>

#include <google/protobuf/message.h>

#include "proto/json/canonical_json.h"
#include "server/service/status.h"

namespace balance::server {

/// Nesting depth accepted in request bodies (messages + arrays).
inline constexpr int kMaxJsonDepth = 64;

Status DecodeJsonFast(std::string_view body, google::protobuf::Message* out);
Status DecodeJsonReference(std::string_view body,
                           google::protobuf::Message* out);
/// The REST decoder (fast path).
inline Status DecodeJson(std::string_view body,
                         google::protobuf::Message* out) {
  return DecodeJsonFast(body, out);
}

/// Canonical proto3 JSON (lowerCamelCase names, defaults omitted), two
/// encoders that must agree value for value (tests/e2e/json_codec_test.cc):
///  * EncodeJsonFast: reflection walk writing shortest round-trip doubles
///    with std::to_chars, packed `repeated double` straight from the field
///    (proto/json/canonical_json.cc, shared with the clients); well-known
///    types, maps and bytes go to protobuf;
///  * EncodeJsonReference: google::protobuf::util::MessageToJsonString.
inline std::string EncodeJsonFast(const google::protobuf::Message& message) {
  return EncodeCanonicalJson(message);
}
std::string EncodeJsonReference(const google::protobuf::Message& message);
/// The REST encoder (fast path).
inline std::string EncodeJson(const google::protobuf::Message& message) {
  return EncodeJsonFast(message);
}

}  // namespace balance::server
