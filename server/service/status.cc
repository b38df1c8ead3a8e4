#include "server/service/status.h"

#include <nlohmann/json.hpp>

#include "google/rpc/error_details.pb.h"

namespace balance::server {

const char* ToString(Code code) {
  switch (code) {
    case Code::kOk: return "OK";
    case Code::kCancelled: return "CANCELLED";
    case Code::kUnknown: return "UNKNOWN";
    case Code::kInvalidArgument: return "INVALID_ARGUMENT";
    case Code::kDeadlineExceeded: return "DEADLINE_EXCEEDED";
    case Code::kNotFound: return "NOT_FOUND";
    case Code::kAlreadyExists: return "ALREADY_EXISTS";
    case Code::kPermissionDenied: return "PERMISSION_DENIED";
    case Code::kResourceExhausted: return "RESOURCE_EXHAUSTED";
    case Code::kFailedPrecondition: return "FAILED_PRECONDITION";
    case Code::kAborted: return "ABORTED";
    case Code::kOutOfRange: return "OUT_OF_RANGE";
    case Code::kUnimplemented: return "UNIMPLEMENTED";
    case Code::kInternal: return "INTERNAL";
    case Code::kUnavailable: return "UNAVAILABLE";
    case Code::kDataLoss: return "DATA_LOSS";
    case Code::kUnauthenticated: return "UNAUTHENTICATED";
  }
  return "UNKNOWN";
}

// The HTTP mapping of google/rpc/code.proto.
int HttpStatusFor(Code code) {
  switch (code) {
    case Code::kOk: return 200;
    case Code::kCancelled: return 499;
    case Code::kInvalidArgument:
    case Code::kFailedPrecondition:
    case Code::kOutOfRange: return 400;
    case Code::kDeadlineExceeded: return 504;
    case Code::kNotFound: return 404;
    case Code::kAlreadyExists:
    case Code::kAborted: return 409;
    case Code::kPermissionDenied: return 403;
    case Code::kResourceExhausted: return 429;
    case Code::kUnimplemented: return 501;
    case Code::kUnavailable: return 503;
    case Code::kUnauthenticated: return 401;
    case Code::kUnknown:
    case Code::kInternal:
    case Code::kDataLoss: return 500;
  }
  return 500;
}

Status Status::InvalidField(const std::string& field, const std::string& rule) {
  return Status(Code::kInvalidArgument, field + ": " + rule,
                {FieldViolation{field, rule}});
}

google::rpc::Status Status::ToProto() const {
  google::rpc::Status out;
  out.set_code(static_cast<int>(code_));
  out.set_message(message_);
  if (!violations_.empty()) {
    google::rpc::BadRequest bad_request;
    for (const FieldViolation& v : violations_) {
      auto* fv = bad_request.add_field_violations();
      fv->set_field(v.field);
      fv->set_description(v.description);
    }
    out.add_details()->PackFrom(bad_request);
  }
  return out;
}

std::string Status::ToHttpJson(int http_status) const {
  nlohmann::ordered_json details = nlohmann::ordered_json::array();
  if (!violations_.empty()) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const FieldViolation& v : violations_) {
      list.push_back({{"field", v.field}, {"description", v.description}});
    }
    details.push_back({{"@type", "type.googleapis.com/google.rpc.BadRequest"},
                       {"fieldViolations", std::move(list)}});
  }
  const nlohmann::ordered_json body = {
      {"error",
       {{"code", http_status > 0 ? http_status : HttpStatusFor(code_)},
        {"message", message_},
        {"status", ToString(code_)},
        {"details", std::move(details)}}}};
  // Invalid UTF-8 (a client's bytes echoed in a message) is replaced, never
  // thrown on.
  return body.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace balance::server
