// The run routes against a real furrowd: a mission's runs, each run's telemetry and report (kept
// once the run has ended, with an ETag), the mission-level routes meaning the latest run, and
// the errors of bad and foreign run ids.
#include <memory>
#include <string>
#include <vector>

#include "server/api_fixture.h"
#include "server/run_support.h"
#include "storage/store.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

// Samples along the x axis, x_m = sign * seq (so that two runs' samples tell apart).
std::vector<storage::TelemetryRow> Rows(int64_t first_seq, int64_t count, double sign) {
  std::vector<storage::TelemetryRow> rows;
  for (int64_t seq = first_seq; seq < first_seq + count; ++seq) {
    storage::TelemetryRow row;
    row.seq = seq;
    row.t_s = 0.1 * static_cast<double>(seq);
    row.x_m = sign * static_cast<double>(seq);
    row.speed_mps = 0.5;
    row.lateral_error_m = 0.01 * sign;
    rows.push_back(row);
  }
  return rows;
}

class RunsApiTest : public ApiTest {
 protected:
  void SetUp() override {
    ApiTest::SetUp();
    field_ = CreateField(PaperFieldJson());
    mission_ = CreateMission(field_);
    base_ = "/v1/missions/" + std::to_string(mission_);
  }

  // A cancelled first run of 10 samples and a completed second one of 20.
  void StoreTwoRuns() {
    std::unique_ptr<storage::Store> store = OpenStore();
    first_ =
        StoreEndedRun(*store, mission_, Rows(0, 10, 1), storage::MissionStatus::kCancelled, "r1");
    second_ =
        StoreEndedRun(*store, mission_, Rows(0, 20, -1), storage::MissionStatus::kCompleted, "r2");
  }

  std::string Run(int64_t run_id) const { return base_ + "/runs/" + std::to_string(run_id); }

  int64_t field_ = 0, mission_ = 0, first_ = 0, second_ = 0;
  std::string base_;
};

TEST_F(RunsApiTest, AMissionNeverDispatchedHasNoRunAndEmptyLatestRunRoutes) {
  EXPECT_TRUE(Json(Call("GET", base_, viewer_))["current_run_id"].is_null());
  const json runs = Json(Call("GET", base_ + "/runs", viewer_));
  EXPECT_EQ(runs["mission_id"], mission_);
  EXPECT_TRUE(runs["runs"].empty());
  const json telemetry = Json(Call("GET", base_ + "/telemetry", viewer_));
  EXPECT_TRUE(telemetry["run_id"].is_null());
  EXPECT_TRUE(telemetry["samples"].empty());
  const json report = Json(Call("GET", base_ + "/report", viewer_));
  EXPECT_TRUE(report["run_id"].is_null());
  EXPECT_EQ(report["status"], "planned");
  EXPECT_EQ(report["sample_count"], 0);
}

TEST_F(RunsApiTest, EachRunServesItsOwnTelemetryAndTheMissionRoutesTheLatest) {
  StoreTwoRuns();
  EXPECT_EQ(Json(Call("GET", base_, viewer_))["current_run_id"], second_);
  const json runs = Json(Call("GET", base_ + "/runs", viewer_))["runs"];
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0]["id"], first_);
  EXPECT_EQ(runs[0]["status"], "cancelled");
  EXPECT_EQ(runs[0]["robot_id"], "r1");
  EXPECT_EQ(runs[0]["sample_count"], 10);
  EXPECT_TRUE(runs[0]["started_at"].is_null());  // cancelled before it ran
  EXPECT_FALSE(runs[0]["ended_at"].is_null());
  EXPECT_TRUE(runs[0]["resumed_from_run_id"].is_null());
  EXPECT_EQ(runs[1]["id"], second_);
  EXPECT_EQ(runs[1]["status"], "completed");
  EXPECT_EQ(runs[1]["robot_id"], "r2");
  EXPECT_EQ(runs[1]["sample_count"], 20);
  EXPECT_FALSE(runs[1]["started_at"].is_null());
  EXPECT_EQ(Json(Call("GET", Run(first_), viewer_)), runs[0]);

  const json first = Json(Call("GET", Run(first_) + "/telemetry", viewer_));
  EXPECT_EQ(first["run_id"], first_);
  ASSERT_EQ(first["samples"].size(), 10u);
  EXPECT_EQ(first["samples"][9]["x_m"], 9.0);
  const json latest = Json(Call("GET", base_ + "/telemetry?limit=5&after_seq=14", viewer_));
  EXPECT_EQ(latest["run_id"], second_);
  ASSERT_EQ(latest["samples"].size(), 5u);
  EXPECT_EQ(latest["samples"][0]["seq"], 15);
  EXPECT_EQ(latest["samples"][0]["x_m"], -15.0);
  ClientResponse csv =
      Call("GET", Run(first_) + "/telemetry", viewer_, "", {{"Accept", "text/csv"}});
  EXPECT_EQ(csv.status, 200);
  EXPECT_NE(csv.body.find("\n9,"), std::string::npos) << csv.body;

  const json first_report = Json(Call("GET", Run(first_) + "/report", viewer_));
  EXPECT_EQ(first_report["run_id"], first_);
  EXPECT_EQ(first_report["status"], "cancelled");
  EXPECT_EQ(first_report["sample_count"], 10);
  const json latest_report = Json(Call("GET", base_ + "/report", viewer_));
  EXPECT_EQ(latest_report["run_id"], second_);
  EXPECT_EQ(latest_report["status"], "completed");
  EXPECT_EQ(latest_report["sample_count"], 20);
  EXPECT_EQ(latest_report, Json(Call("GET", Run(second_) + "/report", viewer_)));
}

