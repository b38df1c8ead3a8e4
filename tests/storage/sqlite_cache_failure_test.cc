// The cache under failure: a corrupt file (garbage header, damaged value,
// damaged B-tree pages) is moved aside and recreated; an unusable path, a
// lock held by another connection, a full database and a newer schema all
// leave a working pass-through that reports the reason and recovers.
#include <sqlite3.h>

#include <chrono>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "storage/result_cache.h"
#include "tests/storage/temp_dir.h"

namespace balance::storage {
namespace {

using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A raw SQLite connection playing "another process".
class RawConnection {
 public:
  explicit RawConnection(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
  }
  ~RawConnection() { sqlite3_close(db_); }
  int Exec(const std::string& sql) {
    return sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  }
  int64_t QueryInt(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    int64_t value = -1;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      value = sqlite3_column_int64(stmt, 0);
    }
    sqlite3_finalize(stmt);
    return value;
  }

 private:
  sqlite3* db_ = nullptr;
};

std::string RandomBytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::string bytes(n, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xFF);
  return bytes;
}

TEST(SqliteCacheFailureTest, GarbageFileIsMovedAsideAndRecreated) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  WriteFile(options.path, RandomBytes(64 * 1024, 7));
  auto cache = OpenSqliteCache(options);
  const std::vector<std::string> aside = dir.FilesStartingWith("cache.sqlite.corrupt-");
  ASSERT_EQ(aside.size(), 1u);
  EXPECT_EQ(ReadFile(dir.File(aside[0])), RandomBytes(64 * 1024, 7));
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_TRUE(cache->Put("k", "v"));
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Get("k"), "v");
  const CacheStats stats = cache->Stats();
  EXPECT_EQ(stats.errors, 1u);
  EXPECT_FALSE(stats.degraded);  // healthy again after the fresh file worked
}

TEST(SqliteCacheFailureTest, DamagedValueIsNeverServed) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  const std::string value = "RESPONSE:" + std::string(200, 'Q') + ":END";
  {
    auto cache = OpenSqliteCache(options);
    ASSERT_TRUE(cache->Put("k", value));
  }  // last connection closed: WAL checkpointed into the main file
  std::string bytes = ReadFile(options.path);
  const size_t at = bytes.find(value);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 50] = 'R';  // SQLite itself cannot notice this flip
  WriteFile(options.path, bytes);

  auto cache = OpenSqliteCache(options);
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_EQ(dir.FilesStartingWith("cache.sqlite.corrupt-").size(), 1u);
  EXPECT_TRUE(Contains(cache->Stats().status, "SHA-256"))
      << cache->Stats().status;
  EXPECT_TRUE(cache->Put("k", value));
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Get("k"), value);
}

TEST(SqliteCacheFailureTest, DamagedPagesNeverCrashAndRecover) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  {
    auto cache = OpenSqliteCache(options);
    for (int i = 0; i < 300; ++i) {
      ASSERT_TRUE(cache->Put("key" + std::to_string(i), std::string(300, 'v')));
    }
  }
  std::string bytes = ReadFile(options.path);
  ASSERT_GT(bytes.size(), 3 * 4096u);
  // Keep page 1 (header + schema), overwrite every other page.
  const std::string garbage = RandomBytes(bytes.size() - 4096, 11);
  bytes.replace(4096, garbage.size(), garbage);
  WriteFile(options.path, bytes);

  auto cache = OpenSqliteCache(options);
  for (int i = 0; i < 300; ++i) {
    const auto got = cache->Get("key" + std::to_string(i));
    if (got) {
      EXPECT_EQ(*got, std::string(300, 'v'));  // never garbage
    }
  }
  EXPECT_TRUE(cache->Put("fresh", "value"));
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Get("fresh"), "value");
  EXPECT_EQ(dir.FilesStartingWith("cache.sqlite.corrupt-").size(), 1u);
  EXPECT_GE(cache->Stats().errors, 1u);
}

TEST(SqliteCacheFailureTest, UnusablePathServesUncachedAndHealsLater) {
  TempDir dir;
  // The parent "directory" is a regular file: works even as root, where a
  // read-only directory would still be writable.
  WriteFile(dir.File("blocker"), "not a directory");
  std::atomic<int64_t> now{1000};
  SqliteCacheOptions options;
  options.path = dir.File("blocker/cache.sqlite");
  options.reopen_interval_ms = 5000;
  options.now_ms = [&now] { return now.load(); };
  auto cache = OpenSqliteCache(options);
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_FALSE(cache->Put("k", "v"));
  CacheStats stats = cache->Stats();
  EXPECT_TRUE(stats.degraded);
  EXPECT_TRUE(Contains(stats.status, "cannot")) << stats.status;
  EXPECT_EQ(stats.errors, 1u);  // retried only after reopen_interval_ms

  std::filesystem::remove(dir.File("blocker"));
  std::filesystem::create_directory(dir.File("blocker"));
  EXPECT_FALSE(cache->Put("k", "v"));  // still inside the retry interval
  now += 5000;
  EXPECT_TRUE(cache->Put("k", "v"));
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Get("k"), "v");
  EXPECT_FALSE(cache->Stats().degraded);
}

