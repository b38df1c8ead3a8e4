// The write side of the cache file: one connection, used only by the
// cache's background thread, that applies a WriteBatch in one transaction
// (LRU re-stamps, TTL purge, then each value with LRU eviction under the
// size cap). The running total lives in the file (`totals`, kept by
// triggers), so the cap holds across processes sharing the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "storage/result_cache.h"
#include "storage/sha256.h"
#include "storage/sqlite_connection.h"
#include "storage/write_queue.h"

namespace balance::storage::internal {

/// A value ready to be written: its digest and charged size precomputed.
struct RowToWrite {
  const PendingValue* value = nullptr;
  Sha256Digest digest{};
  int64_t charged = 0;
  /// Bytes to free on top of what the cap needs (after SQLITE_FULL).
  int64_t extra_free = 0;
};

class CacheWriter {
 public:
  explicit CacheWriter(const SqliteCacheOptions& options) : options_(options) {}
  ~CacheWriter() { Close(); }

  /// Opens a write connection to the (already prepared) file.
  int Open(const std::string& path);
  void Close();
  bool is_open() const { return connection_.is_open(); }

  /// One transaction: touches, the TTL purge (when ttl_seconds > 0 and
  /// either rows are written or purge is set), then rows in order. A batch
  /// of touches alone does not wait for a lock (busy timeout 0).
  /// *evicted counts rows removed for the cap or TTL.
  int Apply(const std::vector<std::pair<std::string, int64_t>>& touches,
            bool purge, const std::vector<RowToWrite>& rows, int64_t now_ms,
            uint64_t* evicted);
  int ReadTotal(int64_t* total);

 private:
  int ApplyInTransaction(
      const std::vector<std::pair<std::string, int64_t>>& touches, bool purge,
      const std::vector<RowToWrite>& rows, int64_t now_ms, uint64_t* evicted);
  int WriteRow(const RowToWrite& row, uint64_t* evicted);

  const SqliteCacheOptions& options_;
  Connection connection_;
  Statement touch_, delete_id_, upsert_, existing_size_, total_bytes_,
      oldest_, purge_expired_;
};

}  // namespace balance::storage::internal