TEST_F(RunsApiTest, AnEndedRunsReportIsKeptWithAnETagUntilALateSample) {
  StoreTwoRuns();
  ClientResponse computed = Call("GET", Run(first_) + "/report", viewer_);
  ASSERT_EQ(computed.status, 200) << computed.body;
  const std::string etag = computed.Header("ETag");
  ASSERT_FALSE(etag.empty());
  EXPECT_EQ(Call("GET", Run(first_) + "/report", viewer_, "", {{"If-None-Match", etag}}).status,
            304);
  // The list shows the kept report's lateral RMS; the second run's report was never read, so
  // none is kept for it.
  const json listed = Json(Call("GET", base_ + "/runs", viewer_))["runs"][0];
  EXPECT_EQ(listed["lateral_rms_m"], Json(computed)["metrics"]["lateral_m"]["rms"]);
  EXPECT_TRUE(Json(Call("GET", base_ + "/runs", viewer_))["runs"][1]["lateral_rms_m"].is_null());

  // A late sample of the cancelled run: stored under it, and its report computed again.
  {
    std::unique_ptr<storage::Store> store = OpenStore();
    std::vector<storage::TelemetryRow> late = Rows(10, 1, 1);
    late[0].run_id = first_;
    store->telemetry_writer().Enqueue(late);
    ASSERT_TRUE(store->telemetry_writer().Flush().ok());
  }
  ClientResponse again =
      Call("GET", Run(first_) + "/report", viewer_, "", {{"If-None-Match", etag}});
  ASSERT_EQ(again.status, 200) << again.body;
  EXPECT_EQ(Json(again)["sample_count"], 11);
  EXPECT_NE(again.Header("ETag"), etag);
  EXPECT_EQ(Json(Call("GET", Run(second_) + "/report", viewer_))["sample_count"], 20);
}

TEST_F(RunsApiTest, BadAndForeignRunIdsAreNotFound) {
  StoreTwoRuns();
  const int64_t other = CreateMission(field_);
  const std::string other_base = "/v1/missions/" + std::to_string(other);
  for (const std::string& suffix :
       {std::string(""), std::string("/telemetry"), std::string("/report")}) {
    SCOPED_TRACE(suffix);
    ExpectProblem(Call("GET", other_base + "/runs/" + std::to_string(first_) + suffix, viewer_),
                  404, "", "not a run of mission");
    ExpectProblem(Call("GET", base_ + "/runs/abc" + suffix, viewer_), 404, "", "abc");
    ExpectProblem(Call("GET", base_ + "/runs/0" + suffix, viewer_), 404);
    ExpectProblem(Call("GET", base_ + "/runs/99999" + suffix, viewer_), 404, "", "run 99999");
    ExpectProblem(
        Call("GET", "/v1/missions/99999/runs/" + std::to_string(first_) + suffix, viewer_), 404);
  }
  ExpectProblem(Call("GET", "/v1/missions/99999/runs", viewer_), 404);
  ExpectProblem(Call("GET", "/v1/missions/x/runs", viewer_), 404);
  ExpectProblem(Call("GET", Run(first_) + "/telemetry?limit=0", viewer_), 400, "", "limit");
  EXPECT_EQ(Call("GET", base_ + "/runs", "").status, 401);
}

}  // namespace
}  // namespace furrow::testing
