#include "engine/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

namespace furrow {
namespace {

constexpr double kPeriod_s = 0.02;

Mission Polyline(const std::vector<Vec2>& corners) {
  std::vector<Segment> segments;
  for (size_t i = 1; i < corners.size(); ++i) {
    segments.push_back(Segment::Line(SegmentType::kSwath, 1, corners[i - 1], corners[i]));
  }
  return MissionFromSegments(std::move(segments));
}

std::unique_ptr<MissionTracker> MakeTracker(const Mission& mission,
                                            const SimulationConfig& config = {}) {
  StatusOr<std::unique_ptr<MissionTracker>> tracker = MissionTracker::Create(mission, config);
  EXPECT_TRUE(tracker.ok()) << tracker.status().message();
  return tracker.ok() ? std::move(*tracker) : nullptr;
}

// Closes the loop around the tracker with an exact unicycle (perfect sensors and actuators),
// from the path's point at `start_s_m`, and returns every step until it finishes (or
// max_steps).
std::vector<TrackStep> RunClosedLoop(MissionTracker* tracker, int max_steps, double start_s_m = 0) {
  const PathPoint first = PathCursor(tracker->mission().path).At(start_s_m, 0);
  Pose2D pose{first.position.x(), first.position.y(), first.heading_rad};
  VelocityCommand command;
  std::vector<TrackStep> steps;
  for (int i = 0; i < max_steps; ++i) {
    const Measurement measured{pose, command.speed_mps, command.angular_speed_radps};
    steps.push_back(tracker->Update(measured, pose, i * kPeriod_s));
    if (steps.back().finished) break;
    command = steps.back().command;
    pose.x_m += command.speed_mps * std::cos(pose.theta_rad) * kPeriod_s;
    pose.y_m += command.speed_mps * std::sin(pose.theta_rad) * kPeriod_s;
    pose.theta_rad = WrapAngle(pose.theta_rad + command.angular_speed_radps * kPeriod_s);
  }
  return steps;
}

TEST(MissionTrackerTest, RejectsAMissionWithoutPath) {
  Mission mission = Polyline({Vec2(0, 0), Vec2(5, 0)});
  mission.path.resize(1);
  StatusOr<std::unique_ptr<MissionTracker>> tracker =
      MissionTracker::Create(mission, SimulationConfig{});
  ASSERT_FALSE(tracker.ok());
  EXPECT_EQ(tracker.status().code(), StatusCode::kInvalidArgument);
}

TEST(MissionTrackerTest, FinishesWithReachedEndAtThePathsEnd) {
  const Mission mission = Polyline({Vec2(0, 0), Vec2(5, 0)});
  std::unique_ptr<MissionTracker> tracker = MakeTracker(mission);
  ASSERT_NE(tracker, nullptr);
  const std::vector<TrackStep> steps = RunClosedLoop(tracker.get(), 100000);
  ASSERT_TRUE(steps.back().finished);
  EXPECT_EQ(steps.back().outcome, RunOutcome::kReachedEnd);
  EXPECT_EQ(steps.back().progress, 1.0);
  EXPECT_GE(steps.back().reference.s_m,
            tracker->length_m() - SimulationConfig{}.progress.end_tolerance_m);
  EXPECT_EQ(steps.back().command.speed_mps, 0);  // nothing more to drive
  EXPECT_EQ(steps.back().command.angular_speed_radps, 0);
  for (size_t i = 0; i + 1 < steps.size(); ++i) ASSERT_FALSE(steps[i].finished) << i;
}

TEST(MissionTrackerTest, StartsAtAnArcLengthPartWay) {
  const Mission mission = Polyline({Vec2(0, 0), Vec2(40, 0)});
  std::unique_ptr<MissionTracker> tracker = MakeTracker(mission);
  ASSERT_NE(tracker, nullptr);
  ASSERT_TRUE(tracker->StartAt(30).ok());
  const std::vector<TrackStep> steps = RunClosedLoop(tracker.get(), 100000, 30);
  ASSERT_TRUE(steps.back().finished);
  EXPECT_EQ(steps.back().outcome, RunOutcome::kReachedEnd);
  // The reference starts where the robot stands, not at the path's start.
  EXPECT_NEAR(steps.front().reference.s_m, 30, 0.1);
  EXPECT_NEAR(steps.front().lateral_error_m, 0, 1e-6);
  for (const TrackStep& step : steps) ASSERT_GE(step.reference.s_m, 29.9);
}

TEST(MissionTrackerTest, StartAtRejectsPositionsOffThePath) {
  const Mission mission = Polyline({Vec2(0, 0), Vec2(10, 0)});
  std::unique_ptr<MissionTracker> tracker = MakeTracker(mission);
  ASSERT_NE(tracker, nullptr);
  for (double s_m : {-0.5, 10.0, 12.0, std::nan("")}) {
    const Status status = tracker->StartAt(s_m);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << s_m;
  }
  EXPECT_TRUE(tracker->StartAt(0).ok());
}

TEST(MissionTrackerTest, ProgressIsMonotoneOnAStraightPath) {
  const Mission mission = Polyline({Vec2(0, 0), Vec2(8, 0)});
  std::unique_ptr<MissionTracker> tracker = MakeTracker(mission);
  ASSERT_NE(tracker, nullptr);
  const std::vector<TrackStep> steps = RunClosedLoop(tracker.get(), 100000);
  ASSERT_GT(steps.size(), 10u);
  EXPECT_EQ(steps.front().progress, 0.0);
  for (size_t i = 1; i < steps.size(); ++i) {
    ASSERT_GE(steps[i].progress, steps[i - 1].progress) << i;
    ASSERT_LT(std::abs(steps[i].lateral_error_m), 0.01) << i;
  }
  EXPECT_EQ(steps.back().outcome, RunOutcome::kReachedEnd);
}

TEST(MissionTrackerTest, LostTruePoseAbortsWithLateralError) {
  const Mission mission = Polyline({Vec2(0, 0), Vec2(5, 0)});
  std::unique_ptr<MissionTracker> tracker = MakeTracker(mission);
  ASSERT_NE(tracker, nullptr);
  const Pose2D on_path{1, 0, 0};
  const Measurement measured{on_path, 0.5, 0};
  // The errors are the TRUE pose's: the measurement on the path does not hide it.
  const TrackStep within = tracker->Update(measured, Pose2D{1, 0.9, 0}, 0);
  EXPECT_FALSE(within.finished);
  EXPECT_NEAR(within.lateral_error_m, 0.9, 1e-9);  // + = left of the path
  const TrackStep lost = tracker->Update(measured, Pose2D{1, -1.2, 0}, kPeriod_s);
  ASSERT_TRUE(lost.finished);
  EXPECT_EQ(lost.outcome, RunOutcome::kLateralErrorAbort);
  EXPECT_NEAR(lost.lateral_error_m, -1.2, 1e-9);
}

TEST(MissionTrackerTest, TimesOutAfterTheTimeout) {
  const Mission mission = Polyline({Vec2(0, 0), Vec2(5, 0)});
  std::unique_ptr<MissionTracker> tracker = MakeTracker(mission);
  ASSERT_NE(tracker, nullptr);
  const Pose2D start{0, 0, 0};
  EXPECT_FALSE(tracker->Update(Measurement{start}, start, tracker->timeout_s()).finished);
  const TrackStep late = tracker->Update(Measurement{start}, start, tracker->timeout_s() + 0.01);
  ASSERT_TRUE(late.finished);
  EXPECT_EQ(late.outcome, RunOutcome::kTimeout);
}

TEST(MissionTrackerTest, TurnsOnTheSpotAtAStopThenFollowsTheNextPiece) {
  // A kink at (4, 0): the speed profile comes to rest there and the unicycle pivots by 90 deg.
  const Mission mission = Polyline({Vec2(0, 0), Vec2(4, 0), Vec2(4, 3)});
  SimulationConfig config;
  config.plant.kind = PlantKind::kUnicycle;
  std::unique_ptr<MissionTracker> tracker = MakeTracker(mission, config);
  ASSERT_NE(tracker, nullptr);
  const std::vector<TrackStep> steps = RunClosedLoop(tracker.get(), 100000);
  ASSERT_EQ(steps.back().outcome, RunOutcome::kReachedEnd);
  int pivoting = 0;
  for (const TrackStep& step : steps) {
    if (!step.pivoting) continue;
    ++pivoting;
    EXPECT_EQ(step.command.speed_mps, 0);            // on the spot (unicycle)
    EXPECT_GT(step.command.angular_speed_radps, 0);  // left, toward +y
  }
  EXPECT_GT(pivoting, 10);
}

TEST(MissionTrackerTest, ConfigForRobotAppliesTheRobotsLimits) {
  RobotParams robot;
  robot.max_speed_mps = 0.7;
  robot.max_angular_speed_radps = 1.3;
  robot.wheelbase_m = 0.42;
  const SimulationConfig config = ConfigForRobot(SimulationConfig{}, robot);
  EXPECT_EQ(config.law.max_speed_mps, 0.7);
  EXPECT_EQ(config.law.max_angular_speed_radps, 1.3);
  EXPECT_EQ(config.plant.wheelbase_m, 0.42);
  EXPECT_EQ(config.stanley.wheelbase_m, 0.42);
}

}  // namespace
}  // namespace furrow
