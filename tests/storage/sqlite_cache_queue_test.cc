// The write path off the request path: Put returns before the write, a hit
// never waits for a write (a blocked background writer, another process's
// write lock), the queue is bounded in bytes and drops with a count, Flush
// reports failed writes, and destroying the cache writes what is queued.
#include <sqlite3.h>

#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "storage/result_cache.h"
#include "tests/storage/temp_dir.h"

namespace balance::storage {
namespace {

using testing::TempDir;

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// "Another process" holding the write lock: BEGIN IMMEDIATE plus a write.
class WriteLockHolder {
 public:
  explicit WriteLockHolder(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
    EXPECT_EQ(Exec("BEGIN IMMEDIATE"), SQLITE_OK);
    EXPECT_EQ(Exec("DELETE FROM entries WHERE key = 'nothing'"), SQLITE_OK);
  }
  ~WriteLockHolder() {
    Release();
    sqlite3_close(db_);
  }
  void Release() {
    if (held_) Exec("COMMIT");
    held_ = false;
  }

 private:
  int Exec(const char* sql) {
    return sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  }
  sqlite3* db_ = nullptr;
  bool held_ = true;
};

// The busy timeout is 1.5 s; with the write lock held elsewhere the
// background writer sits in it. Under the former one-mutex design every Get
// waited behind that write. 0.5 s per call separates the two outcomes with
// room for a loaded 2-core machine (a hit costs well under 1 ms).
TEST(SqliteCacheQueueTest, HitsDoNotWaitForABlockedWriter) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  options.busy_timeout_ms = 1500;
  options.touch_interval_ms = 0;  // every hit queues an LRU re-stamp too
  auto cache = OpenSqliteCache(options);
  ASSERT_TRUE(cache->Put("stored", "bytes"));
  ASSERT_TRUE(cache->Flush());

  WriteLockHolder other(options.path);
  auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(cache->Put("blocked", std::string(100'000, 'b')));
  EXPECT_LT(SecondsSince(start), 0.5) << "Put waited for the write";
  for (int i = 0; i < 20; ++i) {
    start = std::chrono::steady_clock::now();
    EXPECT_EQ(cache->Get("stored"), "bytes");
    EXPECT_LT(SecondsSince(start), 0.5) << "hit " << i << " waited";
  }
  EXPECT_EQ(cache->Get("blocked"), std::string(100'000, 'b'));  // queued
  EXPECT_GT(cache->Stats().queued_bytes, 100'000u);
  other.Release();  // before the busy timeout runs out: the write succeeds
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Stats().queued_bytes, 0u);
  EXPECT_EQ(OpenSqliteCache(options)->Get("blocked"),
            std::string(100'000, 'b'));
}

// Opening an existing file only reads its schema version, so a server that
// starts while another process writes serves hits at once.
TEST(SqliteCacheQueueTest, OpensAndServesHitsWhileAnotherProcessWrites) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  options.busy_timeout_ms = 1500;
  {
    auto creator = OpenSqliteCache(options);
    ASSERT_TRUE(creator->Put("k", "v"));
  }
  WriteLockHolder other(options.path);
  const auto start = std::chrono::steady_clock::now();
  auto cache = OpenSqliteCache(options);
  EXPECT_EQ(cache->Get("k"), "v");
  EXPECT_LT(SecondsSince(start), 0.5) << "opening waited for the write lock";
  EXPECT_FALSE(cache->Stats().degraded) << cache->Stats().status;
}

TEST(SqliteCacheQueueTest, FullQueueDropsAndCounts) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  options.busy_timeout_ms = 3000;
  // Room for two 4000-byte values with their 2-byte keys, not three.
  options.max_queue_bytes = 9000;
  auto cache = OpenSqliteCache(options);
  WriteLockHolder other(options.path);  // keeps the writer from draining
  EXPECT_TRUE(cache->Put("k1", std::string(4000, '1')));
  EXPECT_TRUE(cache->Put("k2", std::string(4000, '2')));
  EXPECT_FALSE(cache->Put("k3", std::string(4000, '3')));
  CacheStats stats = cache->Stats();
  EXPECT_EQ(stats.dropped, 1u);
  EXPECT_EQ(stats.queued_bytes, 8004u);
  EXPECT_TRUE(stats.degraded);
  EXPECT_NE(stats.status.find("write queue full"), std::string::npos)
      << stats.status;
  EXPECT_EQ(stats.errors, 0u);  // a full queue is load, not a failure
  other.Release();
  EXPECT_TRUE(cache->Flush());
  stats = cache->Stats();
  EXPECT_FALSE(stats.degraded);  // the next stored write clears it
  EXPECT_EQ(stats.writes, 2u);
  EXPECT_EQ(cache->Get("k1"), std::string(4000, '1'));
  EXPECT_EQ(cache->Get("k3"), std::nullopt);
}

TEST(SqliteCacheQueueTest, DestructionWritesWhatIsQueued) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  constexpr int kValues = 300;
  {
    auto cache = OpenSqliteCache(options);
    for (int i = 0; i < kValues; ++i) {
      ASSERT_TRUE(cache->Put("k" + std::to_string(i), std::string(i * 50, 'x')));
    }
  }  // no Flush: the destructor drains the queue
  auto reopened = OpenSqliteCache(options);
  for (int i = 0; i < kValues; ++i) {
    EXPECT_EQ(reopened->Get("k" + std::to_string(i)), std::string(i * 50, 'x'))
        << i;
  }
}

TEST(SqliteCacheQueueTest, FlushWithNothingQueuedReturnsAtOnce) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  auto cache = OpenSqliteCache(options);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(cache->Flush());
  EXPECT_TRUE(cache->Flush());
  EXPECT_LT(SecondsSince(start), 1.0);
}

}  // namespace
}  // namespace balance::storage
