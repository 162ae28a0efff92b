// POST /v1/missions/{id}/resume of an aborted or cancelled run, through a real furrowd process
// with a scripted robot (loopback DDS): the new run it creates, where that run starts, the order
// the robot gets, the resumed run's report, and every refusal (problem+json, nothing written).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fleet_api_fixture.h"

namespace furrow::testing {
namespace {

using fleet::RobotMode;
using nlohmann::json;

// Not the default overlap, so that the option is seen to reach the start position.
constexpr double kOverlapM = 0.75;

class ResumeRunApiTest : public FleetApiFixture {
 protected:
  std::vector<std::string> ExtraArgs() const override {
    return {"--resume-overlap-m", std::to_string(kOverlapM)};
  }

  json Runs(int64_t mission) { return Json(Call("GET", Base(mission) + "/runs", viewer_))["runs"]; }

  // Dispatches the mission to `robot`, which runs it and reports samples whose path positions
  // climb to `reached_s_m`; once they are stored the run is cancelled. Returns its order.
  fleet::MissionOrder CancelledRun(ScriptedRobot& robot, int64_t mission, double reached_s_m) {
    std::size_t orders = robot.order_count();
    EXPECT_EQ(Call("POST", Base(mission) + "/dispatch", operator_,
                   R"({"robot_id":")" + robot.id() + "\"}")
                  .status,
              202);
    std::optional<fleet::MissionOrder> order = robot.WaitForOrder(orders + 1);
    EXPECT_TRUE(order);
    if (!order) return {};
    robot.Work(*order, RobotMode::kRunning, 0.3);
    EXPECT_TRUE(WaitUntil([&] { return MissionStatus(mission) == "running"; }, 10));
    std::vector<fleet::TelemetrySample> samples(11);
    for (int i = 0; i <= 10; ++i) {
      samples[i].seq = i;
      samples[i].t_s = i * 0.1;
      samples[i].path_s_m = reached_s_m * i / 10;
    }
    // Out of order on the wire: the confirmed position is the largest, not the last.
    std::swap(samples[9], samples[10]);
    EXPECT_TRUE(robot.link().SendTelemetry(mission, order->run_id, samples).ok());
    EXPECT_TRUE(WaitUntil([&] { return Runs(mission).back().value("sample_count", 0) == 11; }, 10));
    const std::size_t cancels = robot.CommandCount(fleet::CommandKind::kCancel);
    EXPECT_EQ(Call("POST", Base(mission) + "/cancel", operator_).status, 202);
    std::optional<fleet::Command> cancel =
        robot.WaitForCommandOf(fleet::CommandKind::kCancel, cancels + 1);
    EXPECT_TRUE(cancel);
    if (cancel) {
      robot.Report([&](fleet::RobotState& s) {
        s.command_id = cancel->command_id;
        s.mode = RobotMode::kCancelled;
      });
    }
    EXPECT_TRUE(WaitUntil([&] { return MissionStatus(mission) == "cancelled"; }, 10));
    EXPECT_TRUE(WaitForRobotStatus(robot.id(), "online"));
    return *order;
  }
};

TEST_F(ResumeRunApiTest, ACancelledRunResumesFromItsLastConfirmedPositionLessTheOverlap) {
  ScriptedRobot robot("r1");
  robot.Report();
  ASSERT_TRUE(WaitForRobotStatus("r1", "online"));
  const int64_t mission = NewMission();
  const fleet::MissionOrder first = CancelledRun(robot, mission, 10.0);
  EXPECT_EQ(first.start_s_m, 0);
  EXPECT_EQ(Runs(mission)[0]["confirmed_s_m"], 10.0);

  ExpectProblem(Call("POST", Base(mission) + "/resume", viewer_), 403);
  ClientResponse resumed = Call("POST", Base(mission) + "/resume", operator_);
  ASSERT_EQ(resumed.status, 202) << resumed.body;
  const json answer = Json(resumed);
  EXPECT_EQ(answer["status"], "dispatched");
  const json run = answer["run"];
  EXPECT_GT(run["id"].get<int64_t>(), first.run_id);
  EXPECT_EQ(run["resumed_from_run_id"], first.run_id);
  EXPECT_DOUBLE_EQ(run["start_s_m"].get<double>(), 10.0 - kOverlapM);
  EXPECT_EQ(run["robot_id"], "r1");
  EXPECT_EQ(run["status"], "dispatched");
  EXPECT_EQ(answer["current_run_id"], run["id"]);
  EXPECT_EQ(resumed.Header("Location"),
            Base(mission) + "/runs/" + std::to_string(run["id"].get<int64_t>()));

  // The robot's order starts the new run there.
  std::optional<fleet::MissionOrder> order = robot.WaitForOrder(2);
  ASSERT_TRUE(order);
  EXPECT_EQ(order->run_id, run["id"].get<int64_t>());
  EXPECT_EQ(order->mission_id, mission);
  EXPECT_DOUBLE_EQ(order->start_s_m, 10.0 - kOverlapM);
  EXPECT_EQ(order->segments.size(), first.segments.size());
  const json runs = Runs(mission);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[1]["id"], run["id"]);
  EXPECT_DOUBLE_EQ(runs[1]["start_s_m"].get<double>(), 10.0 - kOverlapM);
  EXPECT_EQ(runs[1]["resumed_from_run_id"], first.run_id);
  EXPECT_EQ(runs[0]["status"], "cancelled");  // the first run keeps its end

