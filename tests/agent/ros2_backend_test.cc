// The ros2 backend against the real fake-ros2-base process (ROS 2 type names and QoS over Fast
// DDS on the loopback profile), each test process on its own DDS domain.
#include "ros2_backend.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

#include "agent.h"
#include "engine/simulation.h"
#include "support/child_process.h"
#include "support/dds_domain.h"

#ifndef FAKE_ROS2_BASE
#error "FAKE_ROS2_BASE must name the fake base binary"
#endif

namespace furrow::agent {
namespace {

using Clock = std::chrono::steady_clock;
using fleet::RobotMode;

double Seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// 1 m straight, then a quarter turn of radius 0.5 m to the left: ends at (1.5, 0.5) heading +y.
Mission ShortMission() {
  return MissionFromSegments(
      {Segment::Line(SegmentType::kSwath, 1, {0, 0}, {1, 0}),
       Segment::Arc(SegmentType::kTurn, 1, {1, 0.5}, 0.5, -M_PI / 2, M_PI / 2)});
}

fleet::MissionOrder OrderFor(const Mission& mission) {
  fleet::MissionOrder order;
  order.robot_id = "r1";
  order.mission_id = 1;
  order.dispatch_id = 1;
  order.segments = mission.segments;
  order.robot = mission.params.robot;
  order.sample_step_m = mission.params.sample_step_m;
  return order;
}

class Ros2BackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dds_.domain = furrow::testing::TestDdsDomain();
    dds_.participant_name = "agent-test-ros2";
    StatusOr<std::unique_ptr<furrow::testing::ChildProcess>> base =
        furrow::testing::ChildProcess::Start(FAKE_ROS2_BASE,
                                             {"--domain", std::to_string(dds_.domain)});
    ASSERT_TRUE(base.ok()) << base.status().message();
    base_ = std::move(*base);
    ASSERT_TRUE(base_->WaitForLogEvent("ready", 20)) << base_->StderrText();
    StatusOr<std::unique_ptr<RobotBackend>> backend = CreateRos2Backend(dds_);
    ASSERT_TRUE(backend.ok()) << backend.status().message();
    backend_ = std::move(*backend);
  }

  // Waits for the base's odometry (discovery takes a moment).
  bool WaitForPose(double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      if (backend_->LatestPose()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  // Ticks at 50 Hz of wall time while `until` is false, for at most timeout_s.
  template <typename Pred>
  bool RunWhile(Agent& agent, double timeout_s, Pred keep_going) {
    const auto start = Clock::now();
    auto next = start;
    while (keep_going()) {
      if (Seconds(Clock::now() - start) > timeout_s) return false;
      agent.Tick(Seconds(Clock::now().time_since_epoch()));
      next += std::chrono::milliseconds(20);
      std::this_thread::sleep_until(next);
    }
    return true;
  }

  static AgentConfig Config() {
    AgentConfig config;
    config.robot_id = "r1";
    config.fixed_plant = PlantKind::kUnicycle;
    config.control.controller = *ParseController("tuned-law");
    config.pose_timeout_s = 0.5;
    return config;
  }

  fleet::DdsOptions dds_;
  std::unique_ptr<furrow::testing::ChildProcess> base_;
  std::unique_ptr<RobotBackend> backend_;
};

TEST(YawTest, ReadsTheHeadingFromAQuaternion) {
  for (double yaw : {0.0, 0.5, -2.0, 3.0}) {
    EXPECT_NEAR(YawFromQuaternion(0, 0, std::sin(yaw / 2), std::cos(yaw / 2)), yaw, 1e-12);
  }
}

TEST_F(Ros2BackendTest, DrivesTheFakeBaseAlongAShortMission) {
  ASSERT_TRUE(WaitForPose(20));
  EXPECT_FALSE(backend_->simulated());
  const Mission mission = ShortMission();
  Agent agent(Config(), *backend_, nullptr);
  agent.OnMission(OrderFor(mission));
  ASSERT_TRUE(RunWhile(agent, 30, [&] { return agent.state().mode != RobotMode::kCompleted; }))
      << "mode " << static_cast<int>(agent.state().mode) << " detail " << agent.state().detail;
  EXPECT_EQ(agent.last_command().speed_mps, 0);
  agent.Tick(Seconds(Clock::now().time_since_epoch()));  // a zero command after the end

  // The base's own account: it followed the path to its end.
  ASSERT_EQ(*base_->Stop(10), 0);
  const std::vector<nlohmann::json> stopped = base_->LogEvents("stopped");
  ASSERT_EQ(stopped.size(), 1u) << base_->StderrText();
  const Vec2 end = mission.path.back().position;
  EXPECT_NEAR(stopped[0]["x"].get<double>(), end.x(), 0.1);
  EXPECT_NEAR(stopped[0]["y"].get<double>(), end.y(), 0.1);
  EXPECT_NEAR(stopped[0]["theta"].get<double>(), M_PI / 2, 0.3);
  EXPECT_NEAR(stopped[0]["odometer_m"].get<double>(), mission.path.back().s_m, 0.15);
  EXPECT_GT(stopped[0]["cmd_vel_received"].get<long>(), 50);
}

TEST_F(Ros2BackendTest, LostOdometryHoldsTheRobotAtZeroVelocity) {
  ASSERT_TRUE(WaitForPose(20));
  Agent agent(Config(), *backend_, nullptr);
  agent.OnMission(OrderFor(ShortMission()));
  const auto start = Clock::now();
  ASSERT_TRUE(RunWhile(agent, 10, [&] { return Seconds(Clock::now() - start) < 0.6; }));
  ASSERT_EQ(agent.state().mode, RobotMode::kRunning);
  EXPECT_GT(agent.last_command().speed_mps, 0);
  base_->Kill();  // the base driver dies: odometry stops
  const auto killed = Clock::now();
  ASSERT_TRUE(RunWhile(agent, 5, [&] { return agent.state().mode == RobotMode::kRunning; }));
  EXPECT_GE(Seconds(Clock::now() - killed), 0.4);  // not before the pose timeout
  EXPECT_EQ(agent.state().mode, RobotMode::kPaused);
  EXPECT_EQ(agent.state().detail, "holding: pose stale");
  EXPECT_EQ(agent.last_command().speed_mps, 0);
  EXPECT_EQ(agent.last_command().angular_speed_radps, 0);
}

}  // namespace
}  // namespace furrow::agent
