// Round-trip latency of IdentifySystem on the paper-sized request (5 trials x
// 9000 x 4 channels) against an in-process server on loopback: gRPC,
// REST JSON and REST protobuf: on the default path (cache on, a request
// not yet cached) and with the cache bypassed (full decode + CR(10) +
// encode), cache hits on both transports, and two transport floors:
// GetCapabilities (an empty request) and the same 1.4 MB request rejected
// before any work (gRPC: by a second server that requires a token, after
// gRPC has received and parsed the message; REST: POSTed to an unknown
// route, after httplib has read the body). The in-process hit cost
// (BalanceService::Call on a hit: normalize + XXH3-128 key + SQLite get +
// parse, no transport) separates the cache from the wire. Prints
// p50/p90/p99 in ms. LookupResult by the returned cache_key is the hit
// without resending the request.
#include <Eigen/Dense>  // before httplib.h (<resolv.h> defines _res)
#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "balance/v1/balance.grpc.pb.h"
#include "bench/server/bench_server.h"
#include "bench/server/latency_report.h"
#include "bench/server/request_fixture.h"
#include "server/app/server_app.h"
#include "server/transport/json_codec.h"

namespace {

// Every timed call of this benchmark ignores its index.
void Report(const char* name, int n, const std::function<bool()>& call) {
  balance::bench::ReportLatency(name, n, 5, [&call](int) { return call(); });
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  const auto dir = std::filesystem::temp_directory_path() / "balance-bench-latency";
  const balance::server::ServerConfig config = balance::bench::BenchServerConfig(dir);
  const std::unique_ptr<balance::server::ServerApp> server =
      balance::bench::StartBenchServer(config);
  if (!server) return 1;
  balance::server::ServerApp& app = *server;
  balance::v1::IdentifySystemRequest uncached = balance::bench::IssueFiveRequest();
  uncached.mutable_options()->set_bypass_cache(true);
  const balance::v1::IdentifySystemRequest cached = balance::bench::IssueFiveRequest();
  const std::string json_uncached = balance::server::EncodeJson(uncached);
  const std::string json_cached = balance::server::EncodeJson(cached);
  const std::string bin_uncached = uncached.SerializeAsString();
  std::printf("request: 5 x 9000 x 4 doubles; JSON %.2f MB, protobuf %.2f MB\n",
              json_uncached.size() / 1e6, bin_uncached.size() / 1e6);

  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  auto channel = grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(app.grpc_port()),
                                           grpc::InsecureChannelCredentials(), args);
  auto stub = balance::v1::BalanceService::NewStub(channel);
  httplib::Client rest("127.0.0.1", app.rest_port());
  rest.set_tcp_nodelay(true);
  rest.set_keep_alive(true);

