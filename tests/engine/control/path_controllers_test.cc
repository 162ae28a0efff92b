#include <gtest/gtest.h>

#include <cmath>

#include "engine/control.h"
#include "engine/path.h"

namespace furrow {
namespace {

TEST(TrackingLawTest, ZeroErrorGivesTheReferenceVelocities) {
  const TrackingLawOutput out =
      TrackingLaw(TrackingLawParams{}, Pose2D{1, 2, 0.3}, Vec2(1, 2), 0.3, 0.6, 0.4);
  EXPECT_DOUBLE_EQ(out.command.speed_mps, 0.6);
  EXPECT_DOUBLE_EQ(out.command.angular_speed_radps, 0.4);
  EXPECT_FALSE(out.angular_saturated);
  EXPECT_FALSE(out.linear_saturated);
}

TEST(TrackingLawTest, SmallErrorsFollowTheLinearBranch) {
  const TrackingLawParams p;
  // Reference 0.01 m to the left of the robot (ye = 0.01), heading error 0.01 rad.
  const TrackingLawOutput out = TrackingLaw(p, Pose2D{0, 0, 0}, Vec2(0, 0.01), 0.01, 0.5, 0);
  const double thbar = 4 * 0.01 + 0.01 / std::sqrt(1 + 0.01 * 0.01);
  EXPECT_NEAR(out.command.angular_speed_radps, 8 * thbar, 1e-12);
  EXPECT_NEAR(out.command.speed_mps, 0.5 * std::cos(0.01), 1e-12);
}

TEST(TrackingLawTest, AngularCorrectionSaturatesAtEpsW) {
  TrackingLawParams p;
  p.max_angular_speed_radps = 10;  // isolate the eps_w saturation
  const TrackingLawOutput out = TrackingLaw(p, Pose2D{0, 0, 0}, Vec2(0, 0), 1.0, 0.5, 0.3);
  EXPECT_DOUBLE_EQ(out.command.angular_speed_radps, 0.3 + 2);
  EXPECT_TRUE(out.angular_saturated);
  const TrackingLawOutput neg = TrackingLaw(p, Pose2D{0, 0, 0}, Vec2(0, 0), -1.0, 0.5, 0.3);
  EXPECT_DOUBLE_EQ(neg.command.angular_speed_radps, 0.3 - 2);
}

TEST(TrackingLawTest, FinalClampHoldsWMax) {
  const TrackingLawOutput out =
      TrackingLaw(TrackingLawParams{}, Pose2D{0, 0, 0}, Vec2(0, 0), 1.0, 0.5, 1.5);
  EXPECT_DOUBLE_EQ(out.command.angular_speed_radps, 2.0);
  EXPECT_TRUE(out.angular_saturated);
}

TEST(TrackingLawTest, LinearSpeedSaturatesAtVMax) {
  // Reference 2 m ahead: vr + k2 xe = 2.5 + 4 > 3.
  const TrackingLawOutput out =
      TrackingLaw(TrackingLawParams{}, Pose2D{0, 0, 0}, Vec2(2, 0), 0, 2.5, 0);
  EXPECT_DOUBLE_EQ(out.command.speed_mps, 3.0);
  EXPECT_TRUE(out.linear_saturated);
  const TrackingLawOutput back =
      TrackingLaw(TrackingLawParams{}, Pose2D{0, 0, 0}, Vec2(-3, 0), 0, 0.5, 0);
  EXPECT_DOUBLE_EQ(back.command.speed_mps, -3.0);
}

class StraightPathTest : public ::testing::Test {
 protected:
  StraightPathTest()
      : path_(SamplePath({Segment::Line(SegmentType::kSwath, 1, Vec2(0, 0), Vec2(10, 0))},
                         RobotParams{}, 0.1)),
        cursor_(path_) {}

  ControlReference Reference(const Vec2& p) {
    ControlReference ref;
    ref.point = cursor_.Project(p, 0, 0, 20);
    ref.speed_mps = 0.6;
    ref.next_stop_s_m = cursor_.length_m();
    ref.cursor = &cursor_;
    return ref;
  }

  std::vector<PathSample> path_;
  PathCursor cursor_;
};

TEST_F(StraightPathTest, ProjectionFindsTheClosestPointAndTheSignedOffset) {
  const PathPoint p = cursor_.Project(Vec2(3.33, 0.2), 0, 0, 20);
  EXPECT_NEAR(p.s_m, 3.33, 1e-9);
  EXPECT_NEAR(LateralError(p, Vec2(3.33, 0.2)), 0.2, 1e-9);
  EXPECT_NEAR(LateralError(p, Vec2(3.33, -0.2)), -0.2, 1e-9);
  // The search window limits how far the projection may jump.
  EXPECT_NEAR(cursor_.Project(Vec2(8, 0), 0, 0, 1).s_m, 1.0, 0.11);
  EXPECT_NEAR(cursor_.At(4.25, 0).position.x(), 4.25, 1e-9);
}

TEST_F(StraightPathTest, BaselinesSteerBackTowardThePath) {
  PurePursuitController pp{PurePursuitParams{}};
  StanleyController stanley{StanleyParams{}};
  const Measurement on{{2, 0, 0}, 0.6, 0};
  const Measurement left{{2, 0.2, 0}, 0.6, 0};
  const Measurement right{{2, -0.2, 0}, 0.6, 0};
  for (PathController* c :
       {static_cast<PathController*>(&pp), static_cast<PathController*>(&stanley)}) {
    EXPECT_NEAR(c->Compute(on, Reference(on.pose.position())).command.angular_speed_radps, 0, 1e-9);
    EXPECT_LT(c->Compute(left, Reference(left.pose.position())).command.angular_speed_radps, 0);
    EXPECT_GT(c->Compute(right, Reference(right.pose.position())).command.angular_speed_radps, 0);
    EXPECT_DOUBLE_EQ(c->Compute(on, Reference(on.pose.position())).command.speed_mps, 0.6);
  }
}

TEST_F(StraightPathTest, PurePursuitTurnsAtTheLimitTowardAGoalBehind) {
  PurePursuitController pp{PurePursuitParams{}};
  // Heading -x on a +x path at y = 0.05: the goal lies behind the robot, on its left.
  const Measurement back{{2, 0.05, M_PI}, 0.3, 0};
  EXPECT_DOUBLE_EQ(pp.Compute(back, Reference(back.pose.position())).command.angular_speed_radps,
                   2.0);
}

}  // namespace
}  // namespace furrow
