// The swath stage through the planner: fold-back rows, turns, headlands on real missions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/body_clearance.h"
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

TEST(SwathsTest, RowEndsAtTurnsMeetTheSeededEdgeOfTheHeadlandPasses) {
  // The body's clearance (the paper robot's disc, 0.381 m, and its 0.05 m margin) is wider than
  // half of the 0.3 m tool: the row ends at turns lie where the tool's corners meet the seeded
  // edge of the innermost headland pass, half a tool beyond it, so that no strip between them is
  // left or seeded twice. Rows near the bottom and top walls are left out (the passes break
  // there).
  const double side_m = 20;
  const Field field{"rectangle", Rect(0, 0, side_m, 10), {}};
  const Mission m = MustPlan(field, Pivoting());
  const double half_tool_m = m.params.swath_width_m / 2;
  ASSERT_GT(CentreClearance(m.params.robot, m.params.swath_width_m), half_tool_m);
  auto wall_distance = [side_m](const Vec2& p) { return std::min(p.x(), side_m - p.x()); };
  auto side = [side_m](const Vec2& p) { return p.x() < side_m / 2 ? 0 : 1; };
  double innermost_pass_m[2] = {0, 0};
  for (const Segment& s : m.segments) {
    if (s.type != SegmentType::kHeadland || std::abs(s.start.x() - s.end.x()) > 1e-9) continue;
    double& pass_m = innermost_pass_m[side(s.start)];
    pass_m = std::max(pass_m, wall_distance(s.start));
  }
  ASSERT_GT(innermost_pass_m[0], 0);
  ASSERT_GT(innermost_pass_m[1], 0);
  int row_ends = 0;
  for (size_t i = 0; i + 1 < m.segments.size(); ++i) {
    const Segment& row = m.segments[i];
    if (row.type != SegmentType::kSwath || m.segments[i + 1].type != SegmentType::kTurn) continue;
    if (row.end.y() < 2 || row.end.y() > 8) continue;
    EXPECT_NEAR(wall_distance(row.end), innermost_pass_m[side(row.end)] + half_tool_m, 1e-3)
        << "row end at (" << row.end.x() << ", " << row.end.y() << ")";
    ++row_ends;
  }
  EXPECT_GT(row_ends, 10);
}

TEST(SwathsTest, ACarsRowKeepsRoomToJoinWhereItsEndsMoveToTheHeadlands) {
  // A property-test field (JoinsTest.PropertyRandomFieldsAreCurvatureBoundedForACar, trial 186):
  // near a narrow end of the cell, a row's far corner lies inside the headland passes along a
  // wall nearly parallel to the rows, and its end moved 12.5 m inward left 1.3 m of row, too
  // little for the car to turn into from the transit before it: the plan was refused. The rows
  // keep 4 turning radii; the leads (tool up) after the shortened rows show it.
  const Field field{"octagon",
                    {{12.215143823827553, -1.4574570774446167},
                     {10.826854804394756, 11.639300115137074},
                     {-1.7686251390846408, 13.993591434474412},
                     {-12.474297128638245, 10.098846664451205},
                     {-14.557487563421985, 2.3104953887997359},
                     {-11.475288442881631, -9.1833071199120955},
                     {1.2494720676430207, -13.304716661921285},
                     {9.2887016585677937, -13.022686430310861}},
                    {}};
  PlanParams p;
  p.swath_width_m = 1;
  p.robot.width_m = 1;
  p.robot.min_turn_radius_m = 0.5;
  p.sweep_angle_deg = 98;
  p.ga_generations = 30;
  p.seed = 186;
  const Mission m = MustPlan(field, p);
  ASSERT_FALSE(m.segments.empty());
  int leads = 0;
  for (size_t i = 0; i + 1 < m.segments.size(); ++i) {
    const Segment &row = m.segments[i], &lead = m.segments[i + 1];
    if (row.type != SegmentType::kSwath || lead.type != SegmentType::kTurn ||
        lead.kind != SegmentKind::kLine) {
      continue;
    }
    EXPECT_GE(row.length_m, 4 * p.robot.min_turn_radius_m - 1e-6);
    ++leads;
  }
  EXPECT_GT(leads, 0);
}

}  // namespace
}  // namespace furrow
