#include <openssl/evp.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <system_error>
#include <type_traits>
#include <utility>

#include "schema.h"
#include "sqlite_store.h"

namespace furrow::storage {
namespace {

Status FailedPrecondition(std::string message) {
  return Status(StatusCode::kFailedPrecondition, std::move(message));
}

// Hex of the first 8 bytes of SHA-256 over the parts, each preceded by its length so that
// moving bytes from one part to the next changes the hash.
std::string Etag(std::initializer_list<std::string_view> parts) {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  for (std::string_view part : parts) {
    const uint64_t size = part.size();
    EVP_DigestUpdate(ctx, &size, sizeof size);
    EVP_DigestUpdate(ctx, part.data(), part.size());
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int digest_size = 0;
  EVP_DigestFinal_ex(ctx, digest, &digest_size);
  EVP_MD_CTX_free(ctx);
  static const char kHex[] = "0123456789abcdef";
  std::string hex;
  for (int i = 0; i < 8; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xf];
  }
  return hex;
}

std::string FieldEtag(const FieldRecord& f) {
  return Etag({f.name, f.field_json, f.geojson, f.projection, f.source});
}

// Covers everything a mission read serves that can change: the status and robot (and so the
// update time) besides the planner's document.
std::string MissionEtag(const MissionRecord& m) {
  return Etag(
      {m.document, MissionStatusName(m.status), m.robot_id, std::to_string(m.updated_unix_ms)});
}

Status CheckLimit(int limit) {
  if (limit < 1) return Status::InvalidArgument("limit must be at least 1");
  return Status::Ok();
}

const char kFieldColumns[] =
    "id, name, field_json, geojson, projection, etag, created_unix_ms, source";
FieldRecord FieldFromRow(const Statement& row) {
  FieldRecord f;
  f.id = row.Int(0);
  f.name = row.Text(1);
  f.field_json = row.Text(2);
  f.geojson = row.Text(3);
  f.projection = row.Text(4);
  f.etag = row.Text(5);
  f.created_unix_ms = row.Int(6);
  f.source = row.Text(7);
  return f;
}

// A stored status column; kInternal naming the row (`what`, "mission 3") when it is unknown.
StatusOr<MissionStatus> StoredStatus(const std::string& status, const std::string& what) {
  const std::optional<MissionStatus> parsed = ParseMissionStatus(status);
  if (!parsed) return Status::Internal(what + ": stored status '" + status + "' is unknown");
  return *parsed;
}

// The current run is the latest one, found through runs_by_mission.
const char kMissionColumns[] =
    "id, field_id, status, robot_id, request_json, document, etag, created_unix_ms, "
    "updated_unix_ms, (SELECT coalesce(max(r.id), 0) FROM runs r WHERE r.mission_id = "
    "missions.id)";
StatusOr<MissionRecord> MissionFromRow(const Statement& row) {
  MissionRecord m;
  m.id = row.Int(0);
  m.field_id = row.Int(1);
  StatusOr<MissionStatus> status = StoredStatus(row.Text(2), "mission " + std::to_string(m.id));
  if (!status.ok()) return status.status();
  m.status = *status;
  m.robot_id = row.Text(3);
  m.request_json = row.Text(4);
  m.document = row.Text(5);
  m.etag = row.Text(6);
  m.created_unix_ms = row.Int(7);
  m.updated_unix_ms = row.Int(8);
  m.current_run_id = row.Int(9);
  return m;
}

const char kRunColumns[] =
    "id, mission_id, robot_id, status, created_unix_ms, coalesce(started_unix_ms, 0), "
    "coalesce(ended_unix_ms, 0), start_s_m, coalesce(resumed_from_run_id, 0), sample_count, "
    "coalesce(report_json, ''), confirmed_s_m";
StatusOr<RunRecord> RunFromRow(const Statement& row) {
  RunRecord r;
  r.id = row.Int(0);
  r.mission_id = row.Int(1);
  r.robot_id = row.Text(2);
  StatusOr<MissionStatus> status = StoredStatus(row.Text(3), "run " + std::to_string(r.id));
  if (!status.ok()) return status.status();
  r.status = *status;
  r.created_unix_ms = row.Int(4);
  r.started_unix_ms = row.Int(5);
  r.ended_unix_ms = row.Int(6);
  r.start_s_m = row.Double(7);
  r.resumed_from_run_id = row.Int(8);
  r.sample_count = row.Int(9);
  r.report_json = row.Text(10);
  if (!row.IsNull(11)) r.confirmed_s_m = row.Double(11);
  if (!r.report_json.empty()) r.report_etag = Etag({r.report_json});
  return r;
}

const char kRobotColumns[] = "id, name, last_seen_unix_ms, state_json";
RobotRecord RobotFromRow(const Statement& row) {
  return RobotRecord{row.Text(0), row.Text(1), row.Int(2), row.Text(3)};
}

const char kTokenColumns[] = "id, name, role, hash, created_unix_ms";
StatusOr<TokenRecord> TokenFromRow(const Statement& row) {
  TokenRecord t;
  t.id = row.Int(0);
  t.name = row.Text(1);
  const std::optional<Role> role = ParseRole(row.Text(2));
  if (!role) return Status::Internal("token " + std::to_string(t.id) + ": stored role is unknown");
  t.role = *role;
  t.hash = row.Text(3);
  t.created_unix_ms = row.Int(4);
  return t;
}

const char kSessionColumns[] =
    "s.hash, s.token_id, t.role, s.created_unix_ms, s.expires_unix_ms "
    "FROM sessions s JOIN api_tokens t ON t.id = s.token_id";
StatusOr<SessionRecord> SessionFromRow(const Statement& row) {
  SessionRecord s;
  s.hash = row.Text(0);
  s.token_id = row.Int(1);
  const std::optional<Role> role = ParseRole(row.Text(2));
  if (!role)
    return Status::Internal("token " + std::to_string(s.token_id) + ": stored role is unknown");
  s.role = *role;
  s.created_unix_ms = row.Int(3);
  s.expires_unix_ms = row.Int(4);
  return s;
}

// Collects every row of a prepared, bound statement through `convert`.
template <typename T, typename Convert>
StatusOr<std::vector<T>> CollectRows(Statement& stmt, Convert convert) {
  std::vector<T> rows;
  for (;;) {
    StatusOr<bool> row = stmt.Step();
    if (!row.ok()) return row.status();
    if (!*row) return rows;
    if constexpr (std::is_same_v<decltype(convert(stmt)), T>) {
      rows.push_back(convert(stmt));
    } else {
      auto value = convert(stmt);
      if (!value.ok()) return value.status();
      rows.push_back(std::move(*value));
    }
  }
}

// The single row of a bound statement through `convert`, or kNotFound naming `what`.
template <typename T, typename Convert>
StatusOr<T> OneRow(Statement& stmt, Convert convert, const std::string& what) {
  StatusOr<bool> row = stmt.Step();
  if (!row.ok()) return row.status();
  if (!*row) return Status::NotFound(what + " not found");
  return convert(stmt);
}

StatusOr<bool> Exists(Connection& c, const std::string& sql, int64_t id) {
  StatusOr<Statement> stmt = c.Prepare(sql);
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, id);
  return stmt->Step();
}

StatusOr<std::optional<InsertOutcome>> FindClaim(Connection& c, std::string_view scope,
                                                 std::string_view key) {
  StatusOr<Statement> stmt = c.Prepare(
      "SELECT coalesce(field_id, mission_id), request_hash FROM idempotency_keys "
      "WHERE scope = ?1 AND key = ?2");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, scope).Bind(2, key);
  StatusOr<bool> row = stmt->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<InsertOutcome>();
  return std::optional<InsertOutcome>(InsertOutcome{stmt->Int(0), true, stmt->Text(1)});
}

