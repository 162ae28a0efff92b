#include "engine/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/body_clearance.h"
#include "engine/coverage.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/workable_coverage.h"

namespace furrow {
namespace {

using testing::kMinWorkableCoverage;
using testing::PaperField;
using testing::Rect;
using testing::WorkableCoverage;

Mission MustPlan(const Field& f, const PlanParams& p) {
  StatusOr<Mission> m = Plan(f, p);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? *m : Mission{};
}

MultiPolygon FreeSpace(const Field& f) {
  return ValidateField(f)->free_space;
}

// The invariants every mission keeps: contiguity, turn radii, footprint inside the field,
// sampling step.
void ExpectFeasible(const Field& field, const Mission& m) {
  ASSERT_FALSE(m.segments.empty());
  for (size_t i = 1; i < m.segments.size(); ++i) {
    EXPECT_LT((m.segments[i].start - m.segments[i - 1].end).norm(), 1e-3) << "joint " << i;
  }
  for (const Segment& s : m.segments) {
    if (s.kind == SegmentKind::kArc) {
      EXPECT_GE(s.radius_m, m.params.robot.min_turn_radius_m - 1e-9);
    }
  }
  const double clearance = MinClearance(FreeSpace(field), m.segments);
  EXPECT_GE(clearance, m.params.robot.width_m / 2 - 1e-3) << "footprint leaves the field";
  // The body invariant, measured independently of the planner's own verify stage.
  const BodyClearance body =
      MeasureBodyClearance(FreeSpace(field), m.params.robot.Outline(), m.segments);
  EXPECT_TRUE(body.Holds(m.params.robot.clearance_m))
      << "body + margin leaves the free area: " << body.min_clearance_m << " m at ("
      << body.where.x() << ", " << body.where.y() << "), segment " << body.segment;
  EXPECT_NEAR(m.stats.min_clearance_m, body.min_clearance_m, 1e-9);
  for (size_t i = 1; i < m.path.size(); ++i) {
    EXPECT_LE((m.path[i].position - m.path[i - 1].position).norm(), m.params.sample_step_m + 1e-9);
  }
}

TEST(PlannerTest, PaperFieldMissionIsFeasibleAndCovers) {
  const Field field = PaperField();
  const Mission m = MustPlan(field, PlanParams{});
  ExpectFeasible(field, m);
  EXPECT_EQ(m.stats.cells, 5);
  EXPECT_EQ(m.order.size(), 5u);
  EXPECT_GE(WorkableCoverage(field, m), kMinWorkableCoverage);
  // The workable area (269.6 m^2 of the 297 m^2 free) at 0.3 m is 899 m of work; turns cut the
  // swaths short by their reach and headlands give most of it back.
  double workable_m2 = 0;
  for (const Polygon& p :
       WorkableArea(ValidateField(field)->free_space, m.params.robot, m.params.swath_width_m)) {
    workable_m2 += std::abs(SignedArea(p.outer));
    for (const Ring& hole : p.holes) workable_m2 -= std::abs(SignedArea(hole));
  }
  EXPECT_NEAR(m.stats.working_length_m, workable_m2 / m.params.swath_width_m, 40);
  EXPECT_LE(m.stats.non_working_ga_m, m.stats.non_working_paper_m);
  EXPECT_GT(m.stats.planned_duration_s, m.stats.path_length_m / m.params.robot.cruise_speed_mps);
}

TEST(PlannerTest, DeterministicForASeed) {
  PlanParams p;
  p.seed = 42;
  const Mission a = MustPlan(PaperField(), p);
  const Mission b = MustPlan(PaperField(), p);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].start, b.segments[i].start);
    EXPECT_EQ(a.segments[i].end, b.segments[i].end);
  }
  EXPECT_EQ(a.order, b.order);
}

TEST(PlannerTest, PaperOrderIsTheDepthFirstWalk) {
  PlanParams p;
  p.order = CellOrderMethod::kPaper;
  const Mission m = MustPlan(PaperField(), p);
  EXPECT_EQ(m.order, (std::vector<int>{1, 2, 4, 3, 5}));
  EXPECT_EQ(m.stats.non_working_ga_m, 0);
}

TEST(PlannerTest, AutoSweepAngleIsReportedAndFeasible) {
  PlanParams p;
  p.sweep_angle_deg.reset();
  const Field field = PaperField();
  const Mission m = MustPlan(field, p);
  ASSERT_TRUE(m.params.sweep_angle_deg.has_value());
  ExpectFeasible(field, m);
}

TEST(PlannerTest, RotatedSweepStaysFeasible) {
  PlanParams p;
  p.sweep_angle_deg = 30;
  const Field field = {"", Rect(0, 0, 30, 20), {Rect(10, 6, 14, 12)}};
  const Mission m = MustPlan(field, p);
  ExpectFeasible(field, m);
  EXPECT_GE(WorkableCoverage(field, m), kMinWorkableCoverage);
}

