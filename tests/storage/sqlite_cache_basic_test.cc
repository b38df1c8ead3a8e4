// Behaviour of the SQLite cache on a real file in a temp dir: hits and
// misses, persistence, LRU eviction order under the size cap, TTL expiry
// with an injected clock, option validation, and the disabled cache.
#include <atomic>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "storage/result_cache.h"
#include "tests/storage/temp_dir.h"

namespace balance::storage {
namespace {

using testing::TempDir;

// A clock tests advance by hand (ms since the epoch).
struct ManualClock {
  std::shared_ptr<std::atomic<int64_t>> now =
      std::make_shared<std::atomic<int64_t>>(1'700'000'000'000);
  std::function<int64_t()> Function() const {
    auto shared = now;
    return [shared] { return shared->load(); };
  }
  void Advance(int64_t ms) { *now += ms; }
};

SqliteCacheOptions OptionsFor(const TempDir& dir) {
  SqliteCacheOptions options;
  options.path = dir.File("cache.sqlite");
  return options;
}

TEST(SqliteCacheTest, MissThenPutThenHit) {
  TempDir dir;
  auto cache = OpenSqliteCache(OptionsFor(dir));
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_TRUE(cache->Put("k", "response-bytes"));
  EXPECT_EQ(cache->Get("k"), "response-bytes");  // from the write queue
  EXPECT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Get("k"), "response-bytes");  // from the file
  const CacheStats stats = cache->Stats();
  EXPECT_EQ(stats.hits, 2u);
  EXPECT_EQ(stats.misses, 1u);
  EXPECT_EQ(stats.writes, 1u);
  EXPECT_EQ(stats.errors, 0u);
  EXPECT_EQ(stats.dropped, 0u);
  EXPECT_EQ(stats.queued_bytes, 0u);
  EXPECT_FALSE(stats.degraded);
  EXPECT_EQ(stats.status, "ok");
}

TEST(SqliteCacheTest, StoresBinaryAndEmptyValuesAndReplaces) {
  TempDir dir;
  auto cache = OpenSqliteCache(OptionsFor(dir));
  const std::string binary("\0\x01\xff proto \0 bytes", 17);
  EXPECT_TRUE(cache->Put("bin", binary));
  EXPECT_TRUE(cache->Put("empty", ""));
  EXPECT_EQ(cache->Get("bin"), binary);
  EXPECT_EQ(cache->Get("empty"), std::string());
  EXPECT_TRUE(cache->Put("bin", "second"));
  EXPECT_EQ(cache->Get("bin"), "second");
  EXPECT_FALSE(cache->Put("", "empty keys are refused"));
  ASSERT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Get("bin"), "second");  // the later write won in the file
  EXPECT_EQ(cache->Get("empty"), std::string());
}

TEST(SqliteCacheTest, SurvivesReopenAndCreatesParentDirectory) {
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("nested/deeper/cache.sqlite");
  {
    auto cache = OpenSqliteCache(options);
    EXPECT_TRUE(cache->Put("k", "v"));
  }
  EXPECT_TRUE(std::filesystem::exists(options.path));
  auto reopened = OpenSqliteCache(options);
  EXPECT_EQ(reopened->Get("k"), "v");
  EXPECT_FALSE(reopened->Stats().degraded);
}

TEST(SqliteCacheTest, EvictsLeastRecentlyUsedFirst) {
  TempDir dir;
  ManualClock clock;
  SqliteCacheOptions options = OptionsFor(dir);
  options.now_ms = clock.Function();
  // Each row is charged 2 (key) + 1300 (value) + 64 (overhead) = 1366
  // bytes, so exactly three fit under 4200.
  options.max_bytes = 4200;
  options.touch_interval_ms = 0;  // every hit re-stamps: exact LRU order
  auto cache = OpenSqliteCache(options);
  const std::string value(1300, 'x');
  for (const char* key : {"k0", "k1", "k2"}) {
    ASSERT_TRUE(cache->Put(key, value));
    clock.Advance(1);
  }
  // The re-stamp of a hit is queued before the next write, whether the hit
  // came from the queue or the file.
  ASSERT_TRUE(cache->Get("k0").has_value());  // k0 is now the most recent
  clock.Advance(1);
  ASSERT_TRUE(cache->Put("k3", value));  // must evict k1, the LRU entry
  ASSERT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Stats().evictions, 1u);
  clock.Advance(1);
  EXPECT_FALSE(cache->Get("k1").has_value());
  for (const char* key : {"k2", "k0", "k3"}) {
    EXPECT_TRUE(cache->Get(key).has_value()) << key;
    clock.Advance(1);
  }
  // Order of use is now k2, k0, k3: a double-size row (2666 bytes) needs
  // 3 * 1366 + 2666 - 4200 = 2564 bytes freed, i.e. k2 and k0.
  ASSERT_TRUE(cache->Put("k4", std::string(2600, 'y')));
  ASSERT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Stats().evictions, 3u);
  EXPECT_FALSE(cache->Get("k2").has_value());
  EXPECT_FALSE(cache->Get("k0").has_value());
  EXPECT_TRUE(cache->Get("k3").has_value());
  EXPECT_TRUE(cache->Get("k4").has_value());
}

