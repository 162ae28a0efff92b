// FleetManager with a real Store (temp file), a real FleetLink and scripted robots on real
// RobotLinks (loopback DDS, this process's own domain): dispatch, echo, re-send, lifecycle,
// telemetry ingest and acks, cancel, robot loss, restart, live events.
#include "server/fleet_manager.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "fleet_support.h"

namespace furrow::server {
namespace {

using fleet::RobotMode;
using storage::MissionStatus;
using testing::ScriptedRobot;
using testing::WaitUntil;

class FleetManagerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char dir[] = "/tmp/furrow-fleet-XXXXXX";
    ASSERT_NE(mkdtemp(dir), nullptr);
    dir_ = dir;
    storage::StoreOptions options;
    options.path = dir_ + "/furrow.db";
    options.telemetry_flush_interval_ms = 10;
    auto store = storage::Store::Open(options);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(store).value();
    StartManager();
  }

  void TearDown() override {
    StopManager();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  void StartManager() {
    FleetManagerOptions options;
    options.store = store_.get();
    options.dispatch_resend_s = 0.2;
    options.robot_lost_grace_s = robot_lost_grace_s_;
    options.steady_now = [this] {
      return std::chrono::steady_clock::now() + std::chrono::milliseconds(clock_ahead_ms_.load());
    };
    auto manager = FleetManager::Create(options);
    ASSERT_TRUE(manager.ok()) << manager.status().ToString();
    manager_ = std::move(manager).value();
    auto link =
        fleet::FleetLink::Create(testing::TestDds("furrowd-test"), manager_->LinkCallbacks());
    ASSERT_TRUE(link.ok()) << link.status().ToString();
    link_ = std::move(link).value();
    manager_->Start(link_.get());
  }

  void StopManager() {
    if (manager_) manager_->Stop();
    link_.reset();
    manager_.reset();
  }

  int64_t NewMission() {
    if (document_.empty()) document_ = testing::SmallMissionDocument();
    if (field_id_ == 0) {
      storage::FieldRecord field;
      field.name = "small";
      field.field_json = R"({"boundary":[[0,0],[12,0],[12,6],[0,6]]})";
      auto inserted = store_->InsertField(field);
      EXPECT_TRUE(inserted.ok());
      field_id_ = inserted->id;
    }
    storage::MissionRecord mission;
    mission.field_id = field_id_;
    mission.request_json = "{}";
    mission.document = document_;
    auto inserted = store_->InsertMission(mission);
    EXPECT_TRUE(inserted.ok()) << inserted.status().ToString();
    return inserted.ok() ? inserted->id : 0;
  }

  MissionStatus StoredStatus(int64_t mission_id) {
    auto record = store_->GetMission(mission_id);
    return record.ok() ? record->status : MissionStatus::kPlanned;
  }
  bool WaitForStatus(int64_t mission_id, MissionStatus status, double timeout_s = 10) {
    return WaitUntil([&] { return StoredStatus(mission_id) == status; }, timeout_s);
  }
  std::string RobotStatus(const std::string& id) {
    auto robot = manager_->GetRobot(id);
    return robot.ok() ? robot->status : "unknown";
  }
  bool WaitForRobot(const std::string& id, const std::string& status, double timeout_s = 10) {
    return WaitUntil([&] { return RobotStatus(id) == status; }, timeout_s);
  }
  // A robot that reported idle and is online.
  std::unique_ptr<ScriptedRobot> OnlineRobot(const std::string& id) {
    auto robot = std::make_unique<ScriptedRobot>(id);
    robot->Report();
    EXPECT_TRUE(WaitForRobot(id, "online")) << RobotStatus(id);
    return robot;
  }
  // Dispatches and walks the robot to running; returns the order.
  fleet::MissionOrder Run(ScriptedRobot& robot, int64_t mission_id) {
    EXPECT_TRUE(manager_->Dispatch(mission_id, robot.id()).ok());
    std::optional<fleet::MissionOrder> order = robot.WaitForOrder();
    EXPECT_TRUE(order.has_value());
    if (!order) return {};
    robot.Work(*order, RobotMode::kRunning, 0.1);
    EXPECT_TRUE(WaitForStatus(mission_id, MissionStatus::kRunning));
    return *order;
  }

  // Moves the manager's deadline clock ahead (the grace runs out without waiting for it).
  void AdvanceClock(double s) { clock_ahead_ms_ += static_cast<int64_t>(s * 1000); }

  std::vector<storage::MissionEventKind> EventKinds(int64_t mission_id) {
    std::vector<storage::MissionEventKind> kinds;
    auto events = store_->ListMissionEvents(mission_id);
    EXPECT_TRUE(events.ok()) << events.status().ToString();
    if (events.ok()) {
      for (const auto& e : *events) kinds.push_back(e.kind);
    }
    return kinds;
  }
  bool WaitForEvent(int64_t mission_id, storage::MissionEventKind kind, double timeout_s = 10) {
    return WaitUntil(
        [&] {
          std::vector<storage::MissionEventKind> kinds = EventKinds(mission_id);
          return !kinds.empty() && kinds.back() == kind;
        },
        timeout_s);
  }

  std::string dir_;
  double robot_lost_grace_s_ = 30;
  std::atomic<int64_t> clock_ahead_ms_{0};
  std::unique_ptr<storage::Store> store_;
  std::unique_ptr<FleetManager> manager_;
  std::unique_ptr<fleet::FleetLink> link_;
  std::string document_;
  int64_t field_id_ = 0;
};

TEST_F(FleetManagerTest, DispatchFollowsTheRobotToCompletionAndAcksTelemetry) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  ASSERT_TRUE(manager_->Dispatch(mission, "r1").ok());
  EXPECT_EQ(StoredStatus(mission), MissionStatus::kDispatched);
  EXPECT_EQ(store_->GetMission(mission)->robot_id, "r1");
  EXPECT_EQ(RobotStatus("r1"), "busy");

