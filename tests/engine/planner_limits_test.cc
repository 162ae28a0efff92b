// PlanLimits (engine/planner.h): each work limit stops a plan that would exceed it with
// kResourceExhausted and a message naming the stage and the limit, and only then: the paper's
// field plans under the defaults.
#include <gtest/gtest.h>

#include <string>

#include "engine/field_generators.h"
#include "engine/path.h"
#include "engine/planner.h"

namespace furrow {
namespace {

using testing::PaperField;

// Plans the paper's field with `limits`, expecting the work limit whose message contains `what`.
void ExpectExhausted(const PlanLimits& limits, const std::string& what,
                     const PlanParams& params = {}) {
  const StatusOr<Mission> m = Plan(PaperField(), params, limits);
  ASSERT_FALSE(m.ok()) << what;
  EXPECT_EQ(m.status().code(), StatusCode::kResourceExhausted) << m.status().ToString();
  EXPECT_NE(m.status().message().find(what), std::string::npos) << m.status().ToString();
  EXPECT_NE(m.status().message().find("limit"), std::string::npos) << m.status().ToString();
}

TEST(PlannerLimitsTest, DefaultsPlanThePaperField) {
  PlanParams p;
  p.sweep_angle_deg.reset();
  const StatusOr<Mission> m = Plan(PaperField(), p, PlanLimits{});
  ASSERT_TRUE(m.ok()) << m.status().ToString();
}

TEST(PlannerLimitsTest, AngleSearchTrapezoids) {
  PlanLimits limits;
  limits.max_angle_search_trapezoids = 50;
  PlanParams p;
  p.sweep_angle_deg.reset();
  ExpectExhausted(limits, "automatic sweep angle search", p);
  // A given angle does not search.
  EXPECT_TRUE(Plan(PaperField(), PlanParams{}, limits).ok());
}

TEST(PlannerLimitsTest, DecompositionTrapezoids) {
  PlanLimits limits;
  limits.max_trapezoids = 2;
  ExpectExhausted(limits, "decomposition needs more than 2 trapezoids");
}

TEST(PlannerLimitsTest, Cells) {
  PlanLimits limits;
  limits.max_cells = 4;  // the paper's field has 5 at 0 degrees
  ExpectExhausted(limits, "the decomposition needs 5 cells (limit 4)");
}

TEST(PlannerLimitsTest, Swaths) {
  PlanLimits limits;
  limits.max_swaths = 10;
  ExpectExhausted(limits, "swaths");
}

TEST(PlannerLimitsTest, AbsurdSwathCountIsReportedNotOverflowed) {
  // 1e-300 m swaths: about 1e301 rows; the message prints the figure instead of converting it
  // to an integer (undefined behaviour).
  PlanParams p;
  p.swath_width_m = 1e-300;
  p.robot.width_m = 0.3;
  const StatusOr<Mission> m = Plan(PaperField(), p);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(m.status().message().find("e+301"), std::string::npos) << m.status().ToString();
}

TEST(PlannerLimitsTest, FreeSpaceVertices) {
  PlanLimits limits;
  limits.max_free_space_vertices = 11;
  const Field two = {"",
                     testing::Rect(0, 0, 30, 20),
                     {testing::Rect(5, 5, 8, 8), testing::Rect(15, 5, 18, 8)}};  // 12 vertices
  const StatusOr<Mission> m = Plan(two, PlanParams{}, limits);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(m.status().message().find("the transit planner needs 12 free-space vertices"),
            std::string::npos)
      << m.status().ToString();
  limits.max_free_space_vertices = 12;
  EXPECT_TRUE(Plan(two, PlanParams{}, limits).ok());
}

TEST(PlannerLimitsTest, TransitGraphNodes) {
  PlanLimits limits;
  limits.max_transit_nodes = 0;  // the paper's obstacles make reflex corners in C
  ExpectExhausted(limits, "the transit graph needs");
}

TEST(PlannerLimitsTest, GaCellEvaluationsOnlyForTheGa) {
  PlanLimits limits;
  limits.max_ga_cell_evaluations = 1000;  // 48 x 200 x 5 by default
  ExpectExhausted(
      limits,
      "cell-order GA (ga_population x ga_generations x 5 cells) needs 48000 cell evaluations");
  PlanParams paper;
  paper.order = CellOrderMethod::kPaper;
  EXPECT_TRUE(Plan(PaperField(), paper, limits).ok());
}

TEST(PlannerLimitsTest, PathSamplesOfTheSwathsAloneStopThePlanBeforeThePatterns) {
  // The paper's swaths alone need about 9,000 samples: a lower bound, checked cell by cell
  // before the cell's patterns are built ("or more").
  PlanLimits limits;
  limits.max_path_samples = 1000;
  ExpectExhausted(limits, "the sampled path needs");
  ExpectExhausted(limits, "samples or more (limit 1000)");
}

TEST(PlannerLimitsTest, TheEarlyPathSampleBoundNeverRefusesAPlanThatFits) {
  // With a limit of exactly the path's sample count each plan must still succeed. The rows'
  // spans are no lower bound: in a wedge whose hypotenuse meets the rows at 2.9 degrees each
  // turn starts metres inside the rows it joins, and without headlands the path is shorter
  // than the spans.
  PlanParams no_headlands;
  no_headlands.headlands = false;
  const std::pair<Field, PlanParams> cases[] = {
      {PaperField(), PlanParams{}},
      {Field{"wedge", {{0, 0}, {80, 0}, {0, 4}}, {}}, no_headlands},
  };
  for (const auto& [field, params] : cases) {
    const StatusOr<Mission> m = Plan(field, params);
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    PlanLimits limits;
    limits.max_path_samples = PathSampleCount(m->segments, params.sample_step_m);
    const StatusOr<Mission> again = Plan(field, params, limits);
    EXPECT_TRUE(again.ok()) << field.name << ": " << again.status().ToString();
  }
}

TEST(PlannerLimitsTest, PathSamplesOfTheWholePath) {
  const StatusOr<Mission> m = Plan(PaperField(), PlanParams{});
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  double swaths_m = 0;
  for (const Segment& s : m->segments) {
    if (s.type == SegmentType::kSwath) swaths_m += s.length_m;
  }
  const double swath_samples = swaths_m / PlanParams{}.sample_step_m;
  const double path_samples = static_cast<double>(m->path.size());
  ASSERT_LT(swath_samples + 100, path_samples);
  // Between the two: the swaths pass, the whole path does not, and the message gives its count
  // (not a lower bound: no "or more").
  PlanLimits limits;
  limits.max_path_samples = 0.5 * (swath_samples + path_samples);
  ExpectExhausted(limits, "the sampled path needs 1");
  ExpectExhausted(limits, " samples (limit ");
}

TEST(PlannerLimitsTest, CoverageSegmentsOnlyWhenMeasuring) {
  PlanLimits limits;
  limits.max_coverage_segments = 10;
  ExpectExhausted(limits, "measuring coverage needs");
  PlanParams p;
  p.measure_coverage = false;
  EXPECT_TRUE(Plan(PaperField(), p, limits).ok());
}

TEST(PlannerLimitsTest, HeadlandSamplesRefuseATurningRadiusFarBeyondTheField) {
  // A 10 km turning radius on a 24 m field: the headland passes would cover what the turns
  // reach, tens of thousands of them per wall; the count stops the plan before any is built.
  PlanParams p;
  p.robot.min_turn_radius_m = 10000;
  ExpectExhausted(PlanLimits{}, "headland coverage needs", p);
  ExpectExhausted(PlanLimits{}, "samples or more (limit 5000000); use a smaller min_turn_radius_m",
                  p);
  PlanLimits none;
  none.max_headland_samples = 0;
  ExpectExhausted(none, "headland coverage needs");
  PlanParams no_headlands;
  no_headlands.headlands = false;
  EXPECT_TRUE(Plan(PaperField(), no_headlands, none).ok());
}

// The case: min_turn_radius_m 1e6 on the paper field took 197 s and 790 MB before a
// 422 when the sample limit was checked at the end; the work estimate refuses it before any
// pattern is built, naming the limit.
TEST(PlannerLimitsTest, AMillionMetreTurningRadiusIsRefusedByTheWorkEstimate) {
  PlanParams p;
  p.robot.min_turn_radius_m = 1e6;
  ExpectExhausted(PlanLimits{}, "headland coverage needs", p);
  ExpectExhausted(PlanLimits{}, "(limit 5000000)", p);
}

TEST(PlannerLimitsTest, ACancelledPlanStopsWithCancelled) {
  for (CellOrderMethod order : {CellOrderMethod::kPaper, CellOrderMethod::kGa}) {
    PlanParams p;
    p.order = order;
    int asked = 0;
    PlanLimits limits;
    limits.cancelled = [&asked] { return ++asked > 3; };
    const StatusOr<Mission> m = Plan(PaperField(), p, limits);
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.status().code(), StatusCode::kCancelled) << m.status().ToString();
    EXPECT_EQ(asked, 4) << "the plan stops at the first check that says cancelled";
  }
  int asked = 0;
  PlanLimits never;
  never.cancelled = [&asked] { return ++asked < 0; };
  EXPECT_TRUE(Plan(PaperField(), PlanParams{}, never).ok());
  EXPECT_GT(asked, 5) << "asked between the stages and cell by cell";
}

}  // namespace
}  // namespace furrow
