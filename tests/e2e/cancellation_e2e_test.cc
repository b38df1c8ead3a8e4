// Cancellation: a gRPC call whose deadline passes, or a REST client that
// hangs up, stops its computation and frees its compute slot. With one slot
// (--max-concurrent=1) the next call waits for the slot, so its latency
// shows whether the abandoned work kept running.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "server/transport/connection_watch.h"
#include "server/transport/json_codec.h"
#include "tests/e2e/raw_clients.h"
#include "tests/e2e/test_server.h"

namespace balance::e2e {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The 400 x 400 gamma_1 chart of Zelei et al. 2021 Fig. 3 (a = 1, tau = 0.2).
balance::v1::AnalyzeDelayStabilityRequest HeavyGrid() {
  balance::v1::AnalyzeDelayStabilityRequest r;
  r.set_a_per_s2(1.0);
  r.set_tau_s(0.2);
  auto* g = r.mutable_grid();
  g->set_p_min_per_s2(0.5);
  g->set_p_max_per_s2(40.0);
  g->set_p_count(400);
  g->set_d_min_per_s(0.05);
  g->set_d_max_per_s(8.0);
  g->set_d_count(400);
  r.mutable_options()->set_bypass_cache(true);
  return r;
}

// 20 recoveries of a damped sway (no fit converges instantly).
balance::v1::FitDelayedPdRequest TwentyTrials() {
  balance::v1::FitDelayedPdRequest r;
  r.set_sample_period_s(1.0 / 120.0);
  r.set_a_per_s2(0.75);
  for (int k = 0; k < 20; ++k) {
    auto* t = r.add_trials();
    for (int i = 0; i < 2400; ++i) {
      const double s = i / 120.0;
      t->add_tilt_rad(s < 1.0 ? 0.0
                              : (0.02 + 0.001 * k) * std::exp(-0.8 * (s - 1.0)) *
                                    std::sin(2.5 * (s - 1.0)));
    }
  }
  r.mutable_options()->set_bypass_cache(true);
  return r;
}

// A cheap call that needs the compute slot.
balance::v1::AnalyzeDelayStabilityRequest Light() {
  balance::v1::AnalyzeDelayStabilityRequest r;
  r.set_a_per_s2(1.0);
  r.set_tau_s(0.2);
  r.mutable_options()->set_bypass_cache(true);
  return r;
}

class CancellationE2e : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = TestConfig(dir_.path());
    config.max_concurrent = 1;
    server_ = std::make_unique<TestServer>(config);
  }

  // Seconds until a light call (which needs the one compute slot) is answered.
  double LightLatency() {
    std::string out;
    const auto start = Clock::now();
    const grpc::Status s = CallRaw(server_->Channel(), "AnalyzeDelayStability",
                                   Light().SerializeAsString(), &out, 120s);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return SecondsSince(start);
  }

  // Runs `request` to completion (the baseline), then again with a 10 ms
  // deadline; returns {full seconds, seconds until the slot was free beyond
  // an idle light call}.
  std::pair<double, double> FullAndAbandoned(const std::string& method,
                                             const google::protobuf::Message& request) {
    std::string out;
    const double idle = LightLatency();
    auto start = Clock::now();
    grpc::Status s = CallRaw(server_->Channel(), method, request.SerializeAsString(), &out, 300s);
    EXPECT_TRUE(s.ok()) << s.error_message();
    const double full = SecondsSince(start);
    start = Clock::now();
    s = CallRaw(server_->Channel(), method, request.SerializeAsString(), &out, 10ms);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << s.error_message();
    EXPECT_LT(SecondsSince(start), 0.5);
    const double freed = SecondsSince(start) + LightLatency() - idle;
    RecordProperty(method + "_full_ms", std::to_string(std::lround(full * 1e3)));
    RecordProperty(method + "_slot_free_after_deadline_ms", std::to_string(std::lround(freed * 1e3)));
    std::printf("%s: full %.0f ms, slot free %.0f ms after a 10 ms deadline\n", method.c_str(),
                full * 1e3, freed * 1e3);
    return {full, freed};
  }

  TempDir dir_;
  std::unique_ptr<TestServer> server_;
};