// Stores the claim for the resource just inserted (column "field_id" or "mission_id").
Status StoreClaim(Connection& c, const IdempotencyClaim& claim, const char* column, int64_t id,
                  int64_t now_unix_ms) {
  StatusOr<Statement> stmt =
      c.Prepare(std::string("INSERT INTO idempotency_keys (scope, key, ") + column +
                ", request_hash, created_unix_ms) VALUES (?1, ?2, ?3, ?4, "
                "?5)");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, claim.scope)
      .Bind(2, claim.key)
      .Bind(3, id)
      .Bind(4, claim.request_hash)
      .Bind(5, now_unix_ms);
  return stmt->Run();
}

StatusOr<MissionRecord> LoadMission(Connection& c, int64_t id) {
  StatusOr<Statement> stmt =
      c.Prepare(std::string("SELECT ") + kMissionColumns + " FROM missions WHERE id = ?1");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, id);
  return OneRow<MissionRecord>(*stmt, MissionFromRow, "mission " + std::to_string(id));
}

Status RequireMission(Connection& c, int64_t id) {
  StatusOr<bool> found = Exists(c, "SELECT 1 FROM missions WHERE id = ?1", id);
  if (!found.ok()) return found.status();
  if (!*found) return Status::NotFound("mission " + std::to_string(id) + " not found");
  return Status::Ok();
}

StatusOr<RunRecord> LoadRun(Connection& c, int64_t id) {
  StatusOr<Statement> stmt =
      c.Prepare(std::string("SELECT ") + kRunColumns + " FROM runs WHERE id = ?1");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, id);
  return OneRow<RunRecord>(*stmt, RunFromRow, "run " + std::to_string(id));
}

// Writes the run's new status with its start and end times.
Status MoveRun(Connection& c, const RunRecord& run, MissionStatus to, int64_t now_unix_ms) {
  if (to == run.status) return Status::Ok();
  StatusOr<Statement> stmt = c.Prepare(
      "UPDATE runs SET status = ?2, started_unix_ms = coalesce(started_unix_ms, ?3), "
      "ended_unix_ms = ?4 WHERE id = ?1");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, run.id).Bind(2, MissionStatusName(to));
  if (to == MissionStatus::kRunning) {
    stmt->Bind(3, now_unix_ms);
  } else {
    stmt->BindNull(3);
  }
  if (IsEnded(to)) {
    stmt->Bind(4, now_unix_ms);
  } else {
    stmt->BindNull(4);
  }
  return stmt->Run();
}

// Moves the mission, and its current run with it (see UpdateMissionStatus).
StatusOr<MissionRecord> MoveMission(Connection& c, MissionRecord m, MissionStatus to,
                                    std::string_view robot_id, int64_t now_unix_ms) {
  if (!IsAllowedTransition(m.status, to)) {
    return FailedPrecondition("mission " + std::to_string(m.id) + " cannot go from " +
                              MissionStatusName(m.status) + " to " + MissionStatusName(to));
  }
  if (m.current_run_id != 0) {
    StatusOr<RunRecord> run = LoadRun(c, m.current_run_id);
    if (!run.ok()) return run.status();
    if (Status s = MoveRun(c, *run, to, now_unix_ms); !s.ok()) return s;
  }
  const std::string new_robot_id = robot_id.empty() ? m.robot_id : std::string(robot_id);
  // A repeated update changes nothing, not even the update time or the ETag.
  if (to == m.status && new_robot_id == m.robot_id) return m;
  m.status = to;
  m.robot_id = new_robot_id;
  m.updated_unix_ms = now_unix_ms;
  m.etag = MissionEtag(m);
  StatusOr<Statement> stmt = c.Prepare(
      "UPDATE missions SET status = ?2, robot_id = ?3, etag = ?4, updated_unix_ms = ?5 "
      "WHERE id = ?1");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, m.id)
      .Bind(2, MissionStatusName(m.status))
      .Bind(3, m.robot_id)
      .Bind(4, m.etag)
      .Bind(5, m.updated_unix_ms);
  if (Status s = stmt->Run(); !s.ok()) return s;
  return m;
}

