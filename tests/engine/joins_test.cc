// Curvature-bounded joins (engine/src/joins.h) through the planner: a car's missions have no
// kink inside, every arc at least the minimum turning radius, the robot's centre in C; a robot
// that turns on the spot keeps its pivots; where a car cannot turn, a located refusal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/body_clearance.h"
#include "engine/coverage.h"
#include "engine/drivable_checks.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "engine/workable_coverage.h"

namespace furrow {
namespace {

using testing::PaperField;
using testing::Rect;

using testing::ExpectCurvatureBounded;
using testing::LargestJointTurn;

TEST(JoinsTest, PaperMissionHasNoStopInsideForACar) {
  const StatusOr<Mission> car = Plan(PaperField(), PlanParams{});
  ASSERT_TRUE(car.ok()) << car.status().ToString();
  ExpectCurvatureBounded(PaperField(), *car);
  // Of the workable area: the band along the walls that the tool cannot reach with the body and
  // its margin inside (WorkableArea()) is no part of what a pattern can cover.
  EXPECT_GE(testing::WorkableCoverage(PaperField(), *car), 0.998);
}

TEST(JoinsTest, ADifferentialRobotKeepsItsPivots) {
  // The same mission for a robot turning on the spot: transit and headland corners stay
  // corners, driven from rest (the car's joins are what removes them).
  PlanParams p;
  p.robot.kinematics = Kinematics::kDifferential;
  const StatusOr<Mission> m = Plan(PaperField(), p);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_GT(LargestJointTurn(m->segments), M_PI / 4);
  EXPECT_GE(PathStops(m->path).size(), 20u);
}

TEST(JoinsTest, ABulbTurningRobotJoinsWithItsRadius) {
  // A 0.4 m turning radius at 0.3 m rows: bulb turns, and joins of 0.4 m.
  PlanParams p;
  p.robot.min_turn_radius_m = 0.4;
  const StatusOr<Mission> m = Plan(PaperField(), p);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ExpectCurvatureBounded(PaperField(), *m);
  EXPECT_GE(testing::WorkableCoverage(PaperField(), *m), 0.98);
}

TEST(JoinsTest, ACarTooWideToTurnInTheStripIsRefused) {
  // A strip whose walls leave the robot's centre a 0.15 m band (it keeps CentreClearance() from
  // each), where a car turning at 0.15 m cannot turn round. The refusal names the turning
  // radius; on the spot it can.
  PlanParams p;
  p.headlands = false;
  const double band_m = 0.15;
  const Field strip = {
      "strip", Rect(0, 0, 20, 2 * CentreClearance(p.robot, p.swath_width_m) + band_m), {}};
  const StatusOr<Mission> car = Plan(strip, p);
  ASSERT_FALSE(car.ok());
  EXPECT_EQ(car.status().code(), StatusCode::kInvalidArgument);
  ASSERT_NE(car.status().location(), nullptr);
  EXPECT_EQ(car.status().location()->part, ErrorLocation::Part::kParameter);
  EXPECT_EQ(car.status().location()->name, "robot.min_turn_radius_m");
  EXPECT_NE(car.status().message().find("no path turning no tighter than 0.15 m"),
            std::string::npos)
      << car.status().message();
  p.robot.kinematics = Kinematics::kDifferential;
  EXPECT_TRUE(Plan(strip, p).ok());
}

TEST(JoinsTest, AHeadlandPassRoundACornerJustSharperThanARightAngleIsDriven) {
  // A rhombus whose side corners are 89 degrees: the headland passes turn 91 degrees there,
  // where a fillet of the radius needs legs of 1.02 radii, a little more than the candidate
  // poses one radius from the corner. Without the fillet's own poses no join followed the pass
  // round the corner and the passes after it were given up (72 % of the workable area).
  PlanParams p;
  p.swath_width_m = 1.0;
  p.robot.width_m = 1.0;
  p.robot.min_turn_radius_m = 0.5;
  p.sweep_angle_deg = 10;
  const double half_height_m = 10 * std::tan(89.0 / 2 * M_PI / 180);
  const Field rhombus = {
      "rhombus", {{-10, 0}, {0, -half_height_m}, {10, 0}, {0, half_height_m}}, {}};
  const StatusOr<Mission> m = Plan(rhombus, p);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ExpectCurvatureBounded(rhombus, *m);
  EXPECT_GE(testing::WorkableCoverage(rhombus, *m), 0.97);
}

TEST(JoinsTest, AMissionStartsAtTheFirstRowACarCanDrive) {
  // Property trial 15: the first row is a 1 mm piece at a corner of C, and a transit leads from
  // it to the next row at 111 degrees, too short to turn into. The mission's start is free: it
  // starts at that row (the transit led only from the piece), where it was refused.
  const testing::PropertyTrialCase trial = testing::PropertyTrial(15);
  const StatusOr<Mission> m = Plan(trial.field, trial.params);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ExpectCurvatureBounded(trial.field, *m);
  const Segment& first = m->segments.front();
  EXPECT_EQ(first.type, SegmentType::kSwath);
  EXPECT_GE(first.length_m, trial.params.robot.min_turn_radius_m);
}

TEST(JoinsTest, ARowPieceACarCannotTurnIntoIsEnteredFartherOrPassedBy) {
  // Property trial 52: in a cell between two obstacles, the pieces of two rows 0.097 m apart
  // are driven one after the other, opposite ways, joined by a 10 cm transit at a wall: a U-turn
  // no car makes. The piece after becomes part of the run, which enters it farther along or
  // passes it by (it covers a strip the piece before it covers but for 0.097 m).
  const testing::PropertyTrialCase trial = testing::PropertyTrial(52);
  const StatusOr<Mission> m = Plan(trial.field, trial.params);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ExpectCurvatureBounded(trial.field, *m);
  EXPECT_GE(testing::WorkableCoverage(trial.field, *m), 0.94);
}

// The 200 fields of PlannerTest.PropertyRandomFieldsAreFeasibleAndCovered with the default
// kinematics, a car: each mission is curvature-bounded. Coverage (of the workable area, as
// there) is lower than the pivoting robot's: a car leaves out the row ends and pass corners it
// cannot turn in.
TEST(JoinsTest, PropertyRandomFieldsAreCurvatureBoundedForACar) {
  std::mt19937_64 rng(testing::kPropertySeed);
  int planned = 0;
  double coverage_sum = 0, coverage_min = 1;
  for (int trial = 0; trial < 200; ++trial) {
    const Field field = testing::RandomSmallField(rng);
    const PlanParams p = testing::PropertyParams(rng, trial);
    ASSERT_EQ(p.robot.kinematics, Kinematics::kCar);
    const StatusOr<Mission> m = Plan(field, p);
    // Every trial is planned and checked: a refusal is reported and the next trial runs.
    EXPECT_TRUE(m.ok()) << "trial " << trial << ": " << m.status().ToString();
    if (!m.ok()) continue;
    ++planned;
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectCurvatureBounded(field, *m);
    const double coverage = testing::WorkableCoverage(field, *m);
    EXPECT_GE(coverage, 0.94) << "trial " << trial;
    coverage_sum += coverage;
    coverage_min = std::min(coverage_min, coverage);
  }
  EXPECT_EQ(planned, 200);
  EXPECT_GE(coverage_sum / planned, 0.985);
  RecordProperty("coverage_mean", std::to_string(coverage_sum / planned));
  RecordProperty("coverage_min", std::to_string(coverage_min));
}

}  // namespace
}  // namespace furrow
