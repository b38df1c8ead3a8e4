// CSV parse rate of the recording reader (std::from_chars, no per-field
// allocation) against two same-run baselines that parse the same bytes:
// strtod over the buffer, and getline + istringstream >> double (what a
// straightforward reader does). Bytes/s is the figure of merit.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <sstream>

#include "bench/clients/synthetic_trial.h"
#include "clients/io/recording_reader.h"

namespace {

using balance::clients::bench::SyntheticTrialCsv;

const std::string& Trial() {
  static const std::string text = SyntheticTrialCsv(9000, 1);  // one 90 s trial, ~0.4 MB
  return text;
}

void BM_RecordingReader(benchmark::State& state) {
  const std::string& text = Trial();
  for (auto _ : state) {
    auto r = balance::clients::ParseRecordingText(text, "bench.csv", {});
    benchmark::DoNotOptimize(r.trials[0].data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_RecordingReader)->Unit(benchmark::kMicrosecond);

void BM_StrtodBaseline(benchmark::State& state) {
  const std::string& text = Trial();
  for (auto _ : state) {
    std::vector<double> values;
    values.reserve(9000 * 5);
    const char* p = text.c_str() + text.find('\n') + 1;
    char* end = nullptr;
    while (*p) {
      values.push_back(std::strtod(p, &end));
      p = end;
      if (*p == ',' || *p == '\n') ++p;
    }
    benchmark::DoNotOptimize(values.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_StrtodBaseline)->Unit(benchmark::kMicrosecond);

void BM_IstreamBaseline(benchmark::State& state) {
  const std::string& text = Trial();
  for (auto _ : state) {
    std::istringstream in(text);
    std::string line, field;
    std::getline(in, line);
    std::vector<double> values;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      while (std::getline(fields, field, ',')) {
        std::istringstream number(field);
        double v = 0;
        number >> v;
        values.push_back(v);
      }
    }
    benchmark::DoNotOptimize(values.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_IstreamBaseline)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
