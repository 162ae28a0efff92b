// The agent's control loop in-process: the sim backend (the engine's plant) driven through
// Agent::Tick(), with a recording RobotLink standing in for the network (the real link is
// exercised by agent_process_test.cc).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agent.h"
#include "agent_harness.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "engine/simulation.h"
#include "engine/tracker.h"
#include "sim_backend.h"

namespace furrow::agent {
namespace {

using fleet::RobotMode;
using namespace testing_support;

void ExpectContiguous(const std::vector<fleet::TelemetrySample>& samples) {
  for (size_t i = 0; i < samples.size(); ++i) ASSERT_EQ(samples[i].seq, static_cast<int64_t>(i));
}

TEST(AgentLoopTest, SimMissionReproducesFurrowSimulateSampleForSample) {
  const Mission mission = SmallMission();
  AgentConfig config = Config();
  config.telemetry_hz = 1 / config.control.period_s;  // one sample per period, as Simulate()
  Harness h(config);
  h.agent.OnMission(OrderFor(mission, 7, 1));
  ASSERT_TRUE(h.RunToEnd());

  StatusOr<SimulationResult> run =
      Simulate(mission, ConfigForRobot(config.control, mission.params.robot));
  ASSERT_TRUE(run.ok());
  ASSERT_EQ(run->outcome, RunOutcome::kReachedEnd);
  const std::vector<fleet::TelemetrySample> samples = h.link.AllSamples();
  ASSERT_EQ(samples.size(), run->samples.size());
  ExpectContiguous(samples);
  for (size_t i = 0; i < samples.size(); ++i) {
    const SimSample& want = run->samples[i];
    ASSERT_NEAR(samples[i].t_s, want.t_s, 1e-9) << i;  // the plant sums its periods
    ASSERT_EQ(samples[i].x_m, want.pose.x_m) << i;
    ASSERT_EQ(samples[i].y_m, want.pose.y_m) << i;
    ASSERT_EQ(samples[i].lateral_error_m, want.lateral_error_m) << i;
    ASSERT_EQ(samples[i].segment, want.segment) << i;
    ASSERT_EQ(samples[i].path_s_m, want.ref_s_m) << i;
  }
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
  EXPECT_EQ(h.agent.state().progress, 1);
}

// Without --plant, the simulator drives each mission on its robot's plant: the bicycle for the
// paper's car, the unicycle for a differential robot; a fixed plant stays for every mission.
TEST(AgentLoopTest, TheSimulatorTakesThePlantOfTheMissionsRobot) {
  Mission car = SmallMission();
  ASSERT_EQ(car.params.robot.kinematics, Kinematics::kCar);
  Mission differential = car;
  differential.params.robot.kinematics = Kinematics::kDifferential;
  SimulationConfig control;
  control.plant.kind = PlantKind::kUnicycle;  // the default's not it: the mission decides
  StatusOr<std::unique_ptr<SimBackend>> sim = SimBackend::Create(control);
  ASSERT_TRUE(sim.ok());
  ASSERT_TRUE((*sim)->BeginMission(car, 0).ok());
  EXPECT_EQ((*sim)->plant_kind(), PlantKind::kBicycle);
  ASSERT_TRUE((*sim)->BeginMission(differential, 0).ok());
  EXPECT_EQ((*sim)->plant_kind(), PlantKind::kUnicycle);
  StatusOr<std::unique_ptr<SimBackend>> fixed = SimBackend::Create(control, PlantKind::kUnicycle);
  ASSERT_TRUE(fixed.ok());
  ASSERT_TRUE((*fixed)->BeginMission(car, 0).ok());
  EXPECT_EQ((*fixed)->plant_kind(), PlantKind::kUnicycle);
}

TEST(AgentLoopTest, TracksAPlannedMissionWithTelemetryAtItsRate) {
  const Mission mission = SmallMission();
  AgentConfig config = Config();  // 50 Hz control, 10 Hz telemetry, batches every 0.2 s
  config.control.controller = *ParseController("tuned-law+ff-pi");
  Harness h(config);
  h.agent.OnMission(OrderFor(mission, 7, 3));
  h.Tick();
  ASSERT_FALSE(h.link.states.empty());
  // The first state after the order echoes it: accepted, then running.
  std::vector<RobotMode> modes;
  for (const auto& s : h.link.states) {
    if (modes.empty() || modes.back() != s.mode) modes.push_back(s.mode);
  }
  EXPECT_EQ(modes, (std::vector<RobotMode>{RobotMode::kAccepted, RobotMode::kRunning}));
  EXPECT_EQ(h.link.states.front().dispatch_id, 3u);
  EXPECT_EQ(h.link.states.front().mission_id, 7);
  EXPECT_EQ(h.link.states.front().run_id, RunFor(7));

  double last_progress = 0;
  for (int i = 0; i < 200000 && h.agent.active(); ++i) {
    h.Tick();
    ASSERT_GE(h.agent.state().progress, last_progress);
    last_progress = h.agent.state().progress;
  }
  ASSERT_EQ(h.agent.state().mode, RobotMode::kCompleted);
  EXPECT_EQ(h.link.states.back().mode, RobotMode::kCompleted);
  EXPECT_EQ(h.link.states.back().progress, 1);
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
  EXPECT_EQ(h.agent.last_command().angular_speed_radps, 0);

  const std::vector<fleet::TelemetrySample> samples = h.link.AllSamples();
  ExpectContiguous(samples);
  ASSERT_GT(samples.size(), 10u);
  EXPECT_EQ(h.link.states.back().last_seq, samples.back().seq);
  double sum_sq = 0;
  for (size_t i = 1; i + 1 < samples.size(); ++i) {
    EXPECT_NEAR(samples[i].t_s - samples[i - 1].t_s, 0.1, 1e-9) << i;
    sum_sq += samples[i].lateral_error_m * samples[i].lateral_error_m;
  }
  EXPECT_LT(std::sqrt(sum_sq / samples.size()), 0.05);
  // The run ends at the path's end, with the final sample.
  const PathSample& end = mission.path.back();
  EXPECT_NEAR(samples.back().x_m, end.position.x(), 0.1);
  EXPECT_NEAR(samples.back().y_m, end.position.y(), 0.1);
  // Batched at 0.2 s of wall time: about two samples per batch at time scale 1.
  EXPECT_LT(h.link.batches.size(), samples.size());
  for (const auto& b : h.link.batches) {
    EXPECT_EQ(b.mission_id, 7);
    EXPECT_EQ(b.run_id, RunFor(7));
    EXPECT_LE(b.samples.size(), 3u);
  }
}

TEST(AgentLoopTest, DuplicateOrdersAreIgnoredAndABusyRobotStaysOnItsMission) {
  const Mission mission = SmallMission();
  Harness h;
  h.agent.OnMission(OrderFor(mission, 7, 1));
  h.Tick(50);
  const double t_before = h.agent.state().mission_time_s;
  h.agent.OnMission(OrderFor(mission, 7, 1));  // a re-send
  h.agent.OnMission(OrderFor(mission, 8, 2));  // another mission while busy
  h.Tick(10);
  EXPECT_EQ(h.agent.state().mission_id, 7);
  EXPECT_EQ(h.agent.state().dispatch_id, 1u);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
  EXPECT_GT(h.agent.state().mission_time_s, t_before);  // not restarted
  ASSERT_TRUE(h.RunToEnd());
  // Once free, the re-sent order for the other mission is taken.
  h.agent.OnMission(OrderFor(mission, 8, 2));
  h.Tick();
  EXPECT_EQ(h.agent.state().mission_id, 8);
  EXPECT_EQ(h.agent.state().dispatch_id, 2u);
  EXPECT_EQ(h.agent.state().last_seq, 0);  // seq starts again per mission
}

// A resumed run's order starts the robot part-way along the path: the first sample is there,
// seq numbering starts at 0 for the run, and it goes on to the end. An order starting beyond
// the path is acknowledged as aborted.
TEST(AgentLoopTest, AnOrderStartingPartWayTracksFromThereToTheEnd) {
  const Mission mission = SmallMission();
  const double length_m = mission.path.back().s_m;
  const double start_s_m = 0.6 * length_m;
  Harness h;
  fleet::MissionOrder order = OrderFor(mission, 7, 1);
  order.start_s_m = start_s_m;
  h.agent.OnMission(order);
  ASSERT_TRUE(h.RunToEnd());
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
  const std::vector<fleet::TelemetrySample> samples = h.link.AllSamples();
  ASSERT_FALSE(samples.empty());
  ExpectContiguous(samples);
  EXPECT_NEAR(samples.front().path_s_m, start_s_m, 0.05);
  for (const fleet::TelemetrySample& s : samples) ASSERT_GE(s.path_s_m, start_s_m - 0.05);
  const PathPoint start = PathCursor(mission.path).At(start_s_m, 0);
  EXPECT_NEAR(samples.front().x_m, start.position.x(), 0.05);
  EXPECT_NEAR(samples.front().y_m, start.position.y(), 0.05);
  EXPECT_NEAR(samples.back().path_s_m, length_m, 0.05);

  order = OrderFor(mission, 8, 2);
  order.start_s_m = length_m + 1;
  h.agent.OnMission(order);
  h.Tick();
  EXPECT_EQ(h.agent.state().mission_id, 8);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kAborted);
  EXPECT_NE(h.agent.state().detail.find("invalid mission"), std::string::npos)
      << h.agent.state().detail;
}

TEST(AgentLoopTest, PauseStopsTheRobotAndMissionTimeResumeContinuesToTheEnd) {
  const Mission mission = SmallMission();
  Harness h;
  h.agent.OnMission(OrderFor(mission, 7, 1));
  h.Tick(100);
  h.agent.OnCommand(CommandFor(fleet::CommandKind::kPause, 7, 11));
  h.Tick();
  EXPECT_EQ(h.agent.state().mode, RobotMode::kPaused);
  EXPECT_EQ(h.agent.state().command_id, 11u);
  EXPECT_EQ(h.link.states.back().command_id, 11u);
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
  const double paused_at = h.agent.state().mission_time_s;
  const int64_t seq_at = h.agent.state().last_seq;
  h.Tick(150);  // 3 s
  EXPECT_EQ(h.agent.state().mission_time_s, paused_at);
  EXPECT_EQ(h.agent.state().last_seq, seq_at);
  // Came to rest: it moves less than 2 cm in the last second of the pause.
  const Vec2 rest = h.backend->sim().plant_state().pose.position();
  h.Tick(50);
  EXPECT_LT((h.backend->sim().plant_state().pose.position() - rest).norm(), 0.02);

  h.agent.OnCommand(CommandFor(fleet::CommandKind::kResume, 7, 12));
  h.Tick();
  EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
  EXPECT_EQ(h.agent.state().command_id, 12u);
  ASSERT_TRUE(h.RunToEnd());
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
  ExpectContiguous(h.link.AllSamples());
}

TEST(AgentLoopTest, CancelStopsTheRobotAndEndsTheMission) {
  const Mission mission = SmallMission();
  Harness h;
  h.agent.OnMission(OrderFor(mission, 7, 1));
  h.Tick(100);
  h.agent.OnCommand(CommandFor(fleet::CommandKind::kCancel, 7, 5));
  h.Tick();
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCancelled);
  EXPECT_EQ(h.agent.state().command_id, 5u);
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
  EXPECT_EQ(h.agent.last_command().angular_speed_radps, 0);
  const size_t samples = h.link.AllSamples().size();
  EXPECT_EQ(static_cast<int64_t>(samples), h.agent.state().last_seq + 1);  // all flushed
  h.Tick(100);
  EXPECT_EQ(h.link.AllSamples().size(), samples);
  const Vec2 rest = h.backend->sim().plant_state().pose.position();
  h.Tick(50);
  EXPECT_LT((h.backend->sim().plant_state().pose.position() - rest).norm(), 0.02);
  // A command for a mission that is not running is echoed but changes nothing.
  h.agent.OnCommand(CommandFor(fleet::CommandKind::kResume, 7, 6));
  h.Tick();
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCancelled);
  EXPECT_EQ(h.agent.state().command_id, 6u);
}

