#include "storage/sqlite_writer.h"

#include <algorithm>
#include <utility>

#include "storage/sqlite_schema.h"

namespace balance::storage::internal {

int CacheWriter::Open(const std::string& path) {
  Close();
  int rc = connection_.Open(path);
  if (rc == SQLITE_OK) rc = ConfigureWriteConnection(connection_, options_);
  sqlite3* db = connection_.db();
  const std::pair<Statement*, const char*> statements[] = {
      // max(): a re-stamp never moves an entry back in LRU order.
      {&touch_,
       "UPDATE entries SET used_ms = max(used_ms, ?2) WHERE key = ?1"},
      {&delete_id_, "DELETE FROM entries WHERE id = ?1"},
      {&upsert_,
       "INSERT INTO entries(key, value, digest, size, created_ms, used_ms)"
       " VALUES (?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT(key) DO UPDATE SET"
       " value = excluded.value, digest = excluded.digest,"
       " size = excluded.size, created_ms = excluded.created_ms,"
       " used_ms = excluded.used_ms"},
      {&existing_size_, "SELECT size FROM entries WHERE key = ?1"},
      {&total_bytes_, "SELECT bytes FROM totals WHERE id = 0"},
      {&oldest_,
       "SELECT id, size FROM entries WHERE key <> ?1"
       " ORDER BY used_ms, id LIMIT 64"},
      {&purge_expired_, "DELETE FROM entries WHERE created_ms <= ?1"},
  };
  for (const auto& [statement, sql] : statements) {
    if (rc != SQLITE_OK) break;
    rc = statement->Prepare(db, sql);
  }
  if (rc != SQLITE_OK) Close();
  return rc;
}

void CacheWriter::Close() {
  for (Statement* statement : {&touch_, &delete_id_, &upsert_, &existing_size_,
                               &total_bytes_, &oldest_, &purge_expired_}) {
    statement->Finalize();
  }
  connection_.Close();
}

int CacheWriter::ReadTotal(int64_t* total) {
  const int rc = total_bytes_.Step();
  if (rc == SQLITE_ROW) *total = total_bytes_.ColumnInt(0);
  total_bytes_.Reset();
  return rc == SQLITE_ROW ? SQLITE_OK : rc;
}

int CacheWriter::Apply(
    const std::vector<std::pair<std::string, int64_t>>& touches, bool purge,
    const std::vector<RowToWrite>& rows, int64_t now_ms, uint64_t* evicted) {
  // Re-stamps are best effort: never wait for another process's lock.
  connection_.SetBusyTimeout(rows.empty() ? 0 : options_.busy_timeout_ms);
  int rc = connection_.Exec("BEGIN IMMEDIATE");
  if (rc != SQLITE_OK) return rc;
  uint64_t removed = 0;
  rc = ApplyInTransaction(touches, purge, rows, now_ms, &removed);
  if (rc == SQLITE_OK) rc = connection_.Exec("COMMIT");
  if (rc != SQLITE_OK) {
    connection_.Exec("ROLLBACK");
    return rc;
  }
  *evicted += removed;
  return SQLITE_OK;
}

int CacheWriter::ApplyInTransaction(
    const std::vector<std::pair<std::string, int64_t>>& touches, bool purge,
    const std::vector<RowToWrite>& rows, int64_t now_ms, uint64_t* evicted) {
  int rc = SQLITE_OK;
  for (const auto& [key, used_ms] : touches) {
    touch_.BindText(1, key);
    touch_.BindInt(2, used_ms);
    rc = touch_.Step();
    touch_.Reset();
    if (rc != SQLITE_DONE) return rc;
  }
  if (options_.ttl_seconds > 0 && (purge || !rows.empty())) {
    purge_expired_.BindInt(1, now_ms - options_.ttl_seconds * 1000);
    rc = purge_expired_.Step();
    purge_expired_.Reset();
    if (rc != SQLITE_DONE) return rc;
    *evicted += sqlite3_changes(connection_.db());
  }
  for (const RowToWrite& row : rows) {
    rc = WriteRow(row, evicted);
    if (rc != SQLITE_OK) return rc;
  }
  return SQLITE_OK;
}

// Evicts least-recently-used rows until the row fits under max_bytes (and
// at least extra_free bytes are freed), then upserts it.
int CacheWriter::WriteRow(const RowToWrite& row, uint64_t* evicted) {
  const std::string& key = row.value->key;
  int64_t total = 0;
  int rc = ReadTotal(&total);
  if (rc != SQLITE_OK) return rc;
  int64_t existing = 0;
  existing_size_.BindText(1, key);
  rc = existing_size_.Step();
  if (rc == SQLITE_ROW) existing = existing_size_.ColumnInt(0);
  existing_size_.Reset();
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) return rc;

  int64_t to_free =
      std::max(total - existing + row.charged - options_.max_bytes, row.extra_free);
  while (to_free > 0) {
    std::vector<std::pair<int64_t, int64_t>> victims;  // (id, size)
    oldest_.BindText(1, key);
    while ((rc = oldest_.Step()) == SQLITE_ROW) {
      victims.emplace_back(oldest_.ColumnInt(0), oldest_.ColumnInt(1));
    }
    oldest_.Reset();
    if (rc != SQLITE_DONE) return rc;
    if (victims.empty()) break;  // only the key itself is left
    for (const auto& [id, size] : victims) {
      if (to_free <= 0) break;
      delete_id_.BindInt(1, id);
      rc = delete_id_.Step();
      delete_id_.Reset();
      if (rc != SQLITE_DONE) return rc;
      to_free -= size;
      ++*evicted;
    }
  }

  const std::string& bytes = row.value->bytes;
  upsert_.BindText(1, key);
  upsert_.BindBlob(2, bytes.data(), bytes.size());
  upsert_.BindBlob(3, row.digest.data(), row.digest.size());
  upsert_.BindInt(4, row.charged);
  upsert_.BindInt(5, row.value->created_ms);
  upsert_.BindInt(6, row.value->used_ms.load(std::memory_order_relaxed));
  rc = upsert_.Step();
  upsert_.Reset();
  return rc == SQLITE_DONE ? SQLITE_OK : rc;
}

}  // namespace balance::storage::internal
