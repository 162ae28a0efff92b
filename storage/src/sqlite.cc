#include "sqlite.h"

#include <sys/statvfs.h>

#include <cerrno>
#include <utility>

#include "storage/errors.h"

namespace furrow::storage {
namespace {

// Less room than one database page plus its WAL frame header: no write can succeed. An I/O
// error then is a full disk even when errno does not say so (posix_fallocate, used to grow
// files, returns ENOSPC instead of setting errno).
constexpr unsigned long long kNoRoomBytes = 4096 + 24;

bool FileSystemHasNoRoom(sqlite3* db) {
  const char* file = db != nullptr ? sqlite3_db_filename(db, "main") : nullptr;
  if (file == nullptr || *file == '\0') return false;
  struct statvfs fs {};
  if (statvfs(file, &fs) != 0) return false;
  return static_cast<unsigned long long>(fs.f_bavail) * fs.f_frsize < kNoRoomBytes;
}

}  // namespace

Status SqliteError(sqlite3* db, int rc, std::string_view context) {
  // Read first: later calls may overwrite it.
  const int system_errno = db != nullptr ? sqlite3_system_errno(db) : 0;
  std::string message = "sqlite: " + std::string(context) + ": ";
  message += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  const int primary = rc & 0xff;
  const bool io_failure = primary == SQLITE_IOERR || primary == SQLITE_CANTOPEN;
  if (primary == SQLITE_FULL || (io_failure && (system_errno == ENOSPC || system_errno == EDQUOT ||
                                                FileSystemHasNoRoom(db)))) {
    return Status::ResourceExhausted("disk full: " + message);
  }
  if (primary == SQLITE_IOERR || primary == SQLITE_BUSY || primary == SQLITE_LOCKED) {
    return Status::Unavailable("database temporarily unavailable: " + message);
  }
  return Status::Internal(std::move(message));
}

StatusOr<std::unique_ptr<Connection>> Connection::Open(const ConnectionOptions& options) {
  // NOMUTEX: each connection is used by one thread at a time, so SQLite's own per-connection
  // mutex would only cost time.
  int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX;
  if (options.create) flags |= SQLITE_OPEN_CREATE;
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(options.path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    Status status = SqliteError(db, rc, "opening " + options.path);
    sqlite3_close_v2(db);
    return status;
  }
  std::unique_ptr<Connection> connection(new Connection(db));
  sqlite3_extended_result_codes(db, 1);
  sqlite3_busy_timeout(db, options.busy_timeout_ms);
  std::string pragmas = "PRAGMA foreign_keys = ON; PRAGMA synchronous = ";
  pragmas += options.synchronous_full ? "FULL;" : "NORMAL;";
  if (options.query_only) pragmas += " PRAGMA query_only = ON;";
  if (Status s = connection->Exec(pragmas); !s.ok()) return s;
  return connection;
}

Connection::~Connection() {
  for (auto& [sql, stmt] : cache_) sqlite3_finalize(stmt);
  sqlite3_close_v2(db_);
}

StatusOr<Statement> Connection::Prepare(const std::string& sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) {
    sqlite3_stmt* stmt = nullptr;
    const int rc = sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()),
                                      SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
    if (rc != SQLITE_OK) return Error(rc, "preparing " + sql);
    it = cache_.emplace(sql, stmt).first;
  }
  return Statement(db_, it->second);
}

Status Connection::Exec(const std::string& sql) {
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) return Error(rc, sql.size() > 60 ? sql.substr(0, 60) + "..." : sql);
  return Status::Ok();
}

StatusOr<std::string> Connection::QueryText(const std::string& sql) {
  StatusOr<Statement> stmt = Prepare(sql);
  if (!stmt.ok()) return stmt.status();
  StatusOr<bool> row = stmt->Step();
  if (!row.ok()) return row.status();
  return *row ? stmt->Text(0) : std::string();
}

Statement::~Statement() {
  Reset();
}

void Statement::Reset() {
  if (stmt_ == nullptr) return;
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

Statement& Statement::Bind(int index, int64_t value) {
  sqlite3_bind_int64(stmt_, index, value);
  return *this;
}

Statement& Statement::Bind(int index, double value) {
  sqlite3_bind_double(stmt_, index, value);
  return *this;
}

Statement& Statement::Bind(int index, std::string_view value) {
  sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  return *this;
}

Statement& Statement::BindNull(int index) {
  sqlite3_bind_null(stmt_, index);
  return *this;
}

StatusOr<bool> Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return SqliteError(db_, rc, sqlite3_sql(stmt_));
}

Status Statement::Run() {
  for (;;) {
    StatusOr<bool> row = Step();
    if (!row.ok()) return row.status();
    if (!*row) return Status::Ok();
  }
}

std::string Statement::Text(int column) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  if (text == nullptr) return {};
  return std::string(text, static_cast<size_t>(sqlite3_column_bytes(stmt_, column)));
}

Status Transaction::Begin(Kind kind) {
  StatusOr<Statement> begin =
      connection_.Prepare(kind == Kind::kWrite ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED");
  if (!begin.ok()) return begin.status();
  if (Status s = begin->Run(); !s.ok()) return s;
  open_ = true;
  return Status::Ok();
}

Status Transaction::Commit() {
  StatusOr<Statement> commit = connection_.Prepare("COMMIT");
  if (!commit.ok()) return commit.status();
  if (Status s = commit->Run(); !s.ok()) return s;  // the destructor rolls back
  open_ = false;
  return Status::Ok();
}

Transaction::~Transaction() {
  if (!open_) return;
  // SQLite may already have rolled back on its own (e.g. after SQLITE_FULL).
  if (sqlite3_get_autocommit(connection_.db()) == 0) {
    sqlite3_exec(connection_.db(), "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

}  // namespace furrow::storage
