// SQLite implementation of ResultCache.
//
// One row per key: the serialized response, its SHA-256 (SQLite does not
// checksum pages, so a damaged value would otherwise be served as a hit),
// the bytes it is charged, and created/used times (schema in
// sqlite_schema.cc, writes in sqlite_writer.cc).
//
// Connections (WAL mode): an "anchor" connection per opening of the file
// sets it up and keeps the WAL and shared-memory index alive; a pool of up
// to max_readers read-only connections serves Get, each in its own WAL
// snapshot, so a hit never waits for a write, in this process or another;
// one write connection belongs to the background writer thread, which takes
// batches from the WriteQueue (values, deferred LRU re-stamps, TTL purges)
// and applies each in one transaction. Put only copies the value into the
// bounded queue; Get looks in the queue first (read-your-writes).
//
// Failure policy (the server must keep answering):
//   - open failed / locked at start / newer schema: pass-through, retried
//     every reopen_interval_ms;
//   - SQLITE_FULL on a write: evict harder and retry once, else the value
//     is not stored;
//   - SQLITE_CORRUPT / SQLITE_NOTADB / digest mismatch: the file (and its
//     WAL) is renamed to <path>.corrupt-<UTC time> and a fresh one created;
//   - the file replaced underneath us (another process recovered it): reopen.
// Each opening of the file is a "generation"; pooled readers and the writer
// reconnect when theirs is stale.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "storage/cache_file.h"
#include "storage/result_cache.h"
#include "storage/sha256.h"
#include "storage/sqlite_connection.h"
#include "storage/sqlite_reader.h"
#include "storage/sqlite_schema.h"
#include "storage/sqlite_writer.h"
#include "storage/write_queue.h"

namespace balance::storage {
namespace {

using internal::CacheReader;
using internal::CacheWriter;
using internal::Connection;
using internal::DescribeSqliteError;
using internal::FileIdentity;
using internal::IdentityOf;
using internal::IsCorruption;
using internal::PendingValue;
using internal::RowToWrite;
using internal::StoredRow;
using internal::WriteBatch;
using internal::WriteQueue;

// One transaction carries at most this many value bytes, so another
// process's writer never waits behind one huge transaction.
constexpr size_t kMaxBatchBytes = size_t{8} << 20;
// Distinct keys waiting for an LRU re-stamp; more are dropped.
constexpr size_t kMaxTouches = 4096;

int64_t SystemNowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool DigestMatches(const std::string& value, const std::string& digest) {
  const Sha256Digest actual = Sha256(value);
  return digest.size() == actual.size() &&
         std::equal(actual.begin(), actual.end(),
                    reinterpret_cast<const uint8_t*>(digest.data()));
}

int64_t Charged(const PendingValue& value) {
  return static_cast<int64_t>(value.charged_bytes()) +
         SqliteCacheOptions::kRowOverheadBytes;
}

class SqliteResultCache final : public ResultCache {
 public:
  explicit SqliteResultCache(SqliteCacheOptions options)
      : options_(std::move(options)),
        queue_(static_cast<size_t>(std::max<int64_t>(options_.max_queue_bytes, 0)),
               kMaxBatchBytes, kMaxTouches),
        writer_(options_) {
    std::string error;
    if (!options_.IsValid(&error)) {
      invalid_options_ = true;
      MarkFailure(error, /*count_error=*/true);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(open_mu_);
      OpenLocked();
    }
    writer_thread_ = std::thread([this] { WriterLoop(); });
  }

  ~SqliteResultCache() override {
    queue_.Stop();  // the writer drains what is queued, then exits
    if (writer_thread_.joinable()) writer_thread_.join();
    std::lock_guard<std::mutex> lock(open_mu_);
    CloseIdleReaders();
    CloseAnchorLocked();
  }

  std::optional<std::string> Get(const std::string& key) override {
    try {
      std::optional<std::string> value = Lookup(key);
      (value ? hits_ : misses_).fetch_add(1, std::memory_order_relaxed);
      return value;
    } catch (...) {  // bad_alloc; never let it reach the request path
      misses_.fetch_add(1, std::memory_order_relaxed);
      return std::nullopt;
    }
  }

