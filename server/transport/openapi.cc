#include "server/transport/openapi.h"

#include <cctype>
#include <set>

#include <google/protobuf/descriptor.h>
#include <nlohmann/json.hpp>

#include "server/service/balance_service.h"
#include "server/service/version.h"

namespace balance::server {
namespace {

namespace pb = google::protobuf;
using nlohmann::json;

std::string Ref(const pb::Descriptor* d) {
  return "#/components/schemas/" + d->full_name();
}

json FieldSchema(const pb::FieldDescriptor* f, std::vector<const pb::Descriptor*>* todo) {
  json s;
  switch (f->type()) {
    case pb::FieldDescriptor::TYPE_DOUBLE:
    case pb::FieldDescriptor::TYPE_FLOAT:
      // proto3 JSON also accepts "NaN"/"Infinity" strings; the server then
      // rejects non-finite values in validation.
      s = {{"type", "number"}, {"format", f->type() == pb::FieldDescriptor::TYPE_DOUBLE ? "double" : "float"}};
      break;
    case pb::FieldDescriptor::TYPE_INT32:
    case pb::FieldDescriptor::TYPE_SINT32:
    case pb::FieldDescriptor::TYPE_SFIXED32:
      s = {{"type", "integer"}, {"format", "int32"}};
      break;
    case pb::FieldDescriptor::TYPE_UINT32:
    case pb::FieldDescriptor::TYPE_FIXED32:
      s = {{"type", "integer"}, {"format", "int64"}, {"minimum", 0}};
      break;
    case pb::FieldDescriptor::TYPE_INT64:
    case pb::FieldDescriptor::TYPE_SINT64:
    case pb::FieldDescriptor::TYPE_SFIXED64:
    case pb::FieldDescriptor::TYPE_UINT64:
    case pb::FieldDescriptor::TYPE_FIXED64:
      s = {{"type", "string"}, {"format", "int64"}};  // proto3 JSON: quoted
      break;
    case pb::FieldDescriptor::TYPE_BOOL:
      s = {{"type", "boolean"}};
      break;
    case pb::FieldDescriptor::TYPE_STRING:
      s = {{"type", "string"}};
      break;
    case pb::FieldDescriptor::TYPE_BYTES:
      s = {{"type", "string"}, {"format", "byte"}};
      break;
    case pb::FieldDescriptor::TYPE_ENUM: {
      json names = json::array();
      for (int i = 0; i < f->enum_type()->value_count(); ++i) {
        names.push_back(f->enum_type()->value(i)->name());
      }
      s = {{"type", "string"}, {"enum", names}};
      break;
    }
    case pb::FieldDescriptor::TYPE_MESSAGE:
    case pb::FieldDescriptor::TYPE_GROUP:
      if (f->message_type()->full_name() == "google.protobuf.Any") {
        s = {{"type", "object"}, {"additionalProperties", true}};
      } else {
        todo->push_back(f->message_type());
        s = {{"$ref", Ref(f->message_type())}};
      }
      break;
  }
  if (f->is_map()) {
    return {{"type", "object"}, {"additionalProperties", FieldSchema(f->message_type()->map_value(), todo)}};
  }
  if (f->is_repeated()) return {{"type", "array"}, {"items", s}};
  return s;
}

}  // namespace

std::string BuildOpenApiJson(const BalanceService& service) {
  json doc;
  doc["openapi"] = "3.0.3";
  doc["info"] = {{"title", "balance-id REST API"},
                 {"version", kServerVersion},
                 {"description",
                  "REST mapping of the balance.v1.BalanceService gRPC service "
                  "(AIP-136 custom methods). Bodies are canonical proto3 JSON "
                  "or application/x-protobuf. Generated from the proto "
                  "descriptors at server start."}};
  doc["components"]["securitySchemes"]["bearer"] = {{"type", "http"}, {"scheme", "bearer"}};
  json error_schema = {
      {"type", "object"},
      {"properties",
       {{"error",
         {{"type", "object"},
          {"properties",
           {{"code", {{"type", "integer"}}},
            {"message", {{"type", "string"}}},
            {"status", {{"type", "string"}}},
            {"details", {{"type", "array"}, {"items", {{"type", "object"}}}}}}}}}}}};
  doc["components"]["schemas"]["Error"] = error_schema;

  std::vector<const pb::Descriptor*> todo;
  json paths = json::object();
  for (const MethodSpec& m : service.methods()) {
    const pb::Descriptor* req = m.request_prototype->GetDescriptor();
    const pb::Descriptor* resp = m.response_prototype->GetDescriptor();
    todo.push_back(req);
    todo.push_back(resp);
    json op;
    op["operationId"] = m.name;
    op["summary"] = m.name + " (" + m.core_module + ")";
    op["security"] = json::array({json::object({{"bearer", json::array()}})});
    if (m.kind == MethodSpec::Kind::kItemStream) {
      op["summary"] = "NDJSON: one " + req->full_name() + " per line in, one " +
                      resp->full_name() + " per line out, in order, streamed";
      op["requestBody"] = {
          {"required", true},
          {"content", {{"application/x-ndjson", {{"schema", {{"type", "string"}}}}}}}};
      op["responses"]["200"] = {{"description", "NDJSON of " + resp->full_name()}};
    } else if (m.rest_verb == "POST") {
      op["requestBody"] = {
          {"required", true},
          {"content",
           {{"application/json", {{"schema", {{"$ref", Ref(req)}}}}},
            {"application/x-protobuf",
             {{"schema", {{"type", "string"}, {"format", "binary"}}}}}}}};
    }
    if (!op["responses"].contains("200")) op["responses"]["200"] = {
        {"description", "OK (header X-Cache: HIT|MISS|BYPASS|UNAVAILABLE)"},
        {"content", {{"application/json", {{"schema", {{"$ref", Ref(resp)}}}}}}}};
    for (const char* code : {"400", "401", "413", "415", "429", "500", "501"}) {
      op["responses"][code] = {
          {"description", "google.rpc.Status error"},
          {"content", {{"application/json", {{"schema", {{"$ref", "#/components/schemas/Error"}}}}}}}};
    }
    std::string verb = m.rest_verb;
    for (auto& c : verb) c = static_cast<char>(std::tolower(c));
    paths[m.rest_path][verb] = op;
  }
  for (const char* p : {"/healthz", "/readyz"}) {
    paths[p]["get"] = {{"summary", std::string(p) == "/healthz" ? "Liveness" : "Readiness (503 while draining)"},
                       {"responses", {{"200", {{"description", "{\"status\":\"SERVING\"}"}}},
                                      {"503", {{"description", "NOT_SERVING"}}}}}};
  }
  paths["/metrics"]["get"] = {{"summary", "Prometheus text exposition"},
                              {"responses", {{"200", {{"description", "text/plain; version=0.0.4"}}}}}};
  paths["/v1/openapi.json"]["get"] = {{"summary", "This document"},
                                      {"responses", {{"200", {{"description", "OpenAPI 3 JSON"}}}}}};
  doc["paths"] = paths;

  std::set<std::string> done;
  json& schemas = doc["components"]["schemas"];
  while (!todo.empty()) {
    const pb::Descriptor* d = todo.back();
    todo.pop_back();
    if (!done.insert(d->full_name()).second) continue;
    json props = json::object();
    for (int i = 0; i < d->field_count(); ++i) {
      const pb::FieldDescriptor* f = d->field(i);
      props[f->json_name()] = FieldSchema(f, &todo);
    }
    schemas[d->full_name()] = {{"type", "object"}, {"properties", props},
                               {"additionalProperties", false}};
  }
  return doc.dump(1);
}

}  // namespace balance::server
