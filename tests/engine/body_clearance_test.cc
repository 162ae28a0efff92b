#include "engine/body_clearance.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/field.h"
#include "engine/field_generators.h"

namespace furrow {
namespace {

using testing::Rect;

constexpr double kLength = 0.4, kWidth = 0.3;  // the paper's robot

MultiPolygon FreeSpace(const Field& f) {
  return ValidateField(f)->free_space;
}

std::vector<Segment> Straight(const Vec2& a, const Vec2& b) {
  return {Segment::Line(SegmentType::kSwath, 1, a, b)};
}

// A box driven along a wall at a known distance: the clearance is that distance less half the
// body's width, found on the side of the body facing the wall.
TEST(BodyClearanceTest, BoxAlongAWallKeepsItsDistanceLessHalfTheWidth) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 20, 10), {}});
  const BodyClearance c =
      MeasureBodyClearance(free, BoxBody(kLength, kWidth), Straight({2, 1}, {18, 1}));
  EXPECT_NEAR(c.min_clearance_m, 1 - kWidth / 2, 1e-9);
  EXPECT_NEAR(c.where.y(), 1 - kWidth / 2, 1e-9);
  EXPECT_EQ(c.segment, 0);
  EXPECT_DOUBLE_EQ(c.area_outside_m2, 0);
  EXPECT_TRUE(c.Holds(RobotParams{}.clearance_m));
}

// The row end: the body's front reaches half its length beyond the reference point.
TEST(BodyClearanceTest, RowEndCountsHalfTheLength) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 20, 10), {}});
  const BodyClearance c =
      MeasureBodyClearance(free, BoxBody(kLength, kWidth), Straight({5, 5}, {19.5, 5}));
  EXPECT_NEAR(c.min_clearance_m, 0.5 - kLength / 2, 1e-9);
  EXPECT_NEAR(c.where.x(), 19.5 + kLength / 2, 1e-9);
  EXPECT_NEAR(c.s_m, 0, 1e-9);  // the step starts at the segment's start
}

// Driven 0.1 m from the wall, the body crosses it by 0.05 m over its whole swept length.
TEST(BodyClearanceTest, IncursionIsNegativeWithTheAreaOutside) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 20, 10), {}});
  const BodyClearance c =
      MeasureBodyClearance(free, BoxBody(kLength, kWidth), Straight({2, 0.1}, {18, 0.1}));
  EXPECT_NEAR(c.min_clearance_m, -(kWidth / 2 - 0.1), 1e-9);
  // Boost.Geometry's overlay snaps to a grid about 1e-7 of the field's size.
  EXPECT_NEAR(c.area_outside_m2, (16 + kLength) * (kWidth / 2 - 0.1), 1e-5);
  EXPECT_FALSE(c.Holds(0));
}

// Two clear poses far apart: the body swept between them crosses an obstacle that neither pose
// touches.
TEST(BodyClearanceTest, TheSweptAreaBetweenPosesCounts) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 20, 10), {Rect(4, 5.1, 6, 6)}});
  const std::vector<BodyPose> poses = {{{1, 5}, 0}, {{10, 5}, 0}};
  const BodyClearance c = MeasureBodyClearance(free, BoxBody(kLength, kWidth), poses);
  EXPECT_NEAR(c.min_clearance_m, -(kWidth / 2 - 0.1), 1e-9);
  EXPECT_NEAR(c.area_outside_m2, 2 * (kWidth / 2 - 0.1), 1e-5);
  EXPECT_EQ(c.pose, 0);
}

// A box turning on a quarter circle of radius R into a corner: its outer corners run on the
// circle of radius rho = |(R + W/2, L/2)| about the turn's centre, so the closest approach to the
// walls is the centre's distance less rho; the hulls between steps stay within the tolerance.
TEST(BodyClearanceTest, BoxTurningNearACornerFollowsItsOuterCorners) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 10, 10), {}});
  const double radius = 1, centre = 1.5, tolerance = 1e-3;
  const std::vector<Segment> turn = {
      Segment::Arc(SegmentType::kTurn, 1, {centre, centre}, radius, M_PI, M_PI / 2)};
  const BodyClearance c = MeasureBodyClearance(free, BoxBody(kLength, kWidth), turn, tolerance);
  const double rho = std::hypot(radius + kWidth / 2, kLength / 2);
  EXPECT_LE(c.min_clearance_m, centre - rho + 1e-9);  // conservative
  EXPECT_GE(c.min_clearance_m, centre - rho - 2 * tolerance);
  EXPECT_LE(c.sweep_error_m, tolerance + 1e-12);
}

// Turning in place at a joint, the box sweeps the disc of its half-diagonal: the clearance is
// less than at either heading.
TEST(BodyClearanceTest, TurningInPlaceAtAJointSweepsTheHalfDiagonal) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 10, 10), {}});
  const std::vector<Segment> kinked = {Segment::Line(SegmentType::kTransit, 0, {2, 0.4}, {5, 0.4}),
                                       Segment::Line(SegmentType::kTransit, 0, {5, 0.4}, {5, 3})};
  const BodyClearance c = MeasureBodyClearance(free, BoxBody(kLength, kWidth), kinked, 1e-3);
  const double half_diagonal = std::hypot(kLength, kWidth) / 2;
  EXPECT_LE(c.min_clearance_m, 0.4 - half_diagonal + 1e-9);
  EXPECT_GE(c.min_clearance_m, 0.4 - half_diagonal - 2e-3);
  EXPECT_EQ(c.segment, 1);
}

// A path wholly inside an obstacle crosses no wall, yet the body is outside the free space.
TEST(BodyClearanceTest, AStepWhollyInsideAnObstacleIsAnIncursion) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 20, 10), {Rect(5, 2, 15, 8)}});
  const BodyClearance c =
      MeasureBodyClearance(free, BoxBody(kLength, kWidth), Straight({8, 5}, {12, 5}));
  EXPECT_NEAR(c.min_clearance_m, -(8 - kLength / 2 - 5), 1e-9);  // the corners nearest a wall
  EXPECT_NEAR(c.area_outside_m2, (4 + kLength) * kWidth, 1e-5);
}

// The paper robot's outline (rear axle at the pose) driven through an obstacle in 5 cm steps:
// its rear corners land on the obstacle's near wall within rounding, and the hulls beyond still
// count as inside the obstacle (the deepest corner 1.5 m from its sides, 3 m x 0.3 m inside).
TEST(BodyClearanceTest, ACornerOnAWallWithinRoundingDoesNotHideAnIncursion) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 20, 10), {Rect(6, 3, 9, 9)}});
  std::vector<BodyPose> poses;
  for (int i = 0; i <= 140; ++i) poses.push_back({{4 + 0.05 * i, 6}, 0});
  const BodyClearance c = MeasureBodyClearance(free, RobotParams{}.Outline(), poses);
  EXPECT_NEAR(c.min_clearance_m, -1.5, 1e-9);
  EXPECT_NEAR(c.area_outside_m2, 3 * 0.3, 1e-5);
}

TEST(BodyClearanceTest, NoPosesNoClearance) {
  const MultiPolygon free = FreeSpace({"f", Rect(0, 0, 20, 10), {}});
  const BodyClearance c =
      MeasureBodyClearance(free, BoxBody(kLength, kWidth), std::vector<BodyPose>{});
  EXPECT_TRUE(std::isinf(c.min_clearance_m));
  EXPECT_EQ(c.pose, -1);
}

}  // namespace
}  // namespace furrow
