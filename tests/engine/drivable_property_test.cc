// The 200 fields of PlannerTest.PropertyRandomFieldsAreFeasibleAndCovered planned for the
// default robot (the paper's car, 0.4 x 0.3 m, its tool and margin): every mission drivable
// (curvature bounded, no stop inside, body + margin inside the free area on the swept area,
// by MeasureBodyClearance rather than the planner's own verify stage), at least 99.5 % of the
// workable area covered, and each mission driven by the bicycle plant with the agent's default
// controller: run completed, the tracked body never outside the free area, lateral error at most
// 10 cm, RMS at most 2 cm on straights and 5 cm in turns. Four shards of 50 fields, so that the
// test runner spreads them over the cores.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>

#include "engine/body_clearance.h"
#include "engine/drivable_checks.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/metrics.h"
#include "engine/planner.h"
#include "engine/simulation.h"
#include "engine/tracker.h"
#include "engine/workable_coverage.h"

namespace furrow {
namespace {

constexpr int kFields = 200;
constexpr int kShards = 4;
constexpr double kTargetWorkableCoverage = 0.995;

SimulationConfig DefaultRun(const RobotParams& robot) {
  SimulationConfig config;
  config.controller = *ParseController(kDefaultControllerName);
  config.plant.kind = PlantKind::kBicycle;
  return ConfigForRobot(config, robot);
}

// Returns the run's largest lateral error (m), 0 when it did not run.
double ExpectDrivenWithinTargets(const Field& field, const Mission& mission) {
  const StatusOr<SimulationResult> run = Simulate(mission, DefaultRun(mission.params.robot));
  EXPECT_TRUE(run.ok()) << run.status().ToString();
  if (!run.ok()) return 0;
  EXPECT_EQ(run->outcome, RunOutcome::kReachedEnd) << RunOutcomeName(run->outcome);
  const MultiPolygon free = ValidateField(field)->free_space;
  const BodyClearance tracked =
      MeasureBodyClearance(free, mission.params.robot.Outline(), BodyPosesOfRun(*run));
  EXPECT_GE(tracked.min_clearance_m, 0) << "tracked body outside at (" << tracked.where.x() << ", "
                                        << tracked.where.y() << "), t " << tracked.t_s;
  const RunMetrics metrics = ComputeMetrics(mission, *run);
  EXPECT_LE(metrics.lateral.max, 0.10);
  EXPECT_LE(metrics.lateral_straights.rms, 0.02);
  EXPECT_LE(metrics.lateral_turns.rms, 0.05);
  return metrics.lateral.max;
}

class DrivablePropertyTest : public ::testing::TestWithParam<int> {};

TEST_P(DrivablePropertyTest, TheDefaultCarPlansAndDrivesEveryField) {
  const int shard = GetParam();
  std::mt19937_64 rng(2026);
  double lateral_max_m = 0;
  for (int trial = 0; trial < kFields; ++trial) {
    // Every field and angle is drawn, so that each trial has the property tests' field.
    const Field field = testing::RandomSmallField(rng);
    PlanParams p = testing::PropertyParams(rng, trial);
    if (trial % kShards != shard) continue;
    p.swath_width_m = PlanParams{}.swath_width_m;
    p.robot = RobotParams{};
    SCOPED_TRACE("trial " + std::to_string(trial));
    const StatusOr<Mission> m = Plan(field, p);
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    testing::ExpectCurvatureBounded(field, *m);
    const BodyClearance planned =
        MeasureBodyClearance(ValidateField(field)->free_space, p.robot.Outline(), m->segments);
    EXPECT_TRUE(planned.Holds(p.robot.clearance_m))
        << "planned body " << planned.min_clearance_m << " m from a wall at (" << planned.where.x()
        << ", " << planned.where.y() << ")";
    EXPECT_GE(testing::WorkableCoverage(field, *m), kTargetWorkableCoverage);
    lateral_max_m = std::max(lateral_max_m, ExpectDrivenWithinTargets(field, *m));
  }
  RecordProperty("lateral_max_m", std::to_string(lateral_max_m));
}

INSTANTIATE_TEST_SUITE_P(Shards, DrivablePropertyTest, ::testing::Range(0, kShards));

}  // namespace
}  // namespace furrow
