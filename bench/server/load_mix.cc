// A mixed load on a running balance-id server over both transports, for the
// saturation and soak figures of docs/RELIABILITY.md ("Load and soak").
//
//   bench_load_mix --grpc=HOST:PORT --rest=HOST:PORT --seconds=S
//                  [--rate=R] [--workers=W] [--server-pid=PID] [--sample=5]
//
// Each call draws its kind from a fixed-seed mix:
//   10 %  IdentifySystem, 5 x 9000 x 4 with the jackknife, cache miss (one
//         sample changed per call, so the key is new: SHA of 1.4 MB, CR(10),
//         a cache write);
//   30 %  the same large request as the last miss again (a cache hit);
//   40 %  a small IdentifySystem (1 x 200 x 1), always a hit;
//   20 %  GetCapabilities;
// and alternates between gRPC and REST (binary protobuf bodies on
// POST /v1:identifySystem, GET /v1/capabilities).
//
// --rate=0 (default): closed loop, each of W workers calls again as soon as
// its call returns (saturation). --rate=R: open loop at R calls/s; call k is
// due at k / R s and its latency counts from then, so a server that falls
// behind shows it in the tail instead of slowing the generator
// (coordinated omission).
//
// Prints, every --sample seconds, the calls completed, the server's resident
// set and open file descriptors (/proc/PID, when --server-pid is given);
// then per call kind the calls/s, p50 / p99 / p99.9 latency and the outcome
// classes. Exit status 1 if any call failed other than by a deliberate shed
// (gRPC RESOURCE_EXHAUSTED, HTTP 429).
#include <Eigen/Dense>  // before httplib.h (<resolv.h> defines _res)
#include <httplib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <grpcpp/grpcpp.h>

#include "balance/v1/balance.grpc.pb.h"
#include "bench/cpu_model.h"
#include "bench/server/request_fixture.h"

namespace balance::bench {
namespace {

using Clock = std::chrono::steady_clock;

enum Kind { kLargeMiss, kLargeHit, kSmallHit, kCapabilities, kKinds };
constexpr std::array<const char*, kKinds> kKindNames = {
    "identify 5x9000x4, miss", "identify 5x9000x4, hit", "identify small, hit",
    "capabilities"};
constexpr std::array<int, kKinds> kKindPercent = {10, 30, 40, 20};

Kind Draw(std::mt19937_64& rng) {
  int u = static_cast<int>(rng() % 100);
  for (int k = 0; k < kKinds; ++k) {
    if (u < kKindPercent[k]) return static_cast<Kind>(k);
    u -= kKindPercent[k];
  }
  return kCapabilities;
}

v1::IdentifySystemRequest SmallRequest() {
  v1::IdentifySystemRequest r;
  auto* rec = r.mutable_recording();
  rec->set_channel_count(1);
  rec->set_sample_period_s(0.01);
  auto* data = rec->add_trials()->mutable_data();
  double x = 0;
  for (int t = 0; t < 200; ++t) {
    x = 0.8 * x + 0.1 * std::sin(1.7 * t);
    data->Add(x);
  }
  r.set_max_lag(5);
  return r;
}

struct Outcome {
  std::vector<double> ms;
  std::map<std::string, long> classes;
};

// One worker's view of the server: a gRPC stub and a REST connection.
class Caller {
 public:
  Caller(const std::string& grpc, const std::string& rest_host, int rest_port,
         std::uint64_t seed)
      : rest_(rest_host, rest_port), large_(IssueFiveRequest(1)),
        small_(SmallRequest()) {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(-1);
    // One channel per worker: calls from different workers do not queue
    // behind each other on one HTTP/2 connection.
    args.SetInt("balance.worker", static_cast<int>(seed));
    stub_ = v1::BalanceService::NewStub(
        grpc::CreateCustomChannel(grpc, grpc::InsecureChannelCredentials(), args));
    large_.set_jackknife(true);
    rest_.set_tcp_nodelay(true);
    rest_.set_keep_alive(true);
    rest_.set_read_timeout(60, 0);
    miss_ = large_;
  }

