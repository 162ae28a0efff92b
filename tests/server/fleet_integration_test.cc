// The whole fleet as real processes on loopback: furrowd plus simulated furrow-agent robots on
// a DDS domain of this test process's own. Missions are planned and dispatched over HTTP,
// tracked by the agents, and their telemetry reported back and stored.
#include <signal.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "api/codec.h"
#include "engine/as_seeded.h"
#include "server/api_fixture.h"
#include "server/fleet_support.h"
#include "support/child_process.h"
#include "support/dds_domain.h"
#include "support/timeout_scale.h"

#ifndef FURROW_AGENT
#error "FURROW_AGENT must name the furrow-agent binary"
#endif

namespace furrow::testing {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kLeaseS = 1.0;

class FleetIntegrationTest : public ApiTest {
 protected:
  FurrowdOptions Options() const override {
    FurrowdOptions options;
    options.args = {"--domain", std::to_string(domain_), "--dispatch-resend-s",
                    "0.5",      "--log-level",           "warn"};
    return options;
  }

  std::unique_ptr<ChildProcess> StartAgent(const std::string& robot_id,
                                           const std::string& time_scale = "40",
                                           std::vector<std::string> more_args = {}) {
    // clang-format off
    std::vector<std::string> args = {
        "--robot-id", robot_id, "--backend", "sim", "--time-scale", time_scale,
        "--domain", std::to_string(domain_), "--controller", "tuned-law+ff-pi",
        "--liveliness-lease-s", std::to_string(agent_lease_s_)};
    // clang-format on
    args.insert(args.end(), more_args.begin(), more_args.end());
    StatusOr<std::unique_ptr<ChildProcess>> agent = ChildProcess::Start(FURROW_AGENT, args);
    EXPECT_TRUE(agent.ok()) << agent.status().ToString();
    return agent.ok() ? std::move(agent).value() : nullptr;
  }

  // The event stream of the mission at `base` (1 Hz telemetry), subscribed: its first status
  // event has arrived, so a dispatch made after this call is on it.
  HttpClient SubscribedEvents(const std::string& base) {
    HttpClient events = daemon_->Client(10);
    EXPECT_TRUE(events.Connect().ok());
    EXPECT_TRUE(events
                    .SendRaw("GET " + base +
                             "/events?hz=1 HTTP/1.1\r\nHost: t\r\nAuthorization: Bearer " +
                             viewer_ + "\r\nAccept: text/event-stream\r\n\r\n")
                    .ok());
    EXPECT_TRUE(events.ReadUntilContains("event: status", 10));
    return events;
  }

  // Dispatches the mission to the robot and pauses it over HTTP once samples are stored; returns
  // when the robot reports paused.
  void DispatchAndPauseOnceRunning(int64_t mission, const std::string& robot_id) {
    ASSERT_EQ(Dispatch(mission, robot_id).status, 202);
    ASSERT_TRUE(WaitFor([&] { return Report(mission)["sample_count"].get<int64_t>() > 20; }, 30));
    ASSERT_EQ(Call("POST", "/v1/missions/" + std::to_string(mission) + "/pause", operator_).status,
              202);
    ASSERT_TRUE(WaitFor([&] { return Robot(robot_id).value("mode", "") == "paused"; }, 10));
  }

  // Polls over HTTP, so every 50 ms.
  template <typename Probe>
  bool WaitFor(Probe probe, double timeout_s) {
    return WaitUntil(probe, timeout_s, 0.05);
  }

  json Robot(const std::string& id) {
    ClientResponse response = Call("GET", "/v1/robots/" + id, viewer_);
    return response.status == 200 ? Json(response) : json();
  }

  bool RobotIs(const std::string& id, const std::string& status) {
    const json robot = Robot(id);
    return robot.is_object() && robot.value("status", "") == status;
  }

  std::string MissionStatus(int64_t mission) {
    return Json(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_))
        .value("status", "");
  }

  ClientResponse Dispatch(int64_t mission, const std::string& robot) {
    return Call("POST", "/v1/missions/" + std::to_string(mission) + "/dispatch", operator_,
                json{{"robot_id", robot}}.dump());
  }

