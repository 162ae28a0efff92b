// Store: Furrow's persistence — fields, missions and their runs, robots, API tokens, browser
// sessions, idempotency keys and telemetry in one SQLite database file.
//
// Contract:
//  - Open() creates the file if needed, sets WAL mode, foreign keys, busy_timeout and
//    synchronous (NORMAL by default: a power cut can lose the transactions of the last
//    moments before it, never corrupt the file or keep half of a transaction; FULL also keeps
//    those, at the cost of an fsync per commit), then migrates the schema to the newest
//    version (PRAGMA user_version; numbered migrations, each in its own transaction). A file
//    written by a newer Furrow (user_version above ours) is refused with kFailedPrecondition.
//  - Every method is safe to call from any thread. Reads use a pool of read connections and
//    never wait for writers (WAL); writes take BEGIN IMMEDIATE on the write connection. Each
//    method is one transaction: it happens entirely or not at all.
//  - No method throws. Missing rows give kNotFound; rule violations (deleting a field with an
//    active mission, an illegal status change) give kFailedPrecondition; SQLite failures give
//    kInternal with SQLite's message, kResourceExhausted when the disk is full and kUnavailable
//    when the database stays locked (storage/errors.h).
//  - A run is one dispatch of a mission: dispatching creates it, and the mission's status is its
//    current (latest) run's status. Telemetry belongs to a run.
//  - Mission events are a log: appended, listed, deleted with their mission.
//  - Telemetry is written only through the TelemetryWriter: one thread, batches in one
//    transaction each, (run_id, seq) unique so that a re-delivered sample is stored once.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/status.h"

