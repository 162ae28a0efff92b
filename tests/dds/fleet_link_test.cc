// FleetLink and RobotLink end to end: real participants on the loopback profile, in this
// process's own DDS domain (a killed-robot test adds a child process).
#include "dds/fleet_link.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds/robot_link.h"
#include "support/dds_domain.h"

extern char** environ;

namespace furrow::fleet {
namespace {

using furrow::testing::TestDdsDomain;
using furrow::testing::WaitUntil;
using Clock = std::chrono::steady_clock;

constexpr double kLeaseS = 0.5;
constexpr double kTimeoutS = 10;  // generous deadline for deliveries; tests normally take ms
// Time allowed past the lease for the offline report (timer granularity, scheduling).
constexpr double kOfflineMarginS = 1.5;

DdsOptions TestDds() {
  DdsOptions options;
  options.domain = TestDdsDomain();
  options.liveliness_lease_s = kLeaseS;
  return options;
}

// What furrowd's end has heard.
struct FleetRecorder {
  std::mutex mu;
  std::vector<RobotState> states;
  std::vector<std::pair<std::string, bool>> alive;
  std::vector<TelemetryBatch> batches;

  FleetLinkCallbacks Callbacks() {
    return {[this](const RobotState& s) {
              std::lock_guard lock(mu);
              states.push_back(s);
            },
            [this](const std::string& id, bool up) {
              std::lock_guard lock(mu);
              alive.emplace_back(id, up);
            },
            [this](const TelemetryBatch& b) {
              std::lock_guard lock(mu);
              batches.push_back(b);
            },
            nullptr};
  }
  std::size_t StateCount() {
    std::lock_guard lock(mu);
    return states.size();
  }
  bool HasAlive(const std::string& id, bool up) {
    std::lock_guard lock(mu);
    for (const auto& a : alive) {
      if (a.first == id && a.second == up) return true;
    }
    return false;
  }
  std::multiset<int64_t> Seqs() {
    std::lock_guard lock(mu);
    std::multiset<int64_t> seqs;
    for (const TelemetryBatch& b : batches) {
      for (const TelemetrySample& s : b.samples) seqs.insert(s.seq);
    }
    return seqs;
  }
};

// What a robot's end has heard.
struct RobotRecorder {
  std::mutex mu;
  std::vector<MissionOrder> missions;
  std::vector<Command> commands;

