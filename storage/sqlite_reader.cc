#include "storage/sqlite_reader.h"

namespace balance::storage::internal {

int CacheReader::Open(const std::string& path) {
  Close();
  int rc = connection_.Open(path, Connection::Mode::kReadOnly);
  if (rc != SQLITE_OK) return rc;
  connection_.SetBusyTimeout(0);
  rc = select_.Prepare(connection_.db(),
                       "SELECT value, digest, created_ms, used_ms FROM entries"
                       " WHERE key = ?1");
  if (rc != SQLITE_OK) Close();
  return rc;
}

void CacheReader::Close() {
  select_.Finalize();
  connection_.Close();
}

int CacheReader::Lookup(const std::string& key, StoredRow* row) {
  select_.BindText(1, key);
  const int rc = select_.Step();
  if (rc == SQLITE_ROW) {
    row->value = std::string(select_.ColumnBlob(0));
    row->digest = std::string(select_.ColumnBlob(1));
    row->created_ms = select_.ColumnInt(2);
    row->used_ms = select_.ColumnInt(3);
  }
  // Reset ends the read transaction, so the WAL can be checkpointed past it.
  select_.Reset();
  return rc;
}

}  // namespace balance::storage::internal