TEST(AgentLoopTest, AStalePoseHoldsTheRobotAtZeroVelocityUntilItUpdates) {
  const Mission mission = SmallMission();
  AgentConfig config = Config();
  config.pose_timeout_s = 0.5;
  Harness h(config);
  h.agent.OnMission(OrderFor(mission, 7, 1));
  h.Tick(100);
  ASSERT_GT(std::abs(h.agent.last_command().speed_mps), 0.05);
  h.backend->frozen = true;
  h.Tick(24);  // 0.48 s: still within the timeout
  EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
  h.Tick(3);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kPaused);
  EXPECT_EQ(h.agent.state().detail, "holding: pose stale");
  EXPECT_EQ(h.link.states.back().detail, "holding: pose stale");
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
  EXPECT_EQ(h.agent.last_command().angular_speed_radps, 0);
  const double held_at = h.agent.state().mission_time_s;
  h.Tick(50);
  EXPECT_EQ(h.agent.state().mission_time_s, held_at);
  h.backend->frozen = false;
  h.Tick(2);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
  EXPECT_EQ(h.agent.state().detail, "");
  ASSERT_TRUE(h.RunToEnd());
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
}

TEST(AgentLoopTest, LinkLossStopsTheRobotOnlyWhenConfiguredTo) {
  const Mission mission = SmallMission();
  for (LinkLossPolicy policy : {LinkLossPolicy::kStop, LinkLossPolicy::kContinue}) {
    AgentConfig config = Config();
    config.on_link_loss = policy;
    config.link_timeout_s = 5;
    Harness h(config);
    h.agent.OnMission(OrderFor(mission, 7, 1));
    h.Tick(50);
    h.link.lost_s = 4.9;
    h.Tick();
    EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
    h.link.lost_s = 5.1;
    h.Tick();
    if (policy == LinkLossPolicy::kStop) {
      EXPECT_EQ(h.agent.state().mode, RobotMode::kPaused);
      EXPECT_EQ(h.agent.state().detail, "holding: link to furrowd lost");
      EXPECT_EQ(h.agent.last_command().speed_mps, 0);
    } else {
      EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
      EXPECT_NE(h.agent.last_command().speed_mps, 0);
    }
    h.link.lost_s = 0;  // the link returns
    ASSERT_TRUE(h.RunToEnd());
    EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
  }
}

