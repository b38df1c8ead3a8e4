// The cache file's schema (version 1) and the set-up every opening of the
// file runs once: WAL mode, page limit, read-only detection, schema check or
// creation.
#pragma once

#include <cstdint>
#include <string>

#include "storage/result_cache.h"
#include "storage/sqlite_connection.h"

namespace balance::storage::internal {

inline constexpr int64_t kSchemaVersion = 1;

/// Prepares a freshly opened connection to options.path for use. Reads the
/// schema version without a lock, so opening an existing file never waits
/// for a writer; only a new file takes the write lock to create the tables.
/// Sets *read_only when the file cannot be written. Returns the SQLite code
/// (SQLITE_CANTOPEN with *error naming the reason for a foreign schema).
int PrepareCacheFile(Connection& connection, const SqliteCacheOptions& options,
                     bool* read_only, std::string* error);

/// Applies the per-connection settings every write connection needs
/// (WAL, synchronous, journal and page limits).
int ConfigureWriteConnection(Connection& connection,
                             const SqliteCacheOptions& options);

}  // namespace balance::storage::internal
