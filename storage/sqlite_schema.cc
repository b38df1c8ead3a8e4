#include "storage/sqlite_schema.h"

namespace balance::storage::internal {
namespace {

// Version 1 schema. `size` is what the row is charged against max_bytes.
constexpr const char* kCreateSchema = R"sql(
CREATE TABLE IF NOT EXISTS entries(
  id INTEGER PRIMARY KEY,
  key TEXT NOT NULL UNIQUE,
  value BLOB NOT NULL,
  digest BLOB NOT NULL,
  size INTEGER NOT NULL,
  created_ms INTEGER NOT NULL,
  used_ms INTEGER NOT NULL);
CREATE INDEX IF NOT EXISTS entries_by_use ON entries(used_ms, id);
CREATE INDEX IF NOT EXISTS entries_by_age ON entries(created_ms);
CREATE TABLE IF NOT EXISTS totals(
  id INTEGER PRIMARY KEY CHECK (id = 0),
  bytes INTEGER NOT NULL,
  entries INTEGER NOT NULL);
INSERT OR IGNORE INTO totals(id, bytes, entries) VALUES (0, 0, 0);
CREATE TRIGGER IF NOT EXISTS entries_insert AFTER INSERT ON entries BEGIN
  UPDATE totals SET bytes = bytes + NEW.size, entries = entries + 1 WHERE id = 0;
END;
CREATE TRIGGER IF NOT EXISTS entries_delete AFTER DELETE ON entries BEGIN
  UPDATE totals SET bytes = bytes - OLD.size, entries = entries - 1 WHERE id = 0;
END;
CREATE TRIGGER IF NOT EXISTS entries_resize AFTER UPDATE OF size ON entries BEGIN
  UPDATE totals SET bytes = bytes - OLD.size + NEW.size WHERE id = 0;
END;
PRAGMA user_version = 1;
)sql";

std::string NewerSchema(int64_t version) {
  return "schema version " + std::to_string(version) +
         " is newer than supported " + std::to_string(kSchemaVersion);
}

int CreateSchema(Connection& connection, std::string* error) {
  // IMMEDIATE: two processes creating the file at once serialize here.
  int64_t version = 0;
  int rc = connection.Exec("BEGIN IMMEDIATE");
  if (rc == SQLITE_OK) rc = connection.QueryInt("PRAGMA user_version", &version);
  if (rc == SQLITE_OK && version > kSchemaVersion) {
    connection.Exec("ROLLBACK");
    *error = NewerSchema(version);
    return SQLITE_CANTOPEN;
  }
  if (rc == SQLITE_OK && version < kSchemaVersion) rc = connection.Exec(kCreateSchema);
  if (rc == SQLITE_OK) rc = connection.Exec("COMMIT");
  if (rc != SQLITE_OK) {
    connection.Exec("ROLLBACK");
    *error = DescribeSqliteError(rc);
  }
  return rc;
}

}  // namespace

int ConfigureWriteConnection(Connection& connection,
                             const SqliteCacheOptions& options) {
  connection.SetBusyTimeout(options.busy_timeout_ms);
  // The first statement reads the header: garbage gives SQLITE_NOTADB here.
  int rc = connection.Exec(
      "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;"
      " PRAGMA journal_size_limit=16777216;");
  if (rc != SQLITE_OK) return rc;
  if (options.max_page_count > 0) {
    const std::string pragma = "PRAGMA max_page_count=" +
                               std::to_string(options.max_page_count) + ";";
    rc = connection.Exec(pragma.c_str());
  }
  return rc;
}

int PrepareCacheFile(Connection& connection, const SqliteCacheOptions& options,
                     bool* read_only, std::string* error) {
  *read_only = options.read_only;
  int rc = SQLITE_OK;
  if (!options.read_only) {
    rc = ConfigureWriteConnection(connection, options);
    if (rc != SQLITE_OK) {
      *error = DescribeSqliteError(rc);
      return rc;
    }
    *read_only = connection.IsReadOnly();
  } else {
    connection.SetBusyTimeout(options.busy_timeout_ms);
  }
  int64_t version = 0;
  rc = connection.QueryInt("PRAGMA user_version", &version);
  if (rc != SQLITE_OK) {
    *error = DescribeSqliteError(rc);
    return rc;
  }
  if (version == kSchemaVersion) return SQLITE_OK;
  if (version > kSchemaVersion) {
    // A newer server owns this file: leave it alone rather than fight.
    *error = NewerSchema(version);
    return SQLITE_CANTOPEN;
  }
  if (*read_only) {
    *error = "read-only file has schema version " + std::to_string(version);
    return SQLITE_CANTOPEN;
  }
  return CreateSchema(connection, error);
}

}  // namespace balance::storage::internal
