// The row-end turn seam (engine/src/turns.h): today's shapes against their closed forms, and the
// conditions every TurnPlanner's shape meets (it starts at the origin heading +X, ends at
// (0, spacing) heading -X, each arc starting where the previous ends, tangent to it).
#include "engine/src/turns.h"

#include <gtest/gtest.h>

#include <cmath>

namespace furrow {
namespace {

void ExpectAConnectedUTurn(const TurnShape& shape, double spacing_m) {
  ASSERT_FALSE(shape.pieces.empty());
  Vec2 at(0, 0);
  double heading = 0;
  for (const Segment& piece : shape.pieces) {
    EXPECT_EQ(piece.type, SegmentType::kTurn);
    EXPECT_LT((piece.start - at).norm(), 1e-12);
    EXPECT_NEAR(WrapAngle(piece.HeadingAt(0) - heading), 0, 1e-12);
    at = piece.end;
    heading = piece.HeadingAt(piece.length_m);
  }
  EXPECT_LT((at - Vec2(0, spacing_m)).norm(), 1e-12);
  EXPECT_NEAR(std::abs(WrapAngle(heading)), M_PI, 1e-12);
}

TEST(ArcTurnPlannerTest, TheSemicircleWhenTheSpacingAllowsIt) {
  const ArcTurnPlanner turns(0.15);
  const TurnShape shape = turns.Shape(0.3);
  ExpectAConnectedUTurn(shape, 0.3);
  ASSERT_EQ(shape.pieces.size(), 1u);
  EXPECT_EQ(shape.pieces[0].radius_m, 0.15);
  EXPECT_EQ(shape.pieces[0].sweep_rad, M_PI);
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
    ASSERT_EQ(shape.pieces.size(), 3u);
    double turned = 0;
    for (const Segment& arc : shape.pieces) {
      EXPECT_EQ(arc.radius_m, radius_m);
      turned += arc.sweep_rad;
    }
    EXPECT_NEAR(turned, M_PI, 1e-12);
    const double k = spacing_m / 2 + radius_m;
    const double c = std::sqrt(4 * radius_m * radius_m - k * k);
    EXPECT_NEAR(shape.reach_m, c + radius_m, 1e-12);
    EXPECT_LT((shape.pieces[1].center - Vec2(c, spacing_m / 2)).norm(), 1e-12);
  }
}

// The K-turn: forward arc alpha, reverse arc pi - 2 alpha, forward arc alpha, all of radius R,
// cos(alpha) = (2R - d) / (4R), ending at (0, d) with the body facing -X; the body's heading is
// continuous through both cusps (the travel reverses there).
TEST(KTurnTest, ThreeArcsOfTheRadiusTheMiddleOneBackwards) {
  for (const auto& [radius_m, spacing_m] : {std::pair{3.0, 3.0}, {1.0, 0.3}, {0.5, 0.99}}) {
    SCOPED_TRACE(spacing_m);
    const TurnShape shape = KTurn(radius_m, spacing_m);
    ASSERT_EQ(shape.pieces.size(), 3u);
    const double alpha = std::acos((2 * radius_m - spacing_m) / (4 * radius_m));
    const double sweeps[] = {alpha, M_PI - 2 * alpha, alpha};
    Vec2 at(0, 0);
    double body = 0, length = 0;
    for (int i = 0; i < 3; ++i) {
      const Segment& piece = shape.pieces[i];
      EXPECT_EQ(piece.reverse, i == 1);
      EXPECT_EQ(piece.radius_m, radius_m);
      EXPECT_NEAR(piece.sweep_rad, sweeps[i], 1e-12);
      EXPECT_LT((piece.start - at).norm(), 1e-12);
      const double flip = piece.reverse ? M_PI : 0;
      EXPECT_NEAR(WrapAngle(piece.HeadingAt(0) + flip - body), 0, 1e-12);
      at = piece.end;
      body = WrapAngle(piece.HeadingAt(piece.length_m) + flip);
      length += piece.length_m;
    }
    EXPECT_LT((at - Vec2(0, spacing_m)).norm(), 1e-12);
    EXPECT_NEAR(std::abs(body), M_PI, 1e-12);
    EXPECT_NEAR(length, M_PI * radius_m, 1e-12);
    EXPECT_NEAR(shape.reach_m, radius_m * std::sin(alpha), 1e-12);
    EXPECT_LT(shape.reach_m, ArcTurnPlanner(radius_m).Shape(spacing_m).reach_m);
  }
}

// Chosen by time: a cusp costs speed / accel; with the default 0.5 m/s^2 the 3 m drill's bulb
// (18.2 m at 1.5 m/s, 12.1 s) beats the K-turn (9.4 m + two stops, 12.3 s), at 2 m/s^2 the
// K-turn wins (7.8 s). Never without reverse_allowed.
TEST(KTurnTest, ChosenOnlyWhenTheRobotMayReverseAndItIsFaster) {
  RobotParams drill;
  drill.min_turn_radius_m = 3;
  drill.cruise_speed_mps = 1.5;
  drill.reverse_allowed = true;
  const double bulb_s = TurnTime(ArcTurnPlanner(3).Shape(3), drill);
  const double k_s = TurnTime(KTurn(3, 3), drill);
  EXPECT_NEAR(k_s, M_PI * 3 / 1.5 + 2 * 1.5 / 0.5, 1e-9);
  EXPECT_LT(bulb_s, k_s);
  EXPECT_EQ(MakeTurnPlanner(drill)->Shape(3).pieces.size(), 3u);
  EXPECT_FALSE(MakeTurnPlanner(drill)->Shape(3).pieces[1].reverse);
  drill.max_accel_mps2 = 2;
  EXPECT_TRUE(MakeTurnPlanner(drill)->Shape(3).pieces[1].reverse);
  EXPECT_FALSE(MakeTurnPlanner(drill)->Shape(6).pieces[0].reverse);  // the semicircle
  drill.reverse_allowed = false;
  EXPECT_FALSE(MakeTurnPlanner(drill)->Shape(3).pieces[1].reverse);
}

TEST(ArcTurnPlannerTest, TheRobotsTurnPlannerUsesItsRadius) {
  RobotParams robot;
  robot.min_turn_radius_m = 2;
  const TurnShape shape = MakeTurnPlanner(robot)->Shape(0.3);
  ASSERT_EQ(shape.pieces.size(), 3u);
  EXPECT_EQ(shape.pieces[0].radius_m, 2);
}

}  // namespace
}  // namespace furrow