// Dispatches the mission: a new run, which becomes its current one, and the mission's move.
StatusOr<RunRecord> StartRun(Connection& c, const MissionRecord& m, const RunStart& start,
                             int64_t now_unix_ms) {
  if (m.status != MissionStatus::kPlanned && m.status != MissionStatus::kAborted &&
      m.status != MissionStatus::kCancelled) {
    return FailedPrecondition("mission " + std::to_string(m.id) + " is " +
                              MissionStatusName(m.status) +
                              "; only planned, aborted or cancelled missions can be dispatched");
  }
  if (start.resumed_from_run_id != 0) {
    StatusOr<RunRecord> from = LoadRun(c, start.resumed_from_run_id);
    if (!from.ok() || from->mission_id != m.id) {
      return Status::InvalidArgument("run " + std::to_string(start.resumed_from_run_id) +
                                     " is not a run of mission " + std::to_string(m.id));
    }
  }
  StatusOr<Statement> stmt = c.Prepare(
      "INSERT INTO runs (mission_id, robot_id, status, created_unix_ms, start_s_m, "
      "resumed_from_run_id) VALUES (?1, ?2, 'dispatched', ?3, ?4, ?5)");
  if (!stmt.ok()) return stmt.status();
  const std::string& robot_id = start.robot_id.empty() ? m.robot_id : start.robot_id;
  stmt->Bind(1, m.id).Bind(2, robot_id).Bind(3, now_unix_ms).Bind(4, start.start_s_m);
  if (start.resumed_from_run_id != 0) {
    stmt->Bind(5, start.resumed_from_run_id);
  } else {
    stmt->BindNull(5);
  }
  if (Status s = stmt->Run(); !s.ok()) return s;
  const int64_t run_id = sqlite3_last_insert_rowid(c.db());
  MissionRecord moved = m;
  moved.current_run_id = run_id;  // already dispatched: MoveMission leaves it as it is
  StatusOr<MissionRecord> mission =
      MoveMission(c, moved, MissionStatus::kDispatched, start.robot_id, now_unix_ms);
  if (!mission.ok()) return mission.status();
  return LoadRun(c, run_id);
}

int64_t FileSizeOrZero(const std::string& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  return error ? 0 : static_cast<int64_t>(size);
}

}  // namespace

StatusOr<std::unique_ptr<Store>> Store::Open(const StoreOptions& options) {
  StatusOr<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(options);
  if (!store.ok()) return store.status();
  return std::unique_ptr<Store>(std::move(*store));
}

StatusOr<std::unique_ptr<SqliteStore>> SqliteStore::Create(const StoreOptions& options) {
  if (options.path.empty()) return Status::InvalidArgument("the database path is empty");
  if (options.read_connections < 1) {
    return Status::InvalidArgument("read_connections must be at least 1");
  }
  if (options.telemetry_batch_rows < 1 || options.telemetry_flush_interval_ms < 0) {
    return Status::InvalidArgument(
        "telemetry_batch_rows must be at least 1 and telemetry_flush_interval_ms not negative");
  }
  if (!options.now_unix_ms) return Status::InvalidArgument("now_unix_ms is empty");

  ConnectionOptions connection_options{options.path, true, false, options.synchronous_full,
                                       options.busy_timeout_ms};
  StatusOr<std::unique_ptr<Connection>> writer = Connection::Open(connection_options);
  if (!writer.ok()) return writer.status();
  // WAL is a property of the file: set once, it holds for every connection and later opens.
  StatusOr<std::string> mode = (*writer)->QueryText("PRAGMA journal_mode = WAL");
  if (!mode.ok()) return mode.status();
  if (*mode != "wal") {
    return Status::Internal("sqlite: " + options.path + ": cannot use WAL (journal mode " + *mode +
                            ")");
  }
  StatusOr<int> version = Migrate(**writer);
  if (!version.ok()) return version.status();

  connection_options.create = false;
  StatusOr<std::unique_ptr<Connection>> telemetry = Connection::Open(connection_options);
  if (!telemetry.ok()) return telemetry.status();
  connection_options.query_only = true;
  std::vector<std::unique_ptr<Connection>> readers;
  for (int i = 0; i < options.read_connections; ++i) {
    StatusOr<std::unique_ptr<Connection>> reader = Connection::Open(connection_options);
    if (!reader.ok()) return reader.status();
    readers.push_back(std::move(*reader));
  }
  auto telemetry_writer = std::make_unique<SqliteTelemetryWriter>(
      std::move(*telemetry), options.telemetry_batch_rows, options.telemetry_flush_interval_ms);
  return std::unique_ptr<SqliteStore>(new SqliteStore(
      options, *version, std::move(*writer), std::move(readers), std::move(telemetry_writer)));
}

SqliteStore::SqliteStore(const StoreOptions& options, int schema_version,
                         std::unique_ptr<Connection> writer,
                         std::vector<std::unique_ptr<Connection>> readers,
                         std::unique_ptr<SqliteTelemetryWriter> telemetry)
    : options_(options),
      schema_version_(schema_version),
      writer_(std::move(writer)),
      readers_(std::move(readers)),
      telemetry_(std::move(telemetry)) {
  for (const auto& reader : readers_) free_readers_.push_back(reader.get());
}