  RobotLinkCallbacks Callbacks() {
    return {[this](const MissionOrder& m) {
              std::lock_guard lock(mu);
              missions.push_back(m);
            },
            [this](const Command& c) {
              std::lock_guard lock(mu);
              commands.push_back(c);
            }};
  }
  std::size_t MissionCount() {
    std::lock_guard lock(mu);
    return missions.size();
  }
  std::size_t CommandCount() {
    std::lock_guard lock(mu);
    return commands.size();
  }
};

std::unique_ptr<FleetLink> StartFleet(FleetRecorder* recorder) {
  StatusOr<std::unique_ptr<FleetLink>> link = FleetLink::Create(TestDds(), recorder->Callbacks());
  EXPECT_TRUE(link.ok()) << link.status().ToString();
  return link.ok() ? std::move(link).value() : nullptr;
}

std::unique_ptr<RobotLink> StartRobot(const std::string& id, RobotRecorder* recorder,
                                      std::size_t max_unacked = 200000,
                                      double resend_after_s = 5.0) {
  RobotLinkOptions options;
  options.robot_id = id;
  options.dds = TestDds();
  options.max_unacked_samples = max_unacked;
  options.resend_after_s = resend_after_s;
  StatusOr<std::unique_ptr<RobotLink>> link = RobotLink::Create(options, recorder->Callbacks());
  EXPECT_TRUE(link.ok()) << link.status().ToString();
  return link.ok() ? std::move(link).value() : nullptr;
}

// Sends every 100 ms until `received` holds, as furrowd re-sends until the echo.
template <typename Send, typename Received>
bool SendUntil(Send send, Received received) {
  const auto deadline = Clock::now() + std::chrono::seconds(static_cast<int>(kTimeoutS));
  while (Clock::now() < deadline) {
    EXPECT_TRUE(send().ok());
    if (WaitUntil(received, 0.1)) return true;
  }
  return false;
}

std::vector<TelemetrySample> Samples(int64_t first, int64_t last) {
  std::vector<TelemetrySample> out;
  for (int64_t seq = first; seq <= last; ++seq) {
    TelemetrySample s;
    s.seq = seq;
    s.t_s = 0.02 * static_cast<double>(seq);
    s.x_m = std::sqrt(static_cast<double>(seq));
    s.y_m = 1.0 / 3.0;
    s.heading_rad = -M_PI / 7;
    s.speed_mps = 0.6;
    s.lateral_error_m = 1e-17 * static_cast<double>(seq);
    s.heading_error_rad = -0.0;
    s.segment = static_cast<int>(seq / 10);
    s.path_s_m = 0.012 * static_cast<double>(seq);
    out.push_back(s);
  }
  return out;
}

TEST(FleetLink, MissionRoundTripIsExact) {
  FleetRecorder fleet_rec;
  RobotRecorder robot_rec;
  auto fleet = StartFleet(&fleet_rec);
  auto robot = StartRobot("r1", &robot_rec);
  ASSERT_TRUE(fleet && robot);

  MissionOrder order;
  order.robot_id = "r1";
  order.mission_id = (int64_t{1} << 40) + 3;
  order.run_id = (int64_t{1} << 41) + 5;
  order.dispatch_id = 4000000001u;
  order.segments = {
      Segment::Line(SegmentType::kSwath, 1, Vec2(0.1, 1.0 / 3.0), Vec2(10.7, 1.0 / 3.0)),
      Segment::Arc(SegmentType::kTurn, 1, Vec2(10.7, 0.48333333333333334), 0.15, -M_PI / 2, M_PI),
      Segment::Line(SegmentType::kTransit, 0, Vec2(10.7, 0.6333333333333333),
                    Vec2(std::nextafter(20.0, 21.0), 5e-324)),
      Segment::Line(SegmentType::kHeadland, 2, Vec2(-1e300, 2), Vec2(3, 4)),
  };
  order.segments[1].reverse = true;  // the direction travels too
  order.robot.width_m = 0.30000000000000004;
  order.robot.max_speed_mps = 2.9999999999999996;
  order.robot.cruise_speed_mps = 0.61;
  order.robot.max_accel_mps2 = 0.45;
  order.robot.kinematics = Kinematics::kDifferential;  // not the default: each member travels
  order.robot.reverse_allowed = true;
  order.robot.max_steering_rate_radps = 2.5;
  order.robot.footprint = {Vec2(-0.1, -0.15), Vec2(0.3, -0.15), Vec2(0.35, 0), Vec2(-0.1, 0.15)};
  order.robot.clearance_m = 0.07;
  order.sample_step_m = 0.07;
  order.start_s_m = 12.345;

  ASSERT_TRUE(SendUntil([&] { return fleet->SendMission(order); },
                        [&] { return robot_rec.MissionCount() > 0; }));
  std::lock_guard lock(robot_rec.mu);
  const MissionOrder& got = robot_rec.missions.front();
  EXPECT_EQ(got.robot_id, "r1");
  EXPECT_EQ(got.mission_id, order.mission_id);
  EXPECT_EQ(got.run_id, order.run_id);
  EXPECT_EQ(got.dispatch_id, order.dispatch_id);
  ASSERT_EQ(got.segments.size(), order.segments.size());
  for (std::size_t i = 0; i < order.segments.size(); ++i) {
    const Segment& a = order.segments[i];
    const Segment& b = got.segments[i];
    EXPECT_EQ(a.type, b.type) << i;
    EXPECT_EQ(a.kind, b.kind) << i;
    EXPECT_EQ(a.start, b.start) << i;
    EXPECT_EQ(a.end, b.end) << i;
    EXPECT_EQ(a.length_m, b.length_m) << i;
    EXPECT_EQ(a.cell, b.cell) << i;
    EXPECT_EQ(a.center, b.center) << i;
    EXPECT_EQ(a.radius_m, b.radius_m) << i;
    EXPECT_EQ(a.sweep_rad, b.sweep_rad) << i;
    EXPECT_EQ(a.reverse, b.reverse) << i;
  }
  EXPECT_EQ(got.robot.width_m, order.robot.width_m);
  EXPECT_EQ(got.robot.length_m, order.robot.length_m);
  EXPECT_EQ(got.robot.wheelbase_m, order.robot.wheelbase_m);
  EXPECT_EQ(got.robot.max_speed_mps, order.robot.max_speed_mps);
  EXPECT_EQ(got.robot.max_angular_speed_radps, order.robot.max_angular_speed_radps);
  EXPECT_EQ(got.robot.min_turn_radius_m, order.robot.min_turn_radius_m);
  EXPECT_EQ(got.robot.cruise_speed_mps, order.robot.cruise_speed_mps);
  EXPECT_EQ(got.robot.max_accel_mps2, order.robot.max_accel_mps2);
  EXPECT_EQ(got.robot.kinematics, order.robot.kinematics);
  EXPECT_EQ(got.robot.reverse_allowed, order.robot.reverse_allowed);
  EXPECT_EQ(got.robot.max_steering_rate_radps, order.robot.max_steering_rate_radps);
  EXPECT_EQ(got.robot.footprint, order.robot.footprint);
  EXPECT_EQ(got.robot.clearance_m, order.robot.clearance_m);
  EXPECT_EQ(got.sample_step_m, order.sample_step_m);
  EXPECT_EQ(got.start_s_m, order.start_s_m);
}

TEST(FleetLink, LateJoinerGetsTheLastOrderUnlessItWasRetracted) {
  FleetRecorder fleet_rec;
  auto fleet = StartFleet(&fleet_rec);
  ASSERT_TRUE(fleet);
  MissionOrder order;
  order.robot_id = "r1";
  order.mission_id = 7;
  ASSERT_TRUE(fleet->SendMission(order).ok());
  {
    // Transient-local: a robot that joins after the write still gets the order.
    RobotRecorder early;
    auto robot = StartRobot("r1", &early);
    ASSERT_TRUE(robot);
    EXPECT_TRUE(WaitUntil([&] { return early.MissionCount() > 0; }, 5));
  }
  ASSERT_TRUE(fleet->RetractMission("r1").ok());
  EXPECT_TRUE(fleet->RetractMission("never-sent").ok());
  RobotRecorder late;
  auto robot = StartRobot("r1", &late);
  ASSERT_TRUE(robot);
  // The robot is matched (its state reaches furrowd) yet hears no order.
  ASSERT_TRUE(SendUntil(
      [&] {
        return robot->PublishState([] {
          RobotState state;
          state.robot_id = "r1";
          return state;
        }());
      },
      [&] { return fleet_rec.StateCount() > 0; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(late.MissionCount(), 0u);
}

TEST(FleetLink, RobotsHearOnlyTheirOwnOrders) {
  FleetRecorder fleet_rec;
  RobotRecorder rec_a, rec_b;
  auto fleet = StartFleet(&fleet_rec);
  auto robot_a = StartRobot("ra", &rec_a);
  auto robot_b = StartRobot("rb", &rec_b);
  ASSERT_TRUE(fleet && robot_a && robot_b);

  MissionOrder mission_a;
  mission_a.robot_id = "ra";
  mission_a.mission_id = 1;
  Command command_a{"ra", 5, 1, CommandKind::kPause};
  MissionOrder mission_b;
  mission_b.robot_id = "rb";
  mission_b.mission_id = 2;
  Command command_b{"rb", 9, 2, CommandKind::kCancel};
  // A's orders go out first, so B's arriving means A's had every chance to reach B.
  ASSERT_TRUE(SendUntil([&] { return fleet->SendMission(mission_a); },
                        [&] { return rec_a.MissionCount() > 0; }));
  ASSERT_TRUE(SendUntil([&] { return fleet->SendCommand(command_a); },
                        [&] { return rec_a.CommandCount() > 0; }));
  ASSERT_TRUE(SendUntil([&] { return fleet->SendMission(mission_b); },
                        [&] { return rec_b.MissionCount() > 0; }));
  ASSERT_TRUE(SendUntil([&] { return fleet->SendCommand(command_b); },
                        [&] { return rec_b.CommandCount() > 0; }));

  std::scoped_lock lock(rec_a.mu, rec_b.mu);
  for (const MissionOrder& m : rec_a.missions) EXPECT_EQ(m.mission_id, 1);
  for (const MissionOrder& m : rec_b.missions) EXPECT_EQ(m.mission_id, 2);
  for (const Command& c : rec_a.commands) {
    EXPECT_EQ(c.command_id, 5u);
    EXPECT_EQ(c.kind, CommandKind::kPause);
  }
  for (const Command& c : rec_b.commands) {
    EXPECT_EQ(c.command_id, 9u);
    EXPECT_EQ(c.kind, CommandKind::kCancel);
  }
}

TEST(FleetLink, StateArrivesAndRobotGoesOfflineWhenItsLinkCloses) {
  FleetRecorder fleet_rec;
  RobotRecorder robot_rec;
  auto fleet = StartFleet(&fleet_rec);
  auto robot = StartRobot("r1", &robot_rec);
  ASSERT_TRUE(fleet && robot);

  RobotState state;
  state.robot_id = "r1";
  state.mission_id = 12;
  state.run_id = 13;
  state.dispatch_id = 3;
  state.command_id = 2;
  state.mode = RobotMode::kRunning;
  state.x_m = 1.25;
  state.heading_rad = -M_PI;
  state.progress = 0.375;
  state.last_seq = 999;
  state.detail = "on swath 4";
  state.mission_time_s = 61.5;
  state.restart_count = 2;
  state.resumed_at_s_m = 17.25;
  ASSERT_TRUE(robot->PublishState(state).ok());
  ASSERT_TRUE(WaitUntil(
      [&] {
        std::lock_guard lock(fleet_rec.mu);
        return !fleet_rec.states.empty();
      },
      kTimeoutS));
  {
    std::lock_guard lock(fleet_rec.mu);
    const RobotState& got = fleet_rec.states.back();
    EXPECT_EQ(got.mission_id, 12);
    EXPECT_EQ(got.run_id, 13);
    EXPECT_EQ(got.dispatch_id, 3u);
    EXPECT_EQ(got.command_id, 2u);
    EXPECT_EQ(got.mode, RobotMode::kRunning);
    EXPECT_EQ(got.x_m, 1.25);
    EXPECT_EQ(got.heading_rad, -M_PI);
    EXPECT_EQ(got.progress, 0.375);
    EXPECT_EQ(got.last_seq, 999);
    EXPECT_EQ(got.detail, "on swath 4");
    EXPECT_EQ(got.mission_time_s, 61.5);
    EXPECT_EQ(got.restart_count, 2u);
    EXPECT_EQ(got.resumed_at_s_m, 17.25);
  }
  EXPECT_TRUE(fleet_rec.HasAlive("r1", true));

  const auto closed = Clock::now();
  robot.reset();
  ASSERT_TRUE(WaitUntil([&] { return fleet_rec.HasAlive("r1", false); }, kTimeoutS));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - closed).count(),
            kLeaseS + kOfflineMarginS);

  // The same robot id coming back is alive again.
  {
    std::lock_guard lock(fleet_rec.mu);
    fleet_rec.alive.clear();
  }
  robot = StartRobot("r1", &robot_rec);
  ASSERT_TRUE(robot);
  ASSERT_TRUE(robot->PublishState(state).ok());
  EXPECT_TRUE(WaitUntil([&] { return fleet_rec.HasAlive("r1", true); }, kTimeoutS));
}

// Run in a child process by KilledRobotGoesOfflineWithinLease: a robot that publishes its state
// until it is SIGKILLed (or gives up after a while if the parent died first).
TEST(DdsChild, RobotThatWaitsToBeKilled) {
  const char* id = std::getenv("FURROW_DDS_CHILD_ROBOT");
  if (id == nullptr) GTEST_SKIP() << "helper process of KilledRobotGoesOfflineWithinLease";
  RobotRecorder rec;
  auto robot = StartRobot(id, &rec);
  ASSERT_TRUE(robot);
  RobotState state;
  state.robot_id = id;
  for (int i = 0; i < 300; ++i) {
    ASSERT_TRUE(robot->PublishState(state).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

TEST(FleetLink, KilledRobotGoesOfflineWithinLease) {
  FleetRecorder fleet_rec;
  auto fleet = StartFleet(&fleet_rec);
  ASSERT_TRUE(fleet);

  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) env_strings.emplace_back(*e);
  env_strings.push_back("FURROW_DDS_CHILD_ROBOT=rk");
  env_strings.push_back("FURROW_TEST_DDS_DOMAIN=" + std::to_string(TestDdsDomain()));
  std::vector<char*> envp;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string exe = "/proc/self/exe";
  std::string filter = "--gtest_filter=DdsChild.RobotThatWaitsToBeKilled";
  char* argv[] = {exe.data(), filter.data(), nullptr};
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv, envp.data()), 0);

  const bool came_up = WaitUntil([&] { return fleet_rec.HasAlive("rk", true); }, kTimeoutS);
  kill(child, SIGKILL);
  const auto killed = Clock::now();
  waitpid(child, nullptr, 0);
  ASSERT_TRUE(came_up);
  ASSERT_TRUE(WaitUntil([&] { return fleet_rec.HasAlive("rk", false); }, kTimeoutS));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - killed).count(),
            kLeaseS + kOfflineMarginS);
}

TEST(FleetLink, TelemetryArrivesAndAcksTrimTheRobotsBuffer) {
  FleetRecorder fleet_rec;
  RobotRecorder robot_rec;
  auto fleet = StartFleet(&fleet_rec);
  auto robot = StartRobot("r1", &robot_rec);
  ASSERT_TRUE(fleet && robot);
  ASSERT_TRUE(WaitUntil([&] { return robot->link_up(); }, kTimeoutS));
  EXPECT_EQ(robot->seconds_since_link_up(), 0);

  const std::vector<TelemetrySample> sent = Samples(0, 99);
  ASSERT_TRUE(robot->SendTelemetry(42, 43, sent).ok());
  EXPECT_EQ(robot->unacked_samples(), 100u);
  ASSERT_TRUE(WaitUntil([&] { return fleet_rec.Seqs().size() >= 100; }, kTimeoutS));
  {
    std::lock_guard lock(fleet_rec.mu);
    const TelemetryBatch& got = fleet_rec.batches.front();
    EXPECT_EQ(got.robot_id, "r1");
    EXPECT_EQ(got.mission_id, 42);
    EXPECT_EQ(got.run_id, 43);
    ASSERT_EQ(got.samples.size(), 100u);
    for (std::size_t i = 0; i < sent.size(); ++i) {
      EXPECT_EQ(got.samples[i].seq, sent[i].seq);
      EXPECT_EQ(got.samples[i].t_s, sent[i].t_s);
      EXPECT_EQ(got.samples[i].x_m, sent[i].x_m);
      EXPECT_EQ(got.samples[i].lateral_error_m, sent[i].lateral_error_m);
      EXPECT_EQ(got.samples[i].segment, sent[i].segment);
      EXPECT_EQ(got.samples[i].path_s_m, sent[i].path_s_m);
    }
  }
  // An ack for another mission, or another run of the same mission, trims nothing.
  ASSERT_TRUE(fleet->SendAck({"r1", 41, 41, 99}).ok());
  ASSERT_TRUE(fleet->SendAck({"r1", 42, 42, 99}).ok());
  ASSERT_TRUE(fleet->SendAck({"r1", 42, 43, 49}).ok());
  EXPECT_TRUE(WaitUntil([&] { return robot->unacked_samples() == 50; }, kTimeoutS))
      << robot->unacked_samples();
  ASSERT_TRUE(fleet->SendAck({"r1", 42, 43, 99}).ok());
  EXPECT_TRUE(WaitUntil([&] { return robot->unacked_samples() == 0; }, kTimeoutS));
  EXPECT_EQ(robot->dropped_samples(), 0);
}

TEST(FleetLink, BoundDropsOldestAndFurrowdGetsTheRestWhenItAppears) {
  RobotRecorder robot_rec;
  auto robot = StartRobot("r1", &robot_rec, /*max_unacked=*/10);
  ASSERT_TRUE(robot);
  EXPECT_FALSE(robot->link_up());
  for (int64_t first = 0; first < 25; first += 5) {
    ASSERT_TRUE(robot->SendTelemetry(7, 7, Samples(first, first + 4)).ok());
  }
  EXPECT_EQ(robot->unacked_samples(), 10u);
  EXPECT_EQ(robot->dropped_samples(), 15);
  EXPECT_GT(robot->seconds_since_link_up(), 0);

  FleetRecorder fleet_rec;
  auto fleet = StartFleet(&fleet_rec);
  ASSERT_TRUE(fleet);
  ASSERT_TRUE(WaitUntil([&] { return fleet_rec.Seqs().size() >= 10; }, kTimeoutS));
  const std::multiset<int64_t> seqs = fleet_rec.Seqs();
  EXPECT_EQ(std::set<int64_t>(seqs.begin(), seqs.end()),
            (std::set<int64_t>{15, 16, 17, 18, 19, 20, 21, 22, 23, 24}));
  EXPECT_TRUE(robot->link_up());
}

TEST(FleetLink, RestartedFurrowdReceivesEveryUnackedSample) {
  RobotRecorder robot_rec;
  auto robot = StartRobot("r1", &robot_rec);
  FleetRecorder first_rec;
  auto first = StartFleet(&first_rec);
  ASSERT_TRUE(robot && first);
  ASSERT_TRUE(WaitUntil([&] { return robot->link_up(); }, kTimeoutS));
  for (int64_t s = 0; s < 100; s += 20) {
    ASSERT_TRUE(robot->SendTelemetry(3, 3, Samples(s, s + 19)).ok());
  }
  ASSERT_TRUE(WaitUntil([&] { return first_rec.Seqs().size() >= 100; }, kTimeoutS));
  ASSERT_TRUE(first->SendAck({"r1", 3, 3, 39}).ok());
  ASSERT_TRUE(WaitUntil([&] { return robot->unacked_samples() == 60; }, kTimeoutS));

  first.reset();  // furrowd goes away
  ASSERT_TRUE(WaitUntil([&] { return !robot->link_up(); }, kTimeoutS));
  EXPECT_GT(robot->seconds_since_link_up(), 0);
  ASSERT_TRUE(robot->SendTelemetry(3, 3, Samples(100, 149)).ok());  // produced while it is down

  FleetRecorder second_rec;
  auto second = StartFleet(&second_rec);
  ASSERT_TRUE(second);
  std::set<int64_t> expected;
  for (int64_t s = 40; s < 150; ++s) expected.insert(s);
  ASSERT_TRUE(WaitUntil(
      [&] {
        const std::multiset<int64_t> seqs = second_rec.Seqs();
        return std::set<int64_t>(seqs.begin(), seqs.end()) == expected;
      },
      kTimeoutS))
      << second_rec.Seqs().size() << " samples";
  EXPECT_TRUE(robot->link_up());
}

TEST(FleetLink, UnackedSamplesAreSentAgainAfterTheResendPeriod) {
  FleetRecorder fleet_rec;
  RobotRecorder robot_rec;
  auto fleet = StartFleet(&fleet_rec);
  auto robot = StartRobot("r1", &robot_rec, 200000, /*resend_after_s=*/0.2);
  ASSERT_TRUE(fleet && robot);
  ASSERT_TRUE(WaitUntil([&] { return robot->link_up(); }, kTimeoutS));
  ASSERT_TRUE(robot->SendTelemetry(5, 5, Samples(0, 9)).ok());
  // Never acknowledged: the same samples come again.
  EXPECT_TRUE(WaitUntil([&] { return fleet_rec.Seqs().count(0) >= 2; }, kTimeoutS));
  ASSERT_TRUE(fleet->SendAck({"r1", 5, 5, 9}).ok());
  EXPECT_TRUE(WaitUntil([&] { return robot->unacked_samples() == 0; }, kTimeoutS));
}

TEST(FleetLink, BadRobotIdIsRejected) {
  FleetRecorder fleet_rec;
  auto fleet = StartFleet(&fleet_rec);
  ASSERT_TRUE(fleet);
  MissionOrder order;
  order.robot_id = "robot.*";
  EXPECT_EQ(fleet->SendMission(order).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(fleet->SendCommand({"", 1, 1, CommandKind::kCancel}).code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace furrow::fleet
