// The method table drives both transports: the proto service, the table,
// GetCapabilities and the REST routes list the same methods; REST error
// bodies repeat the HTTP status; NDJSON cohorts stream, number every line
// and stop when the client goes away.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/transport/json_codec.h"
#include "tests/e2e/test_server.h"

namespace balance::e2e {
namespace {

using balance::v1::IdentifySystemRequest;

class ServiceTableE2e : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<TestServer>(TestConfig(dir_.path()));
  }
  TempDir dir_;
  std::unique_ptr<TestServer> server_;
};

IdentifySystemRequest SmallIdentify(uint32_t seed) {
  Eigen::MatrixXd A(2, 2);
  A << 0.6, 0.1, 0.0, 0.5;
  IdentifySystemRequest r;
  *r.mutable_recording() = SimulateAr1(A, 3, 300, seed);
  return r;
}

// The "code" of a REST error body.
int BodyCode(const std::string& body) {
  const auto j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.contains("error")) return -1;
  return j["error"].value("code", -1);
}

TEST_F(ServiceTableE2e, CapabilitiesListEveryRpcOfTheProtoServiceWithItsRoute) {
  const auto* service = balance::v1::Capabilities::descriptor()->file()->FindServiceByName(
      "BalanceService");
  ASSERT_NE(service, nullptr);
  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  balance::v1::Capabilities caps;
  ASSERT_TRUE(stub->GetCapabilities(&ctx, {}, &caps).ok());
  std::set<std::string> proto_names, listed;
  for (int i = 0; i < service->method_count(); ++i) proto_names.insert(service->method(i)->name());
  for (const auto& m : caps.methods()) {
    listed.insert(m.name());
    EXPECT_TRUE(m.available()) << m.name();
  }
  EXPECT_EQ(listed, proto_names);

  // Every listed route answers on REST (not 404): an empty body is at worst
  // a validation error of that method.
  auto rest = server_->Rest();
  for (const auto& m : caps.methods()) {
    const std::string route = m.rest_route();
    const size_t space = route.find(' ');
    ASSERT_NE(space, std::string::npos) << route;
    const std::string verb = route.substr(0, space), path = route.substr(space + 1);
    auto res = verb == "GET" ? rest->Get(path.c_str())
                             : rest->Post(path.c_str(), "{}",
                                          m.name() == "ScoreCohort" ? "application/x-ndjson"
                                                                    : "application/json");
    ASSERT_TRUE(res) << route;
    EXPECT_NE(res->status, 404) << route;
  }
  // The estimators come from the identification adapter's own list.
  std::set<int> estimators(caps.estimators().begin(), caps.estimators().end());
  EXPECT_TRUE(estimators.count(balance::v1::ESTIMATOR_CR));
  EXPECT_TRUE(estimators.count(balance::v1::ESTIMATOR_OLS));
}

TEST(ServiceTableErrorsE2e, RestBodyCodeEqualsTheHttpStatusForEveryErrorClass) {
  TempDir dir;
  auto config = TestConfig(dir.path());
  config.max_body_mb = 1;
  TestServer server(config);
  auto rest = server.Rest();
  struct Probe {
    std::string name;
    std::function<httplib::Result()> send;
    int status;
  };
  // 413 (declared length over the limit) is answered before the body is read and the
  // connection closed, so it is probed over raw TCP in bad_input_corpus_test.cc.
  const std::vector<Probe> probes = {
      {"validation 400", [&] { return rest->Post("/v1:identifySystem", "{}", "application/json"); }, 400},
      {"bad JSON 400", [&] { return rest->Post("/v1:identifySystem", "{", "application/json"); }, 400},
      {"unknown route 404", [&] { return rest->Post("/v1:nope", "{}", "application/json"); }, 404},
      {"unary 415", [&] { return rest->Post("/v1:identifySystem", "x", "text/plain"); }, 415},
      {"cohort 415", [&] { return rest->Post("/v1:scoreCohort", "x", "text/plain"); }, 415},
      {"lookup miss 404",
       [&] {
         return rest->Post("/v1:lookupResult",
                           R"({"method":"IdentifySystem","cacheKey":")" + std::string(32, 'a') + "\"}",
                           "application/json");
       },
       404},
  };
  for (const Probe& p : probes) {
    auto res = p.send();
    ASSERT_TRUE(res) << p.name;
    EXPECT_EQ(res->status, p.status) << p.name << ": " << res->body;
    EXPECT_EQ(BodyCode(res->body), res->status) << p.name << ": " << res->body;
  }
}

TEST_F(ServiceTableE2e, NdjsonLineNumbersCountBlankLines) {
  balance::v1::CohortRequest item;
  *item.mutable_identify_system() = SmallIdentify(1);
  const std::string body = "\n" + server::EncodeJson(item) + "\n\n{broken\n";
  auto rest = server_->Rest();
  auto res = rest->Post("/v1:scoreCohort", body, "application/x-ndjson");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  std::vector<std::string> lines;
  for (size_t b = 0, e; (e = res->body.find('\n', b)) != std::string::npos; b = e + 1) {
    lines.push_back(res->body.substr(b, e - b));
  }
  ASSERT_EQ(lines.size(), 2u) << res->body;  // blank lines get no result
  const auto broken = nlohmann::json::parse(lines[1]);
  ASSERT_TRUE(broken.contains("error")) << lines[1];
  // "{broken" is the 4th line of the body (index 3).
  EXPECT_NE(broken["error"]["message"].get<std::string>().find("line 4"), std::string::npos)
      << lines[1];
  EXPECT_NE(lines[1].find("lines[3]"), std::string::npos) << lines[1];
}

// A raw HTTP/1.1 connection, so the test controls when each byte is sent.
class RawHttpConnection {
 public:
  explicit RawHttpConnection(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~RawHttpConnection() { Close(); }
  bool connected() const { return connected_; }
  bool Send(const std::string& bytes) {
    return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
           static_cast<ssize_t>(bytes.size());
  }
  // Reads until `needle` has arrived or `timeout` passes.
  bool ReadUntil(const std::string& needle, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (received_.find(needle) == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return false;
      received_.append(buf, static_cast<size_t>(n));
    }
    return true;
  }
  const std::string& received() const { return received_; }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  std::string received_;
};

TEST_F(ServiceTableE2e, NdjsonResultsStreamBeforeTheBodyEnds) {
  balance::v1::CohortRequest first;
  first.set_correlation_id("first-item");
  *first.mutable_identify_system() = SmallIdentify(2);
  balance::v1::CohortRequest second;
  second.set_correlation_id("second-item");
  *second.mutable_identify_system() = SmallIdentify(3);
  const std::string line1 = server::EncodeJson(first) + "\n";
  const std::string line2 = server::EncodeJson(second) + "\n";
  RawHttpConnection c(server_->rest_port());
  ASSERT_TRUE(c.connected());
  ASSERT_TRUE(c.Send("POST /v1:scoreCohort HTTP/1.1\r\nHost: localhost\r\n"
                     "Content-Type: application/x-ndjson\r\nContent-Length: " +
                     std::to_string(line1.size() + line2.size()) + "\r\n\r\n" + line1));
  // The first result arrives while the second line has not been sent: the
  // server answers item by item instead of buffering the body.
  ASSERT_TRUE(c.ReadUntil("first-item", std::chrono::seconds(20))) << c.received();
  EXPECT_EQ(c.received().find("second-item"), std::string::npos);
  ASSERT_TRUE(c.Send(line2));
  ASSERT_TRUE(c.ReadUntil("second-item", std::chrono::seconds(20))) << c.received();
}

}  // namespace
}  // namespace balance::e2e
