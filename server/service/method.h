// One entry of the method table (server/service/method_table.cc): what an
// RPC is called, which messages it takes and returns, how its request is
// validated and computed. Both transports are built from the table — the
// gRPC service registers one handler per entry, REST one route per entry —
// so a method exists on both or on neither, and GetCapabilities and the
// OpenAPI document list exactly what is served.
#pragma once

#include <cctype>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include <google/protobuf/message.h>

#include "balance/v1/balance.pb.h"
#include "server/service/argument_map.h"
#include "server/service/call_context.h"
#include "server/service/limits.h"
#include "server/service/status.h"

namespace balance::server {

struct MethodSpec {
  enum class Kind {
    /// One request, one response (gRPC unary, REST POST or GET).
    kUnary,
    /// A stream of request items answered in order by a stream of results
    /// (gRPC bidirectional stream, REST NDJSON); `compute` answers one item
    /// and reports item errors inside the result.
    kItemStream,
  };

  /// gRPC method name, e.g. "IdentifySystem" (the proto's rpc name).
  std::string name;
  Kind kind = Kind::kUnary;
  /// REST route: POST "/v1:identifySystem" (AIP-136 custom method, derived
  /// from the name) unless set otherwise, e.g. GET "/v1/capabilities".
  std::string rest_path;
  std::string rest_verb = "POST";
  /// What computes it, e.g. "core/identification".
  std::string core_module;
  /// Results are cached (a pure function of the request).
  bool cacheable = true;
  /// Field reported when the core rejects the input naming no argument (or
  /// one `arguments` does not map).
  std::string primary_field;
  /// How the request feeds the core: core argument -> request field path.
  ArgumentMap arguments;
  const google::protobuf::Message* request_prototype = nullptr;
  const google::protobuf::Message* response_prototype = nullptr;
  /// Validates what only the service can know (message shapes, limits,
  /// enum values) and fills defaults in place, so equivalent requests hash
  /// equally. Must not call the core: the core checks its own inputs and
  /// its errors are mapped through `arguments`.
  std::function<Status(google::protobuf::Message*, const ServiceLimits&)>
      normalize;
  /// Computes the response from a normalized request (may throw the core's
  /// exceptions; the service layer maps them).
  std::function<Status(const google::protobuf::Message&,
                       google::protobuf::Message*, const CallContext&)>
      compute;
  /// kItemStream only: answers one item in place (the item may be
  /// normalized); errors go inside the result, never abort the stream.
  std::function<void(google::protobuf::Message* item,
                     google::protobuf::Message* result, const CallContext&)>
      answer_item;
  /// Optional: the request from a CSV/TSV body and the query parameters
  /// (REST Content-Type text/csv); empty = JSON and protobuf only.
  std::function<Status(std::string_view body,
                       const std::multimap<std::string, std::string>& params,
                       google::protobuf::Message* request)>
      decode_csv;
  /// Adds what this method offers to GetCapabilities (e.g. the estimators
  /// IdentifySystem accepts); may be empty.
  std::function<void(balance::v1::Capabilities*)> describe;
};

/// "/v1:identifySystem" for "IdentifySystem" (AIP-136).
inline std::string CustomMethodPath(const std::string& name) {
  std::string path = "/v1:" + name;
  if (path.size() > 4) {
    path[4] = static_cast<char>(std::tolower(static_cast<unsigned char>(path[4])));
  }
  return path;
}

/// Builds a unary, cached, POST MethodSpec from typed functions.
template <class Req, class Resp>
MethodSpec MakeMethod(std::string name, std::string core_module,
                      std::string primary_field,
                      Status (*normalize)(Req*, const ServiceLimits&),
                      Status (*compute)(const Req&, Resp*, const CallContext&)) {
  MethodSpec m;
  m.rest_path = CustomMethodPath(name);
  m.name = std::move(name);
  m.core_module = std::move(core_module);
  m.primary_field = std::move(primary_field);
  m.request_prototype = &Req::default_instance();
  m.response_prototype = &Resp::default_instance();
  m.normalize = [normalize](google::protobuf::Message* req,
                            const ServiceLimits& limits) {
    return normalize(static_cast<Req*>(req), limits);
  };
  m.compute = [compute](const google::protobuf::Message& req,
                        google::protobuf::Message* resp,
                        const CallContext& ctx) {
    return compute(static_cast<const Req&>(req), static_cast<Resp*>(resp), ctx);
  };
  return m;
}

}  // namespace balance::server