TEST_F(CancellationE2e, GrpcDeadlineStopsTheGammaGrid) {
  // One row of the grid is 1/400 of the work: the slot is free within a
  // row of the deadline, not at the end of the grid.
  const auto [full, freed] = FullAndAbandoned("AnalyzeDelayStability", HeavyGrid());
  ASSERT_GT(full, 0.1) << "the grid is too fast to show cancellation";
  EXPECT_LT(freed, 0.25 * full);
}

TEST_F(CancellationE2e, GrpcDeadlineStopsTheRecoveryFits) {
  // Polled between trials: the slot is free within about one trial's fit
  // (1/20 of the work) of the deadline.
  const auto [full, freed] = FullAndAbandoned("FitDelayedPd", TwentyTrials());
  ASSERT_GT(full, 0.04) << "the fits are too fast to show cancellation";
  EXPECT_LT(freed, 0.5 * full);
}

TEST_F(CancellationE2e, RestClientThatHangsUpStopsTheGrid) {
  const std::string body = server::EncodeJson(HeavyGrid());
  auto rest = server_->Rest();
  const double idle = LightLatency();
  auto start = Clock::now();
  auto res = rest->Post("/v1:analyzeDelayStability", body, "application/json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  const double full = SecondsSince(start);
  ASSERT_GT(full, 0.1);

  RawConnection conn(server_->rest_port());
  ASSERT_TRUE(conn.connected());
  ASSERT_TRUE(conn.Send("POST /v1:analyzeDelayStability HTTP/1.1\r\nHost: x\r\n"
                        "Content-Type: application/json\r\nContent-Length: " +
                        std::to_string(body.size()) + "\r\n\r\n" + body));
  std::this_thread::sleep_for(std::chrono::duration<double>(0.1 * full));  // computing
  start = Clock::now();
  conn.Close();
  const double freed = SecondsSince(start) + LightLatency() - idle;
  RecordProperty("rest_full_ms", std::to_string(std::lround(full * 1e3)));
  RecordProperty("rest_slot_free_after_hangup_ms", std::to_string(std::lround(freed * 1e3)));
  std::printf("REST grid: full %.0f ms, slot free %.0f ms after the client hung up\n",
              full * 1e3, freed * 1e3);
  EXPECT_LT(freed, 0.25 * full);
}

// The watch itself on a loopback pair: found by its four-tuple, quiet while
// the peer is connected (even with unread data), gone once it closes.
TEST(ConnectionWatchTest, SeesThePeerHangUp) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(listener, 1), 0);
  socklen_t len = sizeof addr;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  auto client = std::make_unique<RawConnection>(port);
  ASSERT_TRUE(client->connected());
  const int accepted = ::accept(listener, nullptr, nullptr);
  ASSERT_GE(accepted, 0);
  sockaddr_in peer{};
  len = sizeof peer;
  ::getpeername(accepted, reinterpret_cast<sockaddr*>(&peer), &len);
  const int peer_port = ntohs(peer.sin_port);

  EXPECT_EQ(server::FindConnectedSocket("127.0.0.1", port, "127.0.0.1", peer_port), accepted);
  EXPECT_EQ(server::FindConnectedSocket("127.0.0.1", port, "127.0.0.1", peer_port + 1), -1);
  server::ConnectionWatch watch("127.0.0.1", port, "127.0.0.1", peer_port);
  EXPECT_FALSE(watch.PeerGone());
  client->Send("pipelined bytes");
  std::this_thread::sleep_for(20ms);
  EXPECT_FALSE(watch.PeerGone());
  client.reset();
  std::this_thread::sleep_for(20ms);
  EXPECT_TRUE(watch.PeerGone());
  ::close(accepted);
  ::close(listener);
}

}  // namespace
}  // namespace balance::e2e