  // Returns the outcome class ("OK", "RESOURCE_EXHAUSTED", "HTTP 429", ...).
  std::string Call(Kind kind, bool over_grpc, long serial) {
    switch (kind) {
      case kLargeMiss: {
        // A new value in one sample: a new cache key, the same statistics.
        miss_.mutable_recording()->mutable_trials(0)->set_data(
            0, large_.recording().trials(0).data(0) + 1e-12 * static_cast<double>(serial + 1));
        return Identify(miss_, over_grpc);
      }
      case kLargeHit: return Identify(miss_, over_grpc);
      case kSmallHit: return Identify(small_, over_grpc);
      case kCapabilities: return Capabilities(over_grpc);
      case kKinds: break;
    }
    return "bad kind";
  }

 private:
  std::string Identify(const v1::IdentifySystemRequest& request, bool over_grpc) {
    if (over_grpc) {
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
      v1::IdentifySystemResponse out;
      return Name(stub_->IdentifySystem(&ctx, request, &out));
    }
    const auto res = rest_.Post("/v1:identifySystem", request.SerializeAsString(),
                                "application/x-protobuf");
    return Name(res);
  }

  std::string Capabilities(bool over_grpc) {
    if (over_grpc) {
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
      v1::Capabilities out;
      return Name(stub_->GetCapabilities(&ctx, v1::GetCapabilitiesRequest(), &out));
    }
    return Name(rest_.Get("/v1/capabilities"));
  }

  static std::string Name(const grpc::Status& s) {
    if (s.ok()) return "OK";
    static const std::map<int, const char*> names = {
        {grpc::CANCELLED, "CANCELLED"},
        {grpc::UNKNOWN, "UNKNOWN"},
        {grpc::INVALID_ARGUMENT, "INVALID_ARGUMENT"},
        {grpc::DEADLINE_EXCEEDED, "DEADLINE_EXCEEDED"},
        {grpc::RESOURCE_EXHAUSTED, "RESOURCE_EXHAUSTED"},
        {grpc::INTERNAL, "INTERNAL"},
        {grpc::UNAVAILABLE, "UNAVAILABLE"}};
    const auto it = names.find(s.error_code());
    return it != names.end() ? it->second : "gRPC " + std::to_string(s.error_code());
  }

  static std::string Name(const httplib::Result& r) {
    if (!r) return "HTTP transport: " + httplib::to_string(r.error());
    return r->status == 200 ? "OK" : "HTTP " + std::to_string(r->status);
  }

  std::unique_ptr<v1::BalanceService::Stub> stub_;
  httplib::Client rest_;
  v1::IdentifySystemRequest large_, miss_, small_;
};

bool IsDeliberateShed(const std::string& c) {
  return c == "RESOURCE_EXHAUSTED" || c == "HTTP 429";
}

long ProcStatusKb(int pid, const char* field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field, 0) == 0) return std::stol(line.substr(std::string(field).size()));
  }
  return -1;
}

long OpenFds(int pid) {
  std::error_code ec;
  long n = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    ++n;
  }
  return ec ? -1 : n;
}

double Quantile(std::vector<double>& v, double p) {
  if (v.empty()) return 0;
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

}  // namespace
}  // namespace balance::bench