  std::optional<fleet::MissionOrder> order = robot->WaitForOrder();
  ASSERT_TRUE(order);
  EXPECT_EQ(order->mission_id, mission);
  EXPECT_EQ(order->robot_id, "r1");
  EXPECT_GT(order->dispatch_id, 0u);
  EXPECT_FALSE(order->segments.empty());
  EXPECT_DOUBLE_EQ(order->sample_step_m, 0.1);

  robot->Work(*order, RobotMode::kAccepted);
  ASSERT_TRUE(WaitForStatus(mission, MissionStatus::kAccepted));
  robot->Work(*order, RobotMode::kRunning, 0.25);
  ASSERT_TRUE(WaitForStatus(mission, MissionStatus::kRunning));

  std::vector<fleet::TelemetrySample> samples;
  for (int seq = 0; seq < 50; ++seq) {
    fleet::TelemetrySample s;
    s.seq = seq;
    s.t_s = seq * 0.1;
    s.x_m = seq * 0.05;
    samples.push_back(s);
  }
  EXPECT_EQ(order->run_id, store_->GetMission(mission)->current_run_id);
  ASSERT_TRUE(robot->link().SendTelemetry(mission, order->run_id, samples).ok());
  EXPECT_TRUE(WaitUntil(
      [&] { return store_->SummarizeTelemetry(order->run_id)->contiguous_seq == 49; }, 10));
  EXPECT_TRUE(WaitUntil([&] { return robot->link().unacked_samples() == 0; }, 10))
      << robot->link().unacked_samples() << " samples still unacknowledged";

  robot->Work(*order, RobotMode::kCompleted, 1.0);
  ASSERT_TRUE(WaitForStatus(mission, MissionStatus::kCompleted));
  EXPECT_TRUE(WaitForRobot("r1", "online"));
  api::RobotView view = *manager_->GetRobot("r1");
  EXPECT_EQ(view.mission_id, mission);
  EXPECT_EQ(view.mode, "completed");
  EXPECT_DOUBLE_EQ(view.progress, 1.0);
  EXPECT_GT(view.last_seen_unix_ms, 0);
}