  json Report(int64_t mission) {
    return Json(Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_));
  }

  // A random point (the same in every run) between 20 % and 70 % of the mission, as a share of its
  // path length, in the middle of a row: the as-seeded check around the restart then measures
  // the restart, not the row ends, where a car's tool goes down and up (and leaves what the map
  // shows there with or without a restart).
  double KillPointMidRow(int64_t mission_id, unsigned seed) {
    api::ApiResult<Mission> mission = api::MissionFromJson(
        Json(Call("GET", "/v1/missions/" + std::to_string(mission_id), viewer_)));
    EXPECT_TRUE(mission.ok());
    if (!mission.ok()) return 0.5;
    const double length_m = SummarizeSegments(mission->segments).path_length_m;
    std::vector<double> row_middles;
    double s_m = 0;
    for (const Segment& segment : mission->segments) {
      const double middle = (s_m + segment.length_m / 2) / length_m;
      if (segment.type == SegmentType::kSwath && segment.length_m >= 3 && middle >= 0.2 &&
          middle <= 0.7) {
        row_middles.push_back(middle);
      }
      s_m += segment.length_m;
    }
    EXPECT_FALSE(row_middles.empty());
    if (row_middles.empty()) return 0.5;
    std::mt19937 random(seed);
    return row_middles[std::uniform_int_distribution<size_t>(0, row_middles.size() - 1)(random)];
  }

  // Every seq in [0, max] stored exactly once, and the run tracked the planned path.
  void ExpectCompleteTelemetry(int64_t mission) {
    // The robot reports completion and sends its last batch at the same moment; the batch may
    // be stored a moment later.
    WaitFor([&] { return Report(mission)["metrics"]["outcome"] == "reached_end"; }, 5);
    const json report = Report(mission);
    SCOPED_TRACE(report.dump().substr(0, 400));
    const int64_t count = report["sample_count"].get<int64_t>();
    EXPECT_GT(count, 100);
    EXPECT_EQ(report["seq"]["min"], 0);
    EXPECT_EQ(report["seq"]["max"], count - 1);
    EXPECT_EQ(report["seq"]["missing"], 0);
    EXPECT_EQ(report["seq"]["contiguous"], count - 1);
    const json& metrics = report["metrics"];
    EXPECT_EQ(metrics["outcome"], "reached_end") << report.dump(1);
    EXPECT_NEAR(metrics["tracked_length_m"].get<double>(),
                metrics["planned_length_m"].get<double>(),
                0.05 * metrics["planned_length_m"].get<double>());
  }

  const int domain_ = TestDdsDomain();
  double agent_lease_s_ = kLeaseS;
};

TEST_F(FleetIntegrationTest, ThreeRobotsEachCompleteAMission) {
  const std::vector<std::string> robots = {"r1", "r2", "r3"};
  std::vector<std::unique_ptr<ChildProcess>> agents;
  for (const std::string& id : robots) agents.push_back(StartAgent(id));
  for (const std::string& id : robots) {
    ASSERT_TRUE(WaitFor([&] { return RobotIs(id, "online"); }, 20))
        << id << " " << Robot(id).dump() << "\nagent: " << agents[0]->StderrText()
        << "\nfurrowd: " << daemon_->StderrText();
  }
  EXPECT_EQ(Json(Call("GET", "/v1/robots", viewer_))["robots"].size(), 3u);
  const int64_t field = CreateField(kSmallField);
  std::vector<int64_t> missions;
  for (const std::string& id : robots) {
    missions.push_back(CreateMission(field, {{"swath_width_m", 0.5}}));
    ClientResponse dispatched = Dispatch(missions.back(), id);
    ASSERT_EQ(dispatched.status, 202) << dispatched.body;
  }
  for (int64_t mission : missions) {
    ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 60))
        << "mission " << mission << " is " << MissionStatus(mission);
  }
  for (int64_t mission : missions) ExpectCompleteTelemetry(mission);
  for (const std::string& id : robots)
    EXPECT_TRUE(WaitFor([&] { return RobotIs(id, "online"); }, 5));
}

// Each stored sample carries the agent's path position (its tracker's reference arc length),
// from the path's start to its end; the report measures every pose there, as the agent measured
// its own errors, so its lateral statistics are those of the agent's reported errors.
TEST_F(FleetIntegrationTest, StoredTelemetryCarriesThePathPositionTheReportMeasuresAt) {
  auto agent = StartAgent("r1");
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  ASSERT_EQ(Dispatch(mission, "r1").status, 202);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 60))
      << MissionStatus(mission);
  ExpectCompleteTelemetry(mission);
  const json report = Report(mission);
  const json samples =
      Json(Call("GET", "/v1/missions/" + std::to_string(mission) + "/telemetry?limit=100000",
                viewer_))["samples"];
  ASSERT_EQ(samples.size(), report["sample_count"].get<size_t>());
  EXPECT_EQ(report["path_position_count"], report["sample_count"]);
  double sum2 = 0, max_m = 0, last_s_m = 0;
  for (const json& sample : samples) {
    ASSERT_TRUE(sample["path_s_m"].is_number()) << sample.dump();
    // The reference may step back a little within a piece as the projection follows the robot.
    EXPECT_GT(sample["path_s_m"].get<double>(), last_s_m - 0.05) << sample.dump();
    last_s_m = sample["path_s_m"].get<double>();
    const double lateral_m = sample["lateral_error_m"].get<double>();
    sum2 += lateral_m * lateral_m;
    max_m = std::max(max_m, std::abs(lateral_m));
  }
  EXPECT_LT(samples.front()["path_s_m"].get<double>(), 0.05);
  EXPECT_NEAR(last_s_m, report["metrics"]["planned_length_m"].get<double>(), 0.05);
  const json& lateral = report["metrics"]["lateral_m"];
  EXPECT_NEAR(lateral["rms"].get<double>(), std::sqrt(sum2 / samples.size()), 1e-6);
  EXPECT_NEAR(lateral["max"].get<double>(), max_m, 1e-6);
}

