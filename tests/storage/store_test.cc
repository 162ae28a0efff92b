// Store: CRUD on every table, pagination and filters, the delete and lifecycle rules,
// idempotency, concurrency, readers beside an open write transaction, backup.
#include <future>
#include <set>
#include <thread>
#include <vector>

#include "storage_fixture.h"

namespace furrow::storage {
namespace {

TEST_F(StoreTest, InsertedFieldReadsBackWithPinnedTimestampAndEtag) {
  FieldRecord field;
  field.name = "geo";
  field.field_json = R"({"boundary":[]})";
  field.geojson = R"({"type":"Feature"})";
  field.projection = "+proj=utm +zone=32 +datum=WGS84";
  StatusOr<InsertOutcome> outcome = store_->InsertField(field);
  ASSERT_TRUE(outcome.ok()) << outcome.status().ToString();
  EXPECT_FALSE(outcome->replayed);

  StatusOr<FieldRecord> read = store_->GetField(outcome->id);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->id, outcome->id);
  EXPECT_EQ(read->name, "geo");
  EXPECT_EQ(read->field_json, field.field_json);
  EXPECT_EQ(read->geojson, field.geojson);
  EXPECT_EQ(read->projection, field.projection);
  EXPECT_EQ(read->created_unix_ms, kPinnedUnixMs);
  EXPECT_EQ(read->etag.size(), 16u);
  EXPECT_EQ(read->etag.find_first_not_of("0123456789abcdef"), std::string::npos);