// DDS permissions keep a robot to its own partition; the manager keeps it to its own missions.
TEST_F(FleetManagerTest, TelemetryForAnotherRobotsMissionIsNeitherStoredNorAcknowledged) {
  auto r1 = OnlineRobot("r1");
  auto r2 = OnlineRobot("r2");
  const int64_t mission = NewMission();
  const int64_t undispatched = NewMission();
  const int64_t r2_mission = NewMission();
  const int64_t r1_run = Run(*r1, mission).run_id;
  const int64_t r2_run = Run(*r2, r2_mission).run_id;

  std::vector<fleet::TelemetrySample> samples(20);
  for (int seq = 0; seq < 20; ++seq) samples[seq].seq = seq;
  ASSERT_TRUE(r2->link().SendTelemetry(mission, r1_run, samples).ok());
  ASSERT_TRUE(r2->link().SendTelemetry(undispatched, r2_run + 1, samples).ok());  // no such run
  ASSERT_TRUE(r2->link().SendTelemetry(mission, r2_run, samples).ok());  // its run, not mission
  ASSERT_TRUE(r2->link().SendTelemetry(r2_mission, r2_run, samples).ok());
  // One writer's samples arrive in order: once r2's own batch is stored, those before it
  // were handled.
  ASSERT_TRUE(WaitUntil([&] { return store_->SummarizeTelemetry(r2_run)->count == 20; }, 10));
  EXPECT_EQ(store_->SummarizeTelemetry(r1_run)->count, 0);
  EXPECT_TRUE(store_->ListRuns(undispatched)->empty());
  // Kept by r2 until acknowledged: the two batches of runs not its own. (An ack covers its run
  // whatever mission a batch named, so the batch of its run under another mission goes too.)
  EXPECT_TRUE(WaitUntil([&] { return r2->link().unacked_samples() == 40; }, 10))
      << r2->link().unacked_samples();
}

TEST_F(FleetManagerTest, UnacknowledgedOrderIsResentUntilEchoed) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  ASSERT_TRUE(manager_->Dispatch(mission, "r1").ok());
  // The robot ignores the first order; furrowd sends it again with the same dispatch id.
  std::optional<fleet::MissionOrder> first = robot->WaitForOrder(1);
  std::optional<fleet::MissionOrder> again = robot->WaitForOrder(2, 5);
  ASSERT_TRUE(first && again);
  EXPECT_EQ(again->dispatch_id, first->dispatch_id);
  EXPECT_EQ(StoredStatus(mission), MissionStatus::kDispatched);
  robot->Work(*again, RobotMode::kAccepted);
  ASSERT_TRUE(WaitForStatus(mission, MissionStatus::kAccepted));
  // Echoed: no more re-sends (resend period 0.2 s).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::size_t settled = robot->order_count();
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_EQ(robot->order_count(), settled);
}

