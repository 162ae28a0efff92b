// Open and migrate: the pragmas each connection runs with, migration from an empty file and from
// version-1 and version-2 files, idempotent reopen, a newer file refused.
#include "../../storage/src/schema.h"
#include "../../storage/src/sqlite_store.h"
#include "storage_fixture.h"

namespace furrow::storage {
namespace {

std::vector<std::string> Pragma(Store& store, const std::string& name) {
  StatusOr<std::vector<std::string>> values =
      dynamic_cast<SqliteStore&>(store).PragmaOnEachConnection(name);
  EXPECT_TRUE(values.ok()) << values.status().ToString();
  return values.ok() ? *values : std::vector<std::string>{};
}

TEST_F(StoreTest, EveryConnectionRunsWalForeignKeysAndNormalSync) {
  const size_t connections = 2 + static_cast<size_t>(options_.read_connections);
  EXPECT_EQ(Pragma(*store_, "journal_mode"), std::vector<std::string>(connections, "wal"));
  EXPECT_EQ(Pragma(*store_, "foreign_keys"), std::vector<std::string>(connections, "1"));
  EXPECT_EQ(Pragma(*store_, "synchronous"), std::vector<std::string>(connections, "1"));
  EXPECT_EQ(Pragma(*store_, "busy_timeout"), std::vector<std::string>(connections, "5000"));
  // Readers cannot write even by mistake.
  std::vector<std::string> query_only = {"0", "0"};
  query_only.resize(connections, "1");
  EXPECT_EQ(Pragma(*store_, "query_only"), query_only);
  // WAL is recorded in the file: a plain connection sees it too.
  EXPECT_EQ(RawDb(options_.path).Text("PRAGMA journal_mode"), "wal");
}

TEST_F(StoreTest, SynchronousFullIsAppliedWhenAsked) {
  options_.synchronous_full = true;
  options_.read_connections = 2;
  Reopen();
  EXPECT_EQ(Pragma(*store_, "synchronous"), std::vector<std::string>(4, "2"));
}

TEST_F(StoreTest, EmptyFileIsMigratedToTheNewestVersionAndReopenIsIdempotent) {
  EXPECT_EQ(store_->SchemaVersion(), kSchemaVersion);
  EXPECT_EQ(RawDb(options_.path).Int("PRAGMA user_version"), kSchemaVersion);
  const int64_t field = AddField("kept");
  Reopen();
  EXPECT_EQ(store_->SchemaVersion(), kSchemaVersion);
  EXPECT_EQ(store_->GetField(field)->name, "kept");
  RawDb raw(options_.path);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = "
                    "'telemetry'"),
            1);
}

