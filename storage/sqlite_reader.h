// The read side of the cache file: a read-only connection with its lookup
// statement. The cache keeps a small pool of these so concurrent Gets each
// read their own WAL snapshot; a read-only connection takes no write lock
// and never waits for one (busy timeout 0: a lock that would block a read,
// e.g. another process in exclusive locking mode, is a miss).
#pragma once

#include <cstdint>
#include <string>

#include "storage/sqlite_connection.h"

namespace balance::storage::internal {

struct StoredRow {
  std::string value;
  std::string digest;
  int64_t created_ms = 0;
  int64_t used_ms = 0;
};

class CacheReader {
 public:
  CacheReader() = default;
  ~CacheReader() { Close(); }
  CacheReader(const CacheReader&) = delete;
  CacheReader& operator=(const CacheReader&) = delete;

  int Open(const std::string& path);
  void Close();

  /// SQLITE_ROW (row filled), SQLITE_DONE (no such key) or an error code.
  int Lookup(const std::string& key, StoredRow* row);

  /// Which opening of the file this connection belongs to.
  uint64_t generation = 0;

 private:
  Connection connection_;
  Statement select_;
};

}  // namespace balance::storage::internal
