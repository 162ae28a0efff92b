// PathWindowSampler against SamplePath: the same doubles at every index, whatever the window
// size, on planned missions and on a path whose stops lie near window boundaries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "engine/field_generators.h"
#include "engine/path.h"
#include "engine/planner.h"

namespace furrow {
namespace {

bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// The first index where the two disagree in any bit, with what differs; "" when identical.
std::string FirstDifference(const std::vector<PathSample>& full,
                            const std::vector<PathSample>& windowed) {
  if (full.size() != windowed.size()) {
    return "sizes " + std::to_string(full.size()) + " and " + std::to_string(windowed.size());
  }
  for (size_t i = 0; i < full.size(); ++i) {
    const PathSample& a = full[i];
    const PathSample& b = windowed[i];
    const bool same =
        SameBits(a.position.x(), b.position.x()) && SameBits(a.position.y(), b.position.y()) &&
        SameBits(a.heading_rad, b.heading_rad) && SameBits(a.curvature_1pm, b.curvature_1pm) &&
        SameBits(a.s_m, b.s_m) && SameBits(a.speed_mps, b.speed_mps) && a.segment == b.segment;
    if (!same) {
      return "sample " + std::to_string(i) + ": speed " + std::to_string(a.speed_mps) + " / " +
             std::to_string(b.speed_mps) + ", s " + std::to_string(a.s_m) + " / " +
             std::to_string(b.s_m);
    }
  }
  return "";
}

// Every window of the sampler, concatenated; each window checked against `window_samples`.
std::vector<PathSample> Windowed(const std::vector<Segment>& segments, const RobotParams& robot,
                                 double step_m, size_t window_samples) {
  PathWindowSampler sampler(segments, robot, step_m);
  std::vector<PathSample> all;
  std::vector<PathSample> window;
  while (sampler.Next(window_samples, &window)) {
    EXPECT_FALSE(window.empty());
    EXPECT_LE(window.size(), window_samples);
    all.insert(all.end(), window.begin(), window.end());
    EXPECT_EQ(sampler.given(), all.size());
  }
  EXPECT_TRUE(window.empty());
  EXPECT_FALSE(sampler.Next(window_samples, &window));  // stays done
  return all;
}

void ExpectSameAsFull(const Mission& mission, const std::vector<size_t>& window_sizes) {
  const std::vector<PathSample> full =
      SamplePath(mission.segments, mission.params.robot, mission.params.sample_step_m);
  ASSERT_GT(full.size(), 1000u);
  for (size_t window_samples : window_sizes) {
    EXPECT_EQ(FirstDifference(full, Windowed(mission.segments, mission.params.robot,
                                             mission.params.sample_step_m, window_samples)),
              "")
        << "windows of " << window_samples;
  }
  EXPECT_TRUE(
      SameBits(PathDuration(full, mission.params.robot.max_accel_mps2),
               PathDuration(mission.segments, mission.params.robot, mission.params.sample_step_m,
                            mission.params.robot.max_accel_mps2)));
}

Mission MustPlan(const Field& field, const PlanParams& params) {
  StatusOr<Mission> mission = Plan(field, params);
  EXPECT_TRUE(mission.ok()) << mission.status().ToString();
  return mission.ok() ? *mission : Mission{};
}

TEST(PathWindowTest, PaperMissionIsSampledIdentically) {
  ExpectSameAsFull(MustPlan(testing::PaperField(), PlanParams{}),
                   {1, 2, 3, 97, PathWindowSampler::kDefaultWindowSamples});
}

TEST(PathWindowTest, FarmFieldMissionIsSampledIdentically) {
  ExpectSameAsFull(MustPlan(testing::FarmField(), testing::DrillParams()),
                   {13, 1000, PathWindowSampler::kDefaultWindowSamples});
}

// Kinks (the robot stops), a zero-length segment, kinks closer than a step, a tight arc below
// cruise and a long straight where the robot reaches cruise, with a robot that brakes over
// several metres (cruise 2 m/s, 0.25 m/s^2: 8 m), far more than a window of a few samples.
std::vector<Segment> StopsAndKinks() {
  std::vector<Segment> segs;
  auto line_to = [&segs](Vec2 end) {
    const Vec2 start = segs.empty() ? Vec2(0, 0) : segs.back().end;
    segs.push_back(Segment::Line(SegmentType::kSwath, 1, start, end));
  };
  line_to({30, 0});
  line_to({30, 10});  // a right angle: a stop
  line_to({30, 10});  // zero length
  line_to({30.05, 10});
  line_to({30.05, 10.04});  // two kinks closer than a step
  line_to({60, 10.04});
  segs.push_back(Segment::Arc(SegmentType::kTurn, 1, {60, 10.54}, 0.5, -M_PI / 2, M_PI));
  line_to({20, 11.04});
  line_to({20.5, 14});  // a shallow kink after a long straight
  return segs;
}

RobotParams SlowBraking() {
  RobotParams robot;
  robot.cruise_speed_mps = 2;
  robot.max_speed_mps = 3;
  robot.max_angular_speed_radps = 1;
  robot.max_accel_mps2 = 0.25;
  return robot;
}

TEST(PathWindowTest, EveryWindowBoundaryNearStopsIsExact) {
  const std::vector<Segment> segs = StopsAndKinks();
  const RobotParams robot = SlowBraking();
  const double step_m = 0.1;
  const std::vector<PathSample> full = SamplePath(segs, robot, step_m);
  ASSERT_GT(full.size(), 1000u);
  // The path has stops to be braked for, and a window ends at each index for some size below.
  size_t stops = 0;
  for (size_t i = 1; i + 1 < full.size(); ++i) stops += full[i].speed_mps == 0;
  ASSERT_GE(stops, 3u);
  EXPECT_DOUBLE_EQ(PathWindowSampler(segs, robot, step_m).lookahead_m(), 2.0 * 2 / 0.5 + step_m);
  for (size_t window_samples = 1; window_samples <= 120; ++window_samples) {
    EXPECT_EQ(FirstDifference(full, Windowed(segs, robot, step_m, window_samples)), "")
        << "windows of " << window_samples;
  }
  EXPECT_TRUE(SameBits(PathDuration(full, robot.max_accel_mps2),
                       PathDuration(segs, robot, step_m, robot.max_accel_mps2)));
}

TEST(PathWindowTest, WithoutAccelerationTheRobotNeverMoves) {
  RobotParams robot = SlowBraking();
  robot.max_accel_mps2 = 0;
  const std::vector<Segment> segs = StopsAndKinks();
  const std::vector<PathSample> full = SamplePath(segs, robot, 0.1);
  EXPECT_EQ(PathWindowSampler(segs, robot, 0.1).lookahead_m(), 0);
  EXPECT_EQ(FirstDifference(full, Windowed(segs, robot, 0.1, 7)), "");
}

TEST(PathWindowTest, NothingToSampleGivesNoWindow) {
  std::vector<PathSample> window(3);
  const std::vector<Segment> none;
  PathWindowSampler no_segments(none, RobotParams{}, 0.1);
  EXPECT_FALSE(no_segments.Next(10, &window));
  EXPECT_TRUE(window.empty());
  const std::vector<Segment> segs = StopsAndKinks();
  PathWindowSampler no_step(segs, RobotParams{}, 0);
  EXPECT_FALSE(no_step.Next(10, &window));
  PathWindowSampler no_room(segs, RobotParams{}, 0.1);
  EXPECT_FALSE(no_room.Next(0, &window));
}

}  // namespace
}  // namespace furrow
