// Several users of one cache file: two cache objects (connections) in one
// process, a forked second process writing concurrently, and threads
// hammering a single cache object. Values are derived from their keys so
// any hit can be checked for integrity.
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "storage/result_cache.h"
#include "tests/storage/temp_dir.h"

namespace balance::storage {
namespace {

using testing::TempDir;

std::string ValueFor(const std::string& key) {
  return "value-of-" + key + std::string(key.size() * 7 % 500, '#');
}

int64_t QueryInt(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  int64_t value = -1;
  if (sqlite3_open(path.c_str(), &db) == SQLITE_OK) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      value = sqlite3_column_int64(stmt, 0);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return value;
}

TEST(SqliteCacheSharingTest, TwoConnectionsSeeEachOthersWrites) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("shared.sqlite");
  auto a = OpenSqliteCache(options);
  auto b = OpenSqliteCache(options);
  ASSERT_TRUE(a->Put("from-a", "1"));
  ASSERT_TRUE(b->Put("from-b", "2"));
  ASSERT_TRUE(a->Flush());  // another object sees only what is in the file
  ASSERT_TRUE(b->Flush());
  EXPECT_EQ(b->Get("from-a"), "1");
  EXPECT_EQ(a->Get("from-b"), "2");
}

// What another process's corruption recovery looks like from here: the file
// (and WAL) renamed away and a fresh one created at the same path. This
// cache must follow the path (by inode), not keep using the renamed file.
TEST(SqliteCacheSharingTest, FollowsTheFileWhenAnotherProcessReplacesIt) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("shared.sqlite");
  auto a = OpenSqliteCache(options);
  ASSERT_TRUE(a->Put("old", "1"));
  ASSERT_TRUE(a->Flush());
  std::filesystem::rename(options.path, options.path + ".corrupt-test");
  std::error_code ec;
  std::filesystem::rename(options.path + "-wal", options.path + ".corrupt-test-wal", ec);
  std::filesystem::remove(options.path + "-shm", ec);
  auto c = OpenSqliteCache(options);  // the "other process" recreates it
  ASSERT_TRUE(c->Put("new", "2"));
  ASSERT_TRUE(c->Flush());
  EXPECT_EQ(a->Get("new"), "2");
  EXPECT_EQ(a->Get("old"), std::nullopt);
  ASSERT_TRUE(a->Put("from-a", "3"));
  ASSERT_TRUE(a->Flush());
  EXPECT_EQ(c->Get("from-a"), "3");
  // Closing a's connections to the renamed file must leave the new file's
  // WAL alone (SQLite skips its close-time checkpoint and WAL deletion,
  // which go by path name, for a file that was moved).
  a.reset();
  EXPECT_EQ(c->Get("new"), "2");
  EXPECT_EQ(c->Get("from-a"), "3");
  EXPECT_EQ(OpenSqliteCache(options)->Get("from-a"), "3");
  EXPECT_EQ(dir.FilesStartingWith("shared.sqlite.corrupt-").size(), 2u)
      << "no second move-aside";  // the test's own file and its WAL only
}

TEST(SqliteCacheSharingTest, DeletedFileIsRecreated) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  auto cache = OpenSqliteCache(options);
  ASSERT_TRUE(cache->Put("k", "v"));
  ASSERT_TRUE(cache->Flush());
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(options.path + suffix, ec);
  }
  EXPECT_EQ(cache->Get("k"), std::nullopt);  // an operator wiped the cache
  EXPECT_TRUE(std::filesystem::exists(options.path));
  EXPECT_TRUE(cache->Put("k", "v2"));
  ASSERT_TRUE(cache->Flush());
  EXPECT_EQ(OpenSqliteCache(options)->Get("k"), "v2");
}

TEST(SqliteCacheSharingTest, ForkedProcessWritesConcurrently) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("shared.sqlite");
  options.max_bytes = 200'000;  // small enough that both processes evict
  { auto create = OpenSqliteCache(options); }  // file exists before fork

  constexpr int kKeysPerProcess = 300;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Child: its own connection (never share one across fork).
    auto cache = OpenSqliteCache(options);
    int failures = 0;
    for (int i = 0; i < kKeysPerProcess; ++i) {
      const std::string key = "child-" + std::to_string(i);
      if (!cache->Put(key, ValueFor(key))) ++failures;
      const auto got = cache->Get("parent-" + std::to_string(i));
      if (got && *got != ValueFor("parent-" + std::to_string(i))) ++failures;
    }
    if (!cache->Flush()) ++failures;  // _exit skips the destructor's drain
    _exit(failures == 0 ? 0 : 1);
  }
  auto cache = OpenSqliteCache(options);
  int failures = 0;
  for (int i = 0; i < kKeysPerProcess; ++i) {
    const std::string key = "parent-" + std::to_string(i);
    if (!cache->Put(key, ValueFor(key))) ++failures;
    const auto got = cache->Get("child-" + std::to_string(i));
    if (got && *got != ValueFor("child-" + std::to_string(i))) ++failures;
  }
  EXPECT_TRUE(cache->Flush());
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "child saw a failed Put or bad value";
  EXPECT_EQ(failures, 0);
  // The most recent writes of both processes are visible here.
  const std::string last_child = "child-" + std::to_string(kKeysPerProcess - 1);
  EXPECT_EQ(cache->Get(last_child), ValueFor(last_child));
  cache.reset();
  // Trigger-maintained totals agree with a full scan, and the cap held.
  const int64_t total = QueryInt(options.path, "SELECT bytes FROM totals");
  EXPECT_EQ(total, QueryInt(options.path, "SELECT sum(size) FROM entries"));
  EXPECT_EQ(QueryInt(options.path, "SELECT entries FROM totals"),
            QueryInt(options.path, "SELECT count(*) FROM entries"));
  EXPECT_LE(total, options.max_bytes);
  EXPECT_GT(total, 0);
}

TEST(SqliteCacheSharingTest, ThreadsHammeringOneCacheStayConsistent) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("threads.sqlite");
  // 60 keys x ~380 charged bytes ~ 23 kB offered to an 8 kB cap: readers
  // race with evictions.
  options.max_bytes = 8'000;
  auto cache = OpenSqliteCache(options);
  const auto value_for = [](const std::string& key) {
    return ValueFor(key) + std::string(300, '#');
  };
  constexpr int kThreads = 8, kOps = 400, kKeys = 60;
  std::atomic<int> bad_values{0}, failed_puts{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(100 + t);  // fixed seeds: reproducible op sequences
      for (int i = 0; i < kOps; ++i) {
        const std::string key = "k" + std::to_string(rng() % kKeys);
        if (rng() % 3 == 0) {
          if (!cache->Put(key, value_for(key))) ++failed_puts;
        } else if (const auto got = cache->Get(key)) {
          if (*got != value_for(key)) ++bad_values;
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(bad_values.load(), 0);
  EXPECT_EQ(failed_puts.load(), 0);
  const CacheStats stats = cache->Stats();
  EXPECT_EQ(stats.hits + stats.misses + stats.writes,
            static_cast<uint64_t>(kThreads * kOps));
  EXPECT_EQ(stats.dropped, 0u);
  EXPECT_GT(stats.hits, 0u);
  EXPECT_GT(stats.evictions, 0u);
  EXPECT_EQ(stats.errors, 0u);
}

}  // namespace
}  // namespace balance::storage
