// The table of RPC methods: one entry per method, shared by both transports
// (gRPC handlers and REST routes are generated from it), so a method exists
// on both or on neither.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include <google/protobuf/message.h>

#include "server/service/argument_map.h"
#include "server/service/call_context.h"
#include "server/service/limits.h"
#include "server/service/status.h"

namespace balance::server {

struct MethodSpec {
  /// gRPC method name, e.g. "IdentifySystem".
  std::string name;
  /// REST path, e.g. "/v1:identifySystem" (POST) or "/v1/capabilities" (GET).
  std::string rest_path;
  std::string rest_verb = "POST";
  /// Core module(s) behind it, e.g. "core/identification".
  std::string core_module;
  /// False when the core module is not in this build: UNIMPLEMENTED.
  bool available = false;
  /// Results are cached (pure function of the request).
  bool cacheable = true;
  /// Field reported when the core rejects the input naming no argument (or
  /// one `arguments` does not map).
  std::string primary_field;
  /// How the request feeds the core: core argument -> request field path.
  ArgumentMap arguments;
  const google::protobuf::Message* request_prototype = nullptr;
  const google::protobuf::Message* response_prototype = nullptr;
  /// Validates and fills defaults in place (so equivalent requests hash
  /// equally). Must not call the core.
  std::function<Status(google::protobuf::Message*, const ServiceLimits&)>
      normalize;
  /// Computes the response from a normalized request (may throw the core's
  /// exceptions; the service layer maps them).
  std::function<Status(const google::protobuf::Message&,
                       google::protobuf::Message*, const CallContext&)>
      compute;
};

/// Builds a MethodSpec from typed functions.
template <class Req, class Resp>
MethodSpec MakeMethod(std::string name, std::string rest_path,
                      std::string core_module, bool available,
                      std::string primary_field,
                      Status (*normalize)(Req*, const ServiceLimits&),
                      Status (*compute)(const Req&, Resp*, const CallContext&)) {
  MethodSpec m;
  m.name = std::move(name);
  m.rest_path = std::move(rest_path);
  m.core_module = std::move(core_module);
  m.available = available;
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

namespace balance::server {

/// Entry for a method whose core module is not in this build yet.
template <class Req, class Resp>
MethodSpec UnavailableMethod(std::string name, std::string rest_path,
                             std::string core_module) {
  auto normalize = +[](Req*, const ServiceLimits&) { return Status::Ok(); };
  auto compute = +[](const Req&, Resp*, const CallContext&) {
    return Status(Code::kUnimplemented, "not in this build");
  };
  return MakeMethod<Req, Resp>(std::move(name), std::move(rest_path),
                               std::move(core_module), false, "", normalize,
                               compute);
}

}  // namespace balance::server
