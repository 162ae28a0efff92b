#include "engine/simulation.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>

#include "engine/metrics.h"

namespace furrow {
namespace {

Mission StraightLine(double length_m) {
  return MissionFromSegments(
      {Segment::Line(SegmentType::kSwath, 1, Vec2(0, 0), Vec2(length_m, 0))});
}

// The paper's cell (4): 20 swaths along X over x in [0, 6] at y = 8.85, 8.55, ..., 3.15,
// joined by semicircle turns of radius 0.15 m.
Mission PaperCell4() {
  std::vector<Segment> segments;
  for (int i = 0; i < 20; ++i) {
    const double y = 8.85 - 0.3 * i;
    const bool east = i % 2 == 0;
    const Vec2 a(east ? 0 : 6, y), b(east ? 6 : 0, y);
    segments.push_back(Segment::Line(SegmentType::kSwath, 4, a, b));
    if (i == 19) break;
    const Vec2 center(b.x(), y - 0.15);
    segments.push_back(
        Segment::Arc(SegmentType::kTurn, 4, center, 0.15, M_PI / 2, east ? -M_PI : M_PI));
  }
  return MissionFromSegments(std::move(segments));
}

SimulationConfig Config(const char* controller) {
  SimulationConfig config;
  StatusOr<ControllerSpec> spec = ParseController(controller);
  EXPECT_TRUE(spec.ok()) << controller;
  config.controller = *spec;
  return config;
}

TEST(ControllerNameTest, RoundTrips) {
  for (const char* name : {"ideal", "pid", "improved-pid", "improved-pid-filtered", "pure-pursuit",
                           "stanley", "stanley+ideal", "pure-pursuit+improved-pid-filtered"}) {
    StatusOr<ControllerSpec> spec = ParseController(name);
    ASSERT_TRUE(spec.ok()) << name;
    EXPECT_EQ(ControllerName(*spec), name);
  }
  EXPECT_FALSE(ParseController("lqr").ok());
  EXPECT_FALSE(ParseController("stanley+lqr").ok());
  EXPECT_FALSE(ParseController("pid+ideal").ok());
}

// Largest |lateral error| over the last 10 m of a 40 m line, started 0.5 m / 20 deg off.
double TailErrorFromOffset(const char* controller, RunOutcome* outcome) {
  const Mission mission = StraightLine(40);
  SimulationConfig config = Config(controller);
  config.start_offset = Pose2D{0, 0.5, 20 * M_PI / 180};
  StatusOr<SimulationResult> run = Simulate(mission, config);
  EXPECT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_NEAR(run->samples.front().lateral_error_m, 0.5, 1e-9);
  *outcome = run->outcome;
  double max_tail = 0;
  for (const SimSample& s : run->samples) {
    if (s.ref_s_m > 30) max_tail = std::max(max_tail, std::abs(s.lateral_error_m));
  }
  return max_tail;
}

class ConvergenceTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ConvergenceTest, ConvergesFromHalfAMetreAndTwentyDegrees) {
  RunOutcome outcome;
  EXPECT_LT(TailErrorFromOffset(GetParam(), &outcome), 0.05);
  EXPECT_EQ(outcome, RunOutcome::kReachedEnd);
}

INSTANTIATE_TEST_SUITE_P(EveryController, ConvergenceTest,
                         ::testing::Values("ideal", "pid", "improved-pid-filtered", "pure-pursuit",
                                           "stanley", "stanley+ideal", "pure-pursuit+ideal"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

// A finding, kept as a test so that it is noticed if it ever changes: eq. 4 as printed has no
// integral in cases 1, 2 and 4; on the lagging actuators the error settles into case 2
// (growing, decelerating) whose increment kP2 [e(k) - e(k-1)] vanishes, so u freezes with an
// offset and the robot does not come back to the line.
TEST(ConvergenceFindingTest, PrintedEquationFourDoesNotConverge) {
  RunOutcome outcome;
  const double tail = TailErrorFromOffset("improved-pid", &outcome);
  EXPECT_TRUE(outcome != RunOutcome::kReachedEnd || tail > 0.05) << tail;
}

TEST(SimulationTest, IsDeterministicForASeed) {
  const Mission mission = PaperCell4();
  SimulationConfig config = Config("pid");
  const StatusOr<SimulationResult> a = Simulate(mission, config);
  const StatusOr<SimulationResult> b = Simulate(mission, config);
  config.seed = 2;
  const StatusOr<SimulationResult> c = Simulate(mission, config);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a->samples.size(), b->samples.size());
  for (size_t i = 0; i < a->samples.size(); ++i) {
    ASSERT_EQ(a->samples[i].pose.x_m, b->samples[i].pose.x_m);
    ASSERT_EQ(a->samples[i].pose.y_m, b->samples[i].pose.y_m);
  }
  EXPECT_NE(a->tracked_length_m, c->tracked_length_m);
}

// Ours: the tuned law's feedforward preview (wr taken 0.2 s of travel ahead, the turn
// actuator's lag) follows the paper's 0.15 m semicircles closer than without it, and closer
// than pure pursuit with the same inner loops.
TEST(SimulationTest, FeedforwardPreviewLeadsTheTurns) {
  const Mission mission = PaperCell4();
  auto turn_rms = [&mission](SimulationConfig config) {
    const StatusOr<SimulationResult> run = Simulate(mission, config);
    EXPECT_TRUE(run.ok());
    EXPECT_EQ(run->outcome, RunOutcome::kReachedEnd);
    return ComputeMetrics(mission, *run).lateral_turns.rms;
  };
  SimulationConfig with_preview = Config("tuned-law+ff-pi");
  SimulationConfig without = with_preview;
  without.tuned_law.preview_s = 0;
  const double preview_rms = turn_rms(with_preview);
  EXPECT_LT(preview_rms, 0.5 * turn_rms(without));
  EXPECT_LT(preview_rms, turn_rms(Config("pure-pursuit+ff-pi")));
}

TEST(SimulationTest, RunEndsAtThePathsEnd) {
  const Mission mission = PaperCell4();
  for (const char* name : {"ideal", "pid", "stanley"}) {
    const StatusOr<SimulationResult> run = Simulate(mission, Config(name));
    ASSERT_TRUE(run.ok());
    EXPECT_EQ(run->outcome, RunOutcome::kReachedEnd) << name;
    const SimSample& last = run->samples.back();
    EXPECT_GE(last.ref_s_m, mission.path.back().s_m - 0.05) << name;
    EXPECT_LT((last.pose.position() - Vec2(0, 3.15)).norm(), 0.15) << name;
  }
}

// A right-angle corner, then a reversal (the path doubles back on itself): both are stops
// of the speed profile. On the unicycle every controller passes them and stays near the path.
TEST(SimulationTest, PassesKinksOnTheUnicycle) {
  const Mission mission =
      MissionFromSegments({Segment::Line(SegmentType::kSwath, 1, Vec2(0, 0), Vec2(3, 0)),
                           Segment::Line(SegmentType::kTransit, 0, Vec2(3, 0), Vec2(3, 2)),
                           Segment::Line(SegmentType::kTransit, 0, Vec2(3, 2), Vec2(3, 0.5))});
  for (const char* name : {"ideal", "pid", "tuned-law+ff-pi", "pure-pursuit", "stanley"}) {
    SimulationConfig config = Config(name);
    config.plant.kind = PlantKind::kUnicycle;
    const StatusOr<SimulationResult> run = Simulate(mission, config);
    ASSERT_TRUE(run.ok());
    EXPECT_EQ(run->outcome, RunOutcome::kReachedEnd) << name;
    EXPECT_LT(ComputeMetrics(mission, *run).lateral.max, 0.1) << name;
    EXPECT_LT((run->samples.back().pose.position() - Vec2(3, 0.5)).norm(), 0.1) << name;
  }
}

TEST(SimulationTest, AbortsOnLateralErrorAndOnTimeout) {
  const Mission mission = StraightLine(20);
  SimulationConfig config = Config("pid");
  config.start_offset = Pose2D{0, 0.5, 0};
  config.progress.max_lateral_error_m = 0.3;
  StatusOr<SimulationResult> run = Simulate(mission, config);
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->outcome, RunOutcome::kLateralErrorAbort);

  config = Config("pid");
  config.progress.min_timeout_s = 2;
  config.progress.timeout_factor = 0.01;
  run = Simulate(mission, config);
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->outcome, RunOutcome::kTimeout);
  EXPECT_NEAR(run->run_time_s, 2, 0.03);
}

