// Disk full: furrowd's data dir on a small tmpfs, filled by a filler file and then by writes.
// Every write path answers 507 problem+json saying the disk is full; reads keep working; furrowd
// keeps running; telemetry is not acknowledged while it cannot be stored (the robot keeps it);
// the file stays sound; once the filler is deleted, writes succeed again and every telemetry
// sample is stored exactly once. Needs mount(2) (root or CAP_SYS_ADMIN), skipped otherwise.
// And a database locked by another process: writes are 503 with Retry-After, reads work.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <functional>

#include "api_fixture.h"
#include "fleet_support.h"
#include "support/fault_support.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

constexpr int64_t kTmpfsBytes = 8 << 20;
// Left free by the filler, for the writes that then fill the disk.
constexpr int64_t kLeftForWritesBytes = 64 << 10;
constexpr int kMaxFillingPosts = 500;
// A write that finds the disk full rolls back and leaves its part-written WAL frames as room
// that a smaller write can reuse; the checks below go from small writes to large ones, so at
// most a small write or two still fit before each one is refused.
constexpr int kAttemptsUntilRefused = 3;
constexpr double kWaitS = 15;
const char kSmallField[] = R"({"name":"%s","boundary":[[0,0],[12,0],[12,6],[0,6]]})";

std::string FieldBody(const std::string& name) {
  char body[256];
  std::snprintf(body, sizeof body, kSmallField, name.c_str());
  return body;
}

class DiskFullTest : public ApiTest {
 protected:
  void SetUp() override {
    StatusOr<std::unique_ptr<SmallTmpfs>> fs = SmallTmpfs::Mount(kTmpfsBytes);
    if (!fs.ok()) GTEST_SKIP() << fs.status().message();
    fs_ = std::move(fs).value();
    ApiTest::SetUp();
    if (HasFatalFailure()) return;
    robot_ = std::make_unique<ScriptedRobot>("r1");
    idle_robot_ = std::make_unique<ScriptedRobot>("r2");
  }

  // furrowd and the robot go before the file system they write to.
  void TearDown() override {
    robot_.reset();
    idle_robot_.reset();
    daemon_.reset();
    fs_.reset();
  }

  FurrowdOptions Options() const override {
    FurrowdOptions options;
    options.data_dir = fs_->path() + "/data";
    options.args = {"--domain", std::to_string(TestDdsDomain()), "--robot-lease-s", "1"};
    return options;
  }

  static std::string MissionBody(int64_t field_id) {
    return json{{"field_id", field_id},
                {"order", "paper"},
                {"swath_width_m", 1.0},
                {"measure_coverage", false}}
        .dump();
  }
  int64_t Id(const ClientResponse& response) {
    EXPECT_TRUE(response.status == 201) << response.status << " " << response.body;
    return response.status == 201 ? Json(response).value("id", int64_t{0}) : 0;
  }

  // Calls attempt(0), attempt(1), ... until one is refused: each answer before it is a success
  // (the write fit in room a rolled-back write left), the refusal is a 507 problem saying the
  // disk is full. Returns the refused attempt's index (-1 when none was refused).
  int ExpectRefusedAsFull(const std::string& what,
                          const std::function<ClientResponse(int attempt)>& attempt) {
    SCOPED_TRACE(what + " on a full disk");
    for (int i = 0; i < kAttemptsUntilRefused; ++i) {
      ClientResponse response = attempt(i);
      if (response.status / 100 == 2) continue;
      ExpectProblem(response, 507, "", "disk");
      EXPECT_NE(Json(response).value("detail", "").find("full"), std::string::npos)
          << response.body;
      return i;
    }
    ADD_FAILURE() << what << " succeeded " << kAttemptsUntilRefused << " times on a full disk";
    return -1;
  }

  std::vector<fleet::TelemetrySample> Samples(int64_t first, int64_t count) {
    std::vector<fleet::TelemetrySample> samples(static_cast<size_t>(count));
    for (int64_t i = 0; i < count; ++i) {
      samples[i].seq = first + i;
      samples[i].t_s = 0.02 * static_cast<double>(first + i);
      samples[i].x_m = 0.01 * static_cast<double>(first + i);
    }
    return samples;
  }

  json Report(int64_t mission) {
    return Json(Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_));
  }

  bool WaitForOnline(const std::string& robot_id) {
    return WaitUntil(
        [&] {
          ClientResponse robot = Call("GET", "/v1/robots/" + robot_id, viewer_);
          return robot.status == 200 && Json(robot).value("status", "") == "online";
        },
        kWaitS);
  }

  std::unique_ptr<SmallTmpfs> fs_;
  std::unique_ptr<ScriptedRobot> robot_;       // runs the mission whose telemetry is checked
  std::unique_ptr<ScriptedRobot> idle_robot_;  // takes the dispatch checked on a full disk
};

