#include "server/app/server_app.h"

#include <filesystem>
#include <thread>

namespace balance::server {

namespace {

std::shared_ptr<balance::storage::ResultCache> CacheFromConfig(const ServerConfig& c) {
  if (c.no_cache) return balance::storage::MakeDisabledCache();
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(c.cache_path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  balance::storage::SqliteCacheOptions options;
  options.path = c.cache_path;
  options.max_bytes = c.cache_max_mb << 20;
  options.ttl_seconds = c.cache_ttl_seconds;
  return balance::storage::OpenSqliteCache(options);  // degrades, never null
}

ServiceLimits LimitsFromConfig(const ServerConfig& c) {
  ServiceLimits l;
  l.max_request_bytes = static_cast<uint64_t>(c.max_body_mb) << 20;
  l.max_total_values = l.max_request_bytes / 8;
  l.max_simulated_values = l.max_total_values;
  l.max_concurrent = static_cast<uint32_t>(c.max_concurrent);
  return l;
}

}  // namespace

ServerApp::ServerApp(ServerConfig config,
                     std::shared_ptr<balance::storage::ResultCache> cache)
    : config_(std::move(config)),
      cache_(cache ? std::move(cache) : CacheFromConfig(config_)),
      service_(std::make_unique<BalanceService>(LimitsFromConfig(config_), cache_,
                                                !config_.no_cache)),
      access_log_(config_.access_log),
      grpc_(&context_),
      rest_(&context_) {
  context_.service = service_.get();
  context_.metrics = &metrics_;
  context_.access_log = &access_log_;
  context_.auth_exempt_health = config_.auth_exempt_health;
}

ServerApp::~ServerApp() { Shutdown(std::chrono::milliseconds(0)); }

bool ServerApp::Start(std::string* error) {
  if (!config_.token_file.empty() &&
      !BearerAuth::FromFile(config_.token_file, &context_.auth, error)) {
    return false;
  }
  GrpcOptions g;
  g.address = config_.grpc_addr;
  g.tls_cert_file = config_.tls_cert;
  g.tls_key_file = config_.tls_key;
  if (!grpc_.Start(g, error)) return false;
  RestOptions r;
  r.address = config_.rest_addr;
  r.tls_cert_file = config_.tls_cert;
  r.tls_key_file = config_.tls_key;
  r.threads = config_.threads;
  if (!rest_.Start(r, error)) {
    grpc_.Shutdown(std::chrono::system_clock::now());
    return false;
  }
  started_ = true;
  return true;
}

void ServerApp::Shutdown(std::chrono::milliseconds grace) {
  if (!started_ || stopped_) return;
  stopped_ = true;
  const auto deadline = std::chrono::system_clock::now() + grace;
  grpc_.SetNotServing();
  rest_.SetNotReady();
  // gRPC: stop accepting, let in-flight calls finish until the deadline,
  // then cancel them (their loops see IsCancelled()).
  grpc_.Shutdown(deadline);
  grpc_.Wait();
  // REST: wait for in-flight requests, then stop the listener and workers.
  while (metrics_.in_flight() > 0 && std::chrono::system_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  rest_.Stop();
  // Results still queued for the background cache writer reach the file
  // before the process exits.
  cache_->Flush();
}

}  // namespace balance::server