namespace furrow::storage {

// Wall-clock time in Unix milliseconds, injected so that tests can pin timestamps.
using UnixMsClock = std::function<int64_t()>;
UnixMsClock SystemUnixMsClock();

struct StoreOptions {
  std::string path;               // the database file, e.g. "<data-dir>/furrow.db"
  bool synchronous_full = false;  // PRAGMA synchronous = FULL instead of NORMAL
  int busy_timeout_ms = 5000;
  int read_connections = 4;  // size of the read-connection pool
  UnixMsClock now_unix_ms = SystemUnixMsClock();
  // Telemetry writer: a batch is committed when it holds this many rows or is this old.
  int telemetry_batch_rows = 2000;
  int telemetry_flush_interval_ms = 50;
};

enum class MissionStatus {
  kPlanned,
  kDispatched,
  kAccepted,
  kRunning,
  kCompleted,
  kAborted,
  kCancelled,
};
const char* MissionStatusName(MissionStatus status);  // "planned", ...
std::optional<MissionStatus> ParseMissionStatus(std::string_view name);
// Dispatched, accepted and running: a robot is (about to be) working on the mission.
bool IsActive(MissionStatus status);
// Completed, aborted and cancelled: the end of a run.
bool IsEnded(MissionStatus status);
// The lifecycle: planned -> dispatched -> accepted -> running -> completed; dispatched,
// accepted and running may also go to aborted or cancelled; planned may go to cancelled;
// aborted and cancelled missions may be dispatched again. Same-status "changes" are allowed
// (idempotent updates).
bool IsAllowedTransition(MissionStatus from, MissionStatus to);

struct FieldRecord {
  int64_t id = 0;  // assigned by InsertField
  std::string name;
  std::string field_json;  // the field in the native format, local metres
  std::string geojson;     // the GeoJSON Feature as posted, "" when posted natively
  std::string projection;  // PROJ definition of the local frame, "" when posted natively
  std::string source;      // the format it came in: "native", "geojson", "shapefile", ...
  std::string etag;        // opaque, changes whenever the stored representation changes
  int64_t created_unix_ms = 0;
};

struct MissionRecord {
  int64_t id = 0;  // assigned by InsertMission
  int64_t field_id = 0;
  MissionStatus status = MissionStatus::kPlanned;
  std::string robot_id;      // "" until dispatched
  std::string request_json;  // the planning request as received (normalised JSON)
  std::string document;      // the mission JSON of the planner, as served
  std::string etag;          // of document, status, robot_id and updated_unix_ms
  int64_t created_unix_ms = 0;
  int64_t updated_unix_ms = 0;
  int64_t current_run_id = 0;  // the latest run (read, not written); 0 until dispatched
};

// One dispatch of a mission. Its status follows the mission lifecycle from dispatched on.
struct RunRecord {
  int64_t id = 0;  // assigned by CreateRun
  int64_t mission_id = 0;
  std::string robot_id;
  MissionStatus status = MissionStatus::kDispatched;
  int64_t created_unix_ms = 0;
  int64_t started_unix_ms = 0;      // when it first went running; 0 until then
  int64_t ended_unix_ms = 0;        // when it went completed, aborted or cancelled; 0 until then
  double start_s_m = 0;             // arc length along the mission path the run starts at
  int64_t resumed_from_run_id = 0;  // 0 when the run starts afresh
  int64_t sample_count = 0;         // telemetry rows stored (read, not written)
  // The last confirmed path position: the largest path_s_m of the stored samples (read, not
  // written); none while no stored sample carries one.
  std::optional<double> confirmed_s_m;
  std::string report_json;  // the report kept once the run has ended; "" when there is none
  std::string report_etag;  // of report_json (read, not written); "" when there is none
};

// What a new run starts from (CreateRun).
struct RunStart {
  std::string robot_id;  // "" keeps the mission's
  double start_s_m = 0;
  int64_t resumed_from_run_id = 0;  // 0 or a run of the same mission
};

// Ties a POST to its Idempotency-Key. `scope` names the route ("POST /v1/missions").
struct IdempotencyClaim {
  std::string scope;
  std::string key;
  std::string request_hash;  // hash of the request body, to detect a reused key
};

struct InsertOutcome {
  int64_t id = 0;  // the new row, or the row stored under the claim's key
  // True when the claim's key was already stored: nothing was inserted and `id` is the first
  // request's resource; `stored_request_hash` is that request's hash.
  bool replayed = false;
  std::string stored_request_hash;
};

struct RobotRecord {
  std::string id;
  std::string name;
  int64_t last_seen_unix_ms = 0;
  std::string state_json;  // the last reported state (pose, progress, ...), "" if none
};

enum class Role { kViewer, kOperator, kAdmin };  // ordered: each includes the ones before
const char* RoleName(Role role);
std::optional<Role> ParseRole(std::string_view name);

struct TokenRecord {
  int64_t id = 0;
  std::string name;
  Role role = Role::kViewer;
  std::string hash;  // hex SHA-256 of the token; the token itself is never stored
  int64_t created_unix_ms = 0;
};

// A browser session: the cookie carries a random id, the store only its hash. It lives no longer
// than its token (deleting the token deletes its sessions).
struct SessionRecord {
  std::string hash;  // hex SHA-256 of the session id
  int64_t token_id = 0;
  Role role = Role::kViewer;  // the token's role, as stored now (read, not written)
  int64_t created_unix_ms = 0;
  int64_t expires_unix_ms = 0;  // refused from this instant on
};

struct TelemetryRow {
  int64_t mission_id = 0;  // read back; the writer takes the mission from the run
  int64_t seq = 0;         // per run, from 0
  double t_s = 0;          // mission time
  double x_m = 0, y_m = 0, heading_rad = 0;
  double speed_mps = 0;
  double lateral_error_m = 0;    // as the robot estimated it
  double heading_error_rad = 0;  // as the robot estimated it
  int segment = 0;               // index of the segment being tracked
  // Arc length of the robot tracker's reference along the mission path; none in rows stored
  // before robots reported it.
  std::optional<double> path_s_m = std::nullopt;
  int64_t run_id = 0;  // the run the sample belongs to
};

// One entry of a mission's lifecycle log.
enum class MissionEventKind {
  kDispatched,           // a dispatch: the entries before it belong to earlier ones
  kPauseRequested,       // by an operator; the robot is paused once it confirms
  kResumeRequested,      // by an operator
  kPaused,               // the robot confirmed the pause
  kResumed,              // the robot confirmed the resume
  kResumedAfterRestart,  // the robot's agent restarted and went on from its progress file
  kLinkLost,             // the robot's liveliness was lost; the run waits for it (a grace)
  kLinkRestored          // the robot was seen again within the grace
};
const char* MissionEventKindName(MissionEventKind kind);  // "dispatched", "pause_requested", ...
std::optional<MissionEventKind> ParseMissionEventKind(std::string_view name);

struct MissionEventRecord {
  int64_t id = 0;  // assigned by AppendMissionEvent, grows
  int64_t mission_id = 0;
  MissionEventKind kind = MissionEventKind::kDispatched;
  int64_t at_unix_ms = 0;          // assigned by AppendMissionEvent
  std::optional<double> path_s_m;  // the robot's path position, when known
};

struct TelemetryQuery {
  int64_t after_seq = -1;  // rows with seq > after_seq
  int limit = 1000;        // at most this many rows returned
  int every = 1;           // keep rows whose seq is a multiple of `every`
};

struct TelemetrySummary {
  int64_t count = 0;
  int64_t min_seq = -1, max_seq = -1;  // -1 when there are none
  // Highest seq such that every seq in [0, contiguous_seq] is stored; -1 if seq 0 is missing.
  int64_t contiguous_seq = -1;
  int64_t missing = 0;  // seqs absent in [0, max_seq]
};

struct ListQuery {
  int64_t after_id = 0;  // rows with id > after_id, in id order
  int limit = 50;
};

struct MissionFilter {
  std::optional<int64_t> field_id;
  std::optional<MissionStatus> status;
};

class TelemetryWriter {
 public:
  virtual ~TelemetryWriter() = default;
  // Queues rows; returns at once. Rows of unknown runs are dropped (and counted). Rows stored
  // into a run whose report is kept clear that report (it no longer covers every sample).
  virtual void Enqueue(std::vector<TelemetryRow> rows) = 0;
  // Blocks until every row queued before the call is committed (or failed).
  virtual Status Flush() = 0;
  // Rows actually inserted so far (duplicates and dropped rows not counted).
  virtual int64_t RowsWritten() const = 0;
  // Rows not stored and never to be: unknown run, negative seq, or lost with a failed batch.
  virtual int64_t RowsDropped() const = 0;
  // Times a batch met a locked database (another connection held the write lock beyond the
  // busy timeout) and was tried again after a short backoff instead of being dropped.
  virtual int64_t BusyRetries() const = 0;
  // Called on the writer thread after each commit, with each run in the batch and its mission.
  // It must not call Flush() (the writer would wait for itself).
  using CommitCallback = std::function<void(int64_t mission_id, int64_t run_id)>;
  virtual void SetCommitCallback(CommitCallback callback) = 0;
  // Called on the writer thread when a batch fails (rolled back whole: none of its rows is
  // stored or passed to the commit callback), with the error and the batch's row count. The
  // same rule about Flush() holds.
  using FailureCallback = std::function<void(const Status& status, int64_t rows)>;
  virtual void SetFailureCallback(FailureCallback callback) = 0;
};

class Store {
 public:
  static StatusOr<std::unique_ptr<Store>> Open(const StoreOptions& options);
  // Flushes and stops the telemetry writer, closes every connection.
  virtual ~Store() = default;