TEST_F(FleetIntegrationTest, MissionCompletesAcrossAFurrowdCrash) {
  auto agent = StartAgent("r1", "10");
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  ASSERT_EQ(Dispatch(mission, "r1").status, 202);
  ASSERT_TRUE(WaitFor([&] { return Report(mission)["sample_count"].get<int64_t>() > 50; }, 30));
  daemon_->Kill();  // SIGKILL mid-mission; the robot keeps going and keeps its telemetry
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_TRUE(daemon_->Restart().ok());
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 90))
      << MissionStatus(mission);
  // The last acknowledged batches may arrive after the completion state.
  ASSERT_TRUE(WaitFor([&] { return Report(mission)["seq"]["missing"] == 0; }, 10));
  ExpectCompleteTelemetry(mission);
}

// furrowd with a short grace for an offline robot's run.
class FleetIntegrationShortGraceTest : public FleetIntegrationTest {
 protected:
  static constexpr double kGraceS = 3;
  FurrowdOptions Options() const override {
    FurrowdOptions options = FleetIntegrationTest::Options();
    options.args.insert(options.args.end(), {"--robot-lost-grace-s", std::to_string(kGraceS)});
    return options;
  }
};

TEST_F(FleetIntegrationShortGraceTest, KilledAgentGoesOfflineAndItsMissionAbortsAfterTheGrace) {
  auto agent = StartAgent("r1", "2");
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  ASSERT_EQ(Dispatch(mission, "r1").status, 202);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "running"; }, 20));
  agent->Kill();
  const auto killed = Clock::now();
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "offline"); }, 10 * kLeaseS));
  const auto offline_at = Clock::now();
  const double seen_offline_s = std::chrono::duration<double>(offline_at - killed).count();
  EXPECT_LT(seen_offline_s, kLeaseS + 2.0);
  EXPECT_EQ(MissionStatus(mission), "running");  // the run waits for the robot's return
  EXPECT_TRUE(WaitFor([&] { return MissionStatus(mission) == "aborted"; }, kGraceS + 5));
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - offline_at).count(), kGraceS - 0.5);
  const json offline = Robot("r1");
  EXPECT_FALSE(offline.value("last_seen", "").empty());
  // The same robot id comes back online and can be dispatched again.
  agent = StartAgent("r1");
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  EXPECT_EQ(Dispatch(mission, "r1").status, 202);
  EXPECT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 60));
}

TEST_F(FleetIntegrationTest, CancelAndDispatchRules) {
  auto agent = StartAgent("r1", "2");
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t field = CreateField(kSmallField);
  const int64_t mission = CreateMission(field, {{"swath_width_m", 0.5}});
  const int64_t other = CreateMission(field, {{"swath_width_m", 0.5}});
  ExpectProblem(Dispatch(mission, "ghost"), 404, "", "ghost");
  ExpectProblem(Dispatch(4242, "r1"), 404);
  ExpectProblem(Call("POST", "/v1/missions/" + std::to_string(mission) + "/dispatch", operator_,
                     R"({"robot":"r1"})"),
                422);
  ASSERT_EQ(Dispatch(mission, "r1").status, 202);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "running"; }, 20));
  ExpectProblem(Dispatch(mission, "r1"), 409);  // already running
  ExpectProblem(Dispatch(other, "r1"), 409);    // robot busy
  EXPECT_TRUE(RobotIs("r1", "busy"));
  ClientResponse cancelled =
      Call("POST", "/v1/missions/" + std::to_string(mission) + "/cancel", operator_);
  EXPECT_EQ(cancelled.status, 202) << cancelled.body;
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "cancelled"; }, 10));
  EXPECT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 10));
  // Zero velocity commanded: the robot comes to rest.
  EXPECT_TRUE(WaitFor([&] { return std::abs(Robot("r1").value("speed_mps", 1.0)) < 1e-3; }, 10))
      << Robot("r1").dump();
  ExpectProblem(Call("POST", "/v1/missions/" + std::to_string(mission) + "/cancel", operator_),
                409);
  // The robot takes the other mission once free.
  EXPECT_EQ(Dispatch(other, "r1").status, 202);
}

