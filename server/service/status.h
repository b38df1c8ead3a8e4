// The one error model of the service layer (AIP-193 / google.rpc.Status):
// a canonical code, a developer-facing message, and field violations that
// name the request field path (e.g. "recording.trials[2].data") and the rule
// it broke. Both transports render it: gRPC as grpc::Status with the
// serialized google.rpc.Status in grpc-status-details-bin, REST as an HTTP
// status plus {"error":{"code","message","status","details"}}.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "google/rpc/status.pb.h"

namespace balance::server {

/// google.rpc.Code values (identical to grpc::StatusCode).
enum class Code : int {
  kOk = 0,
  kCancelled = 1,
  kUnknown = 2,
  kInvalidArgument = 3,
  kDeadlineExceeded = 4,
  kNotFound = 5,
  kAlreadyExists = 6,
  kPermissionDenied = 7,
  kResourceExhausted = 8,
  kFailedPrecondition = 9,
  kAborted = 10,
  kOutOfRange = 11,
  kUnimplemented = 12,
  kInternal = 13,
  kUnavailable = 14,
  kDataLoss = 15,
  kUnauthenticated = 16,
};

/// "INVALID_ARGUMENT" etc.
const char* ToString(Code code);
/// HTTP status for a code (google.rpc.Code mapping: 400, 429, 504 ...).
int HttpStatusFor(Code code);

struct FieldViolation {
  std::string field;        ///< Request field path, e.g. "trials[2].data".
  std::string description;  ///< The rule it broke; never sample values.
};

class Status {
 public:
  Status() = default;
  Status(Code code, std::string message,
         std::vector<FieldViolation> violations = {})
      : code_(code),
        message_(std::move(message)),
        violations_(std::move(violations)) {}

  static Status Ok() { return Status(); }
  /// INVALID_ARGUMENT with one field violation; message "<field>: <rule>".
  static Status InvalidField(const std::string& field,
                             const std::string& rule);

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  const std::string& message() const { return message_; }
  const std::vector<FieldViolation>& violations() const { return violations_; }

  /// google.rpc.Status with a google.rpc.BadRequest detail when there are
  /// field violations.
  google::rpc::Status ToProto() const;
  /// {"error":{"code":400,"message":..,"status":"INVALID_ARGUMENT",
  ///  "details":[{"@type":"type.googleapis.com/google.rpc.BadRequest",
  ///  "fieldViolations":[{"field":..,"description":..}]}]}}
  /// `http_status` is the status line's code, repeated in the body so the
  /// two always agree (0 = HttpStatusFor(code())).
  std::string ToHttpJson(int http_status = 0) const;

 private:
  Code code_ = Code::kOk;
  std::string message_;
  std::vector<FieldViolation> violations_;
};

}  // namespace balance::server