  virtual int SchemaVersion() const = 0;
  // Size of the database file plus its WAL, bytes.
  virtual int64_t DatabaseSizeBytes() const = 0;
  // An online, consistent copy of the database to `path` (SQLite's backup API).
  virtual Status Backup(const std::string& path) = 0;

  // Fields. InsertField assigns id, etag and created_unix_ms.
  virtual StatusOr<InsertOutcome> InsertField(FieldRecord record,
                                              const IdempotencyClaim* claim = nullptr) = 0;
  // Several fields in one transaction: all are stored or none. They get consecutive ids, the
  // outcome's id being the first (the claim names that one); an empty list is kInvalidArgument.
  virtual StatusOr<InsertOutcome> InsertFields(std::vector<FieldRecord> records,
                                               const IdempotencyClaim* claim = nullptr) = 0;
  virtual StatusOr<FieldRecord> GetField(int64_t id) = 0;
  virtual StatusOr<std::vector<FieldRecord>> ListFields(const ListQuery& query) = 0;
  // Deletes the field, its missions and their telemetry; kFailedPrecondition while one of its
  // missions is active.
  virtual Status DeleteField(int64_t id) = 0;

  // Missions. InsertMission assigns id, etag and timestamps; the field must exist.
  virtual StatusOr<InsertOutcome> InsertMission(MissionRecord record,
                                                const IdempotencyClaim* claim = nullptr) = 0;
  virtual StatusOr<MissionRecord> GetMission(int64_t id) = 0;
  virtual StatusOr<std::vector<MissionRecord>> ListMissions(const MissionFilter& filter,
                                                            const ListQuery& query) = 0;
  // Moves the mission to `to` (kFailedPrecondition unless IsAllowedTransition), setting
  // robot_id when it is not empty, and its current run with it. A move to dispatched from
  // planned, aborted or cancelled is a dispatch: it creates a run as CreateRun does. Returns the
  // updated record.
  virtual StatusOr<MissionRecord> UpdateMissionStatus(int64_t id, MissionStatus to,
                                                      std::string_view robot_id = "") = 0;

