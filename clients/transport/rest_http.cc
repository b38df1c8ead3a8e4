#include "clients/transport/rest_http.h"

#include <chrono>

#include <nlohmann/json.hpp>

namespace balance::clients {

void ConfigureRestClient(const ConnectionOptions& options, httplib::Client* client) {
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(options.timeout_s * 1000));
  client->set_connection_timeout(std::chrono::seconds(10));
  client->set_read_timeout(timeout);
  client->set_write_timeout(timeout);
  client->set_tcp_nodelay(true);
  client->set_keep_alive(true);
#ifdef CPPHTTPLIB_OPENSSL_SUPPORT
  if (!options.ca_cert_file.empty()) {
    client->set_ca_cert_path(options.ca_cert_file.c_str());
    client->enable_server_certificate_verification(true);
  }
#endif
  if (!options.token.empty()) client->set_bearer_token_auth(options.token);
}

CallStatus StatusOfFailedRestCall(const httplib::Result& result) {
  CallStatus status;
  if (!result) {
    status.code = "UNAVAILABLE";
    status.unreachable = true;
    status.message = "HTTP request failed: " + httplib::to_string(result.error());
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
  // upstream died or timed out (grpc/doc/http-grpc-status-mapping.md).
  if (result->status == 502 || result->status == 503 || result->status == 504) status.code = "UNAVAILABLE";
  return status;
}

}  // namespace balance::clients
