// Operations: capabilities over both transports, gRPC health and
// reflection, /healthz /readyz /metrics /v1/openapi.json, concurrency
// limit, and graceful shutdown of the real binary on SIGTERM.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <future>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "grpc/health/v1/health.grpc.pb.h"
#include "server/transport/json_codec.h"
#include "src/proto/grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "tests/e2e/test_server.h"

namespace balance::e2e {
namespace {

class OpsE2e : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<TestServer>(TestConfig(dir_.path()));
  }
  TempDir dir_;
  std::unique_ptr<TestServer> server_;
};

TEST_F(OpsE2e, CapabilitiesEqualOverBothTransports) {
  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  balance::v1::Capabilities via_grpc;
  ASSERT_TRUE(stub->GetCapabilities(&ctx, {}, &via_grpc).ok());
  auto rest = server_->Rest();
  auto res = rest->Get("/v1/capabilities");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  balance::v1::Capabilities via_rest;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(res->body, &via_rest).ok());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(via_grpc, via_rest));
  EXPECT_EQ(via_grpc.limits().max_request_bytes(), 64u << 20);
  bool identify = false;
  for (const auto& m : via_grpc.methods()) {
    if (m.name() == "IdentifySystem") {
      identify = m.available();
      EXPECT_EQ(m.rest_route(), "POST /v1:identifySystem");
    }
  }
  EXPECT_TRUE(identify);
  EXPECT_TRUE(via_grpc.cache_enabled()) << via_grpc.cache_status();
}

TEST_F(OpsE2e, GrpcHealthForEmptyAndServiceName) {
  auto health = grpc::health::v1::Health::NewStub(server_->Channel());
  for (const std::string service : {"", "balance.v1.BalanceService"}) {
    grpc::ClientContext ctx;
    grpc::health::v1::HealthCheckRequest req;
    req.set_service(service);
    grpc::health::v1::HealthCheckResponse resp;
    ASSERT_TRUE(health->Check(&ctx, req, &resp).ok()) << service;
    EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING) << service;
  }
  grpc::ClientContext ctx;
  grpc::health::v1::HealthCheckRequest req;
  req.set_service("no.such.Service");
  grpc::health::v1::HealthCheckResponse resp;
  EXPECT_EQ(health->Check(&ctx, req, &resp).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(OpsE2e, ReflectionListsAndDescribesTheService) {
  using namespace grpc::reflection::v1alpha;
  auto stub = ServerReflection::NewStub(server_->Channel());
  grpc::ClientContext ctx;
  auto stream = stub->ServerReflectionInfo(&ctx);
  ServerReflectionRequest list;
  list.set_list_services("");
  ASSERT_TRUE(stream->Write(list));
  ServerReflectionResponse resp;
  ASSERT_TRUE(stream->Read(&resp));
  std::set<std::string> names;
  for (const auto& s : resp.list_services_response().service()) names.insert(s.name());
  EXPECT_TRUE(names.count("balance.v1.BalanceService"));
  EXPECT_TRUE(names.count("grpc.health.v1.Health"));

  ServerReflectionRequest describe;
  describe.set_file_containing_symbol("balance.v1.BalanceService");
  ASSERT_TRUE(stream->Write(describe));
  ASSERT_TRUE(stream->Read(&resp));
  ASSERT_GT(resp.file_descriptor_response().file_descriptor_proto_size(), 0);
  google::protobuf::FileDescriptorProto file;
  ASSERT_TRUE(file.ParseFromString(resp.file_descriptor_response().file_descriptor_proto(0)));
  EXPECT_EQ(file.name(), "balance/v1/balance.proto");
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(OpsE2e, HealthzReadyzAndRequestId) {
  auto rest = server_->Rest();
  auto h = rest->Get("/healthz");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  EXPECT_EQ(h->get_header_value("X-Request-Id").size(), 16u);
  httplib::Headers id{{"X-Request-Id", "client-id.42"}};
  auto r = rest->Get("/readyz", id);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("X-Request-Id"), "client-id.42");
}

TEST_F(OpsE2e, MetricsTextParsesAndCountsRequests) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(1, 1) * 0.5;
  balance::v1::IdentifySystemRequest req;
  *req.mutable_recording() = SimulateAr1(A, 2, 100, 5);
  auto rest = server_->Rest();
  ASSERT_EQ(rest->Post("/v1:identifySystem", server::EncodeJson(req), "application/json")->status, 200);
  ASSERT_EQ(rest->Post("/v1:identifySystem", server::EncodeJson(req), "application/json")->status, 200);
  // The REST transport records a request's metrics after its response is
  // written, so the client may see the response first: poll (bounded) until
  // both requests are counted and only the /metrics call is in flight.
  auto m = rest->Get("/metrics");
  for (int attempt = 0; attempt < 100; ++attempt) {
    ASSERT_TRUE(m);
    const std::string done =
        "balance_requests_total{transport=\"rest\",method=\"IdentifySystem\",code=\"200\"} 2\n";
    if (m->body.find(done) != std::string::npos &&
        m->body.find("balance_requests_in_flight 1\n") != std::string::npos) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    m = rest->Get("/metrics");
  }
  ASSERT_TRUE(m);
  ASSERT_EQ(m->status, 200);
  EXPECT_NE(m->get_header_value("Content-Type").find("text/plain"), std::string::npos);
  // Prometheus text format 0.0.4: comments or `name{labels} value`.
  const std::regex sample(
      R"(^[a-zA-Z_:][a-zA-Z0-9_:]*(\{([a-zA-Z_][a-zA-Z0-9_]*="[^"]*",?)*\})? (-?[0-9.eE+-]+|\+Inf|NaN)$)");
  std::map<std::string, double> values;
  std::istringstream lines(m->body);
  std::string line;
  int samples = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    EXPECT_TRUE(std::regex_match(line, sample)) << line;
    const size_t sp = line.rfind(' ');
    values[line.substr(0, sp)] = std::stod(line.substr(sp + 1));
    ++samples;
  }
  EXPECT_GT(samples, 10);
  EXPECT_EQ((values["balance_requests_total{transport=\"rest\",method=\"IdentifySystem\",code=\"200\"}"]), 2);
  EXPECT_EQ(values["balance_cache_hits_total"], 1);
  EXPECT_EQ(values["balance_cache_misses_total"], 1);
  EXPECT_EQ((values["balance_request_duration_seconds_count{transport=\"rest\",method=\"IdentifySystem\"}"]), 2);
  EXPECT_EQ(values["balance_requests_in_flight"], 1);  // the /metrics call itself
}