// The telemetry sample counts the agent logs as each mission ends ("ended" lines), in order.
std::vector<int64_t> EndedSampleCounts(const std::string& agent_stderr) {
  std::vector<int64_t> counts;
  std::istringstream lines(agent_stderr);
  for (std::string line; std::getline(lines, line);) {
    const json parsed = json::parse(line, nullptr, false);
    if (!parsed.is_object() || parsed.value("event", "") != "ended") continue;
    const std::string message = parsed.value("msg", "");
    const std::size_t end = message.rfind(" telemetry samples");
    const std::size_t start = message.rfind(", ", end);
    if (end == std::string::npos || start == std::string::npos) continue;
    counts.push_back(std::stoll(message.substr(start + 2, end - start - 2)));
  }
  return counts;
}

// A cancelled mission dispatched again is a second run: its telemetry (seqs from 0 again) is
// stored beside the first run's, not taken for re-deliveries of it, and each run's report is
// that run's: the first stops part-way, the second reaches the end.
TEST_F(FleetIntegrationTest, ASecondDispatchStoresASecondRunAndBothReportsAreTheirRuns) {
  auto agent = StartAgent("r1", "10");
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  const std::string base = "/v1/missions/" + std::to_string(mission);
  ASSERT_EQ(Dispatch(mission, "r1").status, 202);
  const int64_t first = Json(Call("GET", base, viewer_))["current_run_id"];
  ASSERT_TRUE(WaitFor([&] { return Report(mission)["sample_count"].get<int64_t>() > 50; }, 30));
  ASSERT_EQ(Call("POST", base + "/cancel", operator_).status, 202);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "cancelled"; }, 10));
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 10));

  ASSERT_EQ(Dispatch(mission, "r1").status, 202);
  const int64_t second = Json(Call("GET", base, viewer_))["current_run_id"];
  EXPECT_GT(second, first);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 90))
      << MissionStatus(mission) << "\nagent: " << agent->StderrText();

  // Both runs' telemetry in full: every sample the agent produced for each, seqs 0..n-1.
  const std::vector<int64_t> produced = EndedSampleCounts(agent->StderrText());
  ASSERT_EQ(produced.size(), 2u) << agent->StderrText();
  auto run_report = [&](int64_t run) {
    return Json(Call("GET", base + "/runs/" + std::to_string(run) + "/report", viewer_));
  };
  for (int i = 0; i < 2; ++i) {
    const int64_t run = i == 0 ? first : second;
    ASSERT_TRUE(
        WaitFor([&] { return run_report(run)["sample_count"].get<int64_t>() == produced[i]; }, 10))
        << "run " << run << ": " << run_report(run).dump().substr(0, 300);
    const json report = run_report(run);
    EXPECT_EQ(report["run_id"], run);
    EXPECT_EQ(report["seq"]["min"], 0);
    EXPECT_EQ(report["seq"]["max"], produced[i] - 1);
    EXPECT_EQ(report["seq"]["missing"], 0);
  }
  const json runs = Json(Call("GET", base + "/runs", viewer_))["runs"];
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0]["status"], "cancelled");
  EXPECT_EQ(runs[1]["status"], "completed");
  EXPECT_EQ(runs[0]["sample_count"], produced[0]);
  EXPECT_EQ(runs[1]["sample_count"], produced[1]);

  // The first run stopped part-way, the second drove the whole path.
  const json cancelled = run_report(first);
  const json completed = run_report(second);
  SCOPED_TRACE(cancelled.dump().substr(0, 400) + "\n" + completed.dump().substr(0, 400));
  EXPECT_EQ(cancelled["status"], "cancelled");
  EXPECT_EQ(completed["status"], "completed");
  const double planned_m = completed["metrics"]["planned_length_m"].get<double>();
  EXPECT_NE(cancelled["metrics"]["outcome"], "reached_end");
  EXPECT_LT(cancelled["metrics"]["tracked_length_m"].get<double>(), 0.9 * planned_m);
  EXPECT_EQ(completed["metrics"]["outcome"], "reached_end");
  EXPECT_NEAR(completed["metrics"]["tracked_length_m"].get<double>(), planned_m, 0.05 * planned_m);
  EXPECT_LT(produced[0], produced[1]);
  // The second run starts again at the path's start.
  const json second_start =
      Json(Call("GET", base + "/runs/" + std::to_string(second) + "/telemetry?limit=1", viewer_));
  EXPECT_LT(second_start["samples"][0]["path_s_m"].get<double>(), 0.05);
  // The mission-level report is the latest run's.
  EXPECT_EQ(Report(mission), completed);
}