template <typename Fn>
auto SqliteStore::Write(Fn&& fn) -> decltype(fn(std::declval<Connection&>())) {
  std::lock_guard<std::mutex> lock(write_mu_);
  Transaction tx(*writer_);
  if (Status s = tx.Begin(Transaction::Kind::kWrite); !s.ok()) return s;
  auto result = fn(*writer_);
  if (!result.ok()) return result;
  if (Status s = tx.Commit(); !s.ok()) return s;
  return result;
}

template <typename Fn>
auto SqliteStore::Read(Fn&& fn) -> decltype(fn(std::declval<Connection&>())) {
  Connection* reader = LeaseReader();
  struct Return {
    SqliteStore* store;
    Connection* reader;
    ~Return() { store->ReturnReader(reader); }
  } give_back{this, reader};
  Transaction tx(*reader);
  if (Status s = tx.Begin(Transaction::Kind::kRead); !s.ok()) return s;
  auto result = fn(*reader);
  if (!result.ok()) return result;
  if (Status s = tx.Commit(); !s.ok()) return s;
  return result;
}

Connection* SqliteStore::LeaseReader() {
  std::unique_lock<std::mutex> lock(readers_mu_);
  reader_free_cv_.wait(lock, [&] { return !free_readers_.empty(); });
  Connection* reader = free_readers_.back();
  free_readers_.pop_back();
  return reader;
}

void SqliteStore::ReturnReader(Connection* reader) {
  {
    std::lock_guard<std::mutex> lock(readers_mu_);
    free_readers_.push_back(reader);
  }
  reader_free_cv_.notify_one();
}

StatusOr<std::vector<std::string>> SqliteStore::PragmaOnEachConnection(const std::string& name) {
  const std::string sql = "PRAGMA " + name;
  std::vector<std::string> values;
  {
    std::lock_guard<std::mutex> lock(write_mu_);
    StatusOr<std::string> value = writer_->QueryText(sql);
    if (!value.ok()) return value.status();
    values.push_back(*value);
  }
  StatusOr<std::string> value = telemetry_->QueryText(sql);
  if (!value.ok()) return value.status();
  values.push_back(*value);
  std::unique_lock<std::mutex> lock(readers_mu_);
  reader_free_cv_.wait(lock, [&] { return free_readers_.size() == readers_.size(); });
  for (const auto& reader : readers_) {
    StatusOr<std::string> reader_value = reader->QueryText(sql);
    if (!reader_value.ok()) return reader_value.status();
    values.push_back(*reader_value);
  }
  return values;
}

int64_t SqliteStore::DatabaseSizeBytes() const {
  return FileSizeOrZero(options_.path) + FileSizeOrZero(options_.path + "-wal");
}

Status SqliteStore::Backup(const std::string& path) {
  std::error_code error;
  if (std::filesystem::exists(path, error)) {
    return FailedPrecondition("backup target " + path + " exists; choose a new file");
  }
  Connection* reader = LeaseReader();
  sqlite3* target = nullptr;
  int rc =
      sqlite3_open_v2(path.c_str(), &target,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  Status status;
  if (rc == SQLITE_OK) {
    // One step over all pages: the copy is a single snapshot of the source (a read
    // transaction), while writers go on appending to the WAL.
    sqlite3_backup* backup = sqlite3_backup_init(target, "main", reader->db(), "main");
    if (backup == nullptr) {
      rc = sqlite3_errcode(target);
    } else {
      rc = sqlite3_backup_step(backup, -1);
      const int finish_rc = sqlite3_backup_finish(backup);
      rc = rc == SQLITE_DONE ? finish_rc : rc;
    }
  }
  if (rc != SQLITE_OK) status = SqliteError(target, rc, "backup to " + path);
  sqlite3_close_v2(target);
  ReturnReader(reader);
  if (!status.ok()) std::filesystem::remove(path, error);
  return status;
}

StatusOr<InsertOutcome> SqliteStore::InsertField(FieldRecord record,
                                                 const IdempotencyClaim* claim) {
  std::vector<FieldRecord> records;
  records.push_back(std::move(record));
  return InsertFields(std::move(records), claim);
}

StatusOr<InsertOutcome> SqliteStore::InsertFields(std::vector<FieldRecord> records,
                                                  const IdempotencyClaim* claim) {
  if (records.empty()) return Status::InvalidArgument("no field to insert");
  return Write([&](Connection& c) -> StatusOr<InsertOutcome> {
    if (claim != nullptr) {
      StatusOr<std::optional<InsertOutcome>> stored = FindClaim(c, claim->scope, claim->key);
      if (!stored.ok()) return stored.status();
      if (*stored) return **stored;
    }
    const int64_t now = options_.now_unix_ms();
    StatusOr<Statement> stmt = c.Prepare(
        "INSERT INTO fields (name, field_json, geojson, projection, source, etag, "
        "created_unix_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    if (!stmt.ok()) return stmt.status();
    int64_t first_id = 0;
    for (std::size_t i = 0; i < records.size(); ++i) {
      const FieldRecord& record = records[i];
      stmt->Reset();
      stmt->Bind(1, record.name)
          .Bind(2, record.field_json)
          .Bind(3, record.geojson)
          .Bind(4, record.projection)
          .Bind(5, record.source)
          .Bind(6, FieldEtag(record))
          .Bind(7, now);
      if (Status s = stmt->Run(); !s.ok()) return s;
      const int64_t id = sqlite3_last_insert_rowid(c.db());
      if (i == 0) first_id = id;
      // AUTOINCREMENT hands out max + 1 and the write lock keeps others out, so the ids follow
      // each other; checked, since callers find the batch by its first id and its size.
      if (id != first_id + static_cast<int64_t>(i)) {
        return Status::Internal("field ids of one batch are not consecutive");
      }
    }
    if (claim != nullptr) {
      if (Status s = StoreClaim(c, *claim, "field_id", first_id, now); !s.ok()) return s;
    }
    return InsertOutcome{first_id, false, ""};
  });
}

StatusOr<FieldRecord> SqliteStore::GetField(int64_t id) {
  return Read([&](Connection& c) -> StatusOr<FieldRecord> {
    StatusOr<Statement> stmt =
        c.Prepare(std::string("SELECT ") + kFieldColumns + " FROM fields WHERE id = ?1");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, id);
    return OneRow<FieldRecord>(*stmt, FieldFromRow, "field " + std::to_string(id));
  });
}

StatusOr<std::vector<FieldRecord>> SqliteStore::ListFields(const ListQuery& query) {
  if (Status s = CheckLimit(query.limit); !s.ok()) return s;
  return Read([&](Connection& c) -> StatusOr<std::vector<FieldRecord>> {
    StatusOr<Statement> stmt = c.Prepare(std::string("SELECT ") + kFieldColumns +
                                         " FROM fields WHERE id > ?1 ORDER BY id LIMIT ?2");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, query.after_id).Bind(2, query.limit);
    return CollectRows<FieldRecord>(*stmt, FieldFromRow);
  });
}