TEST_F(FleetManagerTest, DispatchRefusesUnknownOfflineBusyAndUndispatchable) {
  auto r1 = OnlineRobot("r1");
  auto r2 = OnlineRobot("r2");
  const int64_t first = NewMission(), second = NewMission();
  EXPECT_EQ(manager_->Dispatch(first, "nobody").code(), StatusCode::kNotFound);
  EXPECT_EQ(manager_->Dispatch(99999, "r1").code(), StatusCode::kNotFound);
  ASSERT_TRUE(manager_->Dispatch(first, "r1").ok());
  // r1 is busy; the first mission is no longer dispatchable (dispatched).
  EXPECT_EQ(manager_->Dispatch(second, "r1").code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(manager_->Dispatch(first, "r2").code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(StoredStatus(second), MissionStatus::kPlanned);
  // A robot that works on something furrowd does not track is busy too.
  r2->Report([](fleet::RobotState& s) {
    s.mode = RobotMode::kRunning;
    s.mission_id = 12345;
  });
  ASSERT_TRUE(WaitForRobot("r2", "busy"));
  EXPECT_EQ(manager_->Dispatch(second, "r2").code(), StatusCode::kFailedPrecondition);
  // An offline robot.
  r2.reset();
  ASSERT_TRUE(WaitForRobot("r2", "offline", 5));
  EXPECT_EQ(manager_->Dispatch(second, "r2").code(), StatusCode::kFailedPrecondition);
}

TEST_F(FleetManagerTest, CancelPlannedDirectlyAndActiveThroughTheRobot) {
  auto robot = OnlineRobot("r1");
  const int64_t planned = NewMission(), active = NewMission();
  ASSERT_TRUE(manager_->Cancel(planned).ok());
  EXPECT_EQ(StoredStatus(planned), MissionStatus::kCancelled);
  EXPECT_EQ(manager_->Cancel(planned).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(manager_->Cancel(99999).code(), StatusCode::kNotFound);

  fleet::MissionOrder order = Run(*robot, active);
  ASSERT_TRUE(manager_->Cancel(active).ok());
  std::optional<fleet::Command> command = robot->WaitForCommand();
  ASSERT_TRUE(command);
  EXPECT_EQ(command->kind, fleet::CommandKind::kCancel);
  EXPECT_EQ(command->mission_id, active);
  EXPECT_GT(command->command_id, order.dispatch_id);         // ids only grow
  EXPECT_EQ(StoredStatus(active), MissionStatus::kRunning);  // until the robot confirms
  robot->Report([&](fleet::RobotState& s) {
    s.command_id = command->command_id;
    s.mode = RobotMode::kCancelled;
  });
  ASSERT_TRUE(WaitForStatus(active, MissionStatus::kCancelled));
  EXPECT_TRUE(WaitForRobot("r1", "online"));
  // A cancelled mission may be dispatched again.
  EXPECT_TRUE(manager_->Dispatch(active, "r1").ok());
}

TEST_F(FleetManagerTest, LostRobotGoesOfflineAndItsMissionIsAbortedAfterTheGrace) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  Run(*robot, mission);
  const auto lost_at = std::chrono::steady_clock::now();
  robot.reset();  // the robot's participant disappears
  ASSERT_TRUE(WaitForRobot("r1", "offline", 5));
  // Lease 1 s: seen within the lease plus discovery slack.
  EXPECT_LT(std::chrono::steady_clock::now() - lost_at, std::chrono::seconds(4));
  ASSERT_TRUE(WaitForEvent(mission, storage::MissionEventKind::kLinkLost));
  // Within the grace the run keeps its status.
  AdvanceClock(robot_lost_grace_s_ - 2);
  EXPECT_FALSE(WaitForStatus(mission, MissionStatus::kAborted, 1));
  EXPECT_EQ(StoredStatus(mission), MissionStatus::kRunning);
  AdvanceClock(2);
  ASSERT_TRUE(WaitForStatus(mission, MissionStatus::kAborted, 5));
  // The same id comes back: online again, the mission stays aborted and nothing is restored.
  auto back = OnlineRobot("r1");
  EXPECT_EQ(StoredStatus(mission), MissionStatus::kAborted);
  EXPECT_EQ(EventKinds(mission),
            (std::vector<storage::MissionEventKind>{storage::MissionEventKind::kDispatched,
                                                    storage::MissionEventKind::kLinkLost}));
}

TEST_F(FleetManagerTest, ARobotBackWithinTheGraceGoesOnWithItsRunAndThePauseAskedMeanwhile) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  const fleet::MissionOrder order = Run(*robot, mission);
  robot.reset();
  ASSERT_TRUE(WaitForRobot("r1", "offline", 5));
  ASSERT_TRUE(WaitForEvent(mission, storage::MissionEventKind::kLinkLost));
  // Dispatching the offline robot is refused; a pause asked now is stored and waits for it.
  EXPECT_EQ(manager_->Dispatch(NewMission(), "r1").code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(manager_->Pause(mission).ok());
  ASSERT_TRUE(WaitForEvent(mission, storage::MissionEventKind::kPauseRequested));
  AdvanceClock(robot_lost_grace_s_ - 2);

  // The robot is back (a new participant, as after a radio shadow), still on the run.
  auto back = std::make_unique<ScriptedRobot>("r1");
  back->Work(order, RobotMode::kRunning, 0.5);
  ASSERT_TRUE(WaitForRobot("r1", "busy"));
  std::optional<fleet::Command> pause = back->WaitForCommandOf(fleet::CommandKind::kPause);
  ASSERT_TRUE(pause);
  EXPECT_EQ(pause->mission_id, mission);
  back->Report([&](fleet::RobotState& s) {
    s.command_id = pause->command_id;
    s.mode = RobotMode::kPaused;
  });
  ASSERT_TRUE(WaitForEvent(mission, storage::MissionEventKind::kPaused));
  // What it drove while away reaches the store.
  std::vector<fleet::TelemetrySample> samples(30);
  for (int seq = 0; seq < 30; ++seq) samples[seq].seq = seq;
  ASSERT_TRUE(back->link().SendTelemetry(mission, order.run_id, samples).ok());
  EXPECT_TRUE(WaitUntil(
      [&] { return store_->SummarizeTelemetry(order.run_id)->contiguous_seq == 29; }, 10));
  // The grace ended with the robot's return: time passing now aborts nothing.
  AdvanceClock(robot_lost_grace_s_);
  EXPECT_FALSE(WaitForStatus(mission, MissionStatus::kAborted, 1));
  EXPECT_EQ(StoredStatus(mission), MissionStatus::kRunning);
  EXPECT_EQ(EventKinds(mission),
            (std::vector<storage::MissionEventKind>{
                storage::MissionEventKind::kDispatched, storage::MissionEventKind::kLinkLost,
                storage::MissionEventKind::kPauseRequested,
                storage::MissionEventKind::kLinkRestored, storage::MissionEventKind::kPaused}));
  back->Work(order, RobotMode::kCompleted, 1.0);
  EXPECT_TRUE(WaitForStatus(mission, MissionStatus::kCompleted));
}

TEST_F(FleetManagerTest, ARestartedFurrowdGivesARobotStillAwayTheFullGraceAgain) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  const fleet::MissionOrder order = Run(*robot, mission);
  robot.reset();
  ASSERT_TRUE(WaitForEvent(mission, storage::MissionEventKind::kLinkLost));
  AdvanceClock(robot_lost_grace_s_ - 5);
  StopManager();
  StartManager();
  // Past the grace since the loss, within it since the restart: the run waits.
  AdvanceClock(robot_lost_grace_s_ - 5);
  EXPECT_FALSE(WaitForStatus(mission, MissionStatus::kAborted, 1));
  auto back = std::make_unique<ScriptedRobot>("r1");
  back->Work(order, RobotMode::kRunning, 0.5);
  // The loss logged before the restart is closed now, once.
  ASSERT_TRUE(WaitForEvent(mission, storage::MissionEventKind::kLinkRestored));
  AdvanceClock(robot_lost_grace_s_);
  EXPECT_FALSE(WaitForStatus(mission, MissionStatus::kAborted, 1));
  EXPECT_EQ(EventKinds(mission),
            (std::vector<storage::MissionEventKind>{storage::MissionEventKind::kDispatched,
                                                    storage::MissionEventKind::kLinkLost,
                                                    storage::MissionEventKind::kLinkRestored}));
}

TEST_F(FleetManagerTest, AnAgentRestartIsLoggedOnceWithWhereItWentOn) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  const fleet::MissionOrder order = Run(*robot, mission);
  robot->Report([](fleet::RobotState& s) {
    s.restart_count = 1;
    s.resumed_at_s_m = 3.25;
  });
  ASSERT_TRUE(WaitForEvent(mission, storage::MissionEventKind::kResumedAfterRestart));
  robot->Report([](fleet::RobotState& s) { s.progress = 0.3; });  // the same count again
  // Two restarts between reports: two events, only the last one's place is known.
  robot->Report([](fleet::RobotState& s) {
    s.restart_count = 3;
    s.resumed_at_s_m = 7.5;
  });
  ASSERT_TRUE(WaitUntil([&] { return EventKinds(mission).size() == 4; }, 10));
  // A restarted furrowd counts the restarts it logged: the same count adds nothing.
  StopManager();
  StartManager();
  robot->Report([](fleet::RobotState& s) { s.progress = 0.4; });
  ASSERT_TRUE(WaitForRobot("r1", "busy"));
  robot->Work(order, RobotMode::kCompleted, 1.0);
  ASSERT_TRUE(WaitForStatus(mission, MissionStatus::kCompleted));
  auto events = store_->ListMissionEvents(mission);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 4u);
  for (int i = 1; i < 4; ++i) {
    EXPECT_EQ((*events)[i].kind, storage::MissionEventKind::kResumedAfterRestart);
  }
  EXPECT_EQ((*events)[1].path_s_m, 3.25);
  EXPECT_FALSE((*events)[2].path_s_m.has_value());
  EXPECT_EQ((*events)[3].path_s_m, 7.5);
}