TEST(Migrations, VersionOneFileIsUpgradedKeepingItsRows) {
  TempDir dir;
  const std::string path = dir.File("old.db");
  {
    StatusOr<std::unique_ptr<Connection>> connection =
        Connection::Open({path, true, false, false, 1000});
    ASSERT_TRUE(connection.ok());
    StatusOr<int> version = Migrate(**connection, 1);
    ASSERT_TRUE(version.ok()) << version.status().ToString();
    EXPECT_EQ(*version, 1);
  }
  {
    RawDb raw(path);
    EXPECT_EQ(raw.Int("PRAGMA user_version"), 1);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema WHERE name = 'telemetry'"), 0);
    raw.Exec(
        "INSERT INTO fields (name, field_json, etag, created_unix_ms) "
        "VALUES ('old', '{}', 'e0', 1)");
    raw.Exec(
        "INSERT INTO missions (field_id, status, request_json, document, etag, "
        "created_unix_ms, updated_unix_ms) VALUES (1, 'planned', '{}', '{}', 'e1', 1, 1)");
  }
  StoreOptions options;
  options.path = path;
  StatusOr<std::unique_ptr<Store>> store = Store::Open(options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ((*store)->SchemaVersion(), kSchemaVersion);
  EXPECT_EQ((*store)->GetField(1)->name, "old");
  EXPECT_EQ((*store)->GetMission(1)->etag, "e1");
  StatusOr<RunRecord> run = (*store)->CreateRun(1, RunStart{"r1"});
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  TelemetryRow row;
  row.run_id = run->id;
  (*store)->telemetry_writer().Enqueue({row});
  ASSERT_TRUE((*store)->telemetry_writer().Flush().ok());
  EXPECT_EQ((*store)->SummarizeTelemetry(run->id)->count, 1);
}

TEST(Migrations, VersionTwoFileGainsTheSessionsTableKeepingItsTokens) {
  TempDir dir;
  const std::string path = dir.File("v2.db");
  {
    StatusOr<std::unique_ptr<Connection>> connection =
        Connection::Open({path, true, false, false, 1000});
    ASSERT_TRUE(connection.ok());
    StatusOr<int> version = Migrate(**connection, 2);
    ASSERT_TRUE(version.ok()) << version.status().ToString();
  }
  {
    RawDb raw(path);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema WHERE name = 'sessions'"), 0);
    raw.Exec(
        "INSERT INTO api_tokens (name, role, hash, created_unix_ms) "
        "VALUES ('old', 'operator', 'cafe', 1)");
  }
  StoreOptions options;
  options.path = path;
  StatusOr<std::unique_ptr<Store>> store = Store::Open(options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ((*store)->SchemaVersion(), kSchemaVersion);
  StatusOr<TokenRecord> token = (*store)->FindTokenByHash("cafe");
  ASSERT_TRUE(token.ok());
  ASSERT_TRUE((*store)->InsertSession({"beef", token->id, Role::kViewer, 1, 2}).ok());
  EXPECT_EQ((*store)->FindSessionByHash("beef")->role, Role::kOperator);
}

// A file of the schema before robots reported their path position: its telemetry rows read
// back without one (NULL), and new rows keep theirs.
TEST(Migrations, VersionThreeFileGainsThePathPositionColumnWithOldRowsWithout) {
  TempDir dir;
  const std::string path = dir.File("v3.db");
  {
    StatusOr<std::unique_ptr<Connection>> connection =
        Connection::Open({path, true, false, false, 1000});
    ASSERT_TRUE(connection.ok());
    StatusOr<int> version = Migrate(**connection, 3);
    ASSERT_TRUE(version.ok()) << version.status().ToString();
  }
  {
    RawDb raw(path);
    raw.Exec(
        "INSERT INTO fields (name, field_json, etag, created_unix_ms) "
        "VALUES ('old', '{}', 'e0', 1)");
    raw.Exec(
        "INSERT INTO missions (field_id, status, request_json, document, etag, "
        "created_unix_ms, updated_unix_ms) VALUES (1, 'completed', '{}', '{}', 'e1', 1, 1)");
    raw.Exec(
        "INSERT INTO telemetry (mission_id, seq, t_s, x_m, y_m, heading_rad, speed_mps, "
        "lateral_error_m, heading_error_rad, segment) VALUES (1, 0, 0.5, 1, 2, 0.1, 0.6, 0.01, "
        "0.02, 3)");
  }
  StoreOptions options;
  options.path = path;
  StatusOr<std::unique_ptr<Store>> store = Store::Open(options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ((*store)->SchemaVersion(), kSchemaVersion);
  TelemetryRow added{1, 1, 0.6, 1.1, 2, 0.1, 0.6, 0.01, 0.02, 3, 12.5};
  added.run_id = 1;  // the run migration 6 made for the mission
  (*store)->telemetry_writer().Enqueue({added});
  ASSERT_TRUE((*store)->telemetry_writer().Flush().ok());
  StatusOr<std::vector<TelemetryRow>> rows = (*store)->ReadTelemetry(1, {});
  ASSERT_TRUE(rows.ok()) << rows.status().ToString();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[0].segment, 3);
  EXPECT_EQ((*rows)[0].path_s_m, std::nullopt);
  EXPECT_EQ((*rows)[1].path_s_m, std::optional<double>(12.5));
  store->reset();
  EXPECT_EQ(RawDb(path).Int("SELECT count(*) FROM telemetry WHERE path_s_m IS NULL"), 1);
}

TEST(Migrations, NewerFileIsRefusedAndLeftAlone) {
  TempDir dir;
  const std::string path = dir.File("future.db");
  RawDb(path).Exec("CREATE TABLE future (x); PRAGMA user_version = " +
                   std::to_string(kSchemaVersion + 1));
  StoreOptions options;
  options.path = path;
  StatusOr<std::unique_ptr<Store>> store = Store::Open(options);
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(store.status().message().find("newer"), std::string::npos) << store.status().message();
  RawDb raw(path);
  EXPECT_EQ(raw.Int("PRAGMA user_version"), kSchemaVersion + 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema WHERE name = 'fields'"), 0);
}

TEST(Migrations, BadOptionsAreRefused) {
  TempDir dir;
  StoreOptions options;
  EXPECT_EQ(Store::Open(options).status().code(), StatusCode::kInvalidArgument);
  options.path = dir.File("x.db");
  options.read_connections = 0;
  EXPECT_EQ(Store::Open(options).status().code(), StatusCode::kInvalidArgument);
  options.read_connections = 1;
  options.path = dir.File("missing-dir/x.db");
  EXPECT_EQ(Store::Open(options).status().code(), StatusCode::kInternal);
}

TEST(Migrations, VersionThreeFieldsGainTheirSourceFromTheGeoJsonColumn) {
  TempDir dir;
  const std::string path = dir.File("v3.db");
  ASSERT_NO_FATAL_FAILURE(MakeFileAtSchema(path, 3));
  RawDb(path).Exec(
      "INSERT INTO fields (name, field_json, geojson, etag, created_unix_ms) VALUES "
      "('plain', '{}', '', 'e0', 1), ('geo', '{}', '{\"type\":\"Feature\"}', 'e1', 1)");
  StoreOptions options;
  options.path = path;
  StatusOr<std::unique_ptr<Store>> store = Store::Open(options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ((*store)->GetField(1)->source, "native");
  EXPECT_EQ((*store)->GetField(2)->source, "geojson");
  EXPECT_EQ((*store)->GetField(2)->etag, "e1");
}

TEST(Migrations, VersionFiveMissionsGainAnEmptyEventLog) {
  TempDir dir;
  const std::string path = dir.File("v5.db");
  ASSERT_NO_FATAL_FAILURE(MakeFileAtSchema(path, 5));
  RawDb(path).Exec(
      "INSERT INTO fields (name, field_json, etag, created_unix_ms) VALUES ('f', '{}', 'e', 1);"
      "INSERT INTO missions (field_id, status, robot_id, request_json, document, etag, "
      "created_unix_ms, updated_unix_ms) VALUES (1, 'running', 'r1', '{}', '{}', 'm', 1, 1)");
  StoreOptions options;
  options.path = path;
  options.now_unix_ms = [] { return int64_t{1234}; };
  StatusOr<std::unique_ptr<Store>> store = Store::Open(options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ((*store)->GetMission(1)->status, MissionStatus::kRunning);
  EXPECT_TRUE((*store)->ListMissionEvents(1)->empty());
  MissionEventRecord pause;
  pause.mission_id = 1;
  pause.kind = MissionEventKind::kPauseRequested;
  ASSERT_TRUE((*store)->AppendMissionEvent(pause).ok());
  StatusOr<std::vector<MissionEventRecord>> events = (*store)->ListMissionEvents(1);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ((*events)[0].kind, MissionEventKind::kPauseRequested);
  EXPECT_EQ((*events)[0].at_unix_ms, 1234);
}

// The link events' migration is the newest: the file is made by the schema before it.
TEST(Migrations, AnEventLogOfThePreviousSchemaKeepsItsRowsAndTakesLinkEvents) {
  TempDir dir;
  const std::string path = dir.File("previous.db");
  ASSERT_NO_FATAL_FAILURE(MakeFileAtSchema(path, kSchemaVersion - 1));
  {
    RawDb raw(path);
    raw.Exec(
        "INSERT INTO fields (name, field_json, etag, created_unix_ms) VALUES ('f', '{}', 'e', 1);"
        "INSERT INTO missions (field_id, status, robot_id, request_json, document, etag, "
        "created_unix_ms, updated_unix_ms) VALUES (1, 'running', 'r1', '{}', '{}', 'm', 1, 1);"
        "INSERT INTO mission_events (mission_id, kind, at_unix_ms, path_s_m) VALUES "
        "(1, 'dispatched', 10, NULL), (1, 'paused', 20, 3.5)");
    // The previous schema refuses the link events: the migration is what lets them in.
    EXPECT_EQ(sqlite3_exec(raw.db(),
                           "INSERT INTO mission_events (mission_id, kind, at_unix_ms) VALUES "
                           "(1, 'link_lost', 30)",
                           nullptr, nullptr, nullptr),
              SQLITE_CONSTRAINT);
  }
  StoreOptions options;
  options.path = path;
  StatusOr<std::unique_ptr<Store>> store = Store::Open(options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  StatusOr<std::vector<MissionEventRecord>> kept = (*store)->ListMissionEvents(1);
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  ASSERT_EQ(kept->size(), 2u);
  EXPECT_EQ((*kept)[0].kind, MissionEventKind::kDispatched);
  EXPECT_EQ((*kept)[1].kind, MissionEventKind::kPaused);
  EXPECT_EQ((*kept)[1].at_unix_ms, 20);
  EXPECT_EQ((*kept)[1].path_s_m, 3.5);
  for (MissionEventKind kind : {MissionEventKind::kLinkLost, MissionEventKind::kLinkRestored}) {
    MissionEventRecord e;
    e.mission_id = 1;
    e.kind = kind;
    StatusOr<MissionEventRecord> stored = (*store)->AppendMissionEvent(e);
    ASSERT_TRUE(stored.ok()) << stored.status().ToString();
    EXPECT_GT(stored->id, (*kept)[1].id);  // ids go on growing after the rebuild
  }
  StatusOr<std::vector<MissionEventRecord>> events = (*store)->ListMissionEvents(1);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 4u);
  EXPECT_EQ((*events)[2].kind, MissionEventKind::kLinkLost);
  EXPECT_EQ((*events)[3].kind, MissionEventKind::kLinkRestored);
  // The log still goes with its mission (the foreign key survived the rebuild).
  ASSERT_TRUE((*store)->UpdateMissionStatus(1, MissionStatus::kAborted).ok());
  ASSERT_TRUE((*store)->DeleteField(1).ok());
  EXPECT_EQ(RawDb(path).Int("SELECT count(*) FROM mission_events"), 0);
}

}  // namespace
}  // namespace furrow::storage
