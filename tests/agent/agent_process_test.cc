// The whole furrow-agent process (sim backend, time-scaled) against a test-side FleetLink, the
// real furrowd end of the fleet link, on this test process's own DDS domain.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dds/fleet_link.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "support/child_process.h"
#include "support/dds_domain.h"

#ifndef FURROW_AGENT
#error "FURROW_AGENT must name the furrow-agent binary"
#endif

namespace furrow::agent {
namespace {

using Clock = std::chrono::steady_clock;
using fleet::RobotMode;
using furrow::testing::ChildProcess;

// furrowd's end, recording what the robot says.
class Fleet {
 public:
  Fleet() {
    fleet::DdsOptions options;
    options.domain = furrow::testing::TestDdsDomain();
    options.participant_name = "agent-test-furrowd";
    fleet::FleetLinkCallbacks callbacks;
    callbacks.on_state = [this](const fleet::RobotState& s) {
      std::lock_guard<std::mutex> lock(mu_);
      states_.push_back(s);
      changed_.notify_all();
    };
    callbacks.on_telemetry = [this](const fleet::TelemetryBatch& b) {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& s : b.samples) samples_[b.mission_id][s.seq] = s;
      changed_.notify_all();
    };
    callbacks.on_robot_alive = [](const std::string&, bool) {};
    StatusOr<std::unique_ptr<fleet::FleetLink>> link = fleet::FleetLink::Create(options, callbacks);
    EXPECT_TRUE(link.ok()) << link.status().message();
    if (link.ok()) link_ = std::move(*link);
  }

  // Waits until a state satisfies `pred`; re-runs `resend` every 0.5 s meanwhile, as furrowd
  // re-sends until the echo.
  bool WaitForState(double timeout_s, const std::function<bool(const fleet::RobotState&)>& pred,
                    const std::function<void()>& resend = {}) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    std::unique_lock<std::mutex> lock(mu_);
    while (Clock::now() < deadline) {
      for (const auto& s : states_) {
        if (pred(s)) return true;
      }
      if (resend) {
        lock.unlock();
        resend();
        lock.lock();
      }
      changed_.wait_for(lock, std::chrono::milliseconds(500));
    }
    return false;
  }

  std::map<int64_t, fleet::TelemetrySample> Samples(int64_t mission_id) {
    std::lock_guard<std::mutex> lock(mu_);
    return samples_[mission_id];
  }
  std::vector<fleet::RobotState> States() {
    std::lock_guard<std::mutex> lock(mu_);
    return states_;
  }
  fleet::FleetLink& link() { return *link_; }

 private:
  std::unique_ptr<fleet::FleetLink> link_;
  std::mutex mu_;
  std::condition_variable changed_;
  std::vector<fleet::RobotState> states_;                                 // guarded by mu_
  std::map<int64_t, std::map<int64_t, fleet::TelemetrySample>> samples_;  // guarded by mu_
};

fleet::MissionOrder SmallOrder(const std::string& robot_id, int64_t mission_id,
                               uint32_t dispatch_id) {
  PlanParams params;
  params.order = CellOrderMethod::kPaper;
  params.measure_coverage = false;
  params.swath_width_m = 0.5;
  StatusOr<Mission> mission = Plan(Field{"small", furrow::testing::Rect(0, 0, 3, 1.5), {}}, params);
  EXPECT_TRUE(mission.ok());
  fleet::MissionOrder order;
  order.robot_id = robot_id;
  order.mission_id = mission_id;
  order.run_id = 100 + mission_id;
  order.dispatch_id = dispatch_id;
  order.segments = mission->segments;
  order.robot = mission->params.robot;
  order.sample_step_m = mission->params.sample_step_m;
  return order;
}

std::unique_ptr<ChildProcess> StartAgent(const std::string& robot_id, double time_scale) {
  StatusOr<std::unique_ptr<ChildProcess>> agent = ChildProcess::Start(
      FURROW_AGENT,
      {"--robot-id", robot_id, "--domain", std::to_string(furrow::testing::TestDdsDomain()),
       "--time-scale", std::to_string(time_scale), "--controller", "tuned-law+ff-pi"});
  EXPECT_TRUE(agent.ok()) << agent.status().message();
  if (!agent.ok()) return nullptr;
  EXPECT_TRUE((*agent)->WaitForLogEvent("ready", 20)) << (*agent)->StderrText();
  return std::move(*agent);
}

