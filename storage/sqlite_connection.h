// Thin RAII wrappers over the SQLite C API used by the cache: a connection,
// prepared statements, and readable error descriptions. Not thread-safe by
// themselves: each connection is used by one thread at a time (the writer
// thread, or a Get holding it from the reader pool).
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace balance::storage::internal {

/// "database or disk is full (SQLITE_FULL)" for an (extended) result code.
std::string DescribeSqliteError(int rc);

/// True for result codes meaning the file is not a usable database.
inline bool IsCorruption(int rc) {
  const int primary = rc & 0xFF;
  return primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB;
}

/// A prepared statement, reset after every use.
class Statement {
 public:
  Statement() = default;
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  /// Prepares sql on db; returns the SQLite result code.
  int Prepare(sqlite3* db, const char* sql);
  /// Releases the compiled statement (before its connection closes).
  void Finalize();

  void BindText(int index, std::string_view text);
  void BindBlob(int index, const void* data, size_t size);
  void BindInt(int index, int64_t value);
  /// sqlite3_step; SQLITE_ROW, SQLITE_DONE or an error code.
  int Step();
  /// Resets and clears bindings; safe to call at any time.
  void Reset();

  int64_t ColumnInt(int column) const;
  std::string_view ColumnBlob(int column) const;

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

/// An open SQLite connection; closes on destruction.
class Connection {
 public:
  Connection() = default;
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  enum class Mode { kReadWriteCreate, kReadOnly };
  /// Opens path (kReadWriteCreate creates it); returns the result code. On
  /// failure the connection stays closed.
  int Open(const std::string& path, Mode mode = Mode::kReadWriteCreate);
  void Close();
  bool is_open() const { return db_ != nullptr; }
  sqlite3* db() const { return db_; }

  /// Runs one or more statements without results.
  int Exec(const char* sql);
  /// Runs a single-integer query such as "PRAGMA user_version".
  int QueryInt(const char* sql, int64_t* value);
  void SetBusyTimeout(int ms);
  bool IsReadOnly() const;

 private:
  sqlite3* db_ = nullptr;
};

}  // namespace balance::storage::internal