// A folder for an agent's --state-dir, removed with the test.
class StateDir {
 public:
  StateDir() {
    char pattern[] = "/tmp/furrow-agent-state-XXXXXX";
    if (::mkdtemp(pattern) != nullptr) path_ = pattern;
  }
  ~StateDir() { std::filesystem::remove_all(path_); }
  const std::string& path() const { return path_; }
  std::string Read(const std::string& name) const {
    std::ifstream in(path_ + "/" + name);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  std::string path_;
};

// The stored samples' path positions, in seq order.
std::vector<std::pair<int64_t, double>> PathPositions(const json& samples) {
  std::vector<std::pair<int64_t, double>> out;
  for (const json& s : samples) out.emplace_back(s["seq"], s["path_s_m"].get<double>());
  return out;
}

// The as-seeded map of the stored samples on a 1 cm grid over a 2 m square centred on
// `centre` (the grid along `angle_rad`), against what the mission's path meant to seed there.
AsSeededMap MapAround(const Mission& mission, const json& samples, const Vec2& centre,
                      double angle_rad) {
  std::vector<SeedingPose> poses;
  const int segments = static_cast<int>(mission.segments.size());
  for (const json& s : samples) {
    const int segment = s["segment"].get<int>();
    poses.push_back(
        {Pose2D{s["x_m"].get<double>(), s["y_m"].get<double>(), s["heading_rad"].get<double>()},
         segment >= 0 && segment < segments && IsToolDown(mission.segments[segment].type)});
  }
  const Vec2 along(std::cos(angle_rad), std::sin(angle_rad));
  const Vec2 across(-along.y(), along.x());
  Polygon square;
  for (const auto& [a, c] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}}) {
    square.outer.push_back(centre + a * along + c * across);
  }
  AsSeededParams params;
  params.tool_width_m = mission.params.swath_width_m;
  params.resolution_m = 0.01;
  params.grid_angle_rad = angle_rad;
  StatusOr<AsSeededMap> map =
      MapAsSeeded(poses, MultiPolygon{square}, params, PlannedSeedingPoses(mission));
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  return map.ok() ? *map : AsSeededMap{};
}

// SIGKILL the agent at a seeded random point in the middle of a row, start it again over
// the same state folder; the run goes on from the progress file and completes, and the stored
// path positions leave no stretch of the path uncovered at the restart point.
TEST_F(FleetIntegrationTest, SigkilledAgentResumesItsRunWithoutAGap) {
  StateDir state;
  ASSERT_FALSE(state.path().empty());
  // Telemetry every control period (50 Hz): a sample every 2 cm or less, finer than the 5 cm
  // asked.
  const std::vector<std::string> args = {"--state-dir", state.path(), "--telemetry-hz", "50"};
  agent_lease_s_ = 2;  // furrowd's default lease: the restarted agent is back within it
  auto agent = StartAgent("r1", "10", args);
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  const double kill_at = KillPointMidRow(mission, 20261221);
  ASSERT_EQ(Dispatch(mission, "r1").status, 202);
  ASSERT_TRUE(WaitFor([&] { return Robot("r1").value("progress", 0.0) >= kill_at; }, 60))
      << Robot("r1").dump();
  agent->Kill();
  const std::string progress_file = state.path() + "/progress-r1.json";
  const json saved = json::parse(state.Read("progress-r1.json"), nullptr, false);
  ASSERT_TRUE(saved.is_object()) << state.Read("progress-r1.json");
  EXPECT_EQ(saved["mission_id"], mission);

  agent = StartAgent("r1", "10", args);  // back within furrowd's 2 s lease
  ASSERT_TRUE(agent->WaitForLogEvent("resumed", 20)) << agent->StderrText();
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 90))
      << MissionStatus(mission) << "\n"
      << agent->StderrText();
  ASSERT_TRUE(WaitFor([&] { return Report(mission)["seq"]["missing"] == 0; }, 10));
  ExpectCompleteTelemetry(mission);

  const json samples =
      Json(Call("GET", "/v1/missions/" + std::to_string(mission) + "/telemetry?limit=100000",
                viewer_))["samples"];
  std::vector<std::pair<int64_t, double>> track = PathPositions(samples);
  const int64_t saved_seq = saved["last_seq"].get<int64_t>();
  const double saved_s_m = saved["path_s_m"].get<double>();
  // The first sample of the resumed process is no further along than the old one got.
  double old_max_s_m = 0;
  for (const auto& [seq, s_m] : track) {
    if (seq <= saved_seq) old_max_s_m = std::max(old_max_s_m, s_m);
  }
  EXPECT_GT(saved_s_m, 0.2 * 0.9 * Report(mission)["metrics"]["planned_length_m"].get<double>());
  // Around the restart point, from a metre before where the new process started to a metre
  // past where the old one got: the stored positions, sorted, step by at most 5 cm.
  const double from_m = std::min(saved_s_m, old_max_s_m) - 1;
  const double to_m = std::max(saved_s_m, old_max_s_m) + 1;
  std::vector<double> positions;
  for (const auto& [seq, s_m] : track) {
    if (s_m >= from_m && s_m <= to_m) positions.push_back(s_m);
  }
  std::sort(positions.begin(), positions.end());
  ASSERT_GT(positions.size(), 40u);
  EXPECT_LT(positions.front() - from_m, 0.05);
  EXPECT_LT(to_m - positions.back(), 0.05);
  double widest_m = 0, widest_at_m = 0;
  for (size_t i = 1; i < positions.size(); ++i) {
    if (positions[i] - positions[i - 1] > widest_m) {
      widest_m = positions[i] - positions[i - 1];
      widest_at_m = positions[i - 1];
    }
  }
  EXPECT_LE(widest_m, 0.05) << "at " << widest_at_m << " m; restart from " << saved_s_m
                            << " m, old run reached " << old_max_s_m << " m";
  EXPECT_FALSE(std::filesystem::exists(progress_file));  // removed at the end

  // furrowd logged the restart, with the arc length the new process went on from.
  const json report = Report(mission);
  ASSERT_EQ(report["restarts"]["count"], 1) << report["restarts"].dump();
  EXPECT_DOUBLE_EQ(report["restarts"]["list"][0]["path_s_m"].get<double>(), saved_s_m);
  EXPECT_EQ(report["pauses"]["resumed_after_restart"], 1);

  // The as-seeded map at the restart point (the first pose of the new process), on a grid
  // finer than the 5 cm asked: no skip there wider than 5 cm.
  const json* restart = nullptr;
  for (const json& s : samples) {
    if (s["seq"].get<int64_t>() > saved_seq) {
      restart = &s;
      break;
    }
  }
  ASSERT_NE(restart, nullptr);
  api::ApiResult<Mission> planned =
      api::MissionFromJson(Json(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_)));
  ASSERT_TRUE(planned.ok());
  const AsSeededMap map = MapAround(
      *planned, samples, Vec2((*restart)["x_m"].get<double>(), (*restart)["y_m"].get<double>()),
      (*restart)["heading_rad"].get<double>());
  EXPECT_GT(map.intended_area_m2, 0.5);  // the plan seeds there: the check is not vacuous
  EXPECT_TRUE(!map.largest_skip || map.largest_skip->width_m <= 0.05)
      << "a skip " << map.largest_skip->width_m << " m wide at (" << map.largest_skip->place.x()
      << ", " << map.largest_skip->place.y() << "); restart at (" << (*restart)["x_m"] << ", "
      << (*restart)["y_m"] << ")";
}

