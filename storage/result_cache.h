// The result cache behind the service: a small interface (ResultCache), an
// SQLite implementation shared safely by several server processes, and a
// disabled pass-through. Every method is thread-safe and never throws: the
// server must keep answering (uncached) when the cache file is missing,
// unwritable, locked, full or corrupt, so failures surface only as `false`
// from Put or Flush, a miss from Get, the `errors` and `dropped` counters
// and `CacheStats::status`.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace balance::storage {

/// Counters since this cache object was created (per process, not per file).
struct CacheStats {
  uint64_t hits = 0;       ///< Get calls that returned a value.
  uint64_t misses = 0;     ///< Get calls that returned nothing (incl. errors).
  uint64_t writes = 0;     ///< Values stored in the file (after the write).
  uint64_t evictions = 0;  ///< Entries removed for the size cap or the TTL.
  uint64_t errors = 0;     ///< SQLite failures (open, locked, full, corrupt).
  /// Put calls refused because the write queue was full (nothing stored).
  uint64_t dropped = 0;
  /// Key + value bytes accepted by Put and not yet written (or failed).
  uint64_t queued_bytes = 0;
  /// True while the cache is not fully working (pass-through, read-only,
  /// or the last operation failed). Cleared by the next successful write.
  bool degraded = false;
  /// "ok", "disabled", or a one-line warning naming the failure, e.g.
  /// "degraded: write failed: database or disk is full (SQLITE_FULL)".
  std::string status;
};

/// Key/value store of serialized responses. Keys are opaque strings (the
/// server passes the XXH3-128 hex of the canonical request + algorithm
/// version, 32 characters).
class ResultCache {
 public:
  virtual ~ResultCache() = default;
  /// The stored value, or nullopt on a miss, an expired entry or any error.
  virtual std::optional<std::string> Get(const std::string& key) = 0;
  /// Stores (or replaces) the value. An implementation may write in the
  /// background: true then means "accepted" (a Get from this object sees it
  /// at once; a failure of the later write is counted in `errors` and shown
  /// in `status`, and makes the next Flush return false). False means the
  /// value will not be stored: pass-through, read-only, refused, or dropped
  /// because the write queue is full.
  virtual bool Put(const std::string& key, std::string_view value) = 0;
  /// Waits until every value accepted before the call has been written (or
  /// its write failed). True when no accepted write failed since the
  /// previous Flush. Used at shutdown and by tests; the default (for caches
  /// that write synchronously or not at all) returns at once.
  virtual bool Flush() { return true; }
  virtual CacheStats Stats() const = 0;
};

/// Options of OpenSqliteCache. Defaults suit one server with a local disk.
struct SqliteCacheOptions {
  /// Cache file; its parent directory is created when missing.
  std::string path = "var/balance-id.sqlite";
  /// Size cap on stored bytes (key + value + a fixed per-row overhead of
  /// kRowOverheadBytes). Least-recently-used entries are evicted to stay
  /// under it. The file itself may exceed it by SQLite's page slack and WAL.
  int64_t max_bytes = int64_t{256} << 20;  // 256 MiB
  /// Entries older than this (since written) are misses; 0 = never expire.
  int64_t ttl_seconds = 0;
  /// How long the background writer waits for another connection's write
  /// lock before giving up on a batch (counted in `errors`). Reads never
  /// wait for it: a hit is served from the WAL snapshot.
  int busy_timeout_ms = 2000;
  /// Open the file read-only (SQLite `mode=ro`): hits are served, nothing is
  /// stored, the file is never created, and status reports "read-only".
  bool read_only = false;
  /// Read connections kept open (one per concurrent Get up to this many;
  /// a further concurrent Get waits for a free one, never for a write).
  int max_readers = 4;
  /// Bound on key + value bytes accepted by Put and not yet written; a Put
  /// that would exceed it is dropped (Put false, `dropped` + 1).
  int64_t max_queue_bytes = int64_t{64} << 20;  // 64 MiB
  /// After the file could not be opened (or was found newer-versioned),
  /// wait this long before trying again, so a fixed disk heals by itself.
  int64_t reopen_interval_ms = 5000;
  /// A hit re-stamps the entry's last-use time only when the stamp is older
  /// than this, so LRU order is exact to this resolution and hot entries do
  /// not turn every read into a write. The re-stamp is queued for the
  /// background writer, never done on the hit path.
  int64_t touch_interval_ms = 1000;
  /// Hard page limit (PRAGMA max_page_count) per connection; 0 = SQLite's
  /// default. Lets tests reproduce a full disk (SQLITE_FULL).
  int64_t max_page_count = 0;
  /// Wall clock in milliseconds since the Unix epoch; empty = system clock.
  /// Injected by tests for TTL and LRU order.
  std::function<int64_t()> now_ms;

  /// Per-row bookkeeping bytes charged against max_bytes.
  static constexpr int64_t kRowOverheadBytes = 64;

  /// False (and a message naming the field and rule) for unusable options.
  bool IsValid(std::string* error) const;
};

/// Opens (creating when needed) the cache at options.path. Never throws and
/// never returns null: on invalid options or an unusable file it returns a
/// cache that passes through (every Get a miss, Put false) with the reason
/// in Stats().status, retrying the file every reopen_interval_ms. Writes go
/// through a bounded queue to one background thread; destroying the cache
/// writes what is still queued first.
std::unique_ptr<ResultCache> OpenSqliteCache(const SqliteCacheOptions& options);

/// A cache that stores nothing: Get always misses, Put returns false
/// (not an error); Stats().status == "disabled".
std::unique_ptr<ResultCache> MakeDisabledCache();

/// Lower-case hex SHA-256 of bytes (OpenSSL EVP), 64 characters.
std::string Sha256Hex(std::string_view bytes);

}  // namespace balance::storage
