// Runs: each dispatch of a mission is a run with its own lifecycle and telemetry; the migration
// that gives a schema-5 file its runs.
#include "../../storage/src/schema.h"
#include "../../storage/src/sqlite.h"
#include "storage_fixture.h"

namespace furrow::storage {
namespace {

std::vector<int64_t> RunIds(const StatusOr<std::vector<RunRecord>>& runs) {
  std::vector<int64_t> ids;
  EXPECT_TRUE(runs.ok()) << runs.status().ToString();
  if (runs.ok()) {
    for (const RunRecord& run : *runs) ids.push_back(run.id);
  }
  return ids;
}

class RunsTest : public StoreTest {
 protected:
  void Advance(int64_t run_id, std::initializer_list<MissionStatus> steps) {
    for (MissionStatus to : steps) {
      StatusOr<RunRecord> moved = store_->UpdateRunStatus(run_id, to);
      ASSERT_TRUE(moved.ok()) << MissionStatusName(to) << ": " << moved.status().ToString();
    }
  }
  void StoreRows(std::vector<TelemetryRow> rows) {
    store_->telemetry_writer().Enqueue(std::move(rows));
    ASSERT_TRUE(store_->telemetry_writer().Flush().ok());
  }
};

TEST_F(RunsTest, DispatchCreatesARunThatTheMissionFollows) {
  const int64_t mission = AddMission(AddField());
  EXPECT_EQ(store_->GetMission(mission)->current_run_id, 0);
  EXPECT_TRUE(store_->ListRuns(mission)->empty());

  now_unix_ms_ = kPinnedUnixMs + 1000;
  StatusOr<RunRecord> run = store_->CreateRun(mission, RunStart{"robot-7", 12.5});
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(run->mission_id, mission);
  EXPECT_EQ(run->robot_id, "robot-7");
  EXPECT_EQ(run->status, MissionStatus::kDispatched);
  EXPECT_EQ(run->created_unix_ms, kPinnedUnixMs + 1000);
  EXPECT_EQ(run->started_unix_ms, 0);
  EXPECT_EQ(run->ended_unix_ms, 0);
  EXPECT_EQ(run->start_s_m, 12.5);
  EXPECT_EQ(run->resumed_from_run_id, 0);
  const MissionRecord dispatched = *store_->GetMission(mission);
  EXPECT_EQ(dispatched.status, MissionStatus::kDispatched);
  EXPECT_EQ(dispatched.robot_id, "robot-7");
  EXPECT_EQ(dispatched.current_run_id, run->id);

  now_unix_ms_ = kPinnedUnixMs + 2000;
  Advance(run->id, {MissionStatus::kAccepted, MissionStatus::kRunning});
  now_unix_ms_ = kPinnedUnixMs + 9000;
  Advance(run->id, {MissionStatus::kCompleted});
  const RunRecord ended = *store_->GetRun(run->id);
  EXPECT_EQ(ended.status, MissionStatus::kCompleted);
  EXPECT_EQ(ended.started_unix_ms, kPinnedUnixMs + 2000);
  EXPECT_EQ(ended.ended_unix_ms, kPinnedUnixMs + 9000);
  EXPECT_EQ(store_->GetMission(mission)->status, MissionStatus::kCompleted);
  // The run's lifecycle is the mission's: nothing after completed.
  EXPECT_EQ(store_->UpdateRunStatus(run->id, MissionStatus::kRunning).status().code(),
            StatusCode::kFailedPrecondition);
}

TEST_F(RunsTest, ASecondDispatchIsASecondRunAndTheFirstKeepsItsEnd) {
  const int64_t mission = AddMission(AddField());
  const int64_t first = AddRun(mission, "r1");
  Advance(first, {MissionStatus::kAccepted, MissionStatus::kRunning, MissionStatus::kCancelled});
  // A run is never dispatched again: a new dispatch is a new run.
  EXPECT_EQ(store_->UpdateRunStatus(first, MissionStatus::kDispatched).status().code(),
            StatusCode::kFailedPrecondition);

  StatusOr<RunRecord> second = store_->CreateRun(mission, RunStart{"r2", 40.0, first});
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_GT(second->id, first);
  EXPECT_EQ(second->resumed_from_run_id, first);
  EXPECT_EQ(RunIds(store_->ListRuns(mission)), (std::vector<int64_t>{first, second->id}));
  EXPECT_EQ(store_->GetRun(first)->status, MissionStatus::kCancelled);
  EXPECT_EQ(store_->GetMission(mission)->current_run_id, second->id);
  EXPECT_EQ(store_->GetMission(mission)->robot_id, "r2");

  // The mission-level move goes to its current run.
  ASSERT_TRUE(store_->UpdateMissionStatus(mission, MissionStatus::kAccepted).ok());
  EXPECT_EQ(store_->GetRun(second->id)->status, MissionStatus::kAccepted);
  EXPECT_EQ(store_->GetRun(first)->status, MissionStatus::kCancelled);
}

TEST_F(RunsTest, AnOlderRunMovesAloneAndTheMissionFollowsOnlyItsCurrentRun) {
  const int64_t mission = AddMission(AddField());
  const int64_t first = AddRun(mission);
  Advance(first, {MissionStatus::kAborted});
  const int64_t second = AddRun(mission);
  Advance(second, {MissionStatus::kAccepted});
  // Refused: the first run has ended.
  EXPECT_EQ(store_->UpdateRunStatus(first, MissionStatus::kCancelled).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(store_->GetMission(mission)->status, MissionStatus::kAccepted);
  Advance(second, {MissionStatus::kAborted});
  EXPECT_EQ(store_->GetMission(mission)->status, MissionStatus::kAborted);
}

TEST_F(RunsTest, BadDispatchesAreRefusedAndWriteNothing) {
  const int64_t mission = AddMission(AddField());
  const int64_t other = AddMission(AddField("other"));
  const int64_t other_run = AddRun(other);
  // A run to resume from must be one of the same mission.
  StatusOr<RunRecord> foreign = store_->CreateRun(mission, RunStart{"r1", 0, other_run});
  EXPECT_EQ(foreign.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(store_->CreateRun(mission, RunStart{"r1", 0, 999}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(store_->GetMission(mission)->status, MissionStatus::kPlanned);
  EXPECT_TRUE(store_->ListRuns(mission)->empty());
  // An active mission is not dispatched again.
  const int64_t run = AddRun(mission);
  EXPECT_EQ(store_->CreateRun(mission, RunStart{"r2"}).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(RunIds(store_->ListRuns(mission)), (std::vector<int64_t>{run}));
  EXPECT_EQ(store_->CreateRun(42, RunStart{"r1"}).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->GetRun(999).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->ListRuns(42).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->UpdateRunStatus(999, MissionStatus::kAccepted).status().code(),
            StatusCode::kNotFound);
}

TEST_F(RunsTest, TheSameSeqsInTwoRunsAreBothStoredAndEachRunDeduplicatesItsOwn) {
  const int64_t mission = AddMission(AddField());
  const int64_t first = AddRun(mission);
  Advance(first, {MissionStatus::kCancelled});
  const int64_t second = AddRun(mission);
  std::vector<TelemetryRow> rows;
  for (int64_t seq = 0; seq < 5; ++seq) rows.push_back(Row(first, seq));
  StoreRows(rows);
  std::vector<TelemetryRow> again = rows;  // the second run starts at seq 0 too
  for (TelemetryRow& row : again) {
    row.run_id = second;
    row.x_m = -7;
  }
  StoreRows(again);
  StoreRows({Row(second, 2)});  // a re-delivery: already stored, kept as it was
  StatusOr<std::vector<TelemetryRow>> first_rows = store_->ReadTelemetry(first, {});
  StatusOr<std::vector<TelemetryRow>> second_rows = store_->ReadTelemetry(second, {});
  ASSERT_TRUE(first_rows.ok() && second_rows.ok());
  ASSERT_EQ(first_rows->size(), 5u);
  ASSERT_EQ(second_rows->size(), 5u);
  for (const TelemetryRow& row : *first_rows) EXPECT_NE(row.x_m, -7);
  for (const TelemetryRow& row : *second_rows) {
    EXPECT_EQ(row.x_m, -7);
    EXPECT_EQ(row.run_id, second);
    EXPECT_EQ(row.mission_id, mission);
  }
  EXPECT_EQ(store_->GetRun(first)->sample_count, 5);
  EXPECT_EQ(store_->GetRun(second)->sample_count, 5);
  EXPECT_EQ(store_->telemetry_writer().RowsWritten(), 10);
}

TEST_F(RunsTest, AKeptReportIsClearedByALateSampleAndAStaleOneIsRefused) {
  const int64_t run = AddRun(AddMission(AddField()));
  StoreRows({Row(run, 0), Row(run, 1)});
  Advance(run, {MissionStatus::kCancelled});
  EXPECT_EQ(store_->SetRunReport(run, R"({"old":1})", 1).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(store_->GetRun(run)->report_json, "");
  ASSERT_TRUE(store_->SetRunReport(run, R"({"samples":2})", 2).ok());
  const RunRecord kept = *store_->GetRun(run);
  EXPECT_EQ(kept.report_json, R"({"samples":2})");
  EXPECT_FALSE(kept.report_etag.empty());
  StoreRows({Row(run, 1)});  // a duplicate changes nothing
  EXPECT_EQ(store_->GetRun(run)->report_json, R"({"samples":2})");
  StoreRows({Row(run, 2)});  // a late sample
  EXPECT_EQ(store_->GetRun(run)->report_json, "");
  EXPECT_EQ(store_->GetRun(run)->sample_count, 3);
  EXPECT_EQ(store_->SetRunReport(999, "{}", 0).code(), StatusCode::kNotFound);
}

TEST_F(RunsTest, TheConfirmedPositionIsTheLargestStoredPathPosition) {
  const int64_t run = AddRun(AddMission(AddField()));
  EXPECT_EQ(store_->GetRun(run)->confirmed_s_m, std::nullopt);
  TelemetryRow unpositioned = Row(run, 0);
  unpositioned.path_s_m = std::nullopt;
  StoreRows({unpositioned});
  EXPECT_EQ(store_->GetRun(run)->confirmed_s_m, std::nullopt);
  TelemetryRow far = Row(run, 2);
  far.path_s_m = 31.5;
  TelemetryRow near = Row(run, 1);
  near.path_s_m = 30.25;
  StoreRows({far, near});  // out of order: the largest counts, not the last
  EXPECT_EQ(store_->GetRun(run)->confirmed_s_m, std::optional<double>(31.5));
  TelemetryRow redelivered = far;
  redelivered.path_s_m = 99;  // a duplicate key is not stored, so it confirms nothing
  TelemetryRow later = Row(run, 3);
  later.path_s_m = std::nullopt;
  StoreRows({redelivered, later});
  EXPECT_EQ(store_->GetRun(run)->confirmed_s_m, std::optional<double>(31.5));
  TelemetryRow back = Row(run, 4);
  back.path_s_m = 2;  // a position behind the confirmed one never lowers it
  StoreRows({back});
  EXPECT_EQ(store_->GetRun(run)->confirmed_s_m, std::optional<double>(31.5));
}

// A file of schema 7: each run's confirmed position is its stored samples' largest path
// position; a run without positioned samples has none.
TEST(RunsMigration, VersionSevenRunsGainTheirConfirmedPosition) {
  TempDir dir;
  const std::string path = dir.File("v7.db");
  ASSERT_NO_FATAL_FAILURE(MakeFileAtSchema(path, 7));
  {
    RawDb raw(path);
    raw.Exec(
        "INSERT INTO fields (name, field_json, etag, created_unix_ms) VALUES ('f', '{}', 'e', 1)");
    raw.Exec(
        "INSERT INTO missions (field_id, status, robot_id, request_json, document, etag, "
        "created_unix_ms, updated_unix_ms) VALUES (1, 'aborted', 'r1', '{}', '{}', 'e1', 10, 20)");
    raw.Exec(
        "INSERT INTO runs (mission_id, robot_id, status, created_unix_ms, sample_count) VALUES "
        "(1, 'r1', 'aborted', 10, 3), (1, 'r1', 'cancelled', 15, 1), (1, 'r1', 'aborted', 18, 0)");
    raw.Exec(
        "INSERT INTO telemetry (run_id, seq, path_s_m, t_s, x_m, y_m, heading_rad, speed_mps, "
        "lateral_error_m, heading_error_rad, segment) VALUES "
        "(1, 0, 4.5, 0, 0, 0, 0, 0, 0, 0, 0), (1, 1, 7.25, 0, 0, 0, 0, 0, 0, 0, 0), "
        "(1, 2, 6.0, 0, 0, 0, 0, 0, 0, 0, 0), (2, 0, NULL, 0, 0, 0, 0, 0, 0, 0, 0)");
  }
  StoreOptions options;
  options.path = path;
  StatusOr<std::unique_ptr<Store>> opened = Store::Open(options);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  Store& store = **opened;
  EXPECT_EQ(store.SchemaVersion(), kSchemaVersion);
  EXPECT_EQ(store.GetRun(1)->confirmed_s_m, std::optional<double>(7.25));
  EXPECT_EQ(store.GetRun(2)->confirmed_s_m, std::nullopt);
  EXPECT_EQ(store.GetRun(3)->confirmed_s_m, std::nullopt);
  EXPECT_EQ(store.GetRun(1)->sample_count, 3);  // the rest of the run is untouched
  EXPECT_EQ(store.GetRun(2)->status, MissionStatus::kCancelled);
}

// A file of schema 5 (one telemetry stream per mission): each mission that was dispatched or
// has telemetry gets one run holding that telemetry; the others get none.
TEST(RunsMigration, VersionFiveMissionsGetOneRunHoldingTheirTelemetry) {
  TempDir dir;
  const std::string path = dir.File("v5.db");
  ASSERT_NO_FATAL_FAILURE(MakeFileAtSchema(path, 5));
  {
    RawDb raw(path);
    raw.Exec(
        "INSERT INTO fields (name, field_json, etag, created_unix_ms) VALUES ('f', '{}', 'e', 1)");
    // 1 planned, 2 completed with telemetry, 3 cancelled before any dispatch, 4 aborted
    // without telemetry.
    raw.Exec(
        "INSERT INTO missions (field_id, status, robot_id, request_json, document, etag, "
        "created_unix_ms, updated_unix_ms) VALUES "
        "(1, 'planned', '', '{}', '{}', 'e1', 10, 10), "
        "(1, 'completed', 'r1', '{}', '{}', 'e2', 20, 25), "
        "(1, 'cancelled', '', '{}', '{}', 'e3', 30, 31), "
        "(1, 'aborted', 'r2', '{}', '{}', 'e4', 40, 44)");
    for (int seq = 0; seq < 3; ++seq) {
      raw.Exec(
          "INSERT INTO telemetry (mission_id, seq, t_s, x_m, y_m, heading_rad, speed_mps, "
          "lateral_error_m, heading_error_rad, segment, path_s_m) VALUES (2, " +
          std::to_string(seq) + ", 0.5, " + std::to_string(seq) + ", 2, 0.1, 0.6, 0.01, 0.02, 3, " +
          (seq == 0 ? std::string("NULL") : std::to_string(seq * 0.5)) + ")");
    }
  }
  StoreOptions options;
  options.path = path;
  StatusOr<std::unique_ptr<Store>> opened = Store::Open(options);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  Store& store = **opened;
  EXPECT_EQ(store.SchemaVersion(), kSchemaVersion);
  EXPECT_EQ(store.GetMission(1)->current_run_id, 0);
  EXPECT_EQ(store.GetMission(3)->current_run_id, 0);
  EXPECT_EQ(store.GetMission(2)->etag, "e2");  // the missions are untouched

  StatusOr<std::vector<RunRecord>> completed = store.ListRuns(2);
  ASSERT_TRUE(completed.ok());
  ASSERT_EQ(completed->size(), 1u);
  const RunRecord& run = completed->front();
  EXPECT_EQ(store.GetMission(2)->current_run_id, run.id);
  EXPECT_EQ(run.status, MissionStatus::kCompleted);
  EXPECT_EQ(run.robot_id, "r1");
  EXPECT_EQ(run.created_unix_ms, 20);
  EXPECT_EQ(run.ended_unix_ms, 25);
  EXPECT_EQ(run.sample_count, 3);
  StatusOr<std::vector<TelemetryRow>> rows = store.ReadTelemetry(run.id, {});
  ASSERT_TRUE(rows.ok()) << rows.status().ToString();
  ASSERT_EQ(rows->size(), 3u);
  EXPECT_EQ((*rows)[0].path_s_m, std::nullopt);
  EXPECT_EQ((*rows)[2].path_s_m, std::optional<double>(1.0));
  EXPECT_EQ((*rows)[2].x_m, 2);
  EXPECT_EQ((*rows)[2].segment, 3);

  StatusOr<std::vector<RunRecord>> aborted = store.ListRuns(4);
  ASSERT_TRUE(aborted.ok());
  ASSERT_EQ(aborted->size(), 1u);
  EXPECT_EQ(aborted->front().status, MissionStatus::kAborted);
  EXPECT_EQ(aborted->front().sample_count, 0);
  // The aborted mission dispatched again: a second run whose seq 0 is stored beside the first's.
  StatusOr<RunRecord> again = store.CreateRun(4, RunStart{"r2"});
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(store.ListRuns(4)->size(), 2u);
  EXPECT_TRUE(store.ListRuns(1)->empty());
  EXPECT_TRUE(store.ListRuns(3)->empty());
  opened->reset();
  RawDb raw(path);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM runs"), 3);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM telemetry"), 3);
  EXPECT_EQ(raw.Text("PRAGMA foreign_key_check"), "");
}

}  // namespace
}  // namespace furrow::storage
