// AssessBalance latency on the default path (cache on, every call a miss):
// one two-sensor IMU recording of 5 trials x 9000 samples (the double
// inverted pendulum of Lee, Zhang & Hogan 2021, case 1, seen by a shank and
// a trunk IMU) over gRPC, against an in-process server on loopback. Same-run
// baseline: IdentifySystem (CR(10) + gains) of the states the assessment
// derived, also a cache miss. Each call changes one sample by 1e-12 so its
// cache key is new. Also the same request again (a cache hit: receiving
// and hashing the request, the floor of the default path), and the key's
// hash alone against SHA-256 of the same bytes. Prints
// p50/p90/p99 in ms, the CPU model, the lag-product kernel the
// identification used and the resident set before and after the calls. Usage: bench_assess_latency [calls [response-file]].
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <grpcpp/grpcpp.h>

#include "balance/v1/balance.grpc.pb.h"
#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/identification/lag_products.h"
#include "core/imu/synthetic_imu.h"
#include "bench/cpu_model.h"
#include "bench/server/bench_server.h"
#include "bench/server/latency_report.h"
#include "server/app/server_app.h"
#include "storage/content_hash.h"
#include "storage/result_cache.h"

namespace {

// The process's resident set (VmRSS, kB): client and server together, so
// only its change across the calls means anything (memory kept by the
// allocator and the cache between requests).
long ResidentKb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

void AddSensor(const balance::imu::ImuSensorRecording& s, balance::v1::SensorPlacement placement,
               balance::v1::ImuSensor* out) {
  out->set_placement(placement);
  out->set_height_above_joint_m(0.3);
  out->set_acceleration_unit(balance::v1::ACCELERATION_UNIT_METERS_PER_SECOND_SQUARED);
  out->set_angular_rate_unit(balance::v1::ANGULAR_RATE_UNIT_RADIANS_PER_SECOND);
  for (Eigen::Index t = 0; t < s.acceleration.rows(); ++t) {
    for (int k = 0; k < 3; ++k) out->add_acceleration(s.acceleration(t, k));
    for (int k = 0; k < 3; ++k) out->add_angular_rate(s.angular_rate(t, k));
  }
}

balance::v1::AssessBalanceRequest TwoImuRecording() {
  namespace imu = balance::imu;
  const auto paper = balance::control::MakeLeePaperCase(1, 0.01);
  balance::control::DipSimulationOptions o;
  o.measurement_noise_sd = 0.0;
  o.initial_condition = balance::control::InitialCondition::kStationary;
  const auto truth = balance::control::SimulateDip(paper.parameters, paper.lqr.K, o);
  balance::v1::AssessBalanceRequest r;
  auto* rec = r.mutable_imu();
  rec->set_sample_period_s(o.dt);
  rec->set_hip_height_m(paper.parameters.l1);
  rec->mutable_still_window()->set_allow_not_still(true);
  for (size_t i = 0; i < truth.size(); ++i) {
    auto* trial = rec->add_trials();
    for (int segment = 0; segment < 2; ++segment) {
      imu::SyntheticSensorSpec s;
      s.placement = segment == 0 ? imu::SensorPlacement::kShank : imu::SensorPlacement::kTrunk;
      s.segment = segment;
      s.height_on_segment = 0.3;
      s.mounting_pitch_rad = 15.0 * std::numbers::pi / 180.0;
      s.acceleration_noise_sd = 0.02;
      s.angular_rate_noise_sd = 0.005;
      s.angular_rate_bias = Eigen::Vector3d::Constant(0.01);
      s.seed = 10 * i + segment + 1;
      AddSensor(imu::SynthesizeImu(truth[i], o.dt, imu::PendulumKind::kDouble, s),
                segment == 0 ? balance::v1::SENSOR_PLACEMENT_SHANK
                             : balance::v1::SENSOR_PLACEMENT_TRUNK,
                trial->add_sensors());
    }
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20;
  const auto dir = std::filesystem::temp_directory_path() / "balance-bench-assess";
  const balance::server::ServerConfig config = balance::bench::BenchServerConfig(dir);
  const std::unique_ptr<balance::server::ServerApp> server =
      balance::bench::StartBenchServer(config);
  if (!server) return 1;
  balance::server::ServerApp& app = *server;
  std::printf("cpu: %s; SIMD kernels: %s\n", balance::bench::CpuModel().c_str(),
              balance::SimdIsaName(balance::ActiveSimdIsa()));
  balance::v1::AssessBalanceRequest assess = TwoImuRecording();
  std::printf("request: 5 trials x 9000 samples x 2 IMUs; %.2f MB protobuf\n",
              assess.ByteSizeLong() / 1e6);
  {
    // What the cache key costs every default call on this request: its
    // hash (XXH3-128) against SHA-256 of the same canonical bytes.
    std::string canonical;
    {
      google::protobuf::io::StringOutputStream sink(&canonical);
      google::protobuf::io::CodedOutputStream coded(&sink);
      coded.SetSerializationDeterministic(true);
      assess.SerializeToCodedStream(&coded);
    }
    balance::bench::ReportLatency("cache key hash: XXH3-128 of the 4.3 MB request", n, 1, [&](int) {
      return !balance::storage::ToHex(balance::storage::Xxh3_128(canonical)).empty();
    });
    balance::bench::ReportLatency("same bytes through SHA-256 (OpenSSL)", n, 1, [&](int) {
      return !balance::storage::Sha256Hex(canonical).empty();
    });
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  auto stub = balance::v1::BalanceService::NewStub(grpc::CreateCustomChannel(
      "127.0.0.1:" + std::to_string(app.grpc_port()), grpc::InsecureChannelCredentials(), args));

  // The derived states, for the baseline.
  balance::v1::IdentifySystemRequest identify;
  {
    balance::v1::AssessBalanceRequest with_states = assess;
    with_states.set_return_states(true);
    grpc::ClientContext ctx;
    balance::v1::AssessBalanceResponse out;
    if (!stub->AssessBalance(&ctx, with_states, &out).ok()) return 1;
    if (argc > 2) {  // the response without its metadata, to compare builds byte for byte
      out.clear_metadata();
      std::ofstream(argv[2], std::ios::binary) << out.SerializeAsString();
    }
    *identify.mutable_recording() = out.states();
    identify.set_jackknife(true);
    identify.mutable_plant();
  }
  const long rss_before = ResidentKb();
  auto* first_acc = assess.mutable_imu()->mutable_trials(0)->mutable_sensors(0)->mutable_acceleration();
  const double acc0 = first_acc->Get(0);
  const double p_assess = balance::bench::ReportLatency("gRPC AssessBalance, 2 IMUs, cache miss", n, 2, [&](int i) {
    first_acc->Set(0, acc0 + 1e-12 * (i + 3));
    grpc::ClientContext ctx;
    balance::v1::AssessBalanceResponse out;
    return stub->AssessBalance(&ctx, assess, &out).ok() &&
           out.metadata().cache() == balance::v1::CACHE_STATUS_MISS;
  });
  // The floor of the default path: the last request again is a cache hit,
  // which receives, canonicalizes and hashes (XXH3-128) the request like a
  // miss and computes nothing.
  balance::bench::ReportLatency("gRPC AssessBalance, same request (cache hit)", n, 1, [&](int) {
    grpc::ClientContext ctx;
    balance::v1::AssessBalanceResponse out;
    return stub->AssessBalance(&ctx, assess, &out).ok() &&
           out.metadata().cache() == balance::v1::CACHE_STATUS_HIT;
  });
  auto* first_state = identify.mutable_recording()->mutable_trials(0)->mutable_data();
  const double x0 = first_state->Get(0);
  const double p_identify =
      balance::bench::ReportLatency("gRPC IdentifySystem of the derived states, cache miss", n, 2, [&](int i) {
        first_state->Set(0, x0 + 1e-15 * (i + 3));
        grpc::ClientContext ctx;
        balance::v1::IdentifySystemResponse out;
        return stub->IdentifySystem(&ctx, identify, &out).ok() &&
               out.metadata().cache() == balance::v1::CACHE_STATUS_MISS;
      });
  if (p_identify > 0) std::printf("ratio AssessBalance / IdentifySystem: %.1f\n", p_assess / p_identify);
  std::printf("resident set: %ld MB after the first call, %ld MB after all (%d calls of each kind)\n",
              rss_before / 1024, ResidentKb() / 1024, n);
  app.Shutdown(std::chrono::milliseconds(500));
  std::filesystem::remove_all(dir);
  return 0;
}
