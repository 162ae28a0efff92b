#include "schema.h"

#include <string>

namespace furrow::storage {
namespace {

// kMigrations[i] takes user_version i to i + 1. Never edit a released migration: add one.
const char* const kMigrations[] = {
    // 1: the REST resources. AUTOINCREMENT so that a deleted id is never handed out again (a
    // client holding /v1/fields/7 must not silently see another field).
    R"sql(
CREATE TABLE fields (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL,
  field_json TEXT NOT NULL,
  geojson TEXT NOT NULL DEFAULT '',
  projection TEXT NOT NULL DEFAULT '',
  etag TEXT NOT NULL,
  created_unix_ms INTEGER NOT NULL
);
CREATE TABLE missions (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  field_id INTEGER NOT NULL REFERENCES fields(id) ON DELETE CASCADE,
  status TEXT NOT NULL CHECK (status IN ('planned', 'dispatched', 'accepted', 'running',
                                         'completed', 'aborted', 'cancelled')),
  robot_id TEXT NOT NULL DEFAULT '',
  request_json TEXT NOT NULL,
  document TEXT NOT NULL,
  etag TEXT NOT NULL,
  created_unix_ms INTEGER NOT NULL,
  updated_unix_ms INTEGER NOT NULL
);
CREATE INDEX missions_by_field ON missions(field_id, id);
CREATE INDEX missions_by_status ON missions(status, id);
CREATE TABLE robots (
  id TEXT PRIMARY KEY,
  name TEXT NOT NULL,
  last_seen_unix_ms INTEGER NOT NULL,
  state_json TEXT NOT NULL DEFAULT ''
) WITHOUT ROWID;
CREATE TABLE api_tokens (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL,
  role TEXT NOT NULL CHECK (role IN ('viewer', 'operator', 'admin')),
  hash TEXT NOT NULL UNIQUE,
  created_unix_ms INTEGER NOT NULL
);
-- Exactly one of field_id / mission_id names the resource a POST created; the cascades remove
-- the key with its resource, so a replay never points at a deleted row.
CREATE TABLE idempotency_keys (
  scope TEXT NOT NULL,
  key TEXT NOT NULL,
  field_id INTEGER REFERENCES fields(id) ON DELETE CASCADE,
  mission_id INTEGER REFERENCES missions(id) ON DELETE CASCADE,
  request_hash TEXT NOT NULL,
  created_unix_ms INTEGER NOT NULL,
  PRIMARY KEY (scope, key),
  CHECK ((field_id IS NULL) <> (mission_id IS NULL))
) WITHOUT ROWID;
CREATE INDEX idempotency_by_field ON idempotency_keys(field_id) WHERE field_id IS NOT NULL;
CREATE INDEX idempotency_by_mission ON idempotency_keys(mission_id) WHERE mission_id IS NOT NULL;
)sql",
    // 2: telemetry samples. WITHOUT ROWID: the rows live in the (mission_id, seq) b-tree itself,
    // one b-tree instead of table + index, and a re-delivered sample hits the key.
    R"sql(
CREATE TABLE telemetry (
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 0),
  t_s REAL NOT NULL,
  x_m REAL NOT NULL,
  y_m REAL NOT NULL,
  heading_rad REAL NOT NULL,
  speed_mps REAL NOT NULL,
  lateral_error_m REAL NOT NULL,
  heading_error_rad REAL NOT NULL,
  segment INTEGER NOT NULL,
  PRIMARY KEY (mission_id, seq)
) WITHOUT ROWID;
)sql",
    // 3: browser sessions. The cookie carries a random id; only its hash is kept. A session
    // belongs to a token and is deleted with it (revoking a token signs its browsers out).
    R"sql(
CREATE TABLE sessions (
  hash TEXT PRIMARY KEY,
  token_id INTEGER NOT NULL REFERENCES api_tokens(id) ON DELETE CASCADE,
  created_unix_ms INTEGER NOT NULL,
  expires_unix_ms INTEGER NOT NULL
) WITHOUT ROWID;
CREATE INDEX sessions_by_token ON sessions(token_id);
CREATE INDEX sessions_by_expiry ON sessions(expires_unix_ms);
)sql",
    // 4: the format a field was posted in, now that more than native JSON and GeoJSON come in;
    // older rows tell it by their geojson column.
    R"sql(
ALTER TABLE fields ADD COLUMN source TEXT NOT NULL DEFAULT '';
UPDATE fields SET source = CASE WHEN geojson = '' THEN 'native' ELSE 'geojson' END;
)sql",
    // 5: the robot's path position (its tracker's reference arc length) per telemetry sample,
    // which the report measures each pose at. NULL in the rows stored before.
    R"sql(
ALTER TABLE telemetry ADD COLUMN path_s_m REAL;
)sql",
    // 6: runs. Each dispatch of a mission is a run with its own lifecycle and telemetry, keyed
    // by (run_id, seq): a mission dispatched again no longer has its new samples taken for
    // re-deliveries of the old ones. Each mission that was dispatched (it has a robot) or has
    // telemetry gets one run holding that telemetry, in the mission's status; its start time is
    // unknown (NULL) and its end is the mission's last update when the mission has ended.
    // sample_count is kept by the telemetry writer, so that listing runs reads no samples.
    R"sql(