TEST_F(FleetManagerTest, RestartResumesActiveMissionsAndRemembersRobots) {
  auto robot = OnlineRobot("r1");
  auto gone = OnlineRobot("r2");
  const int64_t mission = NewMission();
  fleet::MissionOrder order = Run(*robot, mission);
  gone.reset();
  ASSERT_TRUE(WaitForRobot("r2", "offline", 5));

  StopManager();
  StartManager();
  // r2 is remembered offline with its last-seen time; r1 reports again (its state is
  // transient-local) and its mission is followed.
  api::RobotView r2 = *manager_->GetRobot("r2");
  EXPECT_EQ(r2.status, "offline");
  EXPECT_GT(r2.last_seen_unix_ms, 0);
  ASSERT_TRUE(WaitForRobot("r1", "busy"));
  EXPECT_EQ(StoredStatus(mission), MissionStatus::kRunning);
  robot->Work(order, RobotMode::kCompleted, 1.0);
  ASSERT_TRUE(WaitForStatus(mission, MissionStatus::kCompleted));
  // Dispatch ids keep growing across the restart.
  const int64_t next = NewMission();
  ASSERT_TRUE(WaitForRobot("r1", "online"));
  ASSERT_TRUE(manager_->Dispatch(next, "r1").ok());
  std::optional<fleet::MissionOrder> second = robot->WaitForOrder(2);
  ASSERT_TRUE(second);
  EXPECT_GT(second->dispatch_id, order.dispatch_id);
}