TEST(SimulationTest, RejectsAMissionWithoutPath) {
  Mission mission;
  EXPECT_EQ(Simulate(mission, SimulationConfig{}).status().code(), StatusCode::kInvalidArgument);
  SimulationConfig config;
  config.substeps = 0;
  EXPECT_FALSE(Simulate(StraightLine(5), config).ok());
}

// With ideal actuators the closed loop is smooth, and halving the sub-step changes nothing
// measurable. The PID loops with the paper's gains limit-cycle on the modelled actuators;
// their metrics then move by a few percent with ANY perturbation (seed, sub-step) without
// converging as the sub-step shrinks, so the integration itself is checked open loop in
// plant_test.cc (HalvingTheSubStepChangesTheTrajectoryByLessThanOnePercent).
TEST(SubStepTest, HalvingTheSubStepChangesClosedLoopResultsByLessThanOnePercent) {
  const Mission mission = PaperCell4();
  SimulationConfig config = Config("ideal");
  const StatusOr<SimulationResult> coarse = Simulate(mission, config);
  config.substeps *= 2;
  const StatusOr<SimulationResult> fine = Simulate(mission, config);
  ASSERT_TRUE(coarse.ok() && fine.ok());
  const RunMetrics a = ComputeMetrics(mission, *coarse);
  const RunMetrics b = ComputeMetrics(mission, *fine);
  EXPECT_NEAR(a.tracked_length_m, b.tracked_length_m, 0.01 * b.tracked_length_m);
  EXPECT_NEAR(a.run_time_s, b.run_time_s, 0.01 * b.run_time_s);
  EXPECT_NEAR(a.lateral.rms, b.lateral.rms, 0.01 * b.lateral.rms);
  EXPECT_NEAR(a.heading.rms, b.heading.rms, 0.01 * b.heading.rms);
}

}  // namespace
}  // namespace furrow