CREATE TABLE runs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  robot_id TEXT NOT NULL DEFAULT '',
  status TEXT NOT NULL CHECK (status IN ('planned', 'dispatched', 'accepted', 'running',
                                         'completed', 'aborted', 'cancelled')),
  created_unix_ms INTEGER NOT NULL,
  started_unix_ms INTEGER,
  ended_unix_ms INTEGER,
  start_s_m REAL NOT NULL DEFAULT 0,
  resumed_from_run_id INTEGER REFERENCES runs(id) ON DELETE SET NULL,
  sample_count INTEGER NOT NULL DEFAULT 0,
  report_json TEXT
);
CREATE INDEX runs_by_mission ON runs(mission_id, id);
INSERT INTO runs (mission_id, robot_id, status, created_unix_ms, ended_unix_ms, sample_count)
SELECT m.id, m.robot_id, m.status, m.created_unix_ms,
       CASE WHEN m.status IN ('completed', 'aborted', 'cancelled') THEN m.updated_unix_ms END,
       (SELECT count(*) FROM telemetry t WHERE t.mission_id = m.id)
FROM missions m
WHERE m.robot_id <> '' OR EXISTS (SELECT 1 FROM telemetry t WHERE t.mission_id = m.id)
ORDER BY m.id;
CREATE TABLE run_telemetry (
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 0),
  t_s REAL NOT NULL,
  x_m REAL NOT NULL,
  y_m REAL NOT NULL,
  heading_rad REAL NOT NULL,
  speed_mps REAL NOT NULL,
  lateral_error_m REAL NOT NULL,
  heading_error_rad REAL NOT NULL,
  segment INTEGER NOT NULL,
  path_s_m REAL,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
INSERT INTO run_telemetry
SELECT r.id, t.seq, t.t_s, t.x_m, t.y_m, t.heading_rad, t.speed_mps, t.lateral_error_m,
       t.heading_error_rad, t.segment, t.path_s_m
FROM telemetry t JOIN runs r ON r.mission_id = t.mission_id;
DROP TABLE telemetry;
ALTER TABLE run_telemetry RENAME TO telemetry;
)sql",
    // 7: a mission's lifecycle log (dispatched, pause and resume asked and done, resumed after
    // a restart): what the operator wants survives a restart of furrowd, and the report shows
    // the pauses.
    R"sql(
CREATE TABLE mission_events (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  kind TEXT NOT NULL CHECK (kind IN ('dispatched', 'pause_requested', 'resume_requested',
                                     'paused', 'resumed', 'resumed_after_restart')),
  at_unix_ms INTEGER NOT NULL,
  path_s_m REAL
);
CREATE INDEX mission_events_by_mission ON mission_events(mission_id, id);
)sql",
    // 8: each run's last confirmed path position: the largest path_s_m of its stored samples,
    // kept by the telemetry writer (as sample_count), so that resuming a run from where it
    // stopped reads no samples. NULL while none of its samples carries a path position.
    R"sql(
ALTER TABLE runs ADD COLUMN confirmed_s_m REAL;
UPDATE runs SET confirmed_s_m = (SELECT max(t.path_s_m) FROM telemetry t WHERE t.run_id = runs.id);
)sql",
    // 9: the fleet link's losses and returns in the lifecycle log: a run outlives a link loss
    // shorter than furrowd's grace, and its log says when the robot was away. SQLite cannot
    // widen a CHECK in place, so the table is rebuilt with its rows and ids.
    R"sql(
CREATE TABLE mission_events_v9 (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  kind TEXT NOT NULL CHECK (kind IN ('dispatched', 'pause_requested', 'resume_requested',
                                     'paused', 'resumed', 'resumed_after_restart',
                                     'link_lost', 'link_restored')),
  at_unix_ms INTEGER NOT NULL,
  path_s_m REAL
);
INSERT INTO mission_events_v9 (id, mission_id, kind, at_unix_ms, path_s_m)
SELECT id, mission_id, kind, at_unix_ms, path_s_m FROM mission_events;
DROP TABLE mission_events;
ALTER TABLE mission_events_v9 RENAME TO mission_events;
CREATE INDEX mission_events_by_mission ON mission_events(mission_id, id);
)sql",
};
static_assert(sizeof(kMigrations) / sizeof(kMigrations[0]) == kSchemaVersion);

StatusOr<int> UserVersion(Connection& connection) {
  StatusOr<std::string> text = connection.QueryText("PRAGMA user_version");
  if (!text.ok()) return text.status();
  return std::stoi(*text);
}

Status TooNew(int version) {
  return Status(StatusCode::kFailedPrecondition,
                "the database has schema version " + std::to_string(version) +
                    ", newer than this Furrow's " + std::to_string(kSchemaVersion) +
                    "; it was written by a newer release");
}

}  // namespace

StatusOr<int> Migrate(Connection& connection, int target_version) {
  for (;;) {
    // The version is read inside the write transaction: another process opening the same file
    // at the same moment waits here and then sees our result.
    Transaction tx(connection);
    if (Status s = tx.Begin(Transaction::Kind::kWrite); !s.ok()) return s;
    StatusOr<int> version = UserVersion(connection);
    if (!version.ok()) return version.status();
    if (*version > kSchemaVersion) return TooNew(*version);
    if (*version >= target_version) return *version;
    const int next = *version + 1;
    if (Status s = connection.Exec(kMigrations[*version]); !s.ok()) {
      return Status(s.code(), "migration " + std::to_string(next) + ": " + s.message());
    }
    if (Status s = connection.Exec("PRAGMA user_version = " + std::to_string(next)); !s.ok()) {
      return s;
    }
    if (Status s = tx.Commit(); !s.ok()) return s;
  }
}

}  // namespace furrow::storage
