// The result cache of the real balance-id-server under a crash: the binary
// is killed with SIGKILL while clients send IdentifySystem requests that
// miss the cache over gRPC and REST, then restarted on the same cache file.
// The file must pass SQLite's integrity check and every cached key must
// answer exactly the bytes a fresh computation gives (compared with the
// cache fields of the metadata cleared).
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/test_server.h"

#ifndef BID_SERVER_BINARY
#define BID_SERVER_BINARY ""
#endif

namespace balance::e2e {
namespace {

using balance::v1::IdentifySystemRequest;
using balance::v1::IdentifySystemResponse;

struct ServerProcess {
  pid_t pid = -1;
  int rest_port = 0;
  int grpc_port = 0;
};

// Starts the binary as a child with its cache at cache_path (flags as in
// ops_e2e_test's BinaryE2e) and waits for its ports file.
ServerProcess StartServer(const std::filesystem::path& dir,
                          const std::string& cache_path) {
  const std::string binary = BID_SERVER_BINARY;
  const std::string ports = (dir / "ports.json").string();
  std::filesystem::remove(ports);
  ServerProcess server;
  server.pid = fork();
  if (server.pid == 0) {
    const std::string ports_flag = "--ports-file=" + ports;
    const std::string cache_flag = "--cache=" + cache_path;
    execl(binary.c_str(), binary.c_str(), "--rest-addr=127.0.0.1:0",
          "--grpc-addr=127.0.0.1:0", ports_flag.c_str(), cache_flag.c_str(),
          "--access-log=false", "--grace-seconds=2", static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 500; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ifstream in(ports);
    if (!in) continue;
    const auto p = nlohmann::json::parse(in, nullptr, false);
    if (p.is_discarded() || !p.contains("rest")) continue;
    server.rest_port = p["rest"].get<int>();
    server.grpc_port = p["grpc"].get<int>();
    return server;
  }
  ADD_FAILURE() << "server did not write its ports";
  return server;
}

void Stop(ServerProcess& server, int signal) {
  if (server.pid <= 0) return;
  kill(server.pid, signal);
  waitpid(server.pid, nullptr, 0);
  server.pid = -1;
}

IdentifySystemRequest RequestFor(uint32_t seed) {
  Eigen::MatrixXd A(2, 2);
  A << 0.9, 0.1, -0.1, 0.9;
  IdentifySystemRequest r;
  // Small (1 x 800 x 2), so that about a thousand misses, each a cache
  // write, are answered before the kill.
  *r.mutable_recording() = SimulateAr1(A, 1, 800, seed);
  r.set_estimator(balance::v1::ESTIMATOR_CR);
  r.set_max_lag(10);
  return r;
}

std::unique_ptr<balance::v1::BalanceService::Stub> StubFor(const ServerProcess& s) {
  return balance::v1::BalanceService::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(s.grpc_port), grpc::InsecureChannelCredentials()));
}

bool CallGrpc(balance::v1::BalanceService::Stub& stub,
              const IdentifySystemRequest& request, IdentifySystemResponse* out) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  return stub.IdentifySystem(&ctx, request, out).ok();
}

bool CallRest(httplib::Client& client, const IdentifySystemRequest& request,
              IdentifySystemResponse* out) {
  const httplib::Headers accept{{"Accept", "application/x-protobuf"}};
  auto res = client.Post("/v1:identifySystem", accept, request.SerializeAsString(),
                         "application/x-protobuf");
  return res && res->status == 200 && out->ParseFromString(res->body);
}

// The response bytes without the fields that say where it came from.
std::string WithoutCacheFields(IdentifySystemResponse response) {
  response.mutable_metadata()->clear_cache();
  response.mutable_metadata()->clear_cache_key();
  return response.SerializeAsString();
}

struct FileAfterCrash {
  std::string integrity;
  std::set<std::string> keys;
};

FileAfterCrash InspectCacheFile(const std::string& path) {
  FileAfterCrash out;
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr),
            SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &stmt, nullptr) == SQLITE_OK) {
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      out.integrity += reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
  }
  sqlite3_finalize(stmt);
  if (sqlite3_prepare_v2(db, "SELECT key FROM entries", -1, &stmt, nullptr) == SQLITE_OK) {
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      out.keys.insert(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)));
    }
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