  // Another representation, another ETag; the same one after a restart.
  field.projection = "+proj=utm +zone=33 +datum=WGS84";
  StatusOr<InsertOutcome> other = store_->InsertField(field);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(store_->GetField(other->id)->etag, read->etag);
  Reopen();
  EXPECT_EQ(store_->GetField(outcome->id)->etag, read->etag);
}

TEST_F(StoreTest, SourceIsStoredAndPartOfTheEtag) {
  FieldRecord field;
  field.field_json = "{}";
  field.source = "shapefile";
  const int64_t first = store_->InsertField(field)->id;
  field.source = "kml";
  const int64_t second = store_->InsertField(field)->id;
  EXPECT_EQ(store_->GetField(first)->source, "shapefile");
  EXPECT_EQ(store_->GetField(second)->source, "kml");
  EXPECT_NE(store_->GetField(first)->etag, store_->GetField(second)->etag);
}

TEST_F(StoreTest, InsertFieldsStoresABatchUnderConsecutiveIds) {
  AddField("before");
  std::vector<FieldRecord> batch(3);
  for (int i = 0; i < 3; ++i) {
    batch[i].name = "part-" + std::to_string(i);
    batch[i].field_json = "{}";
  }
  const IdempotencyClaim claim{"POST /v1/fields", "batch", "hash"};
  StatusOr<InsertOutcome> outcome = store_->InsertFields(batch, &claim);
  ASSERT_TRUE(outcome.ok()) << outcome.status().ToString();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(store_->GetField(outcome->id + i)->name, "part-" + std::to_string(i));
  }
  StatusOr<InsertOutcome> replay = store_->InsertFields(batch, &claim);
  ASSERT_TRUE(replay.ok());
  EXPECT_TRUE(replay->replayed);
  EXPECT_EQ(replay->id, outcome->id);
  EXPECT_EQ(store_->ListFields({})->size(), 4u);
  EXPECT_EQ(store_->InsertFields({}).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(StoreTest, InsertFieldsStoresNothingWhenOneRowFails) {
  // A trigger behind the store's back refuses the second row of the batch.
  RawDb(options_.path)
      .Exec(
          "CREATE TRIGGER refuse_bad BEFORE INSERT ON fields WHEN NEW.name = 'bad' "
          "BEGIN SELECT RAISE(ABORT, 'refused'); END");
  std::vector<FieldRecord> batch(3);
  for (FieldRecord& record : batch) record.field_json = "{}";
  batch[0].name = "good";
  batch[1].name = "bad";
  const IdempotencyClaim claim{"POST /v1/fields", "failing", "hash"};
  EXPECT_FALSE(store_->InsertFields(batch, &claim).ok());
  EXPECT_TRUE(store_->ListFields({})->empty());
  EXPECT_FALSE(store_->LookupIdempotency(claim.scope, claim.key)->has_value());
}

TEST_F(StoreTest, UnknownIdsAreNotFound) {
  EXPECT_EQ(store_->GetField(42).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->DeleteField(42).code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->GetMission(42).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->UpdateMissionStatus(42, MissionStatus::kDispatched).status().code(),
            StatusCode::kNotFound);
  EXPECT_EQ(store_->GetRobot("r9").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->FindTokenByHash("00").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->DeleteToken(42).code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->ReadTelemetry(42, {}).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->SummarizeTelemetry(42).status().code(), StatusCode::kNotFound);
  MissionRecord mission;
  mission.field_id = 42;
  EXPECT_EQ(store_->InsertMission(mission).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(RawDb(options_.path).Int("SELECT count(*) FROM missions"), 0);
}

TEST_F(StoreTest, ListFieldsPagesByIdAndDeletedIdsAreNotReused) {
  std::vector<int64_t> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(AddField("f" + std::to_string(i)));
  StatusOr<std::vector<FieldRecord>> page = store_->ListFields({0, 2});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->size(), 2u);
  EXPECT_EQ((*page)[0].id, ids[0]);
  EXPECT_EQ((*page)[1].id, ids[1]);
  page = store_->ListFields({(*page)[1].id, 2});
  ASSERT_EQ(page->size(), 2u);
  EXPECT_EQ((*page)[0].id, ids[2]);
  page = store_->ListFields({ids[4], 2});
  EXPECT_TRUE(page->empty());
  EXPECT_EQ(store_->ListFields({0, 0}).status().code(), StatusCode::kInvalidArgument);

  ASSERT_TRUE(store_->DeleteField(ids[4]).ok());
  EXPECT_GT(AddField("after delete"), ids[4]);
}

TEST_F(StoreTest, MissionsAreStoredAndFilteredByFieldAndStatus) {
  const int64_t north = AddField("north"), south = AddField("south");
  const int64_t a = AddMission(north), b = AddMission(south), c = AddMission(north);
  now_unix_ms_ = kPinnedUnixMs + 500;
  ASSERT_TRUE(store_->UpdateMissionStatus(c, MissionStatus::kDispatched, "robot-1").ok());

  StatusOr<MissionRecord> read = store_->GetMission(a);
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->field_id, north);
  EXPECT_EQ(read->status, MissionStatus::kPlanned);
  EXPECT_EQ(read->robot_id, "");
  EXPECT_EQ(read->request_json, R"({"field_id":)" + std::to_string(north) + "}");
  EXPECT_EQ(read->document, R"({"path":[]})");
  EXPECT_EQ(read->created_unix_ms, kPinnedUnixMs);
  EXPECT_EQ(read->updated_unix_ms, kPinnedUnixMs);

  auto ids = [&](MissionFilter filter, ListQuery query = {}) {
    std::vector<int64_t> out;
    StatusOr<std::vector<MissionRecord>> list = store_->ListMissions(filter, query);
    EXPECT_TRUE(list.ok()) << list.status().ToString();
    if (list.ok()) {
      for (const MissionRecord& m : *list) out.push_back(m.id);
    }
    return out;
  };
  EXPECT_EQ(ids({}), (std::vector<int64_t>{a, b, c}));
  EXPECT_EQ(ids({north, std::nullopt}), (std::vector<int64_t>{a, c}));
  EXPECT_EQ(ids({std::nullopt, MissionStatus::kPlanned}), (std::vector<int64_t>{a, b}));
  EXPECT_EQ(ids({north, MissionStatus::kDispatched}), (std::vector<int64_t>{c}));
  EXPECT_EQ(ids({south, MissionStatus::kDispatched}), (std::vector<int64_t>{}));
  EXPECT_EQ(ids({north, std::nullopt}, {a, 1}), (std::vector<int64_t>{c}));
  EXPECT_EQ(ids({}, {0, 2}), (std::vector<int64_t>{a, b}));
}

TEST_F(StoreTest, StatusUpdatesFollowTheLifecycleAndRefreshTimeAndEtag) {
  const int64_t id = AddMission(AddField());
  const MissionRecord planned = *store_->GetMission(id);

  now_unix_ms_ = kPinnedUnixMs + 1000;
  StatusOr<MissionRecord> dispatched =
      store_->UpdateMissionStatus(id, MissionStatus::kDispatched, "robot-7");
  ASSERT_TRUE(dispatched.ok()) << dispatched.status().ToString();
  EXPECT_EQ(dispatched->status, MissionStatus::kDispatched);
  EXPECT_EQ(dispatched->robot_id, "robot-7");
  EXPECT_EQ(dispatched->updated_unix_ms, kPinnedUnixMs + 1000);
  EXPECT_EQ(dispatched->created_unix_ms, kPinnedUnixMs);
  EXPECT_NE(dispatched->etag, planned.etag);
  const MissionRecord stored = *store_->GetMission(id);
  EXPECT_EQ(stored.status, MissionStatus::kDispatched);
  EXPECT_EQ(stored.etag, dispatched->etag);
  EXPECT_EQ(stored.updated_unix_ms, kPinnedUnixMs + 1000);

  // The same status again (robot_id empty: keep it) changes nothing.
  now_unix_ms_ = kPinnedUnixMs + 2000;
  StatusOr<MissionRecord> again = store_->UpdateMissionStatus(id, MissionStatus::kDispatched);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->robot_id, "robot-7");
  EXPECT_EQ(again->etag, dispatched->etag);
  EXPECT_EQ(again->updated_unix_ms, kPinnedUnixMs + 1000);

