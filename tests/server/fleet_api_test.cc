// The fleet routes through a real furrowd process (its own DDS domain, loopback) with a scripted
// robot in the test process: dispatch and cancel over HTTP, the robots resource, and the
// Server-Sent Events stream of a mission from its first status to its end.
#include <gtest/gtest.h>

#include <thread>

#include "api/geojson.h"
#include "fleet_api_fixture.h"
#include "support/timeout_scale.h"

namespace furrow::testing {
namespace {

using fleet::RobotMode;
using nlohmann::json;

class FleetApiTest : public FleetApiFixture {};

TEST_F(FleetApiTest, DispatchRunsAMissionAndTheEventStreamFollowsItToTheEnd) {
  ScriptedRobot robot("r1");
  robot.Report();
  ASSERT_TRUE(WaitForRobotStatus("r1", "online")) << Robot("r1").dump();
  const int64_t mission = NewMission();

  HttpClient events = OpenEvents(mission, "?hz=50");
  std::string stream;
  // The stream ends by itself: a wait for something that must happen, so it scales.
  std::thread reader([&] { stream = events.ReadUntilClose(ScaledTimeout(20)); });

  ClientResponse dispatched = Call("POST", "/v1/missions/" + std::to_string(mission) + "/dispatch",
                                   operator_, R"({"robot_id":"r1"})");
  ASSERT_EQ(dispatched.status, 202) << dispatched.body;
  EXPECT_EQ(Json(dispatched)["status"], "dispatched");
  EXPECT_EQ(Json(dispatched)["robot_id"], "r1");
  std::optional<fleet::MissionOrder> order = robot.WaitForOrder();
  ASSERT_TRUE(order);
  robot.Work(*order, RobotMode::kRunning, 0.5);
  ASSERT_TRUE(WaitUntil([&] { return MissionStatus(mission) == "running"; }, 10));
  json listed = Json(Call("GET", "/v1/robots", viewer_));
  ASSERT_EQ(listed["robots"].size(), 1u);
  const json r1 = listed["robots"][0];
  EXPECT_EQ(r1["id"], "r1");
  EXPECT_EQ(r1["status"], "busy");
  EXPECT_EQ(r1["mission_id"], mission);
  EXPECT_EQ(r1["mode"], "running");
  EXPECT_DOUBLE_EQ(r1["progress"].get<double>(), 0.5);
  EXPECT_TRUE(r1["pose"].contains("heading_rad"));
  EXPECT_EQ(r1["last_seen"].get<std::string>().back(), 'Z');

  std::vector<fleet::TelemetrySample> samples(20);
  for (int i = 0; i < 20; ++i) {
    samples[i].seq = i;
    samples[i].t_s = i * 0.1;
  }
  ASSERT_TRUE(robot.link().SendTelemetry(mission, order->run_id, samples).ok());
  ASSERT_TRUE(WaitUntil(
      [&] {
        return Json(Call("GET", "/v1/missions/" + std::to_string(mission) + "/report",
                         viewer_))["seq"]["contiguous"] == 19;
      },
      10));
  robot.Work(*order, RobotMode::kCompleted, 1.0);
  reader.join();

  std::vector<std::pair<std::string, json>> parsed = ParseEvents(stream);
  ASSERT_FALSE(parsed.empty()) << stream;
  EXPECT_NE(stream.find("Content-Type: text/event-stream"), std::string::npos) << stream;
  EXPECT_EQ(parsed.front().first, "status");
  // The first event is the status when the subscription started, which may be just before or
  // just after the dispatch (the stream is read on another thread).
  const std::string first = parsed.front().second.value("status", "");
  EXPECT_TRUE(first == "planned" || first == "dispatched") << first;
  EXPECT_EQ(parsed.back().first, "status");
  EXPECT_EQ(parsed.back().second["status"], "completed");
  EXPECT_EQ(parsed.back().second["mission_id"], mission);
  int telemetry = 0;
  for (const auto& [event, data] : parsed) {
    if (event == "telemetry") {
      ++telemetry;
      EXPECT_TRUE(data.contains("x_m")) << data.dump();
    }
  }
  EXPECT_EQ(telemetry, 20);  // 10 Hz of mission time under the 50 Hz cap
  EXPECT_EQ(MissionStatus(mission), "completed");
}

TEST_F(FleetApiTest, EventStreamOfACancelledPlannedMissionEndsAfterTheCancel) {
  const int64_t mission = NewMission();
  HttpClient events = OpenEvents(mission);
  std::string stream;
  std::thread reader([&] { stream = events.ReadUntilClose(ScaledTimeout(10)); });
  // Let the subscription start before the change.
  ASSERT_TRUE(daemon_->WaitForLogEvent("request", 5, 5));  // tokens, field, mission, events
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ClientResponse cancelled =
      Call("POST", "/v1/missions/" + std::to_string(mission) + "/cancel", operator_);
  ASSERT_EQ(cancelled.status, 202) << cancelled.body;
  EXPECT_EQ(Json(cancelled)["status"], "cancelled");
  reader.join();
  std::vector<std::pair<std::string, json>> parsed = ParseEvents(stream);
  ASSERT_EQ(parsed.size(), 2u) << stream;
  EXPECT_EQ(parsed[0].second["status"], "planned");
  EXPECT_EQ(parsed[1].second["status"], "cancelled");
  // Cancelling again: not active or planned.
  ExpectProblem(Call("POST", "/v1/missions/" + std::to_string(mission) + "/cancel", operator_),
                409);
}

TEST_F(FleetApiTest, DispatchErrors) {
  const int64_t mission = NewMission();
  const std::string dispatch = "/v1/missions/" + std::to_string(mission) + "/dispatch";
  ExpectProblem(Call("POST", dispatch, operator_, R"({"robot_id":"ghost"})"), 404, "", "ghost");
  ExpectProblem(Call("POST", "/v1/missions/99999/dispatch", operator_, R"({"robot_id":"r1"})"),
                404);
  ExpectProblem(Call("POST", dispatch, operator_, R"({})"), 422, "/robot_id");
  ExpectProblem(Call("POST", dispatch, operator_, R"({"robot_id":7})"), 422, "/robot_id");
  ExpectProblem(Call("POST", dispatch, operator_, R"({"robot_id":"r1","x":1})"), 422, "/x");
  ExpectProblem(Call("POST", dispatch, viewer_, R"({"robot_id":"r1"})"), 403);
  ExpectProblem(Call("GET", "/v1/robots/ghost", viewer_), 404);

  ScriptedRobot robot("r1");
  robot.Report();
  ASSERT_TRUE(WaitForRobotStatus("r1", "online"));
  ASSERT_EQ(Call("POST", dispatch, operator_, R"({"robot_id":"r1"})").status, 202);
  // Busy robot, and a mission that is already dispatched.
  const int64_t other = NewMission();
  ExpectProblem(Call("POST", "/v1/missions/" + std::to_string(other) + "/dispatch", operator_,
                     R"({"robot_id":"r1"})"),
                409, "", "busy");
  ExpectProblem(Call("POST", dispatch, operator_, R"({"robot_id":"r1"})"), 409);
}

TEST_F(FleetApiTest, ARobotOnAGeoFieldHasLonLatBesideItsPose) {
  ClientResponse geo = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump(),
                            {{"Content-Type", "application/geo+json"}});
  ASSERT_EQ(geo.status, 201) << geo.body;
  const std::string projection = Json(geo)["projection"];
  const int64_t geo_mission = CreateMission(Json(geo)["id"].get<int64_t>(),
                                            {{"swath_width_m", 1.0}, {"measure_coverage", false}});
  const int64_t native_mission = NewMission();
  ScriptedRobot on_geo("geo-bot");
  on_geo.Report([&](fleet::RobotState& s) {
    s.mission_id = geo_mission;
    s.x_m = 5.25;
    s.y_m = 7.5;
  });
  ScriptedRobot on_native("plain-bot");
  on_native.Report([&](fleet::RobotState& s) {
    s.mission_id = native_mission;
    s.x_m = 5.25;
  });
  // Seen once the robot's resource shows the reported pose (404 before).
  auto reported = [&](const std::string& id) {
    const json robot = Robot(id);
    return robot.contains("pose") && robot["pose"].value("x_m", 0.0) == 5.25;
  };
  ASSERT_TRUE(WaitUntil([&] { return reported("geo-bot") && reported("plain-bot"); }, 10));
  json listed = Json(Call("GET", "/v1/robots", viewer_));
  ASSERT_EQ(listed["robots"].size(), 2u);
  for (const json& robot : listed["robots"]) {
    const json& pose = robot["pose"];
    if (robot["id"] == "plain-bot") {
      EXPECT_FALSE(pose.contains("lon")) << robot.dump();
      EXPECT_FALSE(pose.contains("lat")) << robot.dump();
      continue;
    }
    ASSERT_TRUE(pose.contains("lon")) << robot.dump();
    api::ApiResult<Vec2> back =
        api::ProjectLonLat(projection, pose["lon"].get<double>(), pose["lat"].get<double>());
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_NEAR(back->x(), 5.25, 0.01);
    EXPECT_NEAR(back->y(), 7.5, 0.01);
    EXPECT_EQ(Robot("geo-bot")["pose"], pose);  // the single robot's resource agrees
  }
}

TEST_F(FleetApiTest, RobotsSurviveARestartAsOffline) {
  {
    ScriptedRobot robot("r9");
    robot.Report();
    ASSERT_TRUE(WaitForRobotStatus("r9", "online"));
  }
  ASSERT_TRUE(WaitForRobotStatus("r9", "offline"));
  ASSERT_TRUE(daemon_->Restart().ok());
  json robot = Robot("r9");
  EXPECT_EQ(robot["status"], "offline") << robot.dump();
  EXPECT_TRUE(robot["last_seen"].is_string()) << robot.dump();
}

// The robot confirms `command` as the agent does: echoes its id, in the mode it leads to.
void Confirm(ScriptedRobot& robot, const fleet::Command& command, RobotMode mode) {
  robot.Report([&](fleet::RobotState& s) {
    s.command_id = command.command_id;
    s.mode = mode;
  });
}

TEST_F(FleetApiTest, PauseAndResumeReachTheRobotAndAreLifecycleEvents) {
  ScriptedRobot robot("r1");
  robot.Report();
  ASSERT_TRUE(WaitForRobotStatus("r1", "online"));
  const int64_t mission = NewMission();
  const std::string base = "/v1/missions/" + std::to_string(mission);
  HttpClient events = OpenEvents(mission, "?hz=50");
  // Subscribed once the stream's first status event is there: the dispatch comes after it.
  ASSERT_TRUE(events.ReadUntilContains("event: status", 10));
  std::string stream;
  std::thread reader([&] { stream = events.ReadUntilClose(ScaledTimeout(20)); });

  ASSERT_EQ(Call("POST", base + "/dispatch", operator_, R"({"robot_id":"r1"})").status, 202);
  std::optional<fleet::MissionOrder> order = robot.WaitForOrder();
  ASSERT_TRUE(order);
  robot.Work(*order, RobotMode::kRunning, 0.3);
  ASSERT_TRUE(WaitUntil([&] { return MissionStatus(mission) == "running"; }, 10));

  ExpectProblem(Call("POST", base + "/pause", viewer_), 403);
  ClientResponse paused = Call("POST", base + "/pause", operator_);
  ASSERT_EQ(paused.status, 202) << paused.body;
  EXPECT_EQ(Json(paused)["status"], "running");
  std::optional<fleet::Command> pause = robot.WaitForCommandOf(fleet::CommandKind::kPause);
  ASSERT_TRUE(pause);
  EXPECT_EQ(pause->mission_id, mission);
  // Asked again before the robot confirmed: the same wish, no new command.
  ASSERT_EQ(Call("POST", base + "/pause", operator_).status, 202);
  Confirm(robot, *pause, RobotMode::kPaused);
  // Re-sends carry the same id; no second pause command is made.
  if (auto resent = robot.WaitForCommandOf(fleet::CommandKind::kPause, 2, 1)) {
    EXPECT_EQ(resent->command_id, pause->command_id);
  }

  ASSERT_EQ(Call("POST", base + "/resume", operator_).status, 202);
  std::optional<fleet::Command> resume = robot.WaitForCommandOf(fleet::CommandKind::kResume);
  ASSERT_TRUE(resume);
  Confirm(robot, *resume, RobotMode::kRunning);
  robot.Work(*order, RobotMode::kCompleted, 1.0);
  reader.join();

  std::vector<std::string> lifecycle;
  for (const auto& [event, data] : ParseEvents(stream)) {
    if (event == "lifecycle") {
      EXPECT_EQ(data["mission_id"], mission);
      EXPECT_GT(data["at_unix_ms"].get<int64_t>(), 0);
      lifecycle.push_back(data["event"]);
    }
  }
  EXPECT_EQ(lifecycle, (std::vector<std::string>{"dispatched", "pause_requested", "paused",
                                                 "resume_requested", "resumed"}));
  // The report shows the pause, from the robot's confirmation of it to that of the resume.
  ASSERT_TRUE(WaitUntil([&] { return MissionStatus(mission) == "completed"; }, 10));
  const json pauses = Json(Call("GET", base + "/report", viewer_))["pauses"];
  EXPECT_EQ(pauses["count"], 1) << pauses.dump();
  EXPECT_FALSE(pauses["paused_now"].get<bool>());
  ASSERT_EQ(pauses["intervals"].size(), 1u);
  EXPECT_GE(pauses["intervals"][0]["duration_s"].get<double>(), 0);
  EXPECT_EQ(pauses["time_paused_s"], pauses["intervals"][0]["duration_s"]);
  EXPECT_EQ(pauses["intervals"][0]["resumed_at"].get<std::string>().back(), 'Z');
  // The run ended: nothing left to pause or resume.
  ExpectProblem(Call("POST", base + "/pause", operator_), 409, "", "completed");
  ExpectProblem(Call("POST", base + "/resume", operator_), 409, "", "completed");
}

TEST_F(FleetApiTest, PauseAndResumeErrors) {
  const int64_t mission = NewMission();
  const std::string base = "/v1/missions/" + std::to_string(mission);
  ExpectProblem(Call("POST", base + "/pause", operator_), 409, "", "never dispatched");
  ExpectProblem(Call("POST", base + "/resume", operator_), 409, "", "never dispatched");
  ExpectProblem(Call("POST", "/v1/missions/99999/pause", operator_), 404);
  ExpectProblem(Call("POST", "/v1/missions/99999/resume", operator_), 404);
  ExpectProblem(Call("POST", base + "/resume", viewer_), 403);
}

}  // namespace
}  // namespace furrow::testing