  bool Put(const std::string& key, std::string_view value) override {
    try {
      if (invalid_options_) return false;
      uint64_t generation = 0;
      if (!EnsureOpen(&generation, /*wait=*/false)) return false;
      if (read_only_.load(std::memory_order_acquire)) {
        if (!options_.read_only) errors_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
      const int64_t charged = static_cast<int64_t>(key.size() + value.size()) +
                              SqliteCacheOptions::kRowOverheadBytes;
      if (key.empty() || charged > options_.max_bytes) return false;
      switch (queue_.Push(key, value, NowMs())) {
        case WriteQueue::PushResult::kQueued:
          return true;
        case WriteQueue::PushResult::kFull:
          dropped_.fetch_add(1, std::memory_order_relaxed);
          MarkFailure("write queue full (" +
                          std::to_string(options_.max_queue_bytes) +
                          " bytes waiting); result dropped",
                      /*count_error=*/false);
          return false;
        case WriteQueue::PushResult::kStopped:
          return false;
      }
      return false;
    } catch (...) {
      return false;
    }
  }

  bool Flush() override {
    if (invalid_options_) return true;  // nothing was ever accepted
    return queue_.Flush();
  }

  CacheStats Stats() const override {
    CacheStats stats;
    stats.hits = hits_.load(std::memory_order_relaxed);
    stats.misses = misses_.load(std::memory_order_relaxed);
    stats.writes = writes_.load(std::memory_order_relaxed);
    stats.evictions = evictions_.load(std::memory_order_relaxed);
    stats.errors = errors_.load(std::memory_order_relaxed);
    stats.dropped = dropped_.load(std::memory_order_relaxed);
    stats.queued_bytes = queue_.queued_bytes();
    std::lock_guard<std::mutex> lock(status_mu_);
    stats.degraded = degraded_;
    stats.status = degraded_ ? "degraded: " + warning_ : "ok";
    return stats;
  }

 private:
  int64_t NowMs() const {
    return options_.now_ms ? options_.now_ms() : SystemNowMs();
  }

  void MarkFailure(const std::string& warning, bool count_error) {
    if (count_error) errors_.fetch_add(1, std::memory_order_relaxed);
    std::lock_guard<std::mutex> lock(status_mu_);
    degraded_ = true;
    warning_ = warning;
  }

  void MarkHealthy() {
    if (read_only_.load(std::memory_order_acquire)) return;
    std::lock_guard<std::mutex> lock(status_mu_);
    degraded_ = false;
  }

  // ---- reads (any thread; never wait for a write) --------------------------

  std::optional<std::string> Lookup(const std::string& key) {
    if (invalid_options_) return std::nullopt;
    const int64_t now = NowMs();
    if (std::shared_ptr<PendingValue> pending = queue_.Pending(key)) {
      const int64_t stamped = pending->used_ms.load(std::memory_order_relaxed);
      pending->MarkUsed(now);
      // The writer may already be writing it with the old stamp.
      if (now - stamped >= options_.touch_interval_ms) queue_.Touch(key, now);
      return pending->bytes;
    }
    uint64_t generation = 0;
    if (!EnsureOpen(&generation, /*wait=*/false)) return std::nullopt;
    int rc = SQLITE_OK;
    std::unique_ptr<CacheReader> reader = AcquireReader(generation, &rc);
    if (reader == nullptr) {
      OnReadError(rc, generation);
      return std::nullopt;
    }
    StoredRow row;
    rc = reader->Lookup(key, &row);
    if (rc != SQLITE_ROW && rc != SQLITE_DONE) {
      DiscardReader(std::move(reader));
      OnReadError(rc, generation);
      return std::nullopt;
    }
    ReleaseReader(std::move(reader));
    if (rc == SQLITE_DONE) return std::nullopt;
    if (!DigestMatches(row.value, row.digest)) {
      Recover("stored value does not match its SHA-256", generation);
      return std::nullopt;
    }
    const bool writable = !read_only_.load(std::memory_order_acquire);
    if (options_.ttl_seconds > 0 &&
        now - row.created_ms >= options_.ttl_seconds * 1000) {
      if (writable) queue_.RequestPurge();
      return std::nullopt;
    }
    // LRU bookkeeping is deferred to the writer, and a hot entry is
    // re-stamped at most once per touch_interval_ms.
    if (writable && now - row.used_ms >= options_.touch_interval_ms) {
      queue_.Touch(key, now);
    }
    return std::move(row.value);
  }

  void OnReadError(int rc, uint64_t generation) {
    if (IsCorruption(rc)) {
      Recover(DescribeSqliteError(rc), generation);
    } else if ((rc & 0xFF) != SQLITE_BUSY && (rc & 0xFF) != SQLITE_LOCKED) {
      // A lock that would make a read wait is a miss, not a failure.
      MarkFailure("read failed: " + DescribeSqliteError(rc), /*count_error=*/true);
    }
  }

  std::unique_ptr<CacheReader> AcquireReader(uint64_t generation, int* rc) {
    {
      std::unique_lock<std::mutex> lock(pool_mu_);
      for (;;) {
        while (!idle_.empty()) {
          std::unique_ptr<CacheReader> reader = std::move(idle_.back());
          idle_.pop_back();
          if (reader->generation == generation) return reader;
          --readers_open_;  // from before a reopen of the file
        }
        if (readers_open_ < options_.max_readers) break;
        pool_cv_.wait(lock);  // waits for another read, never for a write
      }
      ++readers_open_;
    }
    auto reader = std::make_unique<CacheReader>();
    *rc = reader->Open(options_.path);
    if (*rc != SQLITE_OK) {
      DiscardReader(std::move(reader));
      return nullptr;
    }
    reader->generation = generation;
    return reader;
  }

  void ReleaseReader(std::unique_ptr<CacheReader> reader) {
    std::lock_guard<std::mutex> lock(pool_mu_);
    if (open_.load(std::memory_order_acquire) &&
        reader->generation == generation_.load(std::memory_order_acquire)) {
      idle_.push_back(std::move(reader));
    } else {
      --readers_open_;
    }
    pool_cv_.notify_one();
  }

  void DiscardReader(std::unique_ptr<CacheReader> reader) {
    reader.reset();
    std::lock_guard<std::mutex> lock(pool_mu_);
    --readers_open_;
    pool_cv_.notify_one();
  }

  void CloseIdleReaders() {
    std::lock_guard<std::mutex> lock(pool_mu_);
    readers_open_ -= static_cast<int>(idle_.size());
    idle_.clear();
    pool_cv_.notify_all();
  }

  // ---- opening and recovery (rare; under open_mu_) --------------------------

  // True with the current generation when the file is open and still the
  // one at options_.path. Reopens when it was replaced or the retry
  // interval has passed; without `wait`, gives up if another thread is
  // opening it right now (the request path never queues behind an open).
  bool EnsureOpen(uint64_t* generation, bool wait) {
    if (invalid_options_) return false;
    if (open_.load(std::memory_order_acquire) && StillOpened()) {
      *generation = generation_.load(std::memory_order_acquire);
      return true;
    }
    std::unique_lock<std::mutex> lock(open_mu_, std::defer_lock);
    if (wait) {
      lock.lock();
    } else if (!lock.try_lock()) {
      return false;
    }
    if (open_.load() && StillOpened()) {
      *generation = generation_.load();
      return true;
    }
    // Another process may have moved a corrupt file aside and recreated it,
    // or an operator deleted it: follow the path, not the old inode.
    if (open_.load()) CloseGenerationLocked();
    if (NowMs() < next_open_ms_ || !OpenLocked()) return false;
    *generation = generation_.load();
    return true;
  }

  bool StillOpened() const {
    const FileIdentity now = IdentityOf(options_.path);
    return now.valid &&
           static_cast<uint64_t>(now.device) ==
               opened_device_.load(std::memory_order_relaxed) &&
           static_cast<uint64_t>(now.inode) ==
               opened_inode_.load(std::memory_order_relaxed);
  }

  bool OpenLocked() {
    std::string error;
    int rc = TryOpenWithinBusyTimeoutLocked(&error);
    if (rc != SQLITE_OK && IsCorruption(rc) && !options_.read_only) {
      MoveAsideLocked(error);
      rc = TryOpenWithinBusyTimeoutLocked(&error);
    }
    if (rc != SQLITE_OK) {
      CloseAnchorLocked();
      next_open_ms_ = NowMs() + options_.reopen_interval_ms;
      MarkFailure("cannot open cache " + options_.path + ": " + error +
                      "; serving uncached",
                  /*count_error=*/true);
      return false;
    }
    return true;
  }

  // Two processes opening one new file race to turn it into WAL and create
  // the schema; SQLite may answer the loser SQLITE_BUSY at once, without
  // calling the busy handler (a connection upgrading its lock could
  // deadlock). Retry for as long as a statement would wait, so a busy
  // neighbour costs milliseconds, not reopen_interval_ms of uncached serving.
  int TryOpenWithinBusyTimeoutLocked(std::string* error) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(options_.busy_timeout_ms);
    auto pause = std::chrono::milliseconds(1);
    for (;;) {
      const int rc = TryOpenLocked(error);
      const int primary = rc & 0xFF;
      if ((primary != SQLITE_BUSY && primary != SQLITE_LOCKED) ||
          std::chrono::steady_clock::now() + pause > deadline) {
        return rc;
      }
      std::this_thread::sleep_for(pause);
      pause = std::min(2 * pause, std::chrono::milliseconds(50));
    }
  }