  // The resumed run goes on to the end; its report is measured from where it started and maps
  // both runs.
  robot.Work(*order, RobotMode::kRunning, 0.5);
  const double length_m = Json(Call("GET", Base(mission), viewer_))["stats"]["path_length_m"];
  std::vector<fleet::TelemetrySample> samples(5);
  for (int i = 0; i < 5; ++i) {
    samples[i].seq = i;
    samples[i].t_s = i * 0.1;
    samples[i].path_s_m = order->start_s_m + (length_m - order->start_s_m) * i / 4;
  }
  ASSERT_TRUE(robot.link().SendTelemetry(mission, order->run_id, samples).ok());
  ASSERT_TRUE(WaitUntil([&] { return Runs(mission)[1].value("sample_count", 0) == 5; }, 10));
  const json report = Json(Call("GET", Base(mission) + "/report", viewer_));
  EXPECT_EQ(report["run_id"], order->run_id);
  EXPECT_EQ(report["resumed_from_run_id"], first.run_id);
  EXPECT_DOUBLE_EQ(report["path_progress"]["start_s_m"].get<double>(), order->start_s_m);
  EXPECT_DOUBLE_EQ(report["path_progress"]["reached_s_m"].get<double>(), length_m);
  EXPECT_DOUBLE_EQ(report["path_progress"]["share_of_run"].get<double>(), 1.0);
  EXPECT_EQ(report["as_seeded"]["runs"], json::array({first.run_id, order->run_id}));
  const json first_report = Json(
      Call("GET", Base(mission) + "/runs/" + std::to_string(first.run_id) + "/report", viewer_));
  EXPECT_EQ(first_report["as_seeded"]["runs"], json::array({first.run_id}));
  EXPECT_TRUE(first_report["resumed_from_run_id"].is_null());
  EXPECT_DOUBLE_EQ(first_report["path_progress"]["share_of_run"].get<double>(), 10.0 / length_m);
}

TEST_F(ResumeRunApiTest, ABodyNamesTheStartAndTheRunsOwnRobot) {
  ScriptedRobot robot("r1");
  robot.Report();
  ASSERT_TRUE(WaitForRobotStatus("r1", "online"));
  const int64_t mission = NewMission();
  CancelledRun(robot, mission, 6.0);
  ClientResponse resumed =
      Call("POST", Base(mission) + "/resume", operator_, R"({"from_s_m":2.25,"robot_id":"r1"})");
  ASSERT_EQ(resumed.status, 202) << resumed.body;
  EXPECT_DOUBLE_EQ(Json(resumed)["run"]["start_s_m"].get<double>(), 2.25);
  std::optional<fleet::MissionOrder> order = robot.WaitForOrder(2);
  ASSERT_TRUE(order);
  EXPECT_DOUBLE_EQ(order->start_s_m, 2.25);

  // A run that confirmed no position is resumed where it started, whatever the overlap.
  const std::size_t cancels = robot.CommandCount(fleet::CommandKind::kCancel);
  ASSERT_EQ(Call("POST", Base(mission) + "/cancel", operator_).status, 202);
  std::optional<fleet::Command> cancel =
      robot.WaitForCommandOf(fleet::CommandKind::kCancel, cancels + 1);
  ASSERT_TRUE(cancel);
  robot.Report([&](fleet::RobotState& s) {
    s.command_id = cancel->command_id;
    s.mode = RobotMode::kCancelled;
  });
  ASSERT_TRUE(WaitUntil([&] { return MissionStatus(mission) == "cancelled"; }, 10));
  ASSERT_TRUE(WaitForRobotStatus("r1", "online"));
  ClientResponse again = Call("POST", Base(mission) + "/resume", operator_);
  ASSERT_EQ(again.status, 202) << again.body;
  EXPECT_DOUBLE_EQ(Json(again)["run"]["start_s_m"].get<double>(), 2.25);
  EXPECT_EQ(Json(again)["run"]["resumed_from_run_id"], order->run_id);
  EXPECT_EQ(Runs(mission).size(), 3u);
}

// A furrowd restarted before the robot took the resumed run's order sends it again, with the
// run's start.
TEST_F(ResumeRunApiTest, ARestartedFurrowdSendsTheResumedOrderAgainWithItsStart) {
  ScriptedRobot robot("r1");
  robot.Report();
  ASSERT_TRUE(WaitForRobotStatus("r1", "online"));
  const int64_t mission = NewMission();
  CancelledRun(robot, mission, 8.0);
  ClientResponse resumed =
      Call("POST", Base(mission) + "/resume", operator_, R"({"from_s_m":4.5})");
  ASSERT_EQ(resumed.status, 202) << resumed.body;
  std::optional<fleet::MissionOrder> order = robot.WaitForOrder(2);
  ASSERT_TRUE(order);
  ASSERT_TRUE(daemon_->Restart().ok());
  const std::size_t before = robot.order_count();
  std::optional<fleet::MissionOrder> again = robot.WaitForOrder(before + 1, 20);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->run_id, order->run_id);
  EXPECT_DOUBLE_EQ(again->start_s_m, 4.5);
}