TEST_F(OpsE2e, OpenApiCoversEveryMethodAndField) {
  auto rest = server_->Rest();
  auto res = rest->Get("/v1/openapi.json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  auto doc = nlohmann::json::parse(res->body);
  EXPECT_EQ(doc["openapi"], "3.0.3");
  for (const auto& m : server_->app().service().methods()) {
    std::string verb = m.rest_verb == "GET" ? "get" : "post";
    ASSERT_TRUE(doc["paths"].contains(m.rest_path)) << m.rest_path;
    EXPECT_EQ(doc["paths"][m.rest_path][verb]["operationId"], m.name);
    // Every request field appears under its JSON name.
    const auto* d = m.request_prototype->GetDescriptor();
    const auto& schema = doc["components"]["schemas"][d->full_name()];
    for (int i = 0; i < d->field_count(); ++i) {
      EXPECT_TRUE(schema["properties"].contains(d->field(i)->json_name()))
          << d->full_name() << "." << d->field(i)->json_name();
    }
  }
  EXPECT_TRUE(doc["paths"].contains("/v1:scoreCohort"));
}

TEST(ConcurrencyE2e, SaturationGivesResourceExhausted) {
  TempDir dir;
  auto config = TestConfig(dir.path());
  config.max_concurrent = 1;  // 1 running + 8 queued
  config.no_cache = true;
  TestServer server(config);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(4, 4) * 0.5;
  balance::v1::IdentifySystemRequest req;
  *req.mutable_recording() = SimulateAr1(A, 5, 40000, 9);
  req.set_auto_lag(true);  // the slowest path: cross-validated m
  const std::string body = req.SerializeAsString();
  std::atomic<int> ok{0}, exhausted{0}, other{0};
  std::vector<std::thread> threads;
  // REST: 32 worker threads, so all 24 calls reach the limiter at once.
  for (int i = 0; i < 24; ++i) {
    threads.emplace_back([&] {
      auto rest = server.Rest();
      auto res = rest->Post("/v1:identifySystem", body, "application/x-protobuf");
      if (res && res->status == 200) ++ok;
      else if (res && res->status == 429 && RestErrorStatus(res->body) == "RESOURCE_EXHAUSTED") ++exhausted;
      else ++other;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(other, 0);
  EXPECT_GE(ok, 1);
  // 24 simultaneous calls against 1 slot + 8 queue places: some must be
  // refused unless calls finish faster than they arrive, which the
  // 5 x 40000 x 4 auto-m workload (tens of ms each) rules out.
  EXPECT_GE(exhausted, 1);
}

TEST_F(OpsE2e, DeadlineExceededLeavesTheServerServing) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(4, 4) * 0.5;
  balance::v1::IdentifySystemRequest req;
  *req.mutable_recording() = SimulateAr1(A, 5, 40000, 9);
  req.set_auto_lag(true);  // tens of ms of work: longer than the deadline
  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(5));
  balance::v1::IdentifySystemResponse out;
  EXPECT_EQ(stub->IdentifySystem(&ctx, req, &out).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
  // The abandoned call does not wedge the server: the next call works.
  balance::v1::IdentifySystemRequest small;
  *small.mutable_recording() = SimulateAr1(Eigen::MatrixXd::Identity(1, 1) * 0.5, 2, 100, 1);
  grpc::ClientContext ctx2;
  EXPECT_TRUE(stub->IdentifySystem(&ctx2, small, &out).ok());
}

#ifndef BID_SERVER_BINARY
#define BID_SERVER_BINARY ""
#endif

// httplib's stop() does nothing until its listener thread has marked the
// server running: a shutdown right after start used to be lost, and the
// REST transport's join then waited in accept() for ever (found by the
// AddressSanitizer build, whose slower thread start widened the window).
// Start() now returns only once the listener runs. The loop runs in a
// detached thread so that a hang fails the test instead of stalling it.
TEST(LifecycleE2e, ShutdownRightAfterStartNeverHangs) {
  auto done = std::make_shared<std::promise<void>>();
  std::future<void> finished = done->get_future();
  std::thread([done] {
    for (int i = 0; i < 20; ++i) {
      TempDir dir;
      TestServer server(TestConfig(dir.path()));
    }
    done->set_value();
  }).detach();
  ASSERT_EQ(finished.wait_for(std::chrono::seconds(120)), std::future_status::ready)
      << "a server stopped right after it started did not stop";
}

TEST(BinaryE2e, HelpListsFlagsAndSigtermDrainsAndExitsZero) {
  const std::string binary = BID_SERVER_BINARY;
  ASSERT_FALSE(binary.empty());
  TempDir dir;
  {
    const std::string help = (dir.path() / "help.txt").string();
    ASSERT_EQ(std::system((binary + " --help > " + help).c_str()), 0);
    std::ifstream in(help);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    for (const char* flag : {"--rest-addr", "--grpc-addr", "--cache", "--max-body-mb",
                             "--threads", "--token-file", "--tls-cert", "--tls-key",
                             "--grace-seconds", "BALANCE_ID_REST_ADDR"}) {
      EXPECT_NE(text.find(flag), std::string::npos) << flag;
    }
  }
  const std::string ports = (dir.path() / "ports.json").string();
  const std::string cache = (dir.path() / "sub" / "cache.sqlite").string();
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string ports_flag = "--ports-file=" + ports;
    const std::string cache_flag = "--cache=" + cache;
    execl(binary.c_str(), binary.c_str(), "--rest-addr=127.0.0.1:0",
          "--grpc-addr=127.0.0.1:0", ports_flag.c_str(), cache_flag.c_str(),
          "--access-log=false", "--grace-seconds=2", static_cast<char*>(nullptr));
    _exit(127);
  }
  nlohmann::json p;
  for (int i = 0; i < 300 && p.is_null(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ifstream in(ports);
    if (in) p = nlohmann::json::parse(in, nullptr, false);
    if (p.is_discarded()) p = nullptr;
  }
  ASSERT_FALSE(p.is_null()) << "server did not write its ports";
  httplib::Client c("127.0.0.1", p["rest"].get<int>());
  auto r = c.Get("/readyz");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(std::filesystem::exists(cache));  // parent dir was created
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 500 && done == 0; ++i) {
    done = waitpid(pid, &status, WNOHANG);
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "server did not exit within 5 s of SIGTERM";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace balance::e2e

namespace balance::e2e {
namespace {

// A listen address whose port is not a whole number in 0..65535 stops the
// server with a message naming the flag, instead of binding a random port.
TEST(BinaryE2e, MalformedListenPortsAreRefused) {
  const std::string binary = BID_SERVER_BINARY;
  TempDir dir;
  for (const char* addr : {"127.0.0.1:abc", "127.0.0.1:80x", "127.0.0.1:70000", "127.0.0.1:"}) {
    SCOPED_TRACE(addr);
    const std::string out = (dir.path() / "out.txt").string();
    const int status = std::system((binary + " --no-cache --grpc-addr=127.0.0.1:0 --rest-addr=" +
                                    addr + " > " + out + " 2>&1")
                                       .c_str());
    EXPECT_NE(status, 0);
    std::ifstream in(out);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    EXPECT_NE(text.find("--rest-addr"), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace balance::e2e
