// Hit latency of the SQLite result cache under write load. Each benchmark
// times every Get and reports p50/p99 (µs) as counters; the idle run is the
// baseline for the ratios in docs/storage.md. Loads:
//   thread_writer  another thread Puts 1.4 MB values back to back (each
//                  followed by Flush, so the background writer is always in a
//                  write transaction);
//   process_lock   a forked process holds BEGIN IMMEDIATE with a write on
//                  the file for the whole run (this process's writes then
//                  wait in the busy timeout);
//   both           the two together.
// A Get that waits for a lock sleeps in the kernel: `blocked_gets` counts
// Gets during which this thread made a voluntary context switch, apart
// from `preempted_gets` (involuntary: the 2 cores were simply busy), so a
// long p99 can be told apart from waiting for a write.
#include <signal.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "storage/result_cache.h"

namespace balance::storage {
namespace {

constexpr int kKeys = 200;
constexpr size_t kHitBytes = 16 * 1024;
constexpr size_t kWriteBytes = 1'400'000;

std::string Key(int i) { return "hit-" + std::to_string(i); }

std::string MakeDir() {
  std::string pattern =
      (std::filesystem::temp_directory_path() / "bid-cache-bench-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) std::abort();
  return pattern;
}

SqliteCacheOptions OptionsIn(const std::string& dir) {
  SqliteCacheOptions options;
  options.path = dir + "/cache.sqlite";
  return options;
}

// Creates the file with kKeys hit values, then closes every connection, so
// a process forked afterwards inherits no SQLite state.
void Populate(const SqliteCacheOptions& options) {
  auto cache = OpenSqliteCache(options);
  for (int i = 0; i < kKeys; ++i) cache->Put(Key(i), std::string(kHitBytes, 'h'));
  cache->Flush();
}

// A child process holding the write lock until the returned pipe closes.
struct LockHolder {
  pid_t pid = -1;
  int release_fd = -1;
};

LockHolder HoldWriteLockInChild(const std::string& path) {
  int ready[2], release[2];
  if (pipe(ready) != 0 || pipe(release) != 0) std::abort();
  const pid_t pid = fork();
  if (pid == 0) {
    close(ready[0]);
    close(release[1]);
    sqlite3* db = nullptr;
    sqlite3_open(path.c_str(), &db);
    sqlite3_exec(db,
                 "BEGIN IMMEDIATE; UPDATE totals SET bytes = bytes WHERE id = 0;",
                 nullptr, nullptr, nullptr);
    char byte = 1;
    if (write(ready[1], &byte, 1) != 1) _exit(1);
    while (read(release[0], &byte, 1) > 0) {
    }
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_close(db);
    _exit(0);
  }
  close(ready[1]);
  close(release[0]);
  char byte = 0;
  if (read(ready[0], &byte, 1) != 1) std::abort();
  close(ready[0]);
  return {pid, release[1]};
}

void Release(LockHolder& holder) {
  if (holder.pid < 0) return;
  close(holder.release_fd);
  waitpid(holder.pid, nullptr, 0);
  holder.pid = -1;
}

enum Load { kIdle = 0, kThreadWriter = 1, kProcessLock = 2, kBoth = 3 };

void BM_CacheHit(benchmark::State& state) {
  const int load = static_cast<int>(state.range(0));
  const std::string dir = MakeDir();
  const SqliteCacheOptions options = OptionsIn(dir);
  Populate(options);
  LockHolder holder;
  if (load & kProcessLock) holder = HoldWriteLockInChild(options.path);

  auto cache = OpenSqliteCache(options);
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> written{0};
  std::thread writer;
  if (load & kThreadWriter) {
    writer = std::thread([&] {
      const std::string value(kWriteBytes, 'w');
      for (int i = 0; !stop.load(); ++i) {
        cache->Put("big-" + std::to_string(i % 64), value);
        if (cache->Flush()) written.fetch_add(1);
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  std::vector<double> micros;
  micros.reserve(state.max_iterations);
  int i = 0;
  int blocked = 0, preempted = 0;
  rusage before{}, after{};
  for (auto _ : state) {
    getrusage(RUSAGE_THREAD, &before);
    const auto start = std::chrono::steady_clock::now();
    std::optional<std::string> hit = cache->Get(Key(i++ % kKeys));
    micros.push_back(std::chrono::duration<double, std::micro>(
                         std::chrono::steady_clock::now() - start)
                         .count());
    getrusage(RUSAGE_THREAD, &after);
    blocked += after.ru_nvcsw > before.ru_nvcsw;
    preempted += after.ru_nivcsw > before.ru_nivcsw;
    if (!hit) state.SkipWithError("a stored value missed");
    benchmark::DoNotOptimize(hit);
  }
  stop = true;
  if (writer.joinable()) writer.join();
  Release(holder);  // the writer's last Put may still be in its busy wait
  const CacheStats stats = cache->Stats();
  cache.reset();
  std::filesystem::remove_all(dir);

  std::sort(micros.begin(), micros.end());
  auto percentile = [&](double p) {
    return micros.empty() ? 0.0
                          : micros[static_cast<size_t>(p * (micros.size() - 1))];
  };
  state.counters["p50_us"] = percentile(0.50);
  state.counters["p99_us"] = percentile(0.99);
  state.counters["max_us"] = micros.empty() ? 0.0 : micros.back();
  state.counters["big_writes"] = static_cast<double>(written.load());
  state.counters["blocked_gets"] = blocked;
  state.counters["preempted_gets"] = preempted;
  state.counters["write_errors"] = static_cast<double>(stats.errors);
}

BENCHMARK(BM_CacheHit)
    ->ArgName("load")  // 0 idle, 1 thread_writer, 2 process_lock, 3 both
    ->Arg(kIdle)
    ->Arg(kThreadWriter)
    ->Arg(kProcessLock)
    ->Arg(kBoth)
    ->Iterations(5000)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace balance::storage

BENCHMARK_MAIN();