Status SqliteStore::DeleteField(int64_t id) {
  return Write([&](Connection& c) -> Status {
    StatusOr<bool> found = Exists(c, "SELECT 1 FROM fields WHERE id = ?1", id);
    if (!found.ok()) return found.status();
    if (!*found) return Status::NotFound("field " + std::to_string(id) + " not found");
    StatusOr<Statement> active = c.Prepare(
        "SELECT id, status FROM missions WHERE field_id = ?1 AND status IN ('dispatched', "
        "'accepted', 'running') ORDER BY id LIMIT 1");
    if (!active.ok()) return active.status();
    active->Bind(1, id);
    StatusOr<bool> row = active->Step();
    if (!row.ok()) return row.status();
    if (*row) {
      return FailedPrecondition("field " + std::to_string(id) + " has an active mission (" +
                                std::to_string(active->Int(0)) + ", " + active->Text(1) +
                                "); abort or finish it first");
    }
    // Missions, their telemetry and the idempotency keys of both go by ON DELETE CASCADE.
    StatusOr<Statement> remove = c.Prepare("DELETE FROM fields WHERE id = ?1");
    if (!remove.ok()) return remove.status();
    remove->Bind(1, id);
    return remove->Run();
  });
}

StatusOr<InsertOutcome> SqliteStore::InsertMission(MissionRecord record,
                                                   const IdempotencyClaim* claim) {
  return Write([&](Connection& c) -> StatusOr<InsertOutcome> {
    if (claim != nullptr) {
      StatusOr<std::optional<InsertOutcome>> stored = FindClaim(c, claim->scope, claim->key);
      if (!stored.ok()) return stored.status();
      if (*stored) return **stored;
    }
    StatusOr<bool> field = Exists(c, "SELECT 1 FROM fields WHERE id = ?1", record.field_id);
    if (!field.ok()) return field.status();
    if (!*field) return Status::NotFound("field " + std::to_string(record.field_id) + " not found");
    record.created_unix_ms = record.updated_unix_ms = options_.now_unix_ms();
    StatusOr<Statement> stmt = c.Prepare(
        "INSERT INTO missions (field_id, status, robot_id, request_json, document, etag, "
        "created_unix_ms, updated_unix_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, record.field_id)
        .Bind(2, MissionStatusName(record.status))
        .Bind(3, record.robot_id)
        .Bind(4, record.request_json)
        .Bind(5, record.document)
        .Bind(6, MissionEtag(record))
        .Bind(7, record.created_unix_ms)
        .Bind(8, record.updated_unix_ms);
    if (Status s = stmt->Run(); !s.ok()) return s;
    const int64_t id = sqlite3_last_insert_rowid(c.db());
    if (claim != nullptr) {
      if (Status s = StoreClaim(c, *claim, "mission_id", id, record.created_unix_ms); !s.ok()) {
        return s;
      }
    }
    return InsertOutcome{id, false, ""};
  });
}

StatusOr<MissionRecord> SqliteStore::GetMission(int64_t id) {
  return Read([&](Connection& c) { return LoadMission(c, id); });
}

StatusOr<std::vector<MissionRecord>> SqliteStore::ListMissions(const MissionFilter& filter,
                                                               const ListQuery& query) {
  if (Status s = CheckLimit(query.limit); !s.ok()) return s;
  // One statement per filter combination (four, each cached) so that each can use its index.
  std::string sql = std::string("SELECT ") + kMissionColumns + " FROM missions WHERE id > ?1";
  if (filter.field_id) sql += " AND field_id = ?3";
  if (filter.status) sql += " AND status = ?4";
  sql += " ORDER BY id LIMIT ?2";
  return Read([&](Connection& c) -> StatusOr<std::vector<MissionRecord>> {
    StatusOr<Statement> stmt = c.Prepare(sql);
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, query.after_id).Bind(2, query.limit);
    if (filter.field_id) stmt->Bind(3, *filter.field_id);
    if (filter.status) stmt->Bind(4, MissionStatusName(*filter.status));
    return CollectRows<MissionRecord>(*stmt, MissionFromRow);
  });
}

