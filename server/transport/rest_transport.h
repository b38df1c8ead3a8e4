// REST transport on cpp-httplib: AIP-136 custom methods POST /v1:<verb>
// with canonical proto3 JSON (fast simdjson decoder) or
// application/x-protobuf bodies, GET /healthz /readyz /metrics
// /v1/openapi.json /v1/capabilities, NDJSON cohort streaming, bearer auth,
// optional TLS (Debian's cpp-httplib is built with OpenSSL), body limit
// (413), keep-alive and TCP_NODELAY tuned for small-request throughput.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "server/transport/transport_context.h"

namespace httplib {
class Server;
}

namespace balance::server {

struct RestOptions {
  std::string address = "127.0.0.1:8080";  ///< host:port; port 0 = pick.
  std::string tls_cert_file, tls_key_file;  ///< both set => HTTPS.
  int threads = 0;                          ///< worker threads, 0 = auto.
};

class RestTransport {
 public:
  explicit RestTransport(TransportContext* ctx);
  ~RestTransport();
  bool Start(const RestOptions& options, std::string* error);
  int port() const { return port_; }
  /// /readyz answers 503 from now on (draining).
  void SetNotReady() { ready_ = false; }
  /// Stops accepting and joins the listener (in-flight handlers finish).
  void Stop();

 private:
  void RegisterRoutes();
  TransportContext* ctx_;
  std::unique_ptr<httplib::Server> server_;
  std::thread listener_;
  std::atomic<bool> listener_done_{false};  // listen_after_bind returned
  std::atomic<bool> ready_{true};
  std::string openapi_;
  int port_ = 0;
};

}  // namespace balance::server