  int TryOpenLocked(std::string* error) {
    CloseAnchorLocked();
    const std::filesystem::path path(options_.path);
    if (!options_.read_only && path.has_parent_path()) {
      std::error_code ec;
      std::filesystem::create_directories(path.parent_path(), ec);
      if (ec) {
        *error = "cannot create directory: " + ec.message();
        return SQLITE_CANTOPEN;
      }
    }
    int rc = anchor_.Open(options_.path, options_.read_only
                                             ? Connection::Mode::kReadOnly
                                             : Connection::Mode::kReadWriteCreate);
    if (rc != SQLITE_OK) {
      *error = DescribeSqliteError(rc);
      return rc;
    }
    bool read_only = false;
    rc = internal::PrepareCacheFile(anchor_, options_, &read_only, error);
    if (rc != SQLITE_OK) return rc;
    identity_ = IdentityOf(options_.path);
    opened_device_.store(static_cast<uint64_t>(identity_.device));
    opened_inode_.store(static_cast<uint64_t>(identity_.inode));
    read_only_.store(read_only, std::memory_order_release);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    open_.store(true, std::memory_order_release);
    if (read_only) {
      MarkFailure("cache file " + options_.path +
                      " is read-only; serving cached results without storing",
                  /*count_error=*/!options_.read_only);
    }
    // A previous warning (e.g. "moved aside") stays visible until a write
    // succeeds on the new file.
    return SQLITE_OK;
  }

