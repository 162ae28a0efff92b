// Curvature-bounded joins (engine/src/joins.h) through the planner: a car's missions have no
// kink inside, every arc at least the minimum turning radius, the robot's centre in C; a robot
// that turns on the spot keeps its pivots; where a car cannot turn, a located refusal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/coverage.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "engine/src/control/path_stops.h"

namespace furrow {
namespace {

using testing::PaperField;
using testing::Rect;

// The largest heading change at a joint of the mission's segments (radians).
double LargestJointTurn(const std::vector<Segment>& segments) {
  double largest = 0;
  const Segment* before = nullptr;
  for (const Segment& s : segments) {
    if (s.length_m <= 1e-9) continue;
    if (before != nullptr) {
      largest = std::max(largest,
                         std::abs(WrapAngle(s.HeadingAt(0) - before->HeadingAt(before->length_m))));
    }
    before = &s;
  }
  return largest;
}

// A car's mission: tangent-continuous, no stop inside (PathStops gives only the end), every arc
// within the curvature bound, the centre in C (the footprint inside the field, within 1 mm).
void ExpectCurvatureBounded(const Field& field, const Mission& m) {
  ASSERT_FALSE(m.segments.empty());
  EXPECT_LE(LargestJointTurn(m.segments), 1e-6);
  EXPECT_EQ(PathStops(m.path).size(), 1u) << "a stop inside the mission";
  const double max_curvature = 1 / m.params.robot.min_turn_radius_m + 1e-6;
  for (size_t i = 0; i < m.segments.size(); ++i) {
    EXPECT_LE(std::abs(m.segments[i].Curvature()), max_curvature) << "segment " << i;
  }
  const double half_width = std::max(m.params.robot.width_m, m.params.swath_width_m) / 2;
  EXPECT_GE(MinClearance(ValidateField(field)->free_space, m.segments), half_width - 1e-3)
      << "the centre leaves C";
}

TEST(JoinsTest, PaperMissionHasNoStopInsideForACar) {
  const StatusOr<Mission> car = Plan(PaperField(), PlanParams{});
  ASSERT_TRUE(car.ok()) << car.status().ToString();
  ExpectCurvatureBounded(PaperField(), *car);
  EXPECT_GE(car->stats.coverage_ratio, 0.998);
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
  EXPECT_GE(m->stats.coverage_ratio, 0.98);
}

TEST(JoinsTest, ACarTooWideToTurnInTheStripIsRefused) {
  // A strip 0.45 m across: the 0.3 m robot's centre has a 0.15 m band, where a car turning at
  // 0.15 m cannot turn round. The refusal names the turning radius; on the spot it can.
  const Field strip = {"strip", Rect(0, 0, 20, 0.45), {}};
  PlanParams p;
  p.headlands = false;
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

// The 200 fields of PlannerTest.PropertyRandomFieldsAreFeasibleAndCovered with the default
// kinematics, a car: each mission is curvature-bounded. Coverage is lower than the pivoting
// robot's 99.5 %: a car leaves out the row ends and pass corners it cannot turn in.
TEST(JoinsTest, PropertyRandomFieldsAreCurvatureBoundedForACar) {
  std::mt19937_64 rng(2026);
  int planned = 0;
  double coverage_sum = 0, coverage_min = 1;
  for (int trial = 0; trial < 200; ++trial) {
    const Field field = testing::RandomSmallField(rng);
    const PlanParams p = testing::PropertyParams(rng, trial);
    ASSERT_EQ(p.robot.kinematics, Kinematics::kCar);
    const StatusOr<Mission> m = Plan(field, p);
    ASSERT_TRUE(m.ok()) << "trial " << trial << ": " << m.status().ToString();
    ++planned;
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectCurvatureBounded(field, *m);
    EXPECT_GE(m->stats.coverage_ratio, 0.94);
    coverage_sum += m->stats.coverage_ratio;
    coverage_min = std::min(coverage_min, m->stats.coverage_ratio);
  }
  EXPECT_EQ(planned, 200);
  EXPECT_GE(coverage_sum / planned, 0.985);
  RecordProperty("coverage_mean", std::to_string(coverage_sum / planned));
  RecordProperty("coverage_min", std::to_string(coverage_min));
}

}  // namespace
}  // namespace furrow