StatusOr<MissionRecord> SqliteStore::UpdateMissionStatus(int64_t id, MissionStatus to,
                                                         std::string_view robot_id) {
  return Write([&](Connection& c) -> StatusOr<MissionRecord> {
    StatusOr<MissionRecord> mission = LoadMission(c, id);
    if (!mission.ok()) return mission;
    const int64_t now = options_.now_unix_ms();
    if (to == MissionStatus::kDispatched && mission->status != MissionStatus::kDispatched) {
      StatusOr<RunRecord> run = StartRun(c, *mission, RunStart{std::string(robot_id)}, now);
      if (!run.ok()) return run.status();
      return LoadMission(c, id);
    }
    return MoveMission(c, std::move(*mission), to, robot_id, now);
  });
}

StatusOr<RunRecord> SqliteStore::CreateRun(int64_t mission_id, const RunStart& start) {
  return Write([&](Connection& c) -> StatusOr<RunRecord> {
    StatusOr<MissionRecord> mission = LoadMission(c, mission_id);
    if (!mission.ok()) return mission.status();
    return StartRun(c, *mission, start, options_.now_unix_ms());
  });
}

StatusOr<RunRecord> SqliteStore::GetRun(int64_t run_id) {
  return Read([&](Connection& c) { return LoadRun(c, run_id); });
}

StatusOr<std::vector<RunRecord>> SqliteStore::ListRuns(int64_t mission_id) {
  return Read([&](Connection& c) -> StatusOr<std::vector<RunRecord>> {
    if (Status s = RequireMission(c, mission_id); !s.ok()) return s;
    StatusOr<Statement> stmt = c.Prepare(std::string("SELECT ") + kRunColumns +
                                         " FROM runs WHERE mission_id = ?1 ORDER BY id");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, mission_id);
    return CollectRows<RunRecord>(*stmt, RunFromRow);
  });
}

StatusOr<RunRecord> SqliteStore::UpdateRunStatus(int64_t run_id, MissionStatus to) {
  return Write([&](Connection& c) -> StatusOr<RunRecord> {
    StatusOr<RunRecord> run = LoadRun(c, run_id);
    if (!run.ok()) return run;
    const bool dispatched_again =
        to == MissionStatus::kDispatched && run->status != MissionStatus::kDispatched;
    if (dispatched_again || !IsAllowedTransition(run->status, to)) {
      return FailedPrecondition("run " + std::to_string(run_id) + " cannot go from " +
                                MissionStatusName(run->status) + " to " + MissionStatusName(to));
    }
    StatusOr<MissionRecord> mission = LoadMission(c, run->mission_id);
    if (!mission.ok()) return mission.status();
    const int64_t now = options_.now_unix_ms();
    if (mission->current_run_id == run_id) {
      StatusOr<MissionRecord> moved = MoveMission(c, std::move(*mission), to, "", now);
      if (!moved.ok()) return moved.status();
    } else if (Status s = MoveRun(c, *run, to, now); !s.ok()) {
      return s;
    }
    return LoadRun(c, run_id);
  });
}

Status SqliteStore::SetRunReport(int64_t run_id, std::string report_json,
                                 int64_t covered_sample_count) {
  return Write([&](Connection& c) -> Status {
    StatusOr<Statement> stmt =
        c.Prepare("UPDATE runs SET report_json = ?2 WHERE id = ?1 AND sample_count = ?3");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, run_id).Bind(2, report_json).Bind(3, covered_sample_count);
    if (Status s = stmt->Run(); !s.ok()) return s;
    if (sqlite3_changes(c.db()) > 0) return Status::Ok();
    StatusOr<bool> found = Exists(c, "SELECT 1 FROM runs WHERE id = ?1", run_id);
    if (!found.ok()) return found.status();
    if (!*found) return Status::NotFound("run " + std::to_string(run_id) + " not found");
    return FailedPrecondition("run " + std::to_string(run_id) +
                              " gained samples since the report was computed");
  });
}

StatusOr<std::optional<InsertOutcome>> SqliteStore::LookupIdempotency(std::string_view scope,
                                                                      std::string_view key) {
  return Read([&](Connection& c) { return FindClaim(c, scope, key); });
}

Status SqliteStore::UpsertRobot(const RobotRecord& record) {
  if (record.id.empty()) return Status::InvalidArgument("robot id is empty");
  return Write([&](Connection& c) -> Status {
    StatusOr<Statement> stmt = c.Prepare(
        "INSERT INTO robots (id, name, last_seen_unix_ms, state_json) VALUES (?1, ?2, ?3, ?4) "
        "ON CONFLICT (id) DO UPDATE SET name = excluded.name, "
        "last_seen_unix_ms = excluded.last_seen_unix_ms, state_json = excluded.state_json");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, record.id)
        .Bind(2, record.name)
        .Bind(3, record.last_seen_unix_ms)
        .Bind(4, record.state_json);
    return stmt->Run();
  });
}

StatusOr<RobotRecord> SqliteStore::GetRobot(std::string_view id) {
  return Read([&](Connection& c) -> StatusOr<RobotRecord> {
    StatusOr<Statement> stmt =
        c.Prepare(std::string("SELECT ") + kRobotColumns + " FROM robots WHERE id = ?1");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, id);
    return OneRow<RobotRecord>(*stmt, RobotFromRow, "robot '" + std::string(id) + "'");
  });
}

StatusOr<std::vector<RobotRecord>> SqliteStore::ListRobots() {
  return Read([&](Connection& c) -> StatusOr<std::vector<RobotRecord>> {
    StatusOr<Statement> stmt =
        c.Prepare(std::string("SELECT ") + kRobotColumns + " FROM robots ORDER BY id");
    if (!stmt.ok()) return stmt.status();
    return CollectRows<RobotRecord>(*stmt, RobotFromRow);
  });
}

