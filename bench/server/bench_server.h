// An in-process balance-id server for the server benchmarks: loopback port
// 0 on both transports, its cache in a fresh `dir`, no access log.
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "server/app/server_app.h"

namespace balance::bench {

inline balance::server::ServerConfig BenchServerConfig(const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  balance::server::ServerConfig config;
  config.rest_addr = "127.0.0.1:0";
  config.grpc_addr = "127.0.0.1:0";
  config.cache_path = (dir / "cache.sqlite").string();
  config.access_log = false;
  return config;
}

/// Started, or null after printing why.
inline std::unique_ptr<balance::server::ServerApp> StartBenchServer(
    const balance::server::ServerConfig& config) {
  auto app = std::make_unique<balance::server::ServerApp>(config);
  std::string error;
  if (!app->Start(&error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return nullptr;
  }
  return app;
}

}  // namespace balance::bench