TEST(AgentLoopTest, AbortsOnTheEnginesLateralErrorRule) {
  const Mission mission = SmallMission();
  AgentConfig config = Config();
  config.control.plant.drift_mps = Vec2(0, 3);  // a slope the robot cannot hold against
  Harness h(config);
  h.agent.OnMission(OrderFor(mission, 7, 1));
  ASSERT_TRUE(h.RunToEnd());
  EXPECT_EQ(h.agent.state().mode, RobotMode::kAborted);
  EXPECT_EQ(h.agent.state().detail.rfind("lateral_error", 0), 0u) << h.agent.state().detail;
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
}

TEST(AgentLoopTest, AnOrderWithoutAPathIsAcknowledgedAsAborted) {
  Harness h;
  fleet::MissionOrder order = OrderFor(SmallMission(), 9, 4);
  order.segments.clear();
  h.agent.OnMission(order);
  h.Tick();
  EXPECT_EQ(h.agent.state().mode, RobotMode::kAborted);
  EXPECT_EQ(h.agent.state().dispatch_id, 4u);
  EXPECT_NE(h.agent.state().detail.find("invalid mission"), std::string::npos);
}

TEST(AgentLoopTest, AnOrderWhosePathCannotBeBuiltIsAbortedAndTheAgentRunsOn) {
  // An order is what any participant on an unsecured domain may publish: a segment of absurd
  // length (about 1e151 samples), a non-finite one, a gap between segments.
  const Mission small = SmallMission();
  std::vector<std::pair<std::string, fleet::MissionOrder>> orders;
  fleet::MissionOrder huge = OrderFor(small, 9, 1);
  huge.segments.back().end = huge.segments.back().start + Vec2(1e150, 0);
  huge.segments.back().length_m = 1e150;
  huge.segments.back().kind = SegmentKind::kLine;
  orders.emplace_back("the path they make has 1e+151 samples", huge);
  fleet::MissionOrder not_finite = OrderFor(small, 10, 2);
  not_finite.segments.front().end.x() = std::nan("");
  orders.emplace_back("segment 0: end is not finite", not_finite);
  fleet::MissionOrder gap = OrderFor(small, 11, 3);
  gap.segments.back().start += Vec2(5, 0);
  gap.segments.back().end += Vec2(5, 0);
  gap.segments.back().center += Vec2(5, 0);
  orders.emplace_back("start does not join the previous segment's end", gap);
  fleet::MissionOrder no_length = OrderFor(small, 13, 5);
  no_length.segments = {Segment::Line(SegmentType::kSwath, 1, Vec2(1, 1), Vec2(1, 1))};
  orders.emplace_back("the path has no length", no_length);
  fleet::MissionOrder beyond = OrderFor(small, 14, 6);
  beyond.start_s_m = 1e6;
  orders.emplace_back("start position 1000000.000000 m is not on the path", beyond);
  fleet::MissionOrder no_start = OrderFor(small, 15, 7);
  no_start.start_s_m = std::nan("");
  orders.emplace_back("start position nan m is not on the path", no_start);
  Harness h;
  for (const auto& [what, order] : orders) {
    SCOPED_TRACE(what);
    h.agent.OnMission(order);
    h.Tick();
    EXPECT_EQ(h.agent.state().mode, RobotMode::kAborted);
    EXPECT_EQ(h.agent.state().dispatch_id, order.dispatch_id);
    EXPECT_NE(h.agent.state().detail.find("invalid mission"), std::string::npos);
    EXPECT_NE(h.agent.state().detail.find(what), std::string::npos) << h.agent.state().detail;
  }
  // And the next good order runs.
  h.agent.OnMission(OrderFor(small, 12, 4));
  h.Tick();
  EXPECT_EQ(h.agent.state().mission_id, 12);
  EXPECT_TRUE(h.agent.active());
}