StatusOr<TokenRecord> SqliteStore::InsertToken(std::string name, Role role, std::string hash) {
  return Write([&](Connection& c) -> StatusOr<TokenRecord> {
    StatusOr<Statement> taken = c.Prepare("SELECT 1 FROM api_tokens WHERE hash = ?1");
    if (!taken.ok()) return taken.status();
    taken->Bind(1, hash);
    StatusOr<bool> row = taken->Step();
    if (!row.ok()) return row.status();
    if (*row) return FailedPrecondition("a token with this hash exists");
    TokenRecord t{0, std::move(name), role, std::move(hash), options_.now_unix_ms()};
    StatusOr<Statement> stmt = c.Prepare(
        "INSERT INTO api_tokens (name, role, hash, created_unix_ms) VALUES (?1, ?2, ?3, ?4)");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, t.name).Bind(2, RoleName(t.role)).Bind(3, t.hash).Bind(4, t.created_unix_ms);
    if (Status s = stmt->Run(); !s.ok()) return s;
    t.id = sqlite3_last_insert_rowid(c.db());
    return t;
  });
}

StatusOr<TokenRecord> SqliteStore::FindTokenByHash(std::string_view hash) {
  return Read([&](Connection& c) -> StatusOr<TokenRecord> {
    StatusOr<Statement> stmt =
        c.Prepare(std::string("SELECT ") + kTokenColumns + " FROM api_tokens WHERE hash = ?1");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, hash);
    return OneRow<TokenRecord>(*stmt, TokenFromRow, "token with this hash");
  });
}

StatusOr<std::vector<TokenRecord>> SqliteStore::ListTokens() {
  return Read([&](Connection& c) -> StatusOr<std::vector<TokenRecord>> {
    StatusOr<Statement> stmt =
        c.Prepare(std::string("SELECT ") + kTokenColumns + " FROM api_tokens ORDER BY id");
    if (!stmt.ok()) return stmt.status();
    return CollectRows<TokenRecord>(*stmt, TokenFromRow);
  });
}

Status SqliteStore::DeleteToken(int64_t id) {
  return Write([&](Connection& c) -> Status {
    StatusOr<Statement> stmt = c.Prepare("DELETE FROM api_tokens WHERE id = ?1");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, id);
    if (Status s = stmt->Run(); !s.ok()) return s;
    if (sqlite3_changes(c.db()) == 0) {
      return Status::NotFound("token " + std::to_string(id) + " not found");
    }
    return Status::Ok();
  });
}

StatusOr<int64_t> SqliteStore::CountTokens() {
  return Read([&](Connection& c) -> StatusOr<int64_t> {
    StatusOr<Statement> stmt = c.Prepare("SELECT count(*) FROM api_tokens");
    if (!stmt.ok()) return stmt.status();
    StatusOr<bool> row = stmt->Step();
    if (!row.ok()) return row.status();
    return stmt->Int(0);
  });
}

Status SqliteStore::InsertSession(const SessionRecord& session) {
  return Write([&](Connection& c) -> Status {
    StatusOr<bool> token = Exists(c, "SELECT 1 FROM api_tokens WHERE id = ?1", session.token_id);
    if (!token.ok()) return token.status();
    if (!*token)
      return Status::NotFound("token " + std::to_string(session.token_id) + " not found");
    StatusOr<Statement> expired = c.Prepare("DELETE FROM sessions WHERE expires_unix_ms <= ?1");
    if (!expired.ok()) return expired.status();
    expired->Bind(1, session.created_unix_ms);
    if (Status s = expired->Run(); !s.ok()) return s;
    StatusOr<Statement> taken = c.Prepare("SELECT 1 FROM sessions WHERE hash = ?1");
    if (!taken.ok()) return taken.status();
    taken->Bind(1, session.hash);
    StatusOr<bool> row = taken->Step();
    if (!row.ok()) return row.status();
    if (*row) return FailedPrecondition("a session with this hash exists");
    StatusOr<Statement> stmt = c.Prepare(
        "INSERT INTO sessions (hash, token_id, created_unix_ms, expires_unix_ms) "
        "VALUES (?1, ?2, ?3, ?4)");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, session.hash)
        .Bind(2, session.token_id)
        .Bind(3, session.created_unix_ms)
        .Bind(4, session.expires_unix_ms);
    return stmt->Run();
  });
}

StatusOr<SessionRecord> SqliteStore::FindSessionByHash(std::string_view hash) {
  return Read([&](Connection& c) -> StatusOr<SessionRecord> {
    StatusOr<Statement> stmt =
        c.Prepare(std::string("SELECT ") + kSessionColumns + " WHERE s.hash = ?1");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, hash);
    return OneRow<SessionRecord>(*stmt, SessionFromRow, "session with this hash");
  });
}

Status SqliteStore::DeleteSession(std::string_view hash) {
  return Write([&](Connection& c) -> Status {
    StatusOr<Statement> stmt = c.Prepare("DELETE FROM sessions WHERE hash = ?1");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, hash);
    if (Status s = stmt->Run(); !s.ok()) return s;
    if (sqlite3_changes(c.db()) == 0) return Status::NotFound("session not found");
    return Status::Ok();
  });
}