TEST(AgentProcessTest, RunsADispatchedMissionToCompletionWithContiguousTelemetry) {
  Fleet fleet;
  std::unique_ptr<ChildProcess> agent = StartAgent("r-proc", 20);
  ASSERT_NE(agent, nullptr);
  ASSERT_TRUE(fleet.WaitForState(20, [](const fleet::RobotState& s) {
    return s.robot_id == "r-proc" && s.mode == RobotMode::kIdle;
  })) << agent->StderrText();

  const fleet::MissionOrder order = SmallOrder("r-proc", 42, 5);
  auto dispatched = [&](const fleet::RobotState& s) { return s.dispatch_id == 5; };
  ASSERT_TRUE(fleet.WaitForState(20, dispatched, [&] { fleet.link().SendMission(order); }));
  ASSERT_TRUE(fleet.WaitForState(120, [](const fleet::RobotState& s) {
    return s.mission_id == 42 && s.mode == RobotMode::kCompleted;
  })) << agent->StderrText();

  fleet::RobotState done;
  for (const auto& s : fleet.States()) {
    if (s.mode == RobotMode::kCompleted) done = s;
  }
  EXPECT_EQ(done.progress, 1);
  EXPECT_EQ(done.dispatch_id, 5u);
  ASSERT_GT(done.last_seq, 10);
  // Every seq up to the last, exactly once (the map de-duplicates re-sends).
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (static_cast<int64_t>(fleet.Samples(42).size()) < done.last_seq + 1 &&
         Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const std::map<int64_t, fleet::TelemetrySample> samples = fleet.Samples(42);
  ASSERT_EQ(static_cast<int64_t>(samples.size()), done.last_seq + 1);
  EXPECT_EQ(samples.begin()->first, 0);
  EXPECT_EQ(samples.rbegin()->first, done.last_seq);
  const fleet::TelemetrySample& last = samples.rbegin()->second;
  EXPECT_NEAR(last.x_m, done.x_m, 0.05);
  EXPECT_NEAR(last.y_m, done.y_m, 0.05);
  EXPECT_EQ(done.run_id, 142);
  ASSERT_TRUE(fleet.link().SendAck({"r-proc", 42, 142, done.last_seq}).ok());

  ASSERT_EQ(*agent->Stop(20), 0);
}

TEST(AgentProcessTest, SigtermMidMissionStopsTheRobotAndReportsItAborted) {
  Fleet fleet;
  std::unique_ptr<ChildProcess> agent = StartAgent("r-term", 1);
  ASSERT_NE(agent, nullptr);
  const fleet::MissionOrder order = SmallOrder("r-term", 43, 1);
  ASSERT_TRUE(fleet.WaitForState(
      20, [](const fleet::RobotState& s) { return s.mode == RobotMode::kRunning; },
      [&] { fleet.link().SendMission(order); }));
  ASSERT_EQ(*agent->Stop(20), 0);
  EXPECT_TRUE(fleet.WaitForState(5, [](const fleet::RobotState& s) {
    return s.mission_id == 43 && s.mode == RobotMode::kAborted && s.detail == "agent stopped";
  }));
}

TEST(AgentProcessTest, PauseResumeAndCancelCommandsAreEchoed) {
  Fleet fleet;
  std::unique_ptr<ChildProcess> agent = StartAgent("r-cmd", 1);
  ASSERT_NE(agent, nullptr);
  const fleet::MissionOrder order = SmallOrder("r-cmd", 44, 1);
  ASSERT_TRUE(fleet.WaitForState(
      20, [](const fleet::RobotState& s) { return s.mode == RobotMode::kRunning; },
      [&] { fleet.link().SendMission(order); }));
  auto send = [&](fleet::CommandKind kind, uint32_t id) {
    return [&fleet, kind, id] { fleet.link().SendCommand({"r-cmd", id, 44, kind}); };
  };
  EXPECT_TRUE(fleet.WaitForState(
      10,
      [](const fleet::RobotState& s) { return s.command_id == 1 && s.mode == RobotMode::kPaused; },
      send(fleet::CommandKind::kPause, 1)));
  EXPECT_TRUE(fleet.WaitForState(
      10,
      [](const fleet::RobotState& s) { return s.command_id == 2 && s.mode == RobotMode::kRunning; },
      send(fleet::CommandKind::kResume, 2)));
  EXPECT_TRUE(fleet.WaitForState(
      10,
      [](const fleet::RobotState& s) {
        return s.command_id == 3 && s.mode == RobotMode::kCancelled;
      },
      send(fleet::CommandKind::kCancel, 3)));
  ASSERT_EQ(*agent->Stop(20), 0);
}

TEST(AgentCliTest, HelpDocumentsEveryFlagAndBadFlagsExitTwo) {
  const furrow::testing::CommandResult help = furrow::testing::RunCommand(FURROW_AGENT, {"--help"});
  EXPECT_EQ(help.exit_code, 0);
  for (const char* flag : {"--robot-id", "--backend", "--controller", "--rate-hz", "--time-scale",
                           "--dds-profile", "--domain", "--telemetry-hz", "--pose-timeout-s",
                           "--link-timeout-s", "--on-link-loss", "--seed", "--plant"}) {
    EXPECT_NE(help.stdout_text.find(flag), std::string::npos) << flag;
  }
  const std::vector<std::vector<std::string>> bad = {
      {},
      {"--robot-id", "r1", "--bogus"},
      {"--robot-id", "r1", "--controller", "nope"},
      {"--robot-id", "r1", "--backend", "tractor"},
      {"--robot-id", "r1", "--plant", "boat"},
      {"--robot-id", "r1", "--rate-hz", "0"},
      {"--robot-id", "r1", "--domain", "300"},
      {"--robot-id", "r1", "--on-link-loss", "maybe"},
      {"--robot-id", "r1", "--telemetry-hz", "100"},
      {"--robot-id", "r1", "--backend", "ros2", "--time-scale", "5"},
      {"--robot-id", "bad id!"},
  };
  for (const auto& args : bad) {
    const furrow::testing::CommandResult r = furrow::testing::RunCommand(FURROW_AGENT, args);
    EXPECT_EQ(r.exit_code, 2) << (args.empty() ? "(none)" : args.back()) << ": " << r.stderr_text;
  }
}

}  // namespace
}  // namespace furrow::agent
