// The swath stage through the planner: fold-back rows, turns, headlands on real missions.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/coverage.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "engine/workable_coverage.h"

namespace furrow {
namespace {

using testing::PaperField;
using testing::Rect;

Mission MustPlan(const Field& f, const PlanParams& p) {
  StatusOr<Mission> m = Plan(f, p);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? *m : Mission{};
}

// The swath stage's own geometry, as a robot that turns on the spot drives it: a car's joins
// trim row ends and round pass corners afterwards (joins_test.cc).
PlanParams Pivoting() {
  PlanParams p;
  p.robot.kinematics = Kinematics::kDifferential;
  return p;
}

TEST(SwathsTest, CellFourFoldBackMatchesThePaper) {
  // Our cell 2 is the paper's cell (4): x 0..6, y 3..9, 20 swaths 0.3 m apart from y = 8.85 to
  // y = 3.15 (or the reverse, by the chosen order).
  const Mission m = MustPlan(PaperField(), Pivoting());
  std::vector<const Segment*> swaths;
  for (const Segment& s : m.segments) {
    if (s.type == SegmentType::kSwath && s.cell == 2) swaths.push_back(&s);
  }
  ASSERT_EQ(swaths.size(), 20u);
  const double first_y = swaths.front()->start.y(), last_y = swaths.back()->end.y();
  EXPECT_NEAR(std::max(first_y, last_y), 8.85, 1e-9);
  EXPECT_NEAR(std::min(first_y, last_y), 3.15, 1e-9);
  for (size_t i = 1; i < swaths.size(); ++i) {
    EXPECT_NEAR(std::abs(swaths[i]->start.y() - swaths[i - 1]->start.y()), 0.3, 1e-9);
  }
  // The first and last swaths start and end on the same wall (x = 0 or x = 6, whichever the
  // order enters by), at the body's clearance from it (its half-diagonal and the margin): the
  // paper's x = 0.0 would put half the robot outside the field.
  const double start_x = swaths.front()->start.x(), end_x = swaths.back()->end.x();
  const double clearance = CentreClearance(m.params.robot, m.params.swath_width_m);
  EXPECT_NEAR(std::min(std::abs(start_x - clearance), std::abs(start_x - (6 - clearance))), 0,
              1e-3);
  EXPECT_NEAR(start_x, end_x, 1e-9);
}

// In cell 2, between two cut lines, the rows keep the paper's 0.3 m spacing, twice the turning
// radius: every turn there is one semicircle.
TEST(SwathsTest, SemicircleTurnsAtThePapersSpacing) {
  // Each turn is one semicircle; where a row end moved inward to the headland's edge, a straight
  // along the row (tool up) joins it to the turn.
  const Mission m = MustPlan(PaperField(), PlanParams{});
  int arcs = 0, turns = 0;
  for (size_t i = 0; i < m.segments.size(); ++i) {
    const Segment& s = m.segments[i];
    if (s.type != SegmentType::kTurn || s.cell != 2) continue;
    turns += i == 0 || m.segments[i - 1].type != SegmentType::kTurn;
    if (s.kind == SegmentKind::kLine) {
      EXPECT_NEAR(s.start.y(), s.end.y(), 1e-9);
      continue;
    }
    ++arcs;
    EXPECT_NEAR(s.radius_m, 0.15, 1e-9);
    EXPECT_NEAR(std::abs(s.sweep_rad), M_PI, 1e-9);
  }
  EXPECT_EQ(arcs, turns);
  EXPECT_EQ(arcs, 19);  // 20 rows
}

TEST(SwathsTest, BulbOrSkipRowTurnsWhenTheRobotCannotTurnThatTight) {
  // 0.3 m rows, 0.4 m radius: bulb turns between neighbouring rows, or skip-row patterns with
  // semicircles between rows three apart; every arc has at least the radius.
  PlanParams p;
  p.robot.min_turn_radius_m = 0.4;
  const Field field = PaperField();
  const Mission m = MustPlan(field, p);
  EXPECT_GE(m.stats.min_clearance_m, m.params.robot.clearance_m - kBodyClearanceToleranceM);
  EXPECT_GE(testing::WorkableCoverage(field, m), testing::kMinWorkableCoverage);
  for (const Segment& s : m.segments) {
    if (s.type == SegmentType::kTurn && s.kind == SegmentKind::kArc) {
      EXPECT_GE(s.radius_m, 0.4 - 1e-9);
    }
  }
}

TEST(SwathsTest, TurnsMoveInwardAlongAWallNearlyParallelToTheRows) {
  // A triangle 4 m high whose hypotenuse meets the rows at 5.7, 2.9 and 1.4 degrees: each turn
  // must move metres inward before it clears that wall. Every triangle gets the same turns (an
  // iterative fit used to give up on the flatter two and drive transits instead), and they keep
  // the footprint inside.
  int first_turns = -1;
  for (double length_m : {40.0, 80.0, 160.0}) {
    SCOPED_TRACE(length_m);
    const Field field{"wedge", {{0, 0}, {length_m, 0}, {0, 4}}, {}};
    const Mission m = MustPlan(field, Pivoting());
    // 13 rows keep the body's clearance in the wedge (0.3 m for this robot, which pivots about
    // the middle of its box); their spacing (0.28 m) asks for bulb turns, and the bulb beside the
    // bottom row would bulge into the wall below it, so that pair and the point-like top row are
    // joined by transits: 10 turns.
    EXPECT_EQ(m.stats.turns, 10);
    if (first_turns < 0) first_turns = m.stats.turns;
    EXPECT_EQ(m.stats.turns, first_turns);
    EXPECT_GE(m.stats.min_clearance_m, m.params.robot.clearance_m - kBodyClearanceToleranceM);
    EXPECT_GE(testing::WorkableCoverage(field, m), testing::kMinWorkableCoverage);
  }
}

TEST(SwathsTest, HeadlandsFollowTheSideWalls) {
  const Mission m = MustPlan(PaperField(), Pivoting());
  // Cell 2 (x 0..6, y 3..9): a headland pass on each wall at the body's clearance from it, cut
  // line to cut line.
  const double clearance = CentreClearance(m.params.robot, m.params.swath_width_m);
  double left = 0, right = 0;
  for (const Segment& s : m.segments) {
    if (s.type != SegmentType::kHeadland || s.cell != 2) continue;
    EXPECT_NEAR(s.start.x(), s.end.x(), 1e-9);
    if (std::abs(s.start.x() - clearance) < 1e-3) left += s.length_m;
    if (std::abs(s.start.x() - (6 - clearance)) < 1e-3) right += s.length_m;
  }
  EXPECT_NEAR(left, 6, 1e-3);
  EXPECT_NEAR(right, 6, 1e-3);
}

TEST(SwathsTest, WithoutHeadlandsTheTurnsLeaveScallops) {
  PlanParams p;
  p.headlands = false;
  const Mission without = MustPlan(PaperField(), p);
  const Mission with = MustPlan(PaperField(), PlanParams{});
  EXPECT_LT(without.stats.coverage_ratio, 0.995);  // below the 99.5 % requirement
  EXPECT_GT(with.stats.coverage_ratio, without.stats.coverage_ratio);
}

}  // namespace
}  // namespace furrow

namespace furrow {
namespace {

// Under the paper field's first obstacle (x 6..9, from y = 3) the rows of the cell below are
// spaced up to its cut line at y = 3; the two nearest it cannot pass under the obstacle with
// the body's clearance. A row piece at the body's limit below the obstacle's flat side works the
// strip they leave.
TEST(SwathsTest, AnObstaclesSideAcrossTheRowsGetsARowAtTheBodysLimit) {
  const Mission m = MustPlan(PaperField(), PlanParams{});
  const double limit_y = 3 - CentreClearance(m.params.robot, m.params.swath_width_m);
  bool found = false;
  for (const Segment& s : m.segments) {
    if (s.type != SegmentType::kSwath || std::abs(s.start.y() - limit_y) > 1e-3) continue;
    found |= std::min(s.start.x(), s.end.x()) <= 6 && std::max(s.start.x(), s.end.x()) >= 9;
  }
  EXPECT_TRUE(found) << "no swath under the obstacle at y = " << limit_y;
}

}  // namespace
}  // namespace furrow
