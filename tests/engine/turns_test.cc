// The row-end turn seam (engine/src/turns.h): today's shapes against their closed forms, and the
// conditions every TurnPlanner's shape meets (it starts at the origin heading +X, ends at
// (0, spacing) heading -X, each arc starting where the previous ends, tangent to it).
#include "engine/src/turns.h"

#include <gtest/gtest.h>

#include <cmath>

namespace furrow {
namespace {

Vec2 PointAt(const TurnShape::Arc& arc, double angle_rad) {
  return arc.center + arc.radius_m * Vec2(std::cos(angle_rad), std::sin(angle_rad));
}

// The heading of the path at `angle_rad` of the arc: along its tangent, in the driving sense.
double HeadingAt(const TurnShape::Arc& arc, double angle_rad) {
  return WrapAngle(angle_rad + (arc.sweep_rad > 0 ? M_PI / 2 : -M_PI / 2));
}

void ExpectAConnectedUTurn(const TurnShape& shape, double spacing_m) {
  ASSERT_FALSE(shape.arcs.empty());
  Vec2 at(0, 0);
  double heading = 0;
  for (const TurnShape::Arc& arc : shape.arcs) {
    EXPECT_LT((PointAt(arc, arc.start_angle_rad) - at).norm(), 1e-12);
    EXPECT_NEAR(WrapAngle(HeadingAt(arc, arc.start_angle_rad) - heading), 0, 1e-12);
    at = PointAt(arc, arc.start_angle_rad + arc.sweep_rad);
    heading = HeadingAt(arc, arc.start_angle_rad + arc.sweep_rad);
  }
  EXPECT_LT((at - Vec2(0, spacing_m)).norm(), 1e-12);
  EXPECT_NEAR(std::abs(WrapAngle(heading)), M_PI, 1e-12);
}

TEST(ArcTurnPlannerTest, TheSemicircleWhenTheSpacingAllowsIt) {
  const ArcTurnPlanner turns(0.15);
  const TurnShape shape = turns.Shape(0.3);
  ExpectAConnectedUTurn(shape, 0.3);
  ASSERT_EQ(shape.arcs.size(), 1u);
  EXPECT_EQ(shape.arcs[0].radius_m, 0.15);
  EXPECT_EQ(shape.arcs[0].sweep_rad, M_PI);
  EXPECT_EQ(shape.reach_m, 0.15);
  ASSERT_EQ(shape.checks.size(), 1u);
  EXPECT_EQ(shape.checks[0].center, Vec2(0, 0.15));
  EXPECT_EQ(shape.checks[0].extra_radius_m, 0.15);
}

// Spacing d below 2R: the bulb's large arc is centred c = sqrt(4R^2 - (d/2 + R)^2) ahead of
// the rows; every arc has the minimum radius, and the path turns by pi in all.
TEST(ArcTurnPlannerTest, ABulbOfTheMinimumRadiusBelowTwiceTheRadius) {
  for (const auto& [radius_m, spacing_m] : {std::pair{1.0, 0.3}, {3.0, 3.0}, {0.5, 0.99}}) {
    SCOPED_TRACE(radius_m);
    const TurnShape shape = ArcTurnPlanner(radius_m).Shape(spacing_m);
    ExpectAConnectedUTurn(shape, spacing_m);
    ASSERT_EQ(shape.arcs.size(), 3u);
    double turned = 0;
    for (const TurnShape::Arc& arc : shape.arcs) {
      EXPECT_EQ(arc.radius_m, radius_m);
      turned += arc.sweep_rad;
    }
    EXPECT_NEAR(turned, M_PI, 1e-12);
    const double k = spacing_m / 2 + radius_m;
    const double c = std::sqrt(4 * radius_m * radius_m - k * k);
    EXPECT_NEAR(shape.reach_m, c + radius_m, 1e-12);
    EXPECT_LT((shape.arcs[1].center - Vec2(c, spacing_m / 2)).norm(), 1e-12);
  }
}

TEST(ArcTurnPlannerTest, TheRobotsTurnPlannerUsesItsRadius) {
  RobotParams robot;
  robot.min_turn_radius_m = 2;
  const TurnShape shape = MakeTurnPlanner(robot)->Shape(0.3);
  ASSERT_EQ(shape.arcs.size(), 3u);
  EXPECT_EQ(shape.arcs[0].radius_m, 2);
}

}  // namespace
}  // namespace furrow