  {
    // The default path (cache on, the request not yet cached: key, lookup,
    // compute, encode; the cache write is queued off the response path).
    // Each call changes the first sample so that its key is new; the
    // change costs nanoseconds (one double in place).
    balance::v1::IdentifySystemRequest fresh = cached;
    auto* first = fresh.mutable_recording()->mutable_trials(0)->mutable_data();
    const double base = first->Get(0);
    int variant = 0;
    Report("gRPC IdentifySystem, default path, cache miss", n, [&] {
      first->Set(0, base * (1.0 + 1e-9 * ++variant));
      grpc::ClientContext ctx;
      balance::v1::IdentifySystemResponse out;
      return stub->IdentifySystem(&ctx, fresh, &out).ok() &&
             out.metadata().cache() == balance::v1::CACHE_STATUS_MISS;
    });
    // REST protobuf: the serialized request patched in place at the bytes
    // of the first sample.
    std::string body = cached.SerializeAsString();
    const std::string needle(reinterpret_cast<const char*>(&base), sizeof(base));
    const size_t at = body.find(needle);
    if (at == std::string::npos) return 1;
    Report("REST protobuf IdentifySystem, default path, cache miss", n, [&] {
      const double value = base * (1.0 + 1e-9 * ++variant);
      body.replace(at, sizeof(value), reinterpret_cast<const char*>(&value), sizeof(value));
      auto r = rest.Post("/v1:identifySystem", {{"Accept", "application/x-protobuf"}}, body,
                         "application/x-protobuf");
      return r && r->status == 200 && r->get_header_value("X-Cache") == "MISS";
    });
    const balance::server::MethodSpec* method = app.service().FindMethod("IdentifySystem");
    Report("in-process IdentifySystem, computed (no transport)", n, [&] {
      balance::v1::IdentifySystemRequest request = uncached;
      balance::v1::IdentifySystemResponse out;
      balance::server::CallOutcome outcome;
      return app.service().Call(*method, &request, &out, {nullptr, "bench"}, &outcome).ok();
    });
  }
  Report("gRPC GetCapabilities (transport floor)", n, [&] {
    grpc::ClientContext ctx;
    balance::v1::Capabilities out;
    return stub->GetCapabilities(&ctx, {}, &out).ok();
  });
  Report("gRPC IdentifySystem, computed (CR(10))", n, [&] {
    grpc::ClientContext ctx;
    balance::v1::IdentifySystemResponse out;
    return stub->IdentifySystem(&ctx, uncached, &out).ok();
  });
  Report("REST JSON IdentifySystem, computed", n, [&] {
    auto r = rest.Post("/v1:identifySystem", json_uncached, "application/json");
    return r && r->status == 200;
  });
  Report("REST protobuf IdentifySystem, computed", n, [&] {
    auto r = rest.Post("/v1:identifySystem", {{"Accept", "application/x-protobuf"}},
                       bin_uncached, "application/x-protobuf");
    return r && r->status == 200;
  });
  {
    grpc::ClientContext ctx;
    balance::v1::IdentifySystemResponse out;
    stub->IdentifySystem(&ctx, cached, &out);  // fill the cache
  }
  Report("gRPC IdentifySystem, cache hit", n, [&] {
    grpc::ClientContext ctx;
    balance::v1::IdentifySystemResponse out;
    return stub->IdentifySystem(&ctx, cached, &out).ok() &&
           out.metadata().cache() == balance::v1::CACHE_STATUS_HIT;
  });
  {
    // A client that kept the cache_key of a response fetches it again
    // without resending the 1.4 MB of samples.
    grpc::ClientContext ctx;
    balance::v1::IdentifySystemResponse out;
    stub->IdentifySystem(&ctx, cached, &out);
    balance::v1::LookupResultRequest lookup;
    lookup.set_method("IdentifySystem");
    lookup.set_cache_key(out.metadata().cache_key());
    Report("gRPC LookupResult by cache_key (same result)", n, [&] {
      grpc::ClientContext lctx;
      balance::v1::CohortResult found;
      return stub->LookupResult(&lctx, lookup, &found).ok() && found.has_identify_system();
    });
    Report("REST JSON LookupResult by cache_key", n, [&] {
      auto r = rest.Post("/v1:lookupResult", balance::server::EncodeJson(lookup),
                         "application/json");
      return r && r->status == 200;
    });
  }
  Report("REST JSON IdentifySystem, cache hit", n, [&] {
    auto r = rest.Post("/v1:identifySystem", json_cached, "application/json");
    return r && r->status == 200 && r->get_header_value("X-Cache") == "HIT";
  });
  const std::string bin_cached = cached.SerializeAsString();
  Report("REST protobuf IdentifySystem, cache hit", n, [&] {
    auto r = rest.Post("/v1:identifySystem", {{"Accept", "application/x-protobuf"}},
                       bin_cached, "application/x-protobuf");
    return r && r->status == 200 && r->get_header_value("X-Cache") == "HIT";
  });
  {
    const balance::server::MethodSpec* method = app.service().FindMethod("IdentifySystem");
    Report("in-process cache hit (no transport)", n, [&] {
      balance::v1::IdentifySystemRequest request = cached;
      balance::v1::IdentifySystemResponse out;
      balance::server::CallOutcome outcome;
      return app.service().Call(*method, &request, &out, {nullptr, "bench"}, &outcome).ok() &&
             outcome.cache == balance::v1::CACHE_STATUS_HIT;
    });
    Report("  of which: copying the request (floor)", n, [&] {
      balance::v1::IdentifySystemRequest request = cached;
      return request.recording().trials_size() == 5;
    });
  }
  {
    // Where a hit pays: a small request (1 trial x 200 samples) and an
    // expensive one (a 200 x 200 gamma1 grid, ~0.1 s of root finding).
    balance::v1::IdentifySystemRequest small;
    auto* rec = small.mutable_recording();
    rec->set_channel_count(1);
    rec->set_sample_period_s(0.01);
    auto* data = rec->add_trials()->mutable_data();
    double x = 0;
    for (int t = 0; t < 200; ++t) data->Add(x = 0.8 * x + 0.1 * std::sin(1.7 * t));
    small.set_max_lag(5);
    Report("gRPC small IdentifySystem (1 x 200), cache hit", n, [&] {
      grpc::ClientContext ctx;
      balance::v1::IdentifySystemResponse out;
      return stub->IdentifySystem(&ctx, small, &out).ok() &&
             out.metadata().cache() == balance::v1::CACHE_STATUS_HIT;
    });
    balance::v1::AnalyzeDelayStabilityRequest grid;
    grid.set_a_per_s2(0.7);
    grid.set_tau_s(0.2);
    auto* g = grid.mutable_grid();
    g->set_p_min_per_s2(0.0);
    g->set_p_max_per_s2(12.0);
    g->set_p_count(200);
    g->set_d_min_per_s(0.0);
    g->set_d_max_per_s(6.0);
    g->set_d_count(200);
    balance::v1::AnalyzeDelayStabilityRequest grid_uncached = grid;
    grid_uncached.mutable_options()->set_bypass_cache(true);
    Report("gRPC 200x200 gamma1 grid, computed", std::max(5, n / 10), [&] {
      grpc::ClientContext ctx;
      balance::v1::AnalyzeDelayStabilityResponse out;
      return stub->AnalyzeDelayStability(&ctx, grid_uncached, &out).ok();
    });
    Report("gRPC 200x200 gamma1 grid, cache hit", n, [&] {
      grpc::ClientContext ctx;
      balance::v1::AnalyzeDelayStabilityResponse out;
      return stub->AnalyzeDelayStability(&ctx, grid, &out).ok() &&
             out.metadata().cache() == balance::v1::CACHE_STATUS_HIT;
    });
  }
  Report("REST 3.5 MB JSON to unknown route (floor)", n, [&] {
    auto r = rest.Post("/v1:noSuchMethod", json_cached, "application/json");
    return r && r->status == 404;
  });
  Report("REST 1.4 MB protobuf to unknown route (floor)", n, [&] {
    auto r = rest.Post("/v1:noSuchMethod", bin_cached, "application/x-protobuf");
    return r && r->status == 404;
  });
  {
    // Same server code with bearer auth: an unauthenticated call is
    // rejected after gRPC has received and parsed the whole message.
    const auto token = dir / "token";
    std::ofstream(token) << "bench-token-0123456789abcdef\n";
    balance::server::ServerConfig auth_config = config;
    auth_config.token_file = token.string();
    const std::unique_ptr<balance::server::ServerApp> auth_server =
        balance::bench::StartBenchServer(auth_config);
    if (!auth_server) return 1;
    balance::server::ServerApp& auth_app = *auth_server;
    auto auth_channel = grpc::CreateCustomChannel(
        "127.0.0.1:" + std::to_string(auth_app.grpc_port()),
        grpc::InsecureChannelCredentials(), args);
    auto auth_stub = balance::v1::BalanceService::NewStub(auth_channel);
    Report("gRPC 1.4 MB request rejected by auth (floor)", n, [&] {
      grpc::ClientContext ctx;
      balance::v1::IdentifySystemResponse out;
      return auth_stub->IdentifySystem(&ctx, cached, &out).error_code() ==
             grpc::StatusCode::UNAUTHENTICATED;
    });
    auth_app.Shutdown(std::chrono::milliseconds(500));
  }
  app.Shutdown(std::chrono::milliseconds(500));
  std::filesystem::remove_all(dir);
  return 0;
}