TEST(SqliteCacheTest, RefusesValueLargerThanTheCapWithoutError) {
  TempDir dir;
  SqliteCacheOptions options = OptionsFor(dir);
  options.max_bytes = 4096;
  auto cache = OpenSqliteCache(options);
  ASSERT_TRUE(cache->Put("small", "v"));
  EXPECT_FALSE(cache->Put("big", std::string(5000, 'z')));
  EXPECT_EQ(cache->Get("small"), "v");  // nothing was evicted for it
  EXPECT_EQ(cache->Stats().errors, 0u);
  EXPECT_FALSE(cache->Stats().degraded);
}

TEST(SqliteCacheTest, EntriesExpireAfterTtl) {
  TempDir dir;
  ManualClock clock;
  SqliteCacheOptions options = OptionsFor(dir);
  options.now_ms = clock.Function();
  options.ttl_seconds = 10;
  auto cache = OpenSqliteCache(options);
  ASSERT_TRUE(cache->Put("k", "v"));
  clock.Advance(9'999);
  EXPECT_EQ(cache->Get("k"), "v");  // age 9.999 s < 10 s; use does not extend
  ASSERT_TRUE(cache->Flush());
  clock.Advance(1);
  EXPECT_EQ(cache->Get("k"), std::nullopt);  // age 10 s: expired
  ASSERT_TRUE(cache->Flush());  // the miss queued a purge
  EXPECT_EQ(cache->Stats().evictions, 1u);
  // Expired rows are also purged by writes.
  ASSERT_TRUE(cache->Put("a", "1"));
  ASSERT_TRUE(cache->Flush());
  clock.Advance(10'000);
  ASSERT_TRUE(cache->Put("b", "2"));
  ASSERT_TRUE(cache->Flush());
  EXPECT_EQ(cache->Stats().evictions, 2u);
  EXPECT_EQ(cache->Get("a"), std::nullopt);
  EXPECT_EQ(cache->Get("b"), "2");
}

TEST(SqliteCacheTest, TtlZeroNeverExpires) {
  TempDir dir;
  ManualClock clock;
  SqliteCacheOptions options = OptionsFor(dir);
  options.now_ms = clock.Function();
  auto cache = OpenSqliteCache(options);
  ASSERT_TRUE(cache->Put("k", "v"));
  ASSERT_TRUE(cache->Flush());
  clock.Advance(int64_t{10} * 365 * 24 * 3600 * 1000);
  EXPECT_EQ(cache->Get("k"), "v");
}

TEST(SqliteCacheOptionsTest, ValidatesEachField) {
  std::string error;
  EXPECT_TRUE(SqliteCacheOptions().IsValid(&error)) << error;
  struct Case {
    void (*mutate)(SqliteCacheOptions&);
    const char* field;
  };
  const Case cases[] = {
      {[](SqliteCacheOptions& o) { o.path.clear(); }, "path"},
      {[](SqliteCacheOptions& o) { o.max_bytes = 100; }, "max_bytes"},
      {[](SqliteCacheOptions& o) { o.ttl_seconds = -1; }, "ttl_seconds"},
      {[](SqliteCacheOptions& o) { o.busy_timeout_ms = -5; },
       "busy_timeout_ms"},
      {[](SqliteCacheOptions& o) { o.busy_timeout_ms = 600000; },
       "busy_timeout_ms"},
      {[](SqliteCacheOptions& o) { o.reopen_interval_ms = -1; },
       "reopen_interval_ms"},
      {[](SqliteCacheOptions& o) { o.touch_interval_ms = -1; },
       "touch_interval_ms"},
      {[](SqliteCacheOptions& o) { o.max_page_count = -1; },
       "max_page_count"},
      {[](SqliteCacheOptions& o) { o.max_readers = 0; }, "max_readers"},
      {[](SqliteCacheOptions& o) { o.max_readers = 65; }, "max_readers"},
      {[](SqliteCacheOptions& o) { o.max_queue_bytes = -1; },
       "max_queue_bytes"},
  };
  for (const Case& c : cases) {
    SqliteCacheOptions options;
    c.mutate(options);
    error.clear();
    EXPECT_FALSE(options.IsValid(&error)) << c.field;
    EXPECT_NE(error.find(c.field), std::string::npos) << error;
    EXPECT_TRUE(options.IsValid(nullptr) == false);
  }
}

TEST(SqliteCacheOptionsTest, InvalidOptionsGivePassThroughCache) {
  SqliteCacheOptions options;
  options.max_bytes = 1;
  auto cache = OpenSqliteCache(options);
  ASSERT_NE(cache, nullptr);
  EXPECT_FALSE(cache->Put("k", "v"));
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_TRUE(cache->Flush());  // nothing was accepted, nothing to wait for
  const CacheStats stats = cache->Stats();
  EXPECT_TRUE(stats.degraded);
  EXPECT_NE(stats.status.find("max_bytes"), std::string::npos) << stats.status;
}

TEST(DisabledCacheTest, StoresNothing) {
  auto cache = MakeDisabledCache();
  EXPECT_FALSE(cache->Put("k", "v"));
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_TRUE(cache->Flush());
  const CacheStats stats = cache->Stats();
  EXPECT_EQ(stats.misses, 1u);
  EXPECT_EQ(stats.writes, 0u);
  EXPECT_EQ(stats.errors, 0u);
  EXPECT_FALSE(stats.degraded);
  EXPECT_EQ(stats.status, "disabled");
}

}  // namespace
}  // namespace balance::storage