TEST_F(FleetIntegrationTest, PauseWaitResumeOverHttpCompletesWithThePauseInTheReport) {
  auto agent = StartAgent("r1", "10");
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  const std::string base = "/v1/missions/" + std::to_string(mission);
  HttpClient events = SubscribedEvents(base);
  ASSERT_FALSE(HasFailure());
  std::string stream;
  std::thread reader([&] { stream = events.ReadUntilClose(ScaledTimeout(120)); });

  DispatchAndPauseOnceRunning(mission, "r1");
  ASSERT_FALSE(HasFailure());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last batch is stored
  const int64_t at_pause = Report(mission)["sample_count"].get<int64_t>();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  // Mission time stands still while paused: no new samples.
  EXPECT_EQ(Report(mission)["sample_count"].get<int64_t>(), at_pause);
  EXPECT_EQ(MissionStatus(mission), "running");
  ASSERT_EQ(Call("POST", base + "/resume", operator_).status, 202);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 90))
      << MissionStatus(mission);
  reader.join();
  ExpectCompleteTelemetry(mission);

  const json pauses = Report(mission)["pauses"];
  EXPECT_EQ(pauses["count"], 1) << pauses.dump();
  EXPECT_GE(pauses["time_paused_s"].get<double>(), 1.4) << pauses.dump();
  std::vector<std::string> lifecycle;
  for (const auto& [event, data] : ParseEvents(stream)) {
    if (event == "lifecycle") lifecycle.push_back(data["event"]);
  }
  EXPECT_EQ(lifecycle, (std::vector<std::string>{"dispatched", "pause_requested", "paused",
                                                 "resume_requested", "resumed"}));
}