// A read-only directory (r-x) cannot hold a new cache file. Root ignores
// the permission bits, so the cache is also opened with read_only (SQLite
// mode=ro), which never creates a file: the same outcome for any user.
TEST(SqliteCacheFailureTest, ReadOnlyDirectoryServesUncached) {
  TempDir dir;
  std::filesystem::create_directory(dir.File("ro"));
  std::filesystem::permissions(dir.File("ro"),
                               std::filesystem::perms::owner_read |
                                   std::filesystem::perms::owner_exec);
  for (const bool read_only_mode : {false, true}) {
    if (!read_only_mode && geteuid() == 0) continue;  // root could write
    SqliteCacheOptions options;
    options.path = dir.File("ro/cache.sqlite");
    options.read_only = read_only_mode;
    auto cache = OpenSqliteCache(options);
    EXPECT_FALSE(cache->Put("k", "v"));
    EXPECT_EQ(cache->Get("k"), std::nullopt);
    EXPECT_TRUE(cache->Flush());
    const CacheStats stats = cache->Stats();
    EXPECT_TRUE(stats.degraded);
    EXPECT_TRUE(Contains(stats.status, "cannot open cache")) << stats.status;
    EXPECT_GE(stats.errors, 1u);
  }
  EXPECT_FALSE(std::filesystem::exists(dir.File("ro/cache.sqlite")));
  std::filesystem::permissions(dir.File("ro"), std::filesystem::perms::owner_all);
}

// An existing cache opened read-only (as a replica on a read-only volume
// would): hits are served with their exact bytes, nothing is written, and
// the file is left byte-for-byte as it was. Works as root.
TEST(SqliteCacheFailureTest, ReadOnlyFileServesHitsAndStoresNothing) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  const std::string value = RandomBytes(5000, 3);
  {
    auto writer = OpenSqliteCache(options);
    ASSERT_TRUE(writer->Put("k", value));
  }  // closed: WAL checkpointed into the main file
  const std::string before = ReadFile(options.path);
  options.read_only = true;
  auto cache = OpenSqliteCache(options);
  EXPECT_EQ(cache->Get("k"), value);
  EXPECT_FALSE(cache->Put("k2", "v"));
  EXPECT_EQ(cache->Get("k2"), std::nullopt);
  EXPECT_TRUE(cache->Flush());
  const CacheStats stats = cache->Stats();
  EXPECT_TRUE(stats.degraded);
  EXPECT_TRUE(Contains(stats.status, "read-only")) << stats.status;
  EXPECT_EQ(stats.errors, 0u);  // asked for, not a failure
  EXPECT_EQ(stats.hits, 1u);
  cache.reset();
  EXPECT_EQ(ReadFile(options.path), before);
}

// Garbage opened read-only is reported, never renamed or recreated.
TEST(SqliteCacheFailureTest, ReadOnlyGarbageIsLeftInPlace) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  options.read_only = true;
  WriteFile(options.path, RandomBytes(8192, 5));
  auto cache = OpenSqliteCache(options);
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_TRUE(cache->Stats().degraded);
  EXPECT_TRUE(dir.FilesStartingWith("cache.sqlite.corrupt-").empty());
  EXPECT_EQ(ReadFile(options.path), RandomBytes(8192, 5));
}

TEST(SqliteCacheFailureTest, WriteLockHeldElsewhereFailsWithinBusyTimeout) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  options.busy_timeout_ms = 200;
  auto cache = OpenSqliteCache(options);
  ASSERT_TRUE(cache->Put("before", "v"));

  ASSERT_TRUE(cache->Flush());

  RawConnection other(options.path);
  ASSERT_EQ(other.Exec("BEGIN EXCLUSIVE"), SQLITE_OK);
  ASSERT_EQ(other.Exec("DELETE FROM entries WHERE key = 'nothing'"), SQLITE_OK);
  // Accepted at once: the background writer is the one that waits.
  EXPECT_TRUE(cache->Put("during", "v"));
  EXPECT_EQ(cache->Get("during"), "v");  // read-your-writes from the queue
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(cache->Flush());  // the write gave up after the busy timeout
  const double waited = std::chrono::duration<double>(
                            std::chrono::steady_clock::now() - start)
                            .count();
  // It must wait about the busy timeout (0.2 s), not hang; 5 s is far
  // beyond any scheduler noise on a loaded 2-core machine.
  EXPECT_LT(waited, 5.0);
  EXPECT_EQ(cache->Get("before"), "v");  // WAL readers are not blocked
  EXPECT_EQ(cache->Get("during"), std::nullopt);  // not stored
  CacheStats stats = cache->Stats();
  EXPECT_TRUE(stats.degraded);
  EXPECT_TRUE(Contains(stats.status, "SQLITE_BUSY")) << stats.status;
  EXPECT_EQ(stats.errors, 1u);

  ASSERT_EQ(other.Exec("COMMIT"), SQLITE_OK);
  EXPECT_TRUE(cache->Put("after", "v"));
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Get("after"), "v");
  EXPECT_FALSE(cache->Stats().degraded);
}