TEST_F(FleetManagerTest, ResumedMissionWhoseRobotNeverReturnsIsAbortedAfterTheGrace) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  Run(*robot, mission);
  StopManager();
  robot.reset();
  StartManager();
  EXPECT_FALSE(WaitForStatus(mission, MissionStatus::kAborted, 1));
  AdvanceClock(robot_lost_grace_s_);
  EXPECT_TRUE(WaitForStatus(mission, MissionStatus::kAborted, 5));
}

TEST_F(FleetManagerTest, APauseAskedWhileTheRobotIsAwaySurvivesARestart) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  Run(*robot, mission);
  ASSERT_TRUE(manager_->Pause(mission).ok());
  std::optional<fleet::Command> first = robot->WaitForCommandOf(fleet::CommandKind::kPause);
  ASSERT_TRUE(first);
  // furrowd restarts before the robot confirmed: the wish is read back and sent again.
  StopManager();
  const std::size_t before_restart = robot->CommandCount(fleet::CommandKind::kPause);
  StartManager();
  std::optional<fleet::Command> again =
      robot->WaitForCommandOf(fleet::CommandKind::kPause, before_restart + 1);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->mission_id, mission);
  robot->Report([&](fleet::RobotState& s) {
    s.command_id = again->command_id;
    s.mode = RobotMode::kPaused;
  });
  ASSERT_TRUE(WaitUntil(
      [&] {
        return store_->ListMissionEvents(mission)->back().kind ==
               storage::MissionEventKind::kPaused;
      },
      10));
  // Confirmed: nothing more is sent, and asking again is a no-op.
  const std::size_t confirmed = robot->CommandCount(fleet::CommandKind::kPause);
  EXPECT_TRUE(manager_->Pause(mission).ok());
  EXPECT_FALSE(robot->WaitForCommandOf(fleet::CommandKind::kPause, confirmed + 1, 1.5));
  EXPECT_EQ(StoredStatus(mission), MissionStatus::kRunning);
  std::vector<storage::MissionEventKind> kinds;
  for (const auto& e : *store_->ListMissionEvents(mission)) kinds.push_back(e.kind);
  EXPECT_EQ(kinds,
            (std::vector<storage::MissionEventKind>{storage::MissionEventKind::kDispatched,
                                                    storage::MissionEventKind::kPauseRequested,
                                                    storage::MissionEventKind::kPaused}));
}