// A link loss longer than the liveliness lease while paused: the agent is SIGSTOPped past its
// 1 s lease and past the 6 s participant lease (dds/src/participant.cc), so furrowd sees it
// offline and forgets its participant; SIGCONT within furrowd's grace (60 s by default) and
// the run is still there, still paused, and completes once resumed over HTTP.
TEST_F(FleetIntegrationTest, APausedRunOutlastsALinkLossLongerThanTheLease) {
  auto agent = StartAgent("r1", "10");
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  const std::string base = "/v1/missions/" + std::to_string(mission);
  HttpClient events = SubscribedEvents(base);
  ASSERT_FALSE(HasFailure());
  std::string stream;
  std::thread reader([&] { stream = events.ReadUntilClose(ScaledTimeout(150)); });

  DispatchAndPauseOnceRunning(mission, "r1");
  ASSERT_FALSE(HasFailure());

  ASSERT_EQ(::kill(agent->pid(), SIGSTOP), 0);
  const auto stopped = Clock::now();
  const bool offline = WaitFor([&] { return RobotIs("r1", "offline"); }, 10 * kLeaseS);
  std::this_thread::sleep_until(stopped + std::chrono::seconds(8));
  const std::string status_while_away = MissionStatus(mission);
  ASSERT_EQ(::kill(agent->pid(), SIGCONT), 0);
  ASSERT_TRUE(offline) << Robot("r1").dump();
  EXPECT_EQ(status_while_away, "running");

  // Rediscovery after the participant lease waits for the next announcements, which a loaded
  // machine delays; the grace (60 s) is what bounds it.
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "busy"); }, 45)) << Robot("r1").dump();
  EXPECT_EQ(MissionStatus(mission), "running");
  EXPECT_EQ(Robot("r1").value("mode", ""), "paused");
  EXPECT_TRUE(Report(mission)["pauses"]["paused_now"].get<bool>());
  ASSERT_EQ(Call("POST", base + "/resume", operator_).status, 202);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 90))
      << MissionStatus(mission) << "\n"
      << agent->StderrText();
  reader.join();
  ASSERT_TRUE(WaitFor([&] { return Report(mission)["seq"]["missing"] == 0; }, 10));
  ExpectCompleteTelemetry(mission);

  // One pause, from before the stop to the resume after it.
  const json pauses = Report(mission)["pauses"];
  ASSERT_EQ(pauses["count"], 1) << pauses.dump();
  EXPECT_GE(pauses["time_paused_s"].get<double>(), 8.0) << pauses.dump();
  EXPECT_FALSE(pauses["paused_now"].get<bool>());
  std::vector<std::string> lifecycle;
  for (const auto& [event, data] : ParseEvents(stream)) {
    if (event == "lifecycle") lifecycle.push_back(data["event"]);
  }
  EXPECT_EQ(lifecycle,
            (std::vector<std::string>{"dispatched", "pause_requested", "paused", "link_lost",
                                      "link_restored", "resume_requested", "resumed"}));
}

// The widest skip of the as-seeded map's missed layer (frame=local) within `radius_m` of
// `near`: each missed polygon's width is the smaller side of its bounding box; 0 when none.
double WidestSkipNear(const json& collection, double near_x_m, double near_y_m, double radius_m) {
  double widest_m = 0;
  for (const json& feature : collection["features"]) {
    if (feature["properties"]["layer"] != "missed") continue;
    for (const json& polygon : feature["geometry"]["coordinates"]) {
      double min_x = INFINITY, min_y = INFINITY, max_x = -INFINITY, max_y = -INFINITY;
      for (const json& point : polygon[0]) {
        min_x = std::min(min_x, point[0].get<double>());
        max_x = std::max(max_x, point[0].get<double>());
        min_y = std::min(min_y, point[1].get<double>());
        max_y = std::max(max_y, point[1].get<double>());
      }
      const double dx = std::max({min_x - near_x_m, 0.0, near_x_m - max_x});
      const double dy = std::max({min_y - near_y_m, 0.0, near_y_m - max_y});
      if (std::hypot(dx, dy) > radius_m) continue;
      widest_m = std::max(widest_m, std::min(max_x - min_x, max_y - min_y));
    }
  }
  return widest_m;
}

