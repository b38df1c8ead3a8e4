// Canonical proto3 JSON of any message, fast: the one encoder of the JSON
// mapping the REST API speaks (server responses, client request bodies).
// Value for value what google::protobuf::util::MessageToJsonString writes,
// with doubles as the shortest text that parses back to the same double.
#pragma once

#include <string>

#include <google/protobuf/message.h>

namespace balance {

/// lowerCamelCase names, defaults omitted, int64 as strings, enums as
/// names, NaN/Infinity/-Infinity as strings (canonical_json.cc).
std::string EncodeCanonicalJson(const google::protobuf::Message& message);

}  // namespace balance