TEST_F(DiskFullTest, WritesAre507ReadsWorkTelemetryWaitsAndAllRecoversWhenSpaceReturns) {
  // Before: a field and missions, spares to delete and cancel, the robot online, telemetry
  // stored and acknowledged.
  const int64_t field = CreateField(FieldBody("kept"));
  const int64_t mission =
      CreateMission(field, {{"swath_width_m", 1.0}, {"measure_coverage", false}});
  const int64_t to_dispatch =
      CreateMission(field, {{"swath_width_m", 1.0}, {"measure_coverage", false}});
  std::vector<int64_t> spare_fields, spare_missions, spare_tokens;
  for (int i = 0; i < kAttemptsUntilRefused; ++i) {
    spare_fields.push_back(CreateField(FieldBody("spare-" + std::to_string(i))));
    spare_missions.push_back(
        CreateMission(field, {{"swath_width_m", 1.0}, {"measure_coverage", false}}));
    spare_tokens.push_back(Id(Call("POST", "/v1/tokens", admin_, R"({"role":"viewer"})")));
  }
  // furrowd stores a robot's telemetry only for a mission dispatched to it; a second robot,
  // idle, takes the dispatch that the full disk refuses.
  robot_->Report();
  idle_robot_->Report();
  ASSERT_TRUE(WaitForOnline("r1"));
  ASSERT_TRUE(WaitForOnline("r2"));
  ClientResponse dispatched = Call("POST", "/v1/missions/" + std::to_string(mission) + "/dispatch",
                                   operator_, R"({"robot_id":"r1"})");
  ASSERT_EQ(dispatched.status, 202) << dispatched.body;
  std::optional<fleet::MissionOrder> order = robot_->WaitForOrder(1, kWaitS);
  ASSERT_TRUE(order);
  robot_->Work(*order, fleet::RobotMode::kRunning);
  // Settled before the disk fills: a status write refused later would be a large write, and
  // its rolled-back frames room for the small writes checked below.
  ASSERT_TRUE(WaitUntil(
      [&] {
        return Json(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_))
                   .value("status", "") == "running";
      },
      kWaitS));
  constexpr int64_t kStoredBefore = 200;
  ASSERT_TRUE(robot_->link().SendTelemetry(mission, order->run_id, Samples(0, kStoredBefore)).ok());
  ASSERT_TRUE(WaitUntil([&] { return robot_->link().unacked_samples() == 0; }, kWaitS))
      << robot_->link().unacked_samples()
      << " samples unacknowledged; stored: " << Report(mission).dump()
      << "; furrowd: " << daemon_->StderrText();

  // Full: the filler leaves a little room, and fields are posted until one is refused.
  ASSERT_TRUE(fs_->Fill(kLeftForWritesBytes).ok());
  int filling_posts = 0;
  for (;; ++filling_posts) {
    ASSERT_LT(filling_posts, kMaxFillingPosts) << fs_->FreeBytes() << " bytes still free";
    ClientResponse response =
        Call("POST", "/v1/fields", operator_, FieldBody("fill-" + std::to_string(filling_posts)));
    if (response.status == 201) continue;
    ExpectProblem(response, 507, "", "full");
    break;
  }
  EXPECT_GT(filling_posts, 0) << "the room the filler left took no write";
  RecordProperty("writes_until_full", filling_posts);

  // Every write path, smallest writes first.
  ExpectRefusedAsFull("DELETE /v1/fields/{id}", [&](int i) {
    return Call("DELETE", "/v1/fields/" + std::to_string(spare_fields[i]), operator_);
  });
  ExpectRefusedAsFull("POST /v1/fields", [&](int i) {
    return Call("POST", "/v1/fields", operator_, FieldBody("refused-" + std::to_string(i)));
  });
  ExpectRefusedAsFull("DELETE /v1/tokens/{id}", [&](int i) {
    return Call("DELETE", "/v1/tokens/" + std::to_string(spare_tokens[i]), admin_);
  });
  ExpectRefusedAsFull("POST /v1/tokens", [&](int) {
    return Call("POST", "/v1/tokens", admin_, R"({"role":"viewer"})");
  });
  auto keyed_post = [&](const std::string& key) {
    return Call("POST", "/v1/fields", operator_, FieldBody("keyed"), {{"Idempotency-Key", key}});
  };
  const int refused_key = ExpectRefusedAsFull("POST /v1/fields with Idempotency-Key", [&](int i) {
    return keyed_post("k" + std::to_string(i));
  });
  ExpectRefusedAsFull("POST /v1/missions/{id}/cancel", [&](int i) {
    return Call("POST", "/v1/missions/" + std::to_string(spare_missions[i]) + "/cancel", operator_);
  });
  const std::string dispatch = "/v1/missions/" + std::to_string(to_dispatch) + "/dispatch";
  ExpectProblem(Call("POST", dispatch, operator_, R"({"robot_id":"r2"})"), 507, "", "full");
  ExpectRefusedAsFull("POST /v1/missions", [&](int) {
    return Call("POST", "/v1/missions", operator_, MissionBody(field));
  });

  // Telemetry that cannot be stored is not acknowledged: the robot keeps it. (One batch, one
  // transaction: none of it fits. Checked before the link's first re-send, 5 s on.)
  constexpr int64_t kSentWhileFull = 2000;
  ASSERT_TRUE(robot_->link()
                  .SendTelemetry(mission, order->run_id, Samples(kStoredBefore, kSentWhileFull))
                  .ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_EQ(robot_->link().unacked_samples(), static_cast<size_t>(kSentWhileFull));
  EXPECT_EQ(Report(mission)["sample_count"], kStoredBefore);
  // furrowd logs each refused batch, with its rows and the reason.
  int64_t logged_rows = 0;
  for (const nlohmann::json& line : daemon_->LogEvents("telemetry_not_stored")) {
    EXPECT_EQ(line.value("level", ""), "warn") << line.dump();
    EXPECT_NE(line.value("error", "").find("disk full"), std::string::npos) << line.dump();
    logged_rows += line.value("rows", int64_t{0});
  }
  EXPECT_EQ(logged_rows, kSentWhileFull) << daemon_->StderrText();

  // Reads keep working, furrowd keeps running, the file is sound.
  EXPECT_EQ(Call("GET", "/v1/fields/" + std::to_string(field), viewer_).status, 200);
  EXPECT_EQ(Call("GET", "/v1/fields?page_size=500", viewer_).status, 200);
  EXPECT_EQ(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_).status, 200);
  EXPECT_EQ(Call("GET", "/v1/missions/" + std::to_string(mission) + "/telemetry", viewer_).status,
            200);
  EXPECT_EQ(Call("GET", "/v1/robots", viewer_).status, 200);
  EXPECT_EQ(Call("GET", "/metrics", admin_).status, 200);
  ExpectStillServing();
  EXPECT_TRUE(daemon_->running());
  EXPECT_EQ(OfflineDatabase(daemon_->database_path()).IntegrityCheck(), "ok");

  // Space returns: writes succeed, the refused key was never stored, the kept telemetry is
  // re-sent and stored once.
  fs_->Unfill();
  CreateField(FieldBody("after"));
  Id(Call("POST", "/v1/tokens", admin_, R"({"role":"viewer"})"));
  if (refused_key >= 0) {
    const std::string key = "k" + std::to_string(refused_key);
    ClientResponse first = keyed_post(key);
    EXPECT_EQ(first.status, 201) << first.body;
    EXPECT_FALSE(first.HasHeader("Idempotent-Replayed"));
    ClientResponse replay = keyed_post(key);
    EXPECT_EQ(replay.status, 201) << replay.body;
    EXPECT_EQ(replay.Header("Idempotent-Replayed"), "true");
    EXPECT_EQ(Json(replay)["id"], Json(first)["id"]);
  }
  CreateMission(field, {{"swath_width_m", 1.0}, {"measure_coverage", false}});
  ClientResponse redispatched = Call("POST", dispatch, operator_, R"({"robot_id":"r2"})");
  EXPECT_EQ(redispatched.status, 202) << redispatched.body;
  EXPECT_TRUE(idle_robot_->WaitForOrder(1, kWaitS));

  EXPECT_TRUE(WaitUntil([&] { return robot_->link().unacked_samples() == 0; }, kWaitS))
      << robot_->link().unacked_samples() << " samples still unacknowledged";
  const json report = Report(mission);
  EXPECT_EQ(report["sample_count"], kStoredBefore + kSentWhileFull) << report.dump();
  EXPECT_EQ(report["seq"]["contiguous"], kStoredBefore + kSentWhileFull - 1) << report.dump();
  EXPECT_EQ(report["seq"]["missing"], 0) << report.dump();
  const std::string metrics = Call("GET", "/metrics", admin_).body;
  EXPECT_NE(metrics.find("furrow_telemetry_rows_written_total " +
                         std::to_string(kStoredBefore + kSentWhileFull) + "\n"),
            std::string::npos)
      << metrics;

  StatusOr<int> exit_code = daemon_->Stop(kWaitS);
  ASSERT_TRUE(exit_code.ok()) << exit_code.status().ToString();
  EXPECT_EQ(*exit_code, 0) << daemon_->StderrText();
  EXPECT_EQ(OfflineDatabase(daemon_->database_path()).IntegrityCheck(), "ok");
}

// Where the daemon cannot tell whether the failure will pass (here: another process holds the
// database's write lock past furrowd's 5 s busy_timeout), a write is 503 with Retry-After.
using LockedDatabaseTest = ApiTest;

TEST_F(LockedDatabaseTest, WritesAre503WithRetryAfterAndReadsWork) {
  const int64_t field = CreateField(FieldBody("kept"));
  sqlite3* holder = nullptr;
  ASSERT_EQ(sqlite3_open(daemon_->database_path().c_str(), &holder), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(holder, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  ClientResponse refused = Call("POST", "/v1/fields", operator_, FieldBody("while-locked"));
  EXPECT_EQ(Call("GET", "/v1/fields/" + std::to_string(field), viewer_).status, 200);
  sqlite3_exec(holder, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(holder);
  ExpectProblem(refused, 503, "", "locked");
  EXPECT_EQ(refused.Header("Retry-After"), "2");
  CreateField(FieldBody("after"));
}

}  // namespace
}  // namespace furrow::testing
