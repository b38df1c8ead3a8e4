// REST implementation of BalanceClient (cpp-httplib): POST <route> with a
// binary protobuf body by default, or canonical proto3 JSON; errors are the
// AIP-193 body {"error": {code, message, status, details}}.
#include <httplib.h>

#include <chrono>

#include <google/protobuf/util/json_util.h>
#include <nlohmann/json.hpp>

#include "clients/transport/balance_client.h"
#include "clients/transport/methods.h"

namespace balance::clients {
namespace {

namespace pbutil = google::protobuf::util;

class RestBalanceClient final : public BalanceClient {
 public:
  explicit RestBalanceClient(const ConnectionOptions& options)
      : options_(options), client_(options.rest_url) {
    const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(options.timeout_s * 1000));
    client_.set_connection_timeout(std::chrono::seconds(10));
    client_.set_read_timeout(timeout);
    client_.set_write_timeout(timeout);
    client_.set_tcp_nodelay(true);
    client_.set_keep_alive(true);
#ifdef CPPHTTPLIB_OPENSSL_SUPPORT
    if (!options.ca_cert_file.empty()) {
      client_.set_ca_cert_path(options.ca_cert_file.c_str());
      client_.enable_server_certificate_verification(true);
    }
#endif
    if (!options.token.empty()) client_.set_bearer_token_auth(options.token);
  }

  CallStatus Call(const std::string& method, const google::protobuf::Message& request,
                  google::protobuf::Message* response) override {
    const MethodRoute* route = FindMethod(method);
    if (route == nullptr) {
      CallStatus status;
      status.code = "UNIMPLEMENTED";
      status.message = "unknown method " + method;
      return status;
    }
    const httplib::Headers headers = {{"Accept", Accept()}};
    if (route->rest_get) return Decode(client_.Get(route->rest_path, headers), response);
    std::string body;
    if (options_.rest_json) {
      pbutil::JsonPrintOptions print;
      if (!pbutil::MessageToJsonString(request, &body, print).ok()) {
        CallStatus status;
        status.code = "INVALID_ARGUMENT";
        status.message = "cannot encode the request as JSON";
        return status;
      }
    } else {
      body = request.SerializeAsString();
    }
    return Decode(client_.Post(route->rest_path, headers, body, Accept()), response);
  }

  std::string Describe() const override { return "REST " + options_.rest_url; }

 private:
  std::string Accept() const {
    return options_.rest_json ? "application/json" : "application/x-protobuf";
  }

  CallStatus Decode(const httplib::Result& result, google::protobuf::Message* response) const {
    CallStatus status;
    if (!result) {
      status.code = "UNAVAILABLE";
      status.unreachable = true;
      status.message = "HTTP request failed: " + httplib::to_string(result.error());
      return status;
    }
    if (result->status == 200) {
      const std::string type = result->get_header_value("Content-Type");
      bool parsed = false;
      if (type.find("json") != std::string::npos) {
        pbutil::JsonParseOptions parse;
        parse.ignore_unknown_fields = true;  // tolerate newer servers
        parsed = pbutil::JsonStringToMessage(result->body, response, parse).ok();
      } else {
        parsed = response->ParseFromString(result->body);
      }
      status.ok = parsed;
      status.code = parsed ? "OK" : "INTERNAL";
      if (!parsed) status.message = "cannot decode the response body";
      return status;
    }
    const nlohmann::json error = nlohmann::json::parse(result->body, nullptr, false);
    if (error.is_object() && error.contains("error") && error["error"].is_object()) {
      const nlohmann::json& e = error["error"];
      status.code = e.value("status", std::string("UNKNOWN"));
      status.message = e.value("message", std::string());
      if (e.contains("details") && e["details"].is_array()) {
        for (const auto& detail : e["details"]) {
          if (!detail.is_object() || !detail.contains("fieldViolations")) continue;
          for (const auto& v : detail["fieldViolations"]) {
            status.field_violations.emplace_back(v.value("field", std::string()),
                                                 v.value("description", std::string()));
          }
        }
      }
    } else {
      status.code = "UNKNOWN";
      status.message = "HTTP " + std::to_string(result->status);
    }
    // 503 from the server, 502/504 from a proxy or load balancer whose
    // upstream died or timed out: UNAVAILABLE (so retried), as in gRPC's
    // HTTP-to-status mapping (grpc/doc/http-grpc-status-mapping.md).
    if (result->status == 502 || result->status == 503 || result->status == 504) status.code = "UNAVAILABLE";
    return status;
  }

  const ConnectionOptions options_;
  mutable httplib::Client client_;
};

}  // namespace

std::unique_ptr<BalanceClient> MakeRestClient(const ConnectionOptions& options) {
  return std::make_unique<RestBalanceClient>(options);
}

}  // namespace balance::clients
