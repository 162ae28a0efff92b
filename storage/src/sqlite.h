// Thin RAII layer over the SQLite C API: a connection with a per-connection cache of prepared
// statements, a borrowed statement that resets itself, a transaction that rolls back unless
// committed, and the mapping of SQLite result codes to furrow::Status.
//
// Contract: a Connection is used by one thread at a time (the store serialises access); nothing
// here throws. Statement handles stay owned by the connection's cache and are finalized when the
// connection closes.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>

#include "engine/status.h"

namespace furrow::storage {

// Classifies as storage/errors.h says: kResourceExhausted for a full disk (SQLITE_FULL, also
// from max_page_count), kUnavailable for busy, locked and other I/O failures, kInternal
// otherwise; the message names `context` and carries sqlite3_errmsg(db).
Status SqliteError(sqlite3* db, int rc, std::string_view context);

struct ConnectionOptions {
  std::string path;
  bool create = false;      // create the file when missing
  bool query_only = false;  // PRAGMA query_only: the read pool never writes
  bool synchronous_full = false;
  int busy_timeout_ms = 5000;
};

class Statement;

class Connection {
 public:
  // Opens the file and applies busy_timeout, foreign_keys=ON, synchronous and query_only. The
  // journal mode is a property of the file and is set once by the store.
  static StatusOr<std::unique_ptr<Connection>> Open(const ConnectionOptions& options);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  sqlite3* db() const { return db_; }
  // The cached prepared statement for `sql` (prepared on first use).
  StatusOr<Statement> Prepare(const std::string& sql);
  // Runs one or more statements without caching them (migrations, pragmas).
  Status Exec(const std::string& sql);
  // The first column of the first row of `sql` as text ("" when there is no row).
  StatusOr<std::string> QueryText(const std::string& sql);
  Status Error(int rc, std::string_view context) const { return SqliteError(db_, rc, context); }

 private:
  explicit Connection(sqlite3* db) : db_(db) {}
  sqlite3* db_;
  std::unordered_map<std::string, sqlite3_stmt*> cache_;
};

// A borrowed cached statement; reset and unbound when it goes out of scope so that the next user
// starts clean and no read transaction is left open by an unfinished SELECT.
class Statement {
 public:
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  Statement(Statement&& other) noexcept : db_(other.db_), stmt_(other.stmt_) {
    other.stmt_ = nullptr;
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& operator=(Statement&&) = delete;
  ~Statement();

  // Parameters are 1-based, as in SQLite. Text is copied (SQLITE_TRANSIENT).
  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<int64_t>(value)); }
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view value);
  Statement& BindNull(int index);

  // Steps once: true when a row is available, false when done, an error otherwise.
  StatusOr<bool> Step();
  // Steps to completion (INSERT, UPDATE, DELETE).
  Status Run();
  void Reset();

  int64_t Int(int column) const { return sqlite3_column_int64(stmt_, column); }
  double Double(int column) const { return sqlite3_column_double(stmt_, column); }
  std::string Text(int column) const;
  bool IsNull(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_;
};

// BEGIN (IMMEDIATE for writers) on construction via Begin(); ROLLBACK on destruction unless
// Commit() succeeded.
class Transaction {
 public:
  enum class Kind { kRead, kWrite };
  explicit Transaction(Connection& connection) : connection_(connection) {}
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  Status Begin(Kind kind);
  Status Commit();

 private:
  Connection& connection_;
  bool open_ = false;
};

}  // namespace furrow::storage
