// The cache file under process faults, with the real SqliteCache in forked
// children: SIGKILL at a random moment during ~1000 writes, and several
// processes writing one file at once (two children and the parent, two of
// them writing the same keys with different bytes). Afterwards the file passes SQLite's
// integrity check, every row is exactly the bytes some Put wrote (read with
// plain SQL, independent of the cache's own digest check), and every value
// whose Flush was acknowledged is there.
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "storage/result_cache.h"
#include "tests/storage/temp_dir.h"

namespace balance::storage {
namespace {

using testing::TempDir;

// Deterministic bytes for (writer, index): 100 B to ~24 kB, so the batches
// span several pages and transactions of varied length.
std::string ValueFor(int writer, int index) {
  std::mt19937 rng(static_cast<uint32_t>(writer * 100'003 + index));
  std::string bytes(100 + rng() % 24'000, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xFF);
  return bytes;
}

std::string KeyFor(const std::string& prefix, int index) {
  return prefix + std::to_string(index);
}

struct FileContents {
  std::string integrity;
  std::map<std::string, std::string> rows;  // key -> value
  int64_t totals_bytes = -1, sum_size = -2, totals_entries = -1, count = -2;
};

FileContents ReadWithPlainSql(const std::string& path) {
  FileContents out;
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr),
            SQLITE_OK);
  auto query = [&](const char* sql, auto&& on_row) {
    sqlite3_stmt* stmt = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr), SQLITE_OK) << sql;
    while (sqlite3_step(stmt) == SQLITE_ROW) on_row(stmt);
    sqlite3_finalize(stmt);
  };
  query("PRAGMA integrity_check", [&](sqlite3_stmt* s) {
    out.integrity += reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
  });
  query("SELECT key, value FROM entries", [&](sqlite3_stmt* s) {
    const char* key = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    const char* value = static_cast<const char*>(sqlite3_column_blob(s, 1));
    out.rows[key] = std::string(value == nullptr ? "" : value,
                                sqlite3_column_bytes(s, 1));
  });
  query("SELECT bytes, entries FROM totals", [&](sqlite3_stmt* s) {
    out.totals_bytes = sqlite3_column_int64(s, 0);
    out.totals_entries = sqlite3_column_int64(s, 1);
  });
  query("SELECT coalesce(sum(size), 0), count(*) FROM entries",
        [&](sqlite3_stmt* s) {
          out.sum_size = sqlite3_column_int64(s, 0);
          out.count = sqlite3_column_int64(s, 1);
        });
  sqlite3_close(db);
  return out;
}

// Child body: Puts `count` values and calls Flush after every `batch`; a
// batch whose Puts were all accepted and whose Flush returned true is
// acknowledged by writing its last index to fd. Never returns.
[[noreturn]] void WriteAndAcknowledge(const SqliteCacheOptions& options,
                                      const std::string& prefix, int writer,
                                      int count, int batch, int fd) {
  auto cache = OpenSqliteCache(options);
  int failures = 0;
  bool batch_accepted = true;
  for (int i = 0; i < count; ++i) {
    if (!cache->Put(KeyFor(prefix, i), ValueFor(writer, i))) {
      std::fprintf(stderr, "writer %d: Put %d refused\n", writer, i);
      batch_accepted = false;
      ++failures;
    }
    if ((i + 1) % batch == 0 || i + 1 == count) {
      if (cache->Flush() && batch_accepted) {
        const int32_t acknowledged = i;
        if (write(fd, &acknowledged, sizeof(acknowledged)) < 0) ++failures;
      } else {
        ++failures;
      }
      batch_accepted = true;
    }
  }
  if (failures > 0) {  // say why in the test log
    std::fprintf(stderr, "writer %d: %d failures, %s\n", writer, failures,
                 cache->Stats().status.c_str());
  }
  _exit(failures == 0 ? 0 : 1);
}

// Indices of the values in acknowledged batches (reads fd until EOF).
std::set<int> Acknowledged(int fd, int batch) {
  std::set<int> indices;
  int32_t last = -1;
  while (read(fd, &last, sizeof(last)) == sizeof(last)) {
    for (int i = last - (last % batch); i <= last; ++i) indices.insert(i);
  }
  return indices;
}

TEST(SqliteCacheCrashTest, KillDuringWritesLeavesExactValuesOnly) {
  constexpr int kWrites = 1000, kBatch = 25;
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    TempDir dir;
    SqliteCacheOptions options;
    options.path = dir.File("cache.sqlite");
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      WriteAndAcknowledge(options, "k", 0, kWrites, kBatch, fds[1]);
    }
    close(fds[1]);
    // Kill after 1..30 of the 40 batches were acknowledged, plus 0..5 ms:
    // the child is then inside Put, the queue, or a write transaction.
    const int wait_for = 1 + static_cast<int>(rng() % 30);
    std::set<int> acknowledged;
    for (int32_t last = -1;
         static_cast<int>(acknowledged.size()) < wait_for * kBatch &&
         read(fds[0], &last, sizeof(last)) == sizeof(last);) {
      for (int i = last - (last % kBatch); i <= last; ++i) acknowledged.insert(i);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 5000));
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    const std::set<int> later = Acknowledged(fds[0], kBatch);
    close(fds[0]);
    acknowledged.insert(later.begin(), later.end());
    ASSERT_FALSE(acknowledged.empty()) << "child never acknowledged a batch";
    const bool killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    EXPECT_TRUE(killed || static_cast<int>(acknowledged.size()) == kWrites);

    const FileContents file = ReadWithPlainSql(options.path);
    EXPECT_EQ(file.integrity, "ok");
    EXPECT_EQ(file.totals_bytes, file.sum_size);
    EXPECT_EQ(file.totals_entries, file.count);
    for (const auto& [key, value] : file.rows) {
      ASSERT_EQ(key[0], 'k') << key;
      const int index = std::stoi(key.substr(1));
      EXPECT_EQ(value, ValueFor(0, index)) << key << " is torn";
    }
    for (const int i : acknowledged) {
      EXPECT_TRUE(file.rows.count(KeyFor("k", i))) << "acknowledged " << i << " lost";
    }
    // The cache itself reopens the file and serves the same bytes.
    auto cache = OpenSqliteCache(options);
    for (int i = 0; i < kWrites; i += 7) {
      const auto got = cache->Get(KeyFor("k", i));
      EXPECT_EQ(got.has_value(), file.rows.count(KeyFor("k", i)) == 1) << i;
      if (got) EXPECT_EQ(*got, ValueFor(0, i)) << i;
    }
    EXPECT_FALSE(cache->Stats().degraded) << cache->Stats().status;
  }
}