TEST_F(FleetManagerTest, ARobotReportingAcceptedWhileRunningDoesNotCompleteTheMission) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  fleet::MissionOrder order = Run(*robot, mission);
  // An agent that restarted and took the same order from the start reports accepted again.
  robot->Work(order, RobotMode::kAccepted, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(StoredStatus(mission), MissionStatus::kRunning);
  robot->Work(order, RobotMode::kRunning, 0.05);
  robot->Work(order, RobotMode::kCompleted, 1.0);
  EXPECT_TRUE(WaitForStatus(mission, MissionStatus::kCompleted));
}

// Collects events of one subscription.
struct EventLog {
  std::mutex mu;
  std::vector<api::FleetEvent> events;
  std::function<void(const api::FleetEvent&)> Sink() {
    return [this](const api::FleetEvent& e) {
      std::lock_guard<std::mutex> lock(mu);
      events.push_back(e);
    };
  }
  std::vector<api::FleetEvent> Copy() {
    std::lock_guard<std::mutex> lock(mu);
    return events;
  }
  std::vector<std::string> Statuses() {
    std::vector<std::string> out;
    for (const auto& e : Copy()) {
      if (e.event == "status") out.push_back(nlohmann::json::parse(e.data_json)["status"]);
    }
    return out;
  }
  int Count(const std::string& kind) {
    int n = 0;
    for (const auto& e : Copy()) n += e.event == kind;
    return n;
  }
};

TEST_F(FleetManagerTest, SubscriptionSeesEveryStatusAndDownsampledTelemetry) {
  auto robot = OnlineRobot("r1");
  const int64_t mission = NewMission();
  EventLog log;
  auto subscription = manager_->Subscribe(mission, 5, log.Sink());
  ASSERT_EQ(log.Statuses(), std::vector<std::string>{"planned"});
  fleet::MissionOrder order = Run(*robot, mission);
  // 2 s of mission time at 100 Hz, at most 5 Hz for the subscriber: 10 samples.
  std::vector<fleet::TelemetrySample> samples;
  for (int seq = 0; seq < 200; ++seq) {
    fleet::TelemetrySample s;
    s.seq = seq;
    s.t_s = seq * 0.01;
    samples.push_back(s);
  }
  ASSERT_TRUE(robot->link().SendTelemetry(mission, order.run_id, samples).ok());
  ASSERT_TRUE(WaitUntil([&] { return log.Count("telemetry") >= 10; }, 5));
  robot->Work(order, RobotMode::kCompleted, 1.0);
  ASSERT_TRUE(WaitForStatus(mission, MissionStatus::kCompleted));
  ASSERT_TRUE(WaitUntil([&] { return !log.Copy().empty() && log.Copy().back().last; }, 5));
  EXPECT_EQ(log.Count("telemetry"), 10);
  const std::vector<std::string> expected = {"planned", "dispatched", "accepted", "running",
                                             "completed"};
  std::vector<std::string> statuses = log.Statuses();
  // Progress changes may repeat a status; the sequence of distinct statuses is the lifecycle.
  statuses.erase(std::unique(statuses.begin(), statuses.end()), statuses.end());
  EXPECT_EQ(statuses, expected);
  const nlohmann::json last = nlohmann::json::parse(log.Copy().back().data_json);
  EXPECT_EQ(last["robot_id"], "r1");
  EXPECT_DOUBLE_EQ(last["progress"].get<double>(), 1.0);
  // A subscription to a finished mission gets its final status at once.
  EventLog late;
  auto again = manager_->Subscribe(mission, 5, late.Sink());
  ASSERT_EQ(late.Copy().size(), 1u);
  EXPECT_TRUE(late.Copy()[0].last);
  // It names the run that ended, as the live events did.
  EXPECT_EQ(nlohmann::json::parse(late.Copy()[0].data_json)["run_id"], order.run_id);
}

}  // namespace
}  // namespace furrow::server