// A run cancelled part-way and resumed over HTTP: the new run starts on the same agent a
// little before where the first one's stored samples got, completes, and together the two runs
// leave nothing of the path, or of the ground, uncovered at the junction; the first run's
// telemetry is not touched.
TEST_F(FleetIntegrationTest, ACancelledRunResumedOverHttpCompletesWithoutAGapAtTheJunction) {
  // Telemetry every control period (50 Hz): a sample every 2 cm or less.
  auto agent = StartAgent("r1", "10", {"--telemetry-hz", "50"});
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 20));
  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  const std::string base = "/v1/missions/" + std::to_string(mission);
  ASSERT_EQ(Dispatch(mission, "r1").status, 202);
  const int64_t first = Json(Call("GET", base, viewer_))["current_run_id"];
  ASSERT_TRUE(WaitFor([&] { return Robot("r1").value("progress", 0.0) >= 0.4; }, 60))
      << Robot("r1").dump();
  ASSERT_EQ(Call("POST", base + "/cancel", operator_).status, 202);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "cancelled"; }, 10));
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 10));
  const std::string first_telemetry =
      base + "/runs/" + std::to_string(first) + "/telemetry?limit=100000";
  auto first_samples = [&] { return Json(Call("GET", first_telemetry, viewer_))["samples"]; };
  // Every sample the agent made for the first run is stored before it is resumed.
  ASSERT_TRUE(WaitFor(
      [&] {
        const std::vector<int64_t> produced = EndedSampleCounts(agent->StderrText());
        return produced.size() == 1 && static_cast<int64_t>(first_samples().size()) == produced[0];
      },
      10))
      << agent->StderrText();
  const json before = first_samples();
  const json first_run = Json(Call("GET", base + "/runs/" + std::to_string(first), viewer_));
  const double confirmed_s_m = first_run["confirmed_s_m"].get<double>();

  ClientResponse resumed = Call("POST", base + "/resume", operator_);
  ASSERT_EQ(resumed.status, 202) << resumed.body;
  const json second_run = Json(resumed)["run"];
  const int64_t second = second_run["id"];
  EXPECT_EQ(second_run["resumed_from_run_id"], first);
  const double start_s_m = second_run["start_s_m"].get<double>();
  EXPECT_DOUBLE_EQ(start_s_m, confirmed_s_m - 0.5);  // furrowd's default overlap
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(mission) == "completed"; }, 90))
      << MissionStatus(mission) << "\n"
      << agent->StderrText();
  const std::string second_telemetry =
      base + "/runs/" + std::to_string(second) + "/telemetry?limit=100000";
  ASSERT_TRUE(WaitFor(
      [&] {
        const std::vector<int64_t> produced = EndedSampleCounts(agent->StderrText());
        return produced.size() == 2 &&
               static_cast<int64_t>(
                   Json(Call("GET", second_telemetry, viewer_))["samples"].size()) == produced[1];
      },
      10))
      << agent->StderrText();
  EXPECT_EQ(first_samples(), before);  // the first run's telemetry is unchanged

  // The resumed run's own report: it reached the end, measured from where it started.
  const json report = Report(mission);
  SCOPED_TRACE(report.dump().substr(0, 600));
  EXPECT_EQ(report["run_id"], second);
  EXPECT_EQ(report["metrics"]["outcome"], "reached_end");
  EXPECT_EQ(report["resumed_from_run_id"], first);
  EXPECT_DOUBLE_EQ(report["path_progress"]["start_s_m"].get<double>(), start_s_m);
  EXPECT_NEAR(report["path_progress"]["share_of_run"].get<double>(), 1.0, 0.01);
  EXPECT_EQ(report["seq"]["min"], 0);  // the new run's seqs start again
  EXPECT_EQ(report["seq"]["missing"], 0);
  const double planned_m = report["metrics"]["planned_length_m"].get<double>();
  EXPECT_NEAR(report["metrics"]["tracked_length_m"].get<double>(), planned_m - start_s_m,
              0.05 * planned_m);
  EXPECT_EQ(report["as_seeded"]["runs"], json::array({first, second}));
  // The turns it left are those the path leaves after its start: none before it counts.
  const json segments = Json(Call("GET", base, viewer_))["segments"];
  int turns_after_start = 0;
  double segment_end_m = 0;
  for (size_t i = 0; i + 1 < segments.size(); ++i) {
    segment_end_m += segments[i]["length_m"].get<double>();
    const bool exit = segments[i]["type"] == "turn" && segments[i + 1]["type"] != "turn";
    turns_after_start += exit && segment_end_m > start_s_m;
  }
  EXPECT_GT(turns_after_start, 0);
  EXPECT_EQ(report["metrics"]["turns_left"], turns_after_start);

  // Around the junction, from a metre before the new run's start to a metre past where the
  // first run got: the two runs' stored positions, sorted, step by at most 5 cm.
  const json after = Json(Call("GET", second_telemetry, viewer_))["samples"];
  std::vector<double> positions;
  for (const json* samples : {&before, &after}) {
    for (const auto& [seq, s_m] : PathPositions(*samples)) {
      if (s_m >= start_s_m - 1 && s_m <= confirmed_s_m + 1) positions.push_back(s_m);
    }
  }
  std::sort(positions.begin(), positions.end());
  ASSERT_GT(positions.size(), 40u);
  double widest_m = 0;
  for (size_t i = 1; i < positions.size(); ++i) {
    widest_m = std::max(widest_m, positions[i] - positions[i - 1]);
  }
  EXPECT_LE(widest_m, 0.05);
  EXPECT_GE(after[0]["path_s_m"].get<double>(), start_s_m - 0.05);
  EXPECT_LE(after[0]["path_s_m"].get<double>(), start_s_m + 0.05);

  // The chained as-seeded map leaves no skip wider than its 5 cm cells near the junction (the
  // first run's last pose), while the first run's map alone misses what the resumed one drove.
  const json last_pose = before.back();
  const json chained = Json(Call("GET", base + "/as-seeded?frame=local", viewer_));
  EXPECT_EQ(chained["as_seeded"]["runs"], json::array({first, second}));
  EXPECT_EQ(chained["as_seeded"]["resolution_m"], 0.05);
  EXPECT_LE(WidestSkipNear(chained, last_pose["x_m"], last_pose["y_m"], 1.0), 0.05)
      << chained["as_seeded"].dump();
  const json first_alone = Json(
      Call("GET", base + "/runs/" + std::to_string(first) + "/as-seeded?frame=local", viewer_));
  EXPECT_GT(first_alone["as_seeded"]["missed"]["m2"].get<double>(),
            chained["as_seeded"]["missed"]["m2"].get<double>() + 1);
}

}  // namespace
}  // namespace furrow::testing