TEST(SqliteCacheCrashTest, TwoProcessesWritingOneFileLoseNothing) {
  constexpr int kWrites = 400, kBatch = 20;
  TempDir dir;
  SqliteCacheOptions options;
  options.path = dir.File("shared.sqlite");
  struct Writer {
    pid_t pid = -1;
    int fd = -1;
  };
  std::vector<Writer> writers(2);
  for (int w = 0; w < 2; ++w) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      // Own keys per writer, plus "s<i>" written by both with different
      // bytes: a row must be one writer's value, never a mixture.
      if (w == 0) {
        WriteAndAcknowledge(options, "a", 1, kWrites, kBatch, fds[1]);
      } else {
        WriteAndAcknowledge(options, "s", 2, kWrites, kBatch, fds[1]);
      }
    }
    close(fds[1]);
    writers[w] = {child, fds[0]};
  }
  // The parent is the second writer of the shared keys (its own cache
  // object, opened after the forks).
  bool parent_acknowledged = true;
  {
    auto cache = OpenSqliteCache(options);
    for (int i = 0; i < kWrites; ++i) {
      parent_acknowledged &= cache->Put(KeyFor("s", i), ValueFor(3, i));
    }
    parent_acknowledged &= cache->Flush();
  }
  std::vector<std::set<int>> acknowledged;
  for (const Writer& writer : writers) {
    acknowledged.push_back(Acknowledged(writer.fd, kBatch));
    close(writer.fd);
    int status = 0;
    ASSERT_EQ(waitpid(writer.pid, &status, 0), writer.pid);
    EXPECT_TRUE(WIFEXITED(status));
  }
  // A write may fail under contention (the busy timeout; reported by the
  // child on stderr and by Flush): then it is not acknowledged, which is
  // the guarantee. Requiring 90 % keeps the check from passing vacuously.
  for (const std::set<int>& indices : acknowledged) {
    EXPECT_GE(indices.size(), kWrites * 9 / 10);
  }

  const FileContents file = ReadWithPlainSql(options.path);
  EXPECT_EQ(file.integrity, "ok");
  EXPECT_EQ(file.totals_bytes, file.sum_size);
  EXPECT_EQ(file.totals_entries, file.count);
  EXPECT_LE(file.count, 2 * kWrites);  // nothing extra
  for (int i = 0; i < kWrites; ++i) {
    const auto own = file.rows.find(KeyFor("a", i));
    if (acknowledged[0].count(i)) {
      EXPECT_NE(own, file.rows.end()) << "acknowledged a" << i << " lost";
    }
    if (own != file.rows.end()) EXPECT_EQ(own->second, ValueFor(1, i)) << i;
    const auto shared = file.rows.find(KeyFor("s", i));
    if (acknowledged[1].count(i) || parent_acknowledged) {
      EXPECT_NE(shared, file.rows.end()) << "acknowledged s" << i << " lost";
    }
    if (shared != file.rows.end()) {
      EXPECT_TRUE(shared->second == ValueFor(2, i) ||
                  shared->second == ValueFor(3, i))
          << "shared row " << i << " is neither writer's bytes";
    }
  }
}

}  // namespace
}  // namespace balance::storage