  // Runs. CreateRun dispatches the mission (planned, aborted or cancelled; kFailedPrecondition
  // otherwise) and creates its new current run in one transaction; start.resumed_from_run_id
  // must name a run of the same mission (kInvalidArgument).
  virtual StatusOr<RunRecord> CreateRun(int64_t mission_id, const RunStart& start) = 0;
  virtual StatusOr<RunRecord> GetRun(int64_t run_id) = 0;
  virtual StatusOr<std::vector<RunRecord>> ListRuns(int64_t mission_id) = 0;  // oldest first
  // Moves the run to `to` under the mission lifecycle (a run is never dispatched again: a new
  // dispatch is a new run); when it is its mission's current run, the mission moves with it.
  // Sets started_unix_ms on the first move to running, ended_unix_ms on the move to an end.
  virtual StatusOr<RunRecord> UpdateRunStatus(int64_t run_id, MissionStatus to) = 0;
  // Keeps `report_json` as the run's report if the run still holds exactly
  // `covered_sample_count` samples; kFailedPrecondition when samples arrived since (compute it
  // again), kNotFound for an unknown run.
  virtual Status SetRunReport(int64_t run_id, std::string report_json,
                              int64_t covered_sample_count) = 0;

  // The stored claim for (scope, key), if any: resource id and request hash.
  virtual StatusOr<std::optional<InsertOutcome>> LookupIdempotency(std::string_view scope,
                                                                   std::string_view key) = 0;

  // Robots.
  virtual Status UpsertRobot(const RobotRecord& record) = 0;
  virtual StatusOr<RobotRecord> GetRobot(std::string_view id) = 0;
  virtual StatusOr<std::vector<RobotRecord>> ListRobots() = 0;

  // API tokens.
  virtual StatusOr<TokenRecord> InsertToken(std::string name, Role role, std::string hash) = 0;
  virtual StatusOr<TokenRecord> FindTokenByHash(std::string_view hash) = 0;
  virtual StatusOr<std::vector<TokenRecord>> ListTokens() = 0;
  virtual Status DeleteToken(int64_t id) = 0;
  virtual StatusOr<int64_t> CountTokens() = 0;

  // Browser sessions. InsertSession stores `session` (its role is ignored: the token's is read
  // back), kNotFound when its token is gone and kFailedPrecondition when the hash is taken; it
  // also deletes every session expired at session.created_unix_ms, so the table holds only
  // live sessions and those that expired since the last sign-in. Expiry is the caller's to
  // check: FindSessionByHash returns expired sessions too.
  virtual Status InsertSession(const SessionRecord& session) = 0;
  virtual StatusOr<SessionRecord> FindSessionByHash(std::string_view hash) = 0;
  virtual Status DeleteSession(std::string_view hash) = 0;  // kNotFound when there is none

  // A mission's lifecycle log. AppendMissionEvent assigns id and at_unix_ms (kNotFound when
  // the mission is gone); ListMissionEvents returns them in id order.
  virtual StatusOr<MissionEventRecord> AppendMissionEvent(MissionEventRecord record) = 0;
  virtual StatusOr<std::vector<MissionEventRecord>> ListMissionEvents(int64_t mission_id) = 0;

  // Telemetry.
  virtual TelemetryWriter& telemetry_writer() = 0;
  // A run's samples (kNotFound for an unknown run).
  virtual StatusOr<std::vector<TelemetryRow>> ReadTelemetry(int64_t run_id,
                                                            const TelemetryQuery& query) = 0;
  virtual StatusOr<TelemetrySummary> SummarizeTelemetry(int64_t run_id) = 0;
};

}  // namespace furrow::storage