// Sampling a whole farm's path takes about a second: the acceptance goes out before.
TEST(AgentLoopTest, AnOrderIsAcknowledgedAcceptedBeforeItsPathIsBuilt) {
  const Mission mission = SmallMission();
  Harness h;
  std::optional<RobotMode> published_when_path_built;
  std::size_t path_samples = 0;
  h.backend->on_begin_mission = [&](const Mission& begun) {
    path_samples = begun.path.size();
    if (!h.link.states.empty()) published_when_path_built = h.link.states.back().mode;
    return Status::Ok();
  };
  h.agent.OnMission(OrderFor(mission, 7, 1));
  h.Tick();
  EXPECT_EQ(path_samples, mission.path.size());
  ASSERT_TRUE(published_when_path_built.has_value());
  EXPECT_EQ(*published_when_path_built, RobotMode::kAccepted);
  EXPECT_EQ(h.link.states.back().dispatch_id, 1u);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
  ASSERT_TRUE(h.RunToEnd());
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
}

// Accepted, then refused by the robot's base: the run ends aborted with the reason, and the next
// order runs.
TEST(AgentLoopTest, AMissionTheBackendRefusesAfterAcceptanceEndsAborted) {
  const Mission mission = SmallMission();
  Harness h;
  h.backend->on_begin_mission = [](const Mission&) {
    return Status::Unavailable("the base is not ready");
  };
  h.agent.OnMission(OrderFor(mission, 7, 1));
  h.Tick();
  ASSERT_GE(h.link.states.size(), 2u);
  EXPECT_EQ(h.link.states[h.link.states.size() - 2].mode, RobotMode::kAccepted);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kAborted);
  EXPECT_EQ(h.agent.state().detail, "invalid mission: the base is not ready");
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
  h.backend->on_begin_mission = nullptr;
  h.agent.OnMission(OrderFor(mission, 8, 2));
  h.Tick();
  EXPECT_EQ(h.agent.state().mission_id, 8);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
}

TEST(AgentLoopTest, ShutdownStopsAndReportsAnActiveMissionAborted) {
  Harness h;
  h.agent.OnMission(OrderFor(SmallMission(), 7, 1));
  h.Tick(100);
  h.agent.Shutdown(h.wall_s);
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
  EXPECT_EQ(h.link.states.back().mode, RobotMode::kAborted);
  EXPECT_EQ(h.link.states.back().detail, "agent stopped");
  EXPECT_EQ(static_cast<int64_t>(h.link.AllSamples().size()), h.link.states.back().last_seq + 1);
}

TEST(AgentLoopTest, IdleRobotPublishesItsStateAtFiveHertz) {
  Harness h;
  h.Tick(50);  // 1 s
  EXPECT_GE(h.link.states.size(), 5u);
  EXPECT_LE(h.link.states.size(), 6u);
  EXPECT_EQ(h.link.states.back().mode, RobotMode::kIdle);
  EXPECT_EQ(h.link.states.back().robot_id, "r1");
}

}  // namespace
}  // namespace furrow::agent