  // Accepted -> running -> completed, then nothing more.
  for (MissionStatus to :
       {MissionStatus::kAccepted, MissionStatus::kRunning, MissionStatus::kCompleted}) {
    ASSERT_TRUE(store_->UpdateMissionStatus(id, to).ok()) << MissionStatusName(to);
  }
  EXPECT_EQ(store_->GetMission(id)->status, MissionStatus::kCompleted);
}

TEST_F(StoreTest, IllegalTransitionIsRefusedAndChangesNothing) {
  const int64_t id = AddMission(AddField());
  const MissionRecord before = *store_->GetMission(id);
  now_unix_ms_ = kPinnedUnixMs + 1000;
  StatusOr<MissionRecord> result = store_->UpdateMissionStatus(id, MissionStatus::kRunning, "r1");
  EXPECT_EQ(result.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(result.status().message().find("planned to running"), std::string::npos)
      << result.status().message();
  const MissionRecord after = *store_->GetMission(id);
  EXPECT_EQ(after.status, MissionStatus::kPlanned);
  EXPECT_EQ(after.robot_id, "");
  EXPECT_EQ(after.etag, before.etag);
  EXPECT_EQ(after.updated_unix_ms, before.updated_unix_ms);

  ASSERT_TRUE(store_->UpdateMissionStatus(id, MissionStatus::kCancelled).ok());
  EXPECT_EQ(store_->UpdateMissionStatus(id, MissionStatus::kCompleted).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_TRUE(store_->UpdateMissionStatus(id, MissionStatus::kDispatched, "r2").ok());
}

TEST_F(StoreTest, DeleteFieldWithActiveMissionIsRefusedAndDeletesNothing) {
  const int64_t field = AddField();
  const int64_t idle = AddMission(field), active = AddMission(field);
  ASSERT_TRUE(store_->UpdateMissionStatus(active, MissionStatus::kDispatched, "r1").ok());
  ASSERT_TRUE(store_->UpdateMissionStatus(active, MissionStatus::kAccepted).ok());
  const int64_t active_run = store_->GetMission(active)->current_run_id;
  store_->telemetry_writer().Enqueue({Row(active_run, 0), Row(active_run, 1)});
  ASSERT_TRUE(store_->telemetry_writer().Flush().ok());

  const Status status = store_->DeleteField(field);
  EXPECT_EQ(status.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(status.message().find("accepted"), std::string::npos) << status.message();
  EXPECT_TRUE(store_->GetField(field).ok());
  EXPECT_TRUE(store_->GetMission(idle).ok());
  EXPECT_TRUE(store_->GetMission(active).ok());
  EXPECT_EQ(store_->SummarizeTelemetry(active_run)->count, 2);

  // Once the mission is over, the field goes.
  ASSERT_TRUE(store_->UpdateMissionStatus(active, MissionStatus::kAborted).ok());
  EXPECT_TRUE(store_->DeleteField(field).ok());
}

TEST_F(StoreTest, DeleteFieldCascadesToMissionsTelemetryAndIdempotencyKeys) {
  const int64_t keep = AddField("keep");
  const int64_t keep_mission = AddMission(keep);
  const int64_t keep_run = AddRun(keep_mission);
  const IdempotencyClaim field_claim{"POST /v1/fields", "k-field", "h1"};
  FieldRecord field;
  field.name = "doomed";
  field.field_json = "{}";
  const int64_t doomed = store_->InsertField(field, &field_claim)->id;
  MissionRecord mission;
  mission.field_id = doomed;
  const IdempotencyClaim mission_claim{"POST /v1/missions", "k-mission", "h2"};
  const int64_t doomed_mission = store_->InsertMission(mission, &mission_claim)->id;
  const int64_t completed_mission = AddMission(doomed);
  for (MissionStatus to : {MissionStatus::kDispatched, MissionStatus::kAccepted,
                           MissionStatus::kRunning, MissionStatus::kCompleted}) {
    ASSERT_TRUE(store_->UpdateMissionStatus(completed_mission, to).ok());
  }
  const int64_t doomed_run = AddRun(doomed_mission);
  ASSERT_TRUE(store_->UpdateRunStatus(doomed_run, MissionStatus::kCancelled).ok());
  const int64_t completed_run = store_->GetMission(completed_mission)->current_run_id;
  store_->telemetry_writer().Enqueue({Row(doomed_run, 0), Row(completed_run, 0), Row(keep_run, 0)});
  ASSERT_TRUE(store_->telemetry_writer().Flush().ok());

  ASSERT_TRUE(store_->DeleteField(doomed).ok());
  EXPECT_EQ(store_->GetField(doomed).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->GetMission(doomed_mission).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->GetMission(completed_mission).status().code(), StatusCode::kNotFound);
  EXPECT_FALSE(store_->LookupIdempotency(field_claim.scope, field_claim.key)->has_value());
  EXPECT_FALSE(store_->LookupIdempotency(mission_claim.scope, mission_claim.key)->has_value());
  RawDb raw(options_.path);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM telemetry"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM runs"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM idempotency_keys"), 0);
  EXPECT_TRUE(store_->GetMission(keep_mission).ok());
  EXPECT_EQ(store_->SummarizeTelemetry(keep_run)->count, 1);
}

TEST_F(StoreTest, IdempotencyClaimReplaysTheFirstInsert) {
  const IdempotencyClaim claim{"POST /v1/fields", "key-1", "hash-a"};
  FieldRecord field;
  field.name = "first";
  field.field_json = "{}";
  StatusOr<InsertOutcome> first = store_->InsertField(field, &claim);
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->replayed);

  field.name = "second";
  StatusOr<InsertOutcome> replay = store_->InsertField(field, &claim);
  ASSERT_TRUE(replay.ok());
  EXPECT_TRUE(replay->replayed);
  EXPECT_EQ(replay->id, first->id);
  EXPECT_EQ(replay->stored_request_hash, "hash-a");

  // A reused key with another body: still nothing inserted, the stored hash tells the caller.
  const IdempotencyClaim reused{"POST /v1/fields", "key-1", "hash-b"};
  StatusOr<InsertOutcome> different = store_->InsertField(field, &reused);
  ASSERT_TRUE(different.ok());
  EXPECT_TRUE(different->replayed);
  EXPECT_EQ(different->id, first->id);
  EXPECT_EQ(different->stored_request_hash, "hash-a");
  EXPECT_EQ(store_->ListFields({})->size(), 1u);
  EXPECT_EQ(store_->GetField(first->id)->name, "first");

  StatusOr<std::optional<InsertOutcome>> lookup = store_->LookupIdempotency(claim.scope, "key-1");
  ASSERT_TRUE(lookup.ok() && lookup->has_value());
  EXPECT_EQ((*lookup)->id, first->id);
  EXPECT_EQ((*lookup)->stored_request_hash, "hash-a");
  EXPECT_FALSE(store_->LookupIdempotency(claim.scope, "key-2")->has_value());

  // Keys are per scope.
  MissionRecord mission;
  mission.field_id = first->id;
  const IdempotencyClaim mission_claim{"POST /v1/missions", "key-1", "hash-c"};
  StatusOr<InsertOutcome> m1 = store_->InsertMission(mission, &mission_claim);
  ASSERT_TRUE(m1.ok());
  EXPECT_FALSE(m1->replayed);
  StatusOr<InsertOutcome> m2 = store_->InsertMission(mission, &mission_claim);
  ASSERT_TRUE(m2.ok());
  EXPECT_TRUE(m2->replayed);
  EXPECT_EQ(m2->id, m1->id);
  EXPECT_EQ(store_->ListMissions({}, {})->size(), 1u);
}

TEST_F(StoreTest, RobotsUpsertAndList) {
  ASSERT_TRUE(store_->UpsertRobot({"r2", "Two", 10, ""}).ok());
  ASSERT_TRUE(store_->UpsertRobot({"r1", "One", 20, R"({"x":1})"}).ok());
  ASSERT_TRUE(store_->UpsertRobot({"r2", "Two bis", 30, R"({"x":2})"}).ok());
  StatusOr<RobotRecord> r2 = store_->GetRobot("r2");
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->name, "Two bis");
  EXPECT_EQ(r2->last_seen_unix_ms, 30);
  EXPECT_EQ(r2->state_json, R"({"x":2})");
  StatusOr<std::vector<RobotRecord>> all = store_->ListRobots();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ((*all)[0].id, "r1");
  EXPECT_EQ((*all)[1].id, "r2");
  EXPECT_EQ(store_->UpsertRobot({"", "nameless", 0, ""}).code(), StatusCode::kInvalidArgument);
}

TEST_F(StoreTest, TokensInsertFindListDeleteCount) {
  EXPECT_EQ(*store_->CountTokens(), 0);
  StatusOr<TokenRecord> admin = store_->InsertToken("bootstrap", Role::kAdmin, "aa11");
  ASSERT_TRUE(admin.ok()) << admin.status().ToString();
  EXPECT_EQ(admin->created_unix_ms, kPinnedUnixMs);
  StatusOr<TokenRecord> viewer = store_->InsertToken("dashboard", Role::kViewer, "bb22");
  ASSERT_TRUE(viewer.ok());
  EXPECT_EQ(store_->InsertToken("again", Role::kOperator, "aa11").status().code(),
            StatusCode::kFailedPrecondition);

  StatusOr<TokenRecord> found = store_->FindTokenByHash("bb22");
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->id, viewer->id);
  EXPECT_EQ(found->name, "dashboard");
  EXPECT_EQ(found->role, Role::kViewer);
  EXPECT_EQ(*store_->CountTokens(), 2);
  ASSERT_EQ(store_->ListTokens()->size(), 2u);
  EXPECT_EQ(store_->ListTokens()->front().role, Role::kAdmin);

  ASSERT_TRUE(store_->DeleteToken(admin->id).ok());
  EXPECT_EQ(store_->FindTokenByHash("aa11").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(*store_->CountTokens(), 1);
}

TEST_F(StoreTest, SessionsCarryTheirTokensRoleAndGoWithTheToken) {
  StatusOr<TokenRecord> admin = store_->InsertToken("admin", Role::kAdmin, "aa11");
  StatusOr<TokenRecord> viewer = store_->InsertToken("viewer", Role::kViewer, "bb22");
  ASSERT_TRUE(admin.ok() && viewer.ok());
  const int64_t t0 = kPinnedUnixMs;
  // The role written is ignored: the token's is read back.
  ASSERT_TRUE(store_->InsertSession({"s1", viewer->id, Role::kAdmin, t0, t0 + 1000}).ok());
  ASSERT_TRUE(store_->InsertSession({"s2", admin->id, Role::kViewer, t0, t0 + 1000}).ok());
  StatusOr<SessionRecord> found = store_->FindSessionByHash("s1");
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_EQ(found->token_id, viewer->id);
  EXPECT_EQ(found->role, Role::kViewer);
  EXPECT_EQ(found->created_unix_ms, t0);
  EXPECT_EQ(found->expires_unix_ms, t0 + 1000);
  EXPECT_EQ(store_->InsertSession({"s1", admin->id, Role::kAdmin, t0, t0 + 1000}).code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(store_->InsertSession({"s3", 999, Role::kAdmin, t0, t0 + 1000}).code(),
            StatusCode::kNotFound);

  // Revoking the token deletes its sessions, and only those.
  ASSERT_TRUE(store_->DeleteToken(viewer->id).ok());
  EXPECT_EQ(store_->FindSessionByHash("s1").status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(store_->FindSessionByHash("s2").ok());

  ASSERT_TRUE(store_->DeleteSession("s2").ok());
  EXPECT_EQ(store_->FindSessionByHash("s2").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->DeleteSession("s2").code(), StatusCode::kNotFound);
}

TEST_F(StoreTest, ASignInDeletesTheSessionsExpiredByThen) {
  StatusOr<TokenRecord> token = store_->InsertToken("t", Role::kOperator, "aa11");
  ASSERT_TRUE(token.ok());
  const int64_t t0 = kPinnedUnixMs;
  ASSERT_TRUE(store_->InsertSession({"old", token->id, Role::kOperator, t0, t0 + 10}).ok());
  ASSERT_TRUE(store_->InsertSession({"live", token->id, Role::kOperator, t0, t0 + 100}).ok());
  // Found while expired: expiry is the caller's to check.
  ASSERT_TRUE(store_->InsertSession({"new", token->id, Role::kOperator, t0 + 5, t0 + 50}).ok());
  EXPECT_TRUE(store_->FindSessionByHash("old").ok());
  ASSERT_TRUE(store_->InsertSession({"newer", token->id, Role::kOperator, t0 + 10, t0 + 60}).ok());
  EXPECT_EQ(store_->FindSessionByHash("old").status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(store_->FindSessionByHash("live").ok());
  EXPECT_TRUE(store_->FindSessionByHash("new").ok());
  EXPECT_EQ(RawDb(options_.path).Int("SELECT count(*) FROM sessions"), 3);
}

TEST_F(StoreTest, EightThreadsInsertingFieldsLoseNothing) {
  constexpr int kThreads = 8, kPerThread = 40;
  std::vector<std::thread> threads;
  std::vector<std::vector<int64_t>> ids(kThreads);
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kPerThread; ++i) {
        FieldRecord field;
        field.name = "t" + std::to_string(t) + "-" + std::to_string(i);
        field.field_json = "{}";
        const IdempotencyClaim claim{"POST /v1/fields", field.name, "h"};
        StatusOr<InsertOutcome> outcome = store_->InsertField(field, &claim);
        ASSERT_TRUE(outcome.ok()) << outcome.status().ToString();
        ids[t].push_back(outcome->id);
        ASSERT_TRUE(store_->ListFields({0, 5}).ok());  // readers interleaved with writers
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  std::set<int64_t> unique;
  for (const auto& list : ids) unique.insert(list.begin(), list.end());
  EXPECT_EQ(unique.size(), static_cast<size_t>(kThreads * kPerThread));
  EXPECT_EQ(store_->ListFields({0, 1000})->size(), static_cast<size_t>(kThreads * kPerThread));
}

TEST_F(StoreTest, ReadersAreNotBlockedByAnOpenWriteTransaction) {
  const int64_t field = AddField("committed");
  options_.busy_timeout_ms = 0;  // a blocked read would fail at once with "database is locked"
  Reopen();
  RawDb other(options_.path);
  other.Exec("BEGIN IMMEDIATE");
  other.Exec(
      "INSERT INTO fields (name, field_json, etag, created_unix_ms) "
      "VALUES ('uncommitted', '{}', 'x', 0)");

  auto reads = std::async(std::launch::async, [&] {
    for (int i = 0; i < 50; ++i) {
      StatusOr<std::vector<FieldRecord>> list = store_->ListFields({});
      if (!list.ok()) return list.status();
      if (list->size() != 1) return Status::Internal("saw the uncommitted row");
      if (!store_->GetField(field).ok()) return Status::Internal("lost the committed row");
    }
    return Status::Ok();
  });
  const Status status = reads.get();
  EXPECT_TRUE(status.ok()) << status.ToString();
  // The store's writer, by contrast, needs the write lock.
  const StatusOr<InsertOutcome> blocked = store_->InsertField(FieldRecord{});
  EXPECT_EQ(blocked.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(blocked.status().message().find("locked"), std::string::npos)
      << blocked.status().message();
  other.Exec("COMMIT");
  EXPECT_EQ(store_->ListFields({})->size(), 2u);
}

TEST_F(StoreTest, BackupIsAReadableConsistentCopy) {
  const int64_t field = AddField("saved");
  const int64_t run = AddRun(AddMission(field));
  store_->telemetry_writer().Enqueue({Row(run, 0), Row(run, 1), Row(run, 2)});
  ASSERT_TRUE(store_->telemetry_writer().Flush().ok());
  const std::string copy = dir_.File("backup.db");
  ASSERT_TRUE(store_->Backup(copy).ok());
  EXPECT_EQ(store_->Backup(copy).code(), StatusCode::kFailedPrecondition);  // never overwrite

  RawDb raw(copy);
  EXPECT_EQ(raw.Text("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(raw.Int("SELECT count(*) FROM telemetry"), 3);
  StoreOptions copy_options = options_;
  copy_options.path = copy;
  StatusOr<std::unique_ptr<Store>> restored = Store::Open(copy_options);
  ASSERT_TRUE(restored.ok()) << restored.status().ToString();
  EXPECT_EQ((*restored)->GetField(field)->name, "saved");
  EXPECT_EQ((*restored)->GetField(field)->etag, store_->GetField(field)->etag);
  EXPECT_EQ((*restored)->SummarizeTelemetry(run)->max_seq, 2);
}

TEST_F(StoreTest, DatabaseSizeCountsFileAndWal) {
  const int64_t before = store_->DatabaseSizeBytes();
  EXPECT_GT(before, 0);
  FieldRecord big;
  big.field_json = std::string(200000, 'x');
  ASSERT_TRUE(store_->InsertField(big).ok());
  EXPECT_GT(store_->DatabaseSizeBytes(), before + 200000);
}

TEST_F(StoreTest, MissionEventsAreALogPerMissionDeletedWithIt) {
  const int64_t field = AddField();
  const int64_t first = AddMission(field);
  const int64_t second = AddMission(field);
  MissionEventRecord e;
  e.mission_id = first;
  for (MissionEventKind kind : {MissionEventKind::kDispatched, MissionEventKind::kPauseRequested,
                                MissionEventKind::kPaused}) {
    e.kind = kind;
    e.path_s_m = kind == MissionEventKind::kPaused ? std::optional<double>(12.5) : std::nullopt;
    ASSERT_TRUE(store_->AppendMissionEvent(e).ok());
  }
  e.mission_id = second;
  e.kind = MissionEventKind::kResumedAfterRestart;
  ASSERT_TRUE(store_->AppendMissionEvent(e).ok());
  e.mission_id = 999;
  EXPECT_EQ(store_->AppendMissionEvent(e).status().code(), StatusCode::kNotFound);

  StatusOr<std::vector<MissionEventRecord>> events = store_->ListMissionEvents(first);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 3u);
  EXPECT_EQ((*events)[0].kind, MissionEventKind::kDispatched);
  EXPECT_EQ((*events)[2].kind, MissionEventKind::kPaused);
  EXPECT_EQ((*events)[2].path_s_m, 12.5);
  EXPECT_FALSE((*events)[1].path_s_m.has_value());
  EXPECT_LT((*events)[0].id, (*events)[1].id);
  EXPECT_EQ(store_->ListMissionEvents(second)->size(), 1u);
  ASSERT_TRUE(store_->DeleteField(field).ok());
  EXPECT_TRUE(store_->ListMissionEvents(first)->empty());
}

}  // namespace
}  // namespace furrow::storage