  // Retires the current generation: pooled readers and the writer reconnect.
  void CloseGenerationLocked() {
    open_.store(false, std::memory_order_release);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    CloseIdleReaders();
    CloseAnchorLocked();
  }

  void CloseAnchorLocked() { anchor_.Close(); }

  void MoveAsideLocked(const std::string& reason) {
    CloseGenerationLocked();
    MarkFailure(internal::MoveCorruptFileAside(options_.path, identity_,
                                               NowMs(), reason),
                /*count_error=*/true);
    next_open_ms_ = 0;
  }

  // Corruption seen by a reader or the writer in `generation`: move the
  // file aside and start a fresh one, unless another thread already did.
  void Recover(const std::string& reason, uint64_t generation) {
    std::lock_guard<std::mutex> lock(open_mu_);
    if (!open_.load() || generation_.load() != generation) return;
    if (options_.read_only) {  // never rename a file opened read-only
      MarkFailure("corrupt cache file (" + reason + ")", /*count_error=*/true);
      return;
    }
    MoveAsideLocked(reason);
    OpenLocked();
  }

  // ---- the background writer -----------------------------------------------

  void WriterLoop() {
    WriteBatch batch;
    while (queue_.Take(&batch)) {
      size_t failed = 0;
      try {
        if (!batch.empty()) failed = Process(batch);
      } catch (...) {  // bad_alloc: lose this batch, keep the thread
        failed = batch.writes.size();
      }
      queue_.Done(batch, failed);
    }
    writer_.Close();
  }