StatusOr<std::vector<TelemetryRow>> SqliteStore::ReadTelemetry(int64_t run_id,
                                                               const TelemetryQuery& query) {
  if (Status s = CheckLimit(query.limit); !s.ok()) return s;
  if (query.every < 1) return Status::InvalidArgument("every must be at least 1");
  return Read([&](Connection& c) -> StatusOr<std::vector<TelemetryRow>> {
    StatusOr<RunRecord> run = LoadRun(c, run_id);
    if (!run.ok()) return run.status();
    StatusOr<Statement> stmt = c.Prepare(
        "SELECT seq, t_s, x_m, y_m, heading_rad, speed_mps, lateral_error_m, heading_error_rad, "
        "segment, path_s_m FROM telemetry WHERE run_id = ?1 AND seq > ?2 AND seq % ?3 = 0 "
        "ORDER BY seq LIMIT ?4");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, run_id).Bind(2, query.after_seq).Bind(3, query.every).Bind(4, query.limit);
    const int64_t mission_id = run->mission_id;
    return CollectRows<TelemetryRow>(*stmt, [&](const Statement& row) {
      TelemetryRow r;
      r.mission_id = mission_id;
      r.run_id = run_id;
      r.seq = row.Int(0);
      r.t_s = row.Double(1);
      r.x_m = row.Double(2);
      r.y_m = row.Double(3);
      r.heading_rad = row.Double(4);
      r.speed_mps = row.Double(5);
      r.lateral_error_m = row.Double(6);
      r.heading_error_rad = row.Double(7);
      r.segment = static_cast<int>(row.Int(8));
      if (!row.IsNull(9)) r.path_s_m = row.Double(9);
      return r;
    });
  });
}

StatusOr<TelemetrySummary> SqliteStore::SummarizeTelemetry(int64_t run_id) {
  return Read([&](Connection& c) -> StatusOr<TelemetrySummary> {
    StatusOr<bool> found = Exists(c, "SELECT 1 FROM runs WHERE id = ?1", run_id);
    if (!found.ok()) return found.status();
    if (!*found) return Status::NotFound("run " + std::to_string(run_id) + " not found");
    StatusOr<Statement> totals = c.Prepare(
        "SELECT count(*), coalesce(min(seq), -1), coalesce(max(seq), -1) FROM telemetry "
        "WHERE run_id = ?1");
    if (!totals.ok()) return totals.status();
    totals->Bind(1, run_id);
    StatusOr<bool> row = totals->Step();
    if (!row.ok()) return row.status();
    TelemetrySummary summary;
    summary.count = totals->Int(0);
    summary.min_seq = totals->Int(1);
    summary.max_seq = totals->Int(2);
    if (summary.count == 0) return summary;
    // Stored seqs are >= 0 (the writer drops others), so [0, max_seq] holds max_seq + 1 seqs.
    summary.missing = summary.max_seq + 1 - summary.count;
    if (summary.min_seq != 0) return summary;  // seq 0 missing: contiguous_seq stays -1
    if (summary.missing == 0) {
      summary.contiguous_seq = summary.max_seq;
      return summary;
    }
    // The first stored seq whose successor is absent ends the stretch that starts at 0.
    StatusOr<Statement> gap = c.Prepare(
        "SELECT t.seq FROM telemetry t WHERE t.run_id = ?1 AND NOT EXISTS "
        "(SELECT 1 FROM telemetry u WHERE u.run_id = ?1 AND u.seq = t.seq + 1) "
        "ORDER BY t.seq LIMIT 1");
    if (!gap.ok()) return gap.status();
    gap->Bind(1, run_id);
    StatusOr<bool> gap_row = gap->Step();
    if (!gap_row.ok()) return gap_row.status();
    summary.contiguous_seq = gap->Int(0);
    return summary;
  });
}

StatusOr<MissionEventRecord> SqliteStore::AppendMissionEvent(MissionEventRecord record) {
  return Write([&](Connection& c) -> StatusOr<MissionEventRecord> {
    StatusOr<Statement> exists = c.Prepare("SELECT 1 FROM missions WHERE id = ?1");
    if (!exists.ok()) return exists.status();
    exists->Bind(1, record.mission_id);
    StatusOr<bool> row = exists->Step();
    if (!row.ok()) return row.status();
    if (!*row) return Status::NotFound("mission " + std::to_string(record.mission_id));
    record.at_unix_ms = options_.now_unix_ms();
    StatusOr<Statement> stmt = c.Prepare(
        "INSERT INTO mission_events (mission_id, kind, at_unix_ms, path_s_m) "
        "VALUES (?1, ?2, ?3, ?4)");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, record.mission_id)
        .Bind(2, MissionEventKindName(record.kind))
        .Bind(3, record.at_unix_ms);
    if (record.path_s_m && std::isfinite(*record.path_s_m)) {
      stmt->Bind(4, *record.path_s_m);
    } else {
      stmt->BindNull(4);
    }
    if (Status s = stmt->Run(); !s.ok()) return s;
    record.id = sqlite3_last_insert_rowid(c.db());
    return record;
  });
}

StatusOr<std::vector<MissionEventRecord>> SqliteStore::ListMissionEvents(int64_t mission_id) {
  return Read([&](Connection& c) -> StatusOr<std::vector<MissionEventRecord>> {
    StatusOr<Statement> stmt = c.Prepare(
        "SELECT id, mission_id, kind, at_unix_ms, path_s_m FROM mission_events "
        "WHERE mission_id = ?1 ORDER BY id");
    if (!stmt.ok()) return stmt.status();
    stmt->Bind(1, mission_id);
    return CollectRows<MissionEventRecord>(
        *stmt, [](const Statement& row) -> StatusOr<MissionEventRecord> {
          MissionEventRecord e;
          e.id = row.Int(0);
          e.mission_id = row.Int(1);
          const std::optional<MissionEventKind> kind = ParseMissionEventKind(row.Text(2));
          if (!kind) return Status::Internal("mission event " + std::to_string(e.id) + ": kind");
          e.kind = *kind;
          e.at_unix_ms = row.Int(3);
          if (!row.IsNull(4)) e.path_s_m = row.Double(4);
          return e;
        });
  });
}

}  // namespace furrow::storage