TEST_F(ResumeRunApiTest, ResumeErrorsAreProblemsAndWriteNothing) {
  ScriptedRobot robot("r1");
  robot.Report();
  ASSERT_TRUE(WaitForRobotStatus("r1", "online"));

  // No run.
  const int64_t planned = NewMission();
  ExpectProblem(Call("POST", Base(planned) + "/resume", operator_, R"({"from_s_m":1})"), 409, "",
                "never dispatched");
  ExpectProblem(Call("POST", Base(planned) + "/resume", operator_), 409, "", "never dispatched");
  ExpectProblem(Call("POST", "/v1/missions/99999/resume", operator_, R"({"from_s_m":1})"), 404);

  // Bad bodies: 422 at the member, 400 for JSON that does not parse.
  const std::string resume = Base(planned) + "/resume";
  ExpectProblem(Call("POST", resume, operator_, R"({"from_s_m":-0.5})"), 422, "/from_s_m");
  ExpectProblem(Call("POST", resume, operator_, R"({"from_s_m":"3"})"), 422, "/from_s_m");
  ExpectProblem(Call("POST", resume, operator_, R"({"from_s_m":1e400})"), 422, "/from_s_m");
  ExpectProblem(Call("POST", resume, operator_, R"({"robot_id":""})"), 422, "/robot_id");
  ExpectProblem(Call("POST", resume, operator_, R"({"at":1})"), 422, "/at");
  ExpectProblem(Call("POST", resume, operator_, R"([1])"), 422);
  ExpectProblem(Call("POST", resume, operator_, R"({"from_s_m":)"), 400);

  const int64_t mission = NewMission();
  CancelledRun(robot, mission, 5.0);
  const double length_m = Json(Call("GET", Base(mission), viewer_))["stats"]["path_length_m"];
  // Beyond the path: 422 naming its length, no run made.
  ClientResponse beyond =
      Call("POST", Base(mission) + "/resume", operator_, json{{"from_s_m", length_m + 1}}.dump());
  ExpectProblem(beyond, 422, "/from_s_m", "path's length");
  char length_text[32];
  std::snprintf(length_text, sizeof length_text, "%.2f m", length_m);
  EXPECT_NE(Json(beyond).value("detail", "").find(length_text), std::string::npos) << beyond.body;
  // Another robot than the run's: 409 naming both.
  ClientResponse other = Call("POST", Base(mission) + "/resume", operator_, R"({"robot_id":"r2"})");
  ExpectProblem(other, 409, "", "'r1'");
  EXPECT_NE(Json(other).value("detail", "").find("'r2'"), std::string::npos) << other.body;
  EXPECT_EQ(Runs(mission).size(), 1u);

  ASSERT_EQ(Call("POST", Base(mission) + "/resume", operator_).status, 202);
  std::optional<fleet::MissionOrder> order = robot.WaitForOrder(2);
  ASSERT_TRUE(order);
  robot.Work(*order, RobotMode::kRunning, 0.6);
  ASSERT_TRUE(WaitUntil([&] { return MissionStatus(mission) == "running"; }, 10));
  // A run still running: pause and resume are for that.
  ExpectProblem(Call("POST", Base(mission) + "/resume", operator_, R"({"from_s_m":1})"), 409, "",
                "/pause");
  // Without a body the running run is resumed as before: nothing to do, no new run.
  ASSERT_EQ(Call("POST", Base(mission) + "/resume", operator_).status, 202);
  EXPECT_EQ(Runs(mission).size(), 2u);

  // The latest run completed: nothing to resume.
  robot.Work(*order, RobotMode::kCompleted, 1.0);
  ASSERT_TRUE(WaitUntil([&] { return MissionStatus(mission) == "completed"; }, 10));
  ExpectProblem(Call("POST", Base(mission) + "/resume", operator_, R"({"from_s_m":1})"), 409, "",
                "completed");
  ExpectProblem(Call("POST", Base(mission) + "/resume", operator_), 409, "", "completed");
  EXPECT_EQ(Runs(mission).size(), 2u);
}

TEST_F(ResumeRunApiTest, AnOfflineRobotIsRefusedAndNoRunIsWritten) {
  const int64_t mission = NewMission();
  {
    ScriptedRobot robot("r1");
    robot.Report();
    ASSERT_TRUE(WaitForRobotStatus("r1", "online"));
    CancelledRun(robot, mission, 4.0);
  }
  ASSERT_TRUE(WaitForRobotStatus("r1", "offline"));
  ExpectProblem(Call("POST", Base(mission) + "/resume", operator_), 409, "", "offline");
  const json runs = Runs(mission);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["status"], "cancelled");
  EXPECT_EQ(MissionStatus(mission), "cancelled");
}

}  // namespace
}  // namespace furrow::testing