TEST(SqliteCacheFailureTest, ExclusiveLockAtOpenGivesPassThroughThenRecovers) {
  TempDir dir;
  std::atomic<int64_t> now{1000};
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  options.busy_timeout_ms = 100;
  options.reopen_interval_ms = 1000;
  options.now_ms = [&now] { return now.load(); };
  {
    auto creator = OpenSqliteCache(options);
    ASSERT_TRUE(creator->Put("k", "v"));
  }
  auto other = std::make_unique<RawConnection>(options.path);
  // Exclusive locking mode keeps even WAL readers out.
  ASSERT_EQ(other->Exec("PRAGMA locking_mode=EXCLUSIVE; BEGIN EXCLUSIVE;"
                        " DELETE FROM entries WHERE key = 'nothing';"),
            SQLITE_OK);
  const auto start = std::chrono::steady_clock::now();
  auto cache = OpenSqliteCache(options);
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_FALSE(cache->Put("k2", "v"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                          start)
                .count(),
            5.0);
  EXPECT_TRUE(cache->Stats().degraded);
  EXPECT_TRUE(Contains(cache->Stats().status, "SQLITE_BUSY"))
      << cache->Stats().status;
  // The locked file was not mistaken for a corrupt one.
  EXPECT_TRUE(dir.FilesStartingWith("cache.sqlite.corrupt-").empty());

  other.reset();  // the other process goes away
  now += 1000;
  EXPECT_EQ(cache->Get("k"), "v");
  EXPECT_TRUE(cache->Put("k2", "v2"));
  EXPECT_TRUE(cache->Flush());
  EXPECT_FALSE(cache->Stats().degraded);
}

TEST(SqliteCacheFailureTest, FullDatabaseEvictsToMakeRoomOrFailsCleanly) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  options.max_page_count = 48;  // ~192 KiB of 4 KiB pages: SQLITE_FULL early
  auto cache = OpenSqliteCache(options);
  const std::string value(8000, 'p');
  for (int i = 0; i < 100; ++i) {  // ~800 KB offered to a ~192 KiB file
    ASSERT_TRUE(cache->Put("key" + std::to_string(i), value)) << i;
  }
  EXPECT_TRUE(cache->Flush());  // every value stored, by evicting older ones
  CacheStats stats = cache->Stats();
  EXPECT_GT(stats.evictions, 0u);
  EXPECT_EQ(stats.errors, 0u);
  EXPECT_EQ(cache->Get("key99"), value);

  // A value that can never fit in the page limit: its write fails, serving
  // goes on.
  EXPECT_TRUE(cache->Put("huge", std::string(1 << 20, 'h')));
  EXPECT_FALSE(cache->Flush());
  stats = cache->Stats();
  EXPECT_EQ(stats.errors, 1u);
  EXPECT_TRUE(stats.degraded);
  EXPECT_TRUE(Contains(stats.status, "SQLITE_FULL")) << stats.status;
  EXPECT_EQ(cache->Get("huge"), std::nullopt);
  EXPECT_TRUE(cache->Put("small", "ok"));
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Get("small"), "ok");
  EXPECT_FALSE(cache->Stats().degraded);
}

TEST(SqliteCacheFailureTest, NewerSchemaVersionIsLeftAlone) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  {
    RawConnection newer(options.path);
    ASSERT_EQ(newer.Exec("CREATE TABLE future(x); PRAGMA user_version = 7;"),
              SQLITE_OK);
  }
  auto cache = OpenSqliteCache(options);
  EXPECT_FALSE(cache->Put("k", "v"));
  EXPECT_TRUE(Contains(cache->Stats().status, "schema version 7"))
      << cache->Stats().status;
  cache.reset();
  RawConnection check(options.path);
  EXPECT_EQ(check.QueryInt("PRAGMA user_version"), 7);
  EXPECT_EQ(check.QueryInt("SELECT count(*) FROM sqlite_master WHERE name = 'entries'"), 0);
}

TEST(SqliteCacheFailureTest, SchemaVersionAndWalModeAreSet) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  auto cache = OpenSqliteCache(options);
  ASSERT_TRUE(cache->Put("k", "v"));
  RawConnection check(options.path);
  EXPECT_EQ(check.QueryInt("PRAGMA user_version"), 1);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(options.path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &stmt, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)),
               "wal");
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}

}  // namespace
}  // namespace balance::storage