TEST(PlannerTest, RejectsBadParameters) {
  PlanParams p;
  p.swath_width_m = 0;
  EXPECT_NE(Plan(PaperField(), p).status().message().find("swath_width_m must be positive"),
            std::string::npos);
  p = {};
  p.robot.min_turn_radius_m = -1;
  EXPECT_NE(Plan(PaperField(), p).status().message().find("min_turn_radius_m"), std::string::npos);
  p = {};
  p.robot.width_m = 0;
  EXPECT_NE(Plan(PaperField(), p).status().message().find("width_m must be positive"),
            std::string::npos);
  p = {};
  p.swath_width_m = 16;
  EXPECT_NE(Plan(PaperField(), p).status().message().find("wider than the field"),
            std::string::npos);
  p = {};
  p.sample_step_m = 0.5;
  EXPECT_FALSE(Plan(PaperField(), p).ok());
  p = {};
  p.sweep_angle_deg = std::nan("");
  EXPECT_FALSE(Plan(PaperField(), p).ok());
}

// The validate and decompose stages locate their failures at the parameter (a robot member
// dotted), so that the API points at it without reading the message.
TEST(PlannerTest, ParameterFailuresAreLocated) {
  struct Case {
    const char* what;
    void (*change)(PlanParams*);
    const char* name;
  };
  const Case cases[] = {
      {"swath 0", [](PlanParams* p) { p->swath_width_m = 0; }, "swath_width_m"},
      {"robot width 0", [](PlanParams* p) { p->robot.width_m = 0; }, "robot.width_m"},
      {"footprint",
       [](PlanParams* p) {
         p->robot.footprint = {{1, 1}, {2, 1}, {2, 2}};
       },
       "robot.footprint"},
      {"step", [](PlanParams* p) { p->sample_step_m = 0.5; }, "sample_step_m"},
      {"generations", [](PlanParams* p) { p->ga_generations = -1; }, "ga_generations"},
      {"swath wider than the field", [](PlanParams* p) { p->swath_width_m = 16; }, "swath_width_m"},
      {"margin wider than the field", [](PlanParams* p) { p->robot.clearance_m = 8; },
       "robot.clearance_m"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    PlanParams p;
    c.change(&p);
    const StatusOr<Mission> m = Plan(PaperField(), p);
    ASSERT_FALSE(m.ok());
    const ErrorLocation* where = m.status().location();
    ASSERT_NE(where, nullptr) << m.status().ToString();
    EXPECT_EQ(where->part, ErrorLocation::Part::kParameter);
    EXPECT_EQ(where->name, c.name);
    EXPECT_FALSE(where->detail.empty());
  }
}

// The margin is the robot's: it must fit across the field with the body, on both sides. A strip
// 0.45 m across takes the 0.3 m robot with 5 cm each side, not with 10 cm.
TEST(PlannerTest, AMarginLargerThanTheFieldAllowsIsRefused) {
  const Field strip = {"strip", Rect(0, 0, 20, 0.45), {}};
  PlanParams p;
  p.headlands = false;
  // Too narrow for a car to turn round in (JoinsTest.ACarTooWideToTurnInTheStripIsRefused).
  p.robot.kinematics = Kinematics::kDifferential;
  p.robot.clearance_m = 0.05;
  ASSERT_TRUE(Plan(strip, p).ok()) << Plan(strip, p).status().ToString();
  p.robot.clearance_m = 0.1;
  const StatusOr<Mission> m = Plan(strip, p);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(m.status().message().find("robot clearance_m"), std::string::npos)
      << m.status().message();
}

TEST(PlannerTest, WorkLimitStopsHugePlans) {
  PlanParams p;
  p.swath_width_m = 0.01;
  p.robot.width_m = 0.01;
  const Field big = {"", Rect(0, 0, 5000, 5000), {}};
  const StatusOr<Mission> m = Plan(big, p);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kResourceExhausted);
}

// Property test: random star-shaped fields with random convex obstacles (see
// field_generators.h), random sweep angles, a 1 m robot that turns on the spot (the same
// fields with a car: JoinsTest.PropertyRandomFieldsAreCurvatureBoundedForACar).
TEST(PlannerTest, PropertyRandomFieldsAreFeasibleAndCovered) {
  std::mt19937_64 rng(testing::kPropertySeed);
  int planned = 0;
  double coverage_sum = 0, coverage_min = 1;
  for (int trial = 0; trial < 200; ++trial) {
    const Field field = testing::RandomSmallField(rng);
    PlanParams p = testing::PropertyParams(rng, trial);
    p.robot.kinematics = Kinematics::kDifferential;
    const StatusOr<Mission> m = Plan(field, p);
    ASSERT_TRUE(m.ok()) << "trial " << trial << ": " << m.status().ToString();
    ++planned;
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectFeasible(field, *m);
    const double coverage = WorkableCoverage(field, *m);
    EXPECT_GE(coverage, kMinWorkableCoverage);
    coverage_sum += coverage;
    coverage_min = std::min(coverage_min, coverage);
    EXPECT_LE(m->stats.non_working_ga_m, m->stats.non_working_paper_m + 1e-9);
  }
  EXPECT_EQ(planned, 200);
  RecordProperty("coverage_mean", std::to_string(coverage_sum / planned));
  RecordProperty("coverage_min", std::to_string(coverage_min));
}

}  // namespace
}  // namespace furrow
