// Calls balance.v1.BalanceService over gRPC or REST through one interface:
// a method is named by its gRPC name and carries any request message, so a
// new RPC needs only a row in the method table (methods.cc).
#pragma once

#include <google/protobuf/message.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace balance::clients {

/// Where and how to connect.
struct ConnectionOptions {
  /// gRPC target "host:port".
  std::string grpc_target = "127.0.0.1:50051";
  /// REST base URL "http[s]://host:port"; when set, REST is used.
  std::string rest_url;
  /// Bearer token ("authorization: Bearer <token>"); empty = none.
  std::string token;
  /// PEM CA bundle: gRPC uses TLS and REST https verification with it.
  std::string ca_cert_file;
  /// Per-call deadline in seconds.
  double timeout_s = 120.0;
  /// REST only: canonical proto3 JSON bodies instead of binary protobuf.
  bool rest_json = false;
  /// Attempts after the first for UNAVAILABLE / HTTP 503 / connection
  /// failures, with exponential back-off from retry_backoff_s.
  int retries = 3;
  double retry_backoff_s = 0.25;
  /// Largest message accepted or sent, bytes.
  int max_message_bytes = 256 << 20;
};

/// Outcome of one call in the service's error model.
struct CallStatus {
  bool ok = false;
  /// Canonical code name: "OK", "INVALID_ARGUMENT", "UNAVAILABLE", ...
  std::string code = "UNKNOWN";
  std::string message;
  /// google.rpc.BadRequest field violations: (field path, description).
  std::vector<std::pair<std::string, std::string>> field_violations;
  /// True when the server could not be reached at all (no connection).
  bool unreachable = false;

  /// Worth retrying: the server was unreachable or answered UNAVAILABLE.
  bool Transient() const { return !ok && (unreachable || code == "UNAVAILABLE"); }
};

class BalanceClient {
 public:
  virtual ~BalanceClient() = default;
  /// Unary call of `method` (gRPC name, e.g. "IdentifySystem"); request and
  /// response must be that method's message types.
  virtual CallStatus Call(const std::string& method,
                          const google::protobuf::Message& request,
                          google::protobuf::Message* response) = 0;
  /// "gRPC 127.0.0.1:50051" / "REST http://...".
  virtual std::string Describe() const = 0;
};

std::unique_ptr<BalanceClient> MakeGrpcClient(const ConnectionOptions& options);
std::unique_ptr<BalanceClient> MakeRestClient(const ConnectionOptions& options);
/// REST when options.rest_url is set, else gRPC; wrapped with retries.
std::unique_ptr<BalanceClient> MakeClient(const ConnectionOptions& options);

/// Code name of a numeric google.rpc.Code (3 -> "INVALID_ARGUMENT").
std::string CodeName(int code);

}  // namespace balance::clients