TEST(CacheFaultsE2e, KillDuringCacheMissesThenRestartServesExactResults) {
  ASSERT_FALSE(std::string(BID_SERVER_BINARY).empty());
  TempDir dir;
  const std::string cache_path = (dir.path() / "cache.sqlite").string();
  ServerProcess server = StartServer(dir.path(), cache_path);
  ASSERT_GT(server.pid, 0);
  ASSERT_GT(server.rest_port, 0);

  // Four gRPC and four REST clients, each sending fresh recordings
  // (distinct seeds, so every call misses and writes the cache) until the
  // kill.
  std::mutex mu;
  std::vector<std::pair<uint32_t, bool>> sent;  // seed, via gRPC
  std::atomic<int> answered{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> clients;
  for (int c = 0; c < 8; ++c) {
    clients.emplace_back([&, c] {
      const bool grpc_client = c % 2 == 0;
      auto stub = StubFor(server);
      httplib::Client rest("127.0.0.1", server.rest_port);
      rest.set_read_timeout(20, 0);
      for (uint32_t n = 0; !stop.load(); ++n) {
        const uint32_t seed = 100000 * (c + 1) + n;
        {
          std::lock_guard<std::mutex> lock(mu);
          sent.emplace_back(seed, grpc_client);
        }
        IdentifySystemResponse out;
        const IdentifySystemRequest request = RequestFor(seed);
        if (grpc_client ? CallGrpc(*stub, request, &out) : CallRest(rest, request, &out)) {
          ++answered;
        }
      }
    });
  }
  // Kill after a random 500-1000 answered misses plus a random 0-20 ms, so
  // the server is somewhere between computing, queueing and writing.
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("kill point seed " + std::to_string(seed));
  std::mt19937 kill_rng(seed);
  const int kill_after = 500 + static_cast<int>(kill_rng() % 501);
  for (int i = 0; i < 6000 && answered.load() < kill_after; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GE(answered.load(), kill_after) << "clients got too few answers";
  std::this_thread::sleep_for(std::chrono::milliseconds(kill_rng() % 20));
  Stop(server, SIGKILL);
  stop = true;
  for (std::thread& client : clients) client.join();

  const FileAfterCrash file = InspectCacheFile(cache_path);
  EXPECT_EQ(file.integrity, "ok");
  EXPECT_FALSE(file.keys.empty()) << "no answered miss reached the file";

  ServerProcess restarted = StartServer(dir.path(), cache_path);
  ASSERT_GT(restarted.pid, 0);
  auto stub = StubFor(restarted);
  httplib::Client rest("127.0.0.1", restarted.rest_port);
  rest.set_read_timeout(20, 0);
  std::set<std::string> verified;
  for (const auto& [request_seed, via_grpc] : sent) {
    SCOPED_TRACE("seed " + std::to_string(request_seed));
    IdentifySystemRequest request = RequestFor(request_seed);
    IdentifySystemResponse answer, fresh;
    ASSERT_TRUE(via_grpc ? CallGrpc(*stub, request, &answer)
                         : CallRest(rest, request, &answer));
    request.mutable_options()->set_bypass_cache(true);
    ASSERT_TRUE(CallGrpc(*stub, request, &fresh));
    EXPECT_EQ(fresh.metadata().cache(), balance::v1::CACHE_STATUS_BYPASS);
    const std::string& key = answer.metadata().cache_key();
    if (file.keys.count(key) == 1) {
      EXPECT_EQ(answer.metadata().cache(), balance::v1::CACHE_STATUS_HIT);
      verified.insert(key);
    }
    EXPECT_EQ(WithoutCacheFields(answer), WithoutCacheFields(fresh));
  }
  // Every row in the file was one of the requests above, checked above.
  EXPECT_EQ(verified, file.keys);
  RecordProperty("requests_sent", static_cast<int>(sent.size()));
  RecordProperty("answered_before_kill", answered.load());
  RecordProperty("rows_after_kill", static_cast<int>(file.keys.size()));
  int corrupt_files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    corrupt_files += entry.path().filename().string().find(".corrupt-") != std::string::npos;
  }
  EXPECT_EQ(corrupt_files, 0) << "the crashed file was treated as corrupt";
  Stop(restarted, SIGTERM);
}

}  // namespace
}  // namespace balance::e2e
