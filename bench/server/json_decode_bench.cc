// REST ingest: decode throughput of the 5 x 9000 x 4 IdentifySystem body
// (canonical proto3 JSON, ~3.5 MB) with the fast simdjson decoder versus
// protobuf's JsonStringToMessage (the baseline, same run). REST output:
// encode throughput of a SimulateTrials response of the same size with the
// fast encoder versus protobuf's MessageToJsonString (the baseline).
#include <benchmark/benchmark.h>

#include "bench/server/request_fixture.h"
#include "server/transport/json_codec.h"

namespace {

const std::string& Body() {
  static const std::string body =
      balance::server::EncodeJson(balance::bench::IssueFiveRequest());
  return body;
}

void BM_DecodeFast(benchmark::State& state) {
  const std::string& body = Body();  // built outside the timed loop
  for (auto _ : state) {
    balance::v1::IdentifySystemRequest r;
    auto s = balance::server::DecodeJsonFast(body, &r);
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(r);
  }
  state.SetBytesProcessed(state.iterations() * Body().size());
}
BENCHMARK(BM_DecodeFast)->Unit(benchmark::kMillisecond);

void BM_DecodeProtobufReference(benchmark::State& state) {
  const std::string& body = Body();  // built outside the timed loop
  for (auto _ : state) {
    balance::v1::IdentifySystemRequest r;
    auto s = balance::server::DecodeJsonReference(body, &r);
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(r);
  }
  state.SetBytesProcessed(state.iterations() * Body().size());
}
BENCHMARK(BM_DecodeProtobufReference)->Unit(benchmark::kMillisecond);

void BM_DecodeBinaryProtobuf(benchmark::State& state) {
  static const std::string bytes = balance::bench::IssueFiveRequest().SerializeAsString();
  for (auto _ : state) {
    balance::v1::IdentifySystemRequest r;
    benchmark::DoNotOptimize(r.ParseFromString(bytes));
  }
  state.SetBytesProcessed(state.iterations() * bytes.size());
}
BENCHMARK(BM_DecodeBinaryProtobuf)->Unit(benchmark::kMillisecond);

// A SimulateTrials response of 5 trials x 9000 samples x 4 channels.
const balance::v1::SimulateTrialsResponse& LargeResponse() {
  static const balance::v1::SimulateTrialsResponse response = [] {
    balance::v1::SimulateTrialsResponse r;
    *r.mutable_recording() = balance::bench::IssueFiveRequest().recording();
    auto* a = r.mutable_true_closed_loop();
    a->set_rows(4);
    a->set_cols(4);
    for (int i = 0; i < 16; ++i) a->add_data(i % 5 == 0 ? 0.99 : 0.01 * i);
    r.mutable_metadata()->set_server_version("bench");
    return r;
  }();
  return response;
}

void BM_EncodeJsonFast(benchmark::State& state) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string json = balance::server::EncodeJsonFast(LargeResponse());
    bytes = json.size();
    benchmark::DoNotOptimize(json.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_EncodeJsonFast)->Unit(benchmark::kMillisecond);

void BM_EncodeJsonProtobufBaseline(benchmark::State& state) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string json = balance::server::EncodeJsonReference(LargeResponse());
    bytes = json.size();
    benchmark::DoNotOptimize(json.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_EncodeJsonProtobufBaseline)->Unit(benchmark::kMillisecond);

// The REST path (EncodeJson = the fast encoder) on the request body.
void BM_EncodeJson(benchmark::State& state) {
  static const auto request = balance::bench::IssueFiveRequest();
  for (auto _ : state) benchmark::DoNotOptimize(balance::server::EncodeJson(request));
  state.SetBytesProcessed(state.iterations() * Body().size());
}
BENCHMARK(BM_EncodeJson)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