  // Applies batch; returns how many of its values were not stored.
  size_t Process(const WriteBatch& batch) {
    uint64_t generation = 0;
    if (!WriterReady(&generation)) return batch.writes.size();
    std::vector<RowToWrite> rows;
    rows.reserve(batch.writes.size());
    for (const auto& value : batch.writes) {
      rows.push_back({value.get(), Sha256(value->bytes), Charged(*value), 0});
    }
    uint64_t evicted = 0;
    const int rc = writer_.Apply(batch.touches, batch.purge_requested, rows,
                                 NowMs(), &evicted);
    if (rc == SQLITE_OK) {
      evictions_.fetch_add(evicted, std::memory_order_relaxed);
      writes_.fetch_add(rows.size(), std::memory_order_relaxed);
      if (!rows.empty()) MarkHealthy();
      return 0;
    }
    if (rows.empty()) {  // re-stamps and purges are best effort
      if (IsCorruption(rc)) OnWriteFailure(rc, generation);
      return 0;
    }
    if ((rc & 0xFF) == SQLITE_FULL) return WriteOneByOne(rows, generation);
    OnWriteFailure(rc, generation);
    return rows.size();
  }

  // After SQLITE_FULL: each value alone, and when it still does not fit,
  // free a tenth of the cache on top of its own size and try once more.
  size_t WriteOneByOne(std::vector<RowToWrite>& rows, uint64_t generation) {
    size_t failed = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      uint64_t evicted = 0;
      int rc = writer_.Apply({}, false, {rows[i]}, NowMs(), &evicted);
      if ((rc & 0xFF) == SQLITE_FULL) {
        int64_t total = 0;
        writer_.ReadTotal(&total);
        rows[i].extra_free = total / 10 + rows[i].charged;
        rc = writer_.Apply({}, false, {rows[i]}, NowMs(), &evicted);
      }
      if (rc == SQLITE_OK) {
        evictions_.fetch_add(evicted, std::memory_order_relaxed);
        writes_.fetch_add(1, std::memory_order_relaxed);
        MarkHealthy();
        continue;
      }
      ++failed;
      OnWriteFailure(rc, generation);
      if (IsCorruption(rc)) return failed + rows.size() - i - 1;
    }
    return failed;
  }

  void OnWriteFailure(int rc, uint64_t generation) {
    if (IsCorruption(rc)) {
      writer_.Close();  // no connection of ours may keep the old file's WAL
      Recover(DescribeSqliteError(rc), generation);
      return;
    }
    MarkFailure("write failed: " + DescribeSqliteError(rc), /*count_error=*/true);
  }

  // The writer's connection to the current generation of the file.
  bool WriterReady(uint64_t* generation) {
    if (!EnsureOpen(generation, /*wait=*/true)) return false;
    if (writer_.is_open() && writer_generation_ == *generation) return true;
    const int rc = writer_.Open(options_.path);
    if (rc != SQLITE_OK) {
      OnWriteFailure(rc, *generation);
      return false;
    }
    writer_generation_ = *generation;
    return true;
  }

  const SqliteCacheOptions options_;
  bool invalid_options_ = false;
  WriteQueue queue_;
  CacheWriter writer_;             // writer thread only
  uint64_t writer_generation_ = 0;  // writer thread only

  std::mutex open_mu_;  // opening, recovery; guards the members below
  Connection anchor_;
  FileIdentity identity_;
  int64_t next_open_ms_ = 0;
  // Read without the lock on the request path.
  std::atomic<bool> open_{false};
  std::atomic<bool> read_only_{false};
  std::atomic<uint64_t> generation_{0};
  std::atomic<uint64_t> opened_device_{0}, opened_inode_{0};

  std::mutex pool_mu_;  // held for list operations only
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<CacheReader>> idle_;
  int readers_open_ = 0;

  std::atomic<uint64_t> hits_{0}, misses_{0}, writes_{0}, evictions_{0},
      errors_{0}, dropped_{0};
  mutable std::mutex status_mu_;
  bool degraded_ = false;
  std::string warning_;

  std::thread writer_thread_;
};

}  // namespace

std::unique_ptr<ResultCache> OpenSqliteCache(
    const SqliteCacheOptions& options) {
  try {
    return std::make_unique<SqliteResultCache>(options);
  } catch (...) {
    // Allocation failure (or no thread) while opening: store nothing.
    return MakeDisabledCache();
  }
}

}  // namespace balance::storage