int main(int argc, char** argv) {
  using namespace balance::bench;
  CLI::App app{"Mixed gRPC / REST load on a running balance-id server"};
  std::string grpc_target, rest_target;
  double seconds = 60, rate = 0, sample = 5;
  int workers = 8, server_pid = 0;
  app.add_option("--grpc", grpc_target, "gRPC address host:port")->required();
  app.add_option("--rest", rest_target, "REST address host:port")->required();
  app.add_option("--seconds", seconds, "duration")->check(CLI::PositiveNumber);
  app.add_option("--rate", rate, "calls/s (open loop); 0 = closed loop, saturation")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--workers", workers, "concurrent callers")->check(CLI::Range(1, 256));
  app.add_option("--server-pid", server_pid, "sample this process's RSS and fds");
  app.add_option("--sample", sample, "seconds between samples")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  const auto colon = rest_target.rfind(':');
  if (colon == std::string::npos) {
    std::fprintf(stderr, "--rest: expected host:port\n");
    return 2;
  }
  const std::string rest_host = rest_target.substr(0, colon);
  const int rest_port = std::stoi(rest_target.substr(colon + 1));

  if (rate > 0) {
    std::printf("cpu: %s; %d workers, open loop at %.1f calls/s, %.0f s\n", CpuModel().c_str(),
                workers, rate, seconds);
  } else {
    std::printf("cpu: %s; %d workers, closed loop (saturation), %.0f s\n", CpuModel().c_str(),
                workers, seconds);
  }
  std::vector<std::array<Outcome, balance::bench::kKinds>> outcomes(workers);
  std::atomic<long> next_call{0}, completed{0};
  const auto start = Clock::now() + std::chrono::milliseconds(200);
  const auto end = start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(seconds));
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) {
    threads.emplace_back([&, w] {
      Caller caller(grpc_target, rest_host, rest_port, 1000 + w);
      std::mt19937_64 rng(77 + w);
      std::this_thread::sleep_until(start);
      while (true) {
        const long k = next_call.fetch_add(1);
        auto due = Clock::now();
        if (rate > 0) {
          due = start + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(static_cast<double>(k) / rate));
          if (due >= end) break;
          std::this_thread::sleep_until(due);
        } else if (due >= end) {
          break;
        }
        const Kind kind = Draw(rng);
        const std::string cls = caller.Call(kind, k % 2 == 0, k);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - due).count();
        outcomes[w][kind].ms.push_back(ms);
        ++outcomes[w][kind].classes[cls];
        completed.fetch_add(1);
      }
    });
  }
  // Samples of the server's footprint while the load runs.
  std::this_thread::sleep_until(start);
  long last = 0;
  for (auto t = start; t < end;) {
    t = std::min(end, t + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(sample)));
    std::this_thread::sleep_until(t);
    const long done = completed.load();
    const double at = std::chrono::duration<double>(t - start).count();
    if (server_pid > 0) {
      std::printf("t=%6.0f s  calls/s %7.1f  server VmRSS %ld kB  open fds %ld  threads %ld\n",
                  at, (done - last) / sample, ProcStatusKb(server_pid, "VmRSS:"),
                  OpenFds(server_pid), ProcStatusKb(server_pid, "Threads:"));
    } else {
      std::printf("t=%6.0f s  calls/s %7.1f\n", at, (done - last) / sample);
    }
    std::fflush(stdout);
    last = done;
  }
  for (auto& t : threads) t.join();

  bool only_deliberate = true;
  long total = 0;
  std::printf("%-26s %8s %9s %9s %9s %9s  outcomes\n", "call", "calls", "calls/s", "p50 ms",
              "p99 ms", "p99.9 ms");
  for (int k = 0; k < balance::bench::kKinds; ++k) {
    std::vector<double> ms;
    std::map<std::string, long> classes;
    for (auto& o : outcomes) {
      ms.insert(ms.end(), o[k].ms.begin(), o[k].ms.end());
      for (const auto& [c, n] : o[k].classes) classes[c] += n;
    }
    total += static_cast<long>(ms.size());
    std::string text;
    for (const auto& [c, n] : classes) {
      text += c + " " + std::to_string(n) + "; ";
      if (c != "OK" && !IsDeliberateShed(c)) only_deliberate = false;
    }
    const double p50 = Quantile(ms, 0.5), p99 = Quantile(ms, 0.99), p999 = Quantile(ms, 0.999);
    std::printf("%-26s %8zu %9.1f %9.2f %9.2f %9.2f  %s\n", balance::bench::kKindNames[k],
                ms.size(), static_cast<double>(ms.size()) / seconds, p50, p99, p999,
                text.c_str());
  }
  std::printf("total %ld calls, %.1f calls/s; %s\n", total, static_cast<double>(total) / seconds,
              only_deliberate ? "no errors other than deliberate sheds"
                              : "ERRORS other than deliberate sheds");
  return only_deliberate ? 0 : 1;
}
