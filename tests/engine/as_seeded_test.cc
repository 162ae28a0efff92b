// GCC 12 gives false "may be used uninitialized" warnings inside Boost.Geometry's area code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "engine/as_seeded.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/src/bg.h"

namespace furrow {
namespace {

constexpr double kStep_m = 0.1;  // a pose every 10 cm, as the path samples
constexpr double kTool_m = 3;
constexpr double kResolution_m = 0.05;

Polygon Rect(double x0, double y0, double x1, double y1) {
  Polygon p;
  p.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return p;
}

// A pass along y = y_m from x0 to x1 (either way), a pose every kStep_m.
void AppendPass(double y_m, double x0, double x1, bool tool_down, std::vector<SeedingPose>* out) {
  const int steps = static_cast<int>(std::round(std::abs(x1 - x0) / kStep_m));
  const double heading = x1 > x0 ? 0 : M_PI;
  for (int k = 0; k <= steps; ++k) {
    const double x = x0 + (x1 - x0) * k / steps;
    out->push_back({Pose2D{x, y_m, heading}, tool_down});
  }
}

// A half circle from (x, y0) to (x, y1) bulging towards +x, a pose every kStep_m.
void AppendTurn(double x, double y0, double y1, bool tool_down, std::vector<SeedingPose>* out) {
  const double r = (y1 - y0) / 2;
  const int steps = static_cast<int>(std::ceil(M_PI * std::abs(r) / kStep_m));
  for (int k = 1; k <= steps; ++k) {
    const double a = -M_PI / 2 + M_PI * k / steps;  // from below the centre to above it
    out->push_back(
        {Pose2D{x + std::abs(r) * std::cos(a), y0 + r + r * std::sin(a), a + M_PI / 2}, tool_down});
  }
}

AsSeededParams Params() {
  AsSeededParams params;
  params.tool_width_m = kTool_m;
  params.resolution_m = kResolution_m;
  return params;
}

double PolygonsArea(const MultiPolygon& polygons) {
  return boost::geometry::area(bgx::ToBg(polygons));
}

const MultiPolygon kField = {Rect(0, 0, 100, 20)};

TEST(AsSeededTest, StraightRunSeedsLengthTimesWidth) {
  std::vector<SeedingPose> run;
  AppendPass(10, 0, 100, true, &run);
  const AsSeededMap map = *MapAsSeeded(run, kField, Params());
  EXPECT_DOUBLE_EQ(map.resolution_m, kResolution_m);
  EXPECT_NEAR(map.free_area_m2, 2000, 1e-6);
  EXPECT_NEAR(map.seeded_m2, 100 * kTool_m, 1e-6);
  EXPECT_NEAR(map.seeded_twice_m2, 0, 1e-9);
  // Without the plan, everything else in the field is missed.
  EXPECT_NEAR(map.missed_m2, 2000 - 100 * kTool_m, 1e-6);
  ASSERT_EQ(map.seeded.size(), 1u);
  EXPECT_NEAR(PolygonsArea(map.seeded), 100 * kTool_m, 1e-6);
  EXPECT_EQ(map.seeded[0].outer.size(), 4u);  // the cells merge into one rectangle
}

TEST(AsSeededTest, TrackingThePlanMissesNothing) {
  std::vector<SeedingPose> run;
  AppendPass(10, 0, 100, true, &run);
  const AsSeededMap map = *MapAsSeeded(run, kField, Params(), run);
  EXPECT_NEAR(map.intended_area_m2, 100 * kTool_m, 1e-6);
  EXPECT_NEAR(map.missed_m2, 0, 1e-9);
  EXPECT_FALSE(map.largest_skip.has_value());
  EXPECT_TRUE(map.missed.empty());
}

TEST(AsSeededTest, OverlappingPassesSeedTheOverlapTwice) {
  // Passes 2 m apart with a 3 m tool: a 1 m strip is seeded twice; the turn has the tool up.
  std::vector<SeedingPose> run;
  AppendPass(9, 0, 90, true, &run);
  AppendTurn(90, 9, 11, false, &run);
  AppendPass(11, 90, 0, true, &run);
  const AsSeededMap map = *MapAsSeeded(run, kField, Params());
  EXPECT_NEAR(map.seeded_m2, 90 * (2 + kTool_m), 1e-6);
  EXPECT_NEAR(map.seeded_twice_m2, 90 * (kTool_m - 2), 1e-6);
  ASSERT_EQ(map.seeded_twice.size(), 1u);
  EXPECT_NEAR(PolygonsArea(map.seeded_twice), 90 * (kTool_m - 2), 1e-6);
}

TEST(AsSeededTest, GapBetweenPassesIsMissed) {
  // Planned 3 m apart; the second pass ran 0.5 m too far out: a 0.5 m skip between them.
  std::vector<SeedingPose> plan, run;
  AppendPass(8, 0, 90, true, &plan);
  AppendTurn(90, 8, 11, false, &plan);
  AppendPass(11, 90, 0, true, &plan);
  AppendPass(8, 0, 90, true, &run);
  AppendTurn(90, 8, 11.5, false, &run);
  AppendPass(11.5, 90, 0, true, &run);
  const AsSeededMap map = *MapAsSeeded(run, kField, Params(), plan);
  EXPECT_NEAR(map.intended_area_m2, 90 * 2 * kTool_m, 1e-6);
  EXPECT_NEAR(map.missed_m2, 90 * 0.5, 1e-6);
  EXPECT_NEAR(map.seeded_twice_m2, 0, 1e-9);
  ASSERT_TRUE(map.largest_skip.has_value());
  EXPECT_NEAR(map.largest_skip->width_m, 0.5, 1e-9);
  EXPECT_NEAR(map.largest_skip->place.y(), 9.75, kResolution_m);
  EXPECT_GE(map.largest_skip->place.x(), 0);
  EXPECT_LE(map.largest_skip->place.x(), 90);
  ASSERT_EQ(map.missed.size(), 1u);
  EXPECT_NEAR(PolygonsArea(map.missed), 90 * 0.5, 1e-6);
}

TEST(AsSeededTest, TurnWithTheToolUpIsNotCounted) {
  std::vector<SeedingPose> up, down;
  AppendPass(5, 0, 80, true, &up);
  AppendTurn(80, 5, 11, false, &up);
  AppendPass(11, 80, 0, true, &up);
  for (SeedingPose p : up) {
    p.tool_down = true;
    down.push_back(p);
  }
  const AsSeededMap map = *MapAsSeeded(up, kField, Params());
  EXPECT_NEAR(map.seeded_m2, 2 * 80 * kTool_m, 1e-6);
  // The same turn with the tool down sweeps a half annulus of radii 1.5 and 4.5 m beyond x = 80
  // (chords of 0.1 m on the outer edge: within 0.1 %).
  const double half_annulus_m2 = M_PI / 2 * (4.5 * 4.5 - 1.5 * 1.5);
  const AsSeededMap turned = *MapAsSeeded(down, kField, Params());
  EXPECT_NEAR(turned.seeded_m2 - map.seeded_m2, half_annulus_m2, 1e-3 * half_annulus_m2);
  EXPECT_NEAR(turned.seeded_twice_m2, 0, 1e-9);
}

TEST(AsSeededTest, PivotWithTheToolDownCountsOnce) {
  // A pass, a quarter turn on the spot with the tool down, and a pass onwards.
  std::vector<SeedingPose> run;
  AppendPass(10, 10, 50, true, &run);
  for (int k = 1; k <= 90; ++k) run.push_back({Pose2D{50, 10, M_PI / 2 * k / 90}, true});
  for (int k = 1; k <= 50; ++k) run.push_back({Pose2D{50, 10 + 0.1 * k, M_PI / 2}, true});
  const AsSeededMap map = *MapAsSeeded(run, {Rect(0, 0, 100, 40)}, Params());
  EXPECT_NEAR(map.seeded_twice_m2, 0, 1e-9);
  // The two strips (sharing a 1.5 m square) plus the quarter disc that the bar's right end
  // sweeps outside both; the left end's quarter lies inside the first strip.
  const double strips_m2 = 40 * kTool_m + 5 * kTool_m - 1.5 * 1.5;
  const double quarter_disc_m2 = M_PI / 4 * 1.5 * 1.5;
  EXPECT_NEAR(map.seeded_m2, strips_m2 + quarter_disc_m2, 0.1);
}

TEST(AsSeededTest, AStepLongerThanTheLimitIsAGap) {
  std::vector<SeedingPose> run;
  AppendPass(10, 0, 40, true, &run);
  run.push_back({Pose2D{45, 10, 0}, true});  // 5 m on: nothing known in between
  AppendPass(10, 45.1, 100, true, &run);
  const AsSeededMap map = *MapAsSeeded(run, kField, Params());
  EXPECT_NEAR(map.seeded_m2, (40 + 55) * kTool_m, 1e-6);
}

TEST(AsSeededTest, ObstacleIsNeitherSeededNorMissed) {
  Polygon field = Rect(0, 0, 100, 20);
  field.holes.push_back({{40, 9}, {40, 11}, {60, 11}, {60, 9}});  // clockwise
  std::vector<SeedingPose> run;
  AppendPass(10, 0, 100, true, &run);
  const AsSeededMap map = *MapAsSeeded(run, {field}, Params());
  EXPECT_NEAR(map.free_area_m2, 2000 - 40, 1e-6);
  EXPECT_NEAR(map.seeded_m2, 100 * kTool_m - 40, 1e-6);
  ASSERT_EQ(map.seeded.size(), 1u);
  ASSERT_EQ(map.seeded[0].holes.size(), 1u);
  EXPECT_NEAR(PolygonsArea(map.seeded), 100 * kTool_m - 40, 1e-6);
}

TEST(AsSeededTest, SlantedStripStaysWithinTheErrorBound) {
  // A strip at 30 degrees to the grid: the area is off by at most the cells its edges cross.
  const double angle = M_PI / 6, length_m = 60;
  std::vector<SeedingPose> run;
  for (int k = 0; k <= 600; ++k) {
    const Vec2 p = Vec2(10, 10) + k * kStep_m * Vec2(std::cos(angle), std::sin(angle));
    run.push_back({Pose2D{p.x(), p.y(), angle}, true});
  }
  const AsSeededMap map = *MapAsSeeded(run, {Rect(0, 0, 100, 60)}, Params());
  const double bound_m2 = 1.5 * 2 * (length_m + kTool_m) * kResolution_m;
  EXPECT_NEAR(map.seeded_m2, length_m * kTool_m, bound_m2);
  EXPECT_NEAR(PolygonsArea(map.seeded), length_m * kTool_m, bound_m2);
  // With the grid along the strip the cells fit it.
  AsSeededParams along = Params();
  along.grid_angle_rad = angle;
  const AsSeededMap aligned = *MapAsSeeded(run, {Rect(0, 0, 100, 60)}, along);
  EXPECT_LT(std::abs(aligned.seeded_m2 - length_m * kTool_m), 2 * kTool_m * kResolution_m);
}

TEST(AsSeededTest, TooManyCellsCoarsenTheGrid) {
  std::vector<SeedingPose> run;
  AppendPass(10, 0, 100, true, &run);
  AsSeededParams params = Params();
  params.max_cells = 40000;  // cells of at least sqrt(2000 m2 / 40000) = 0.224 m
  const AsSeededMap map = *MapAsSeeded(run, kField, params);
  EXPECT_GE(map.resolution_m, std::sqrt(2000.0 / 40000));
  EXPECT_LT(map.resolution_m, 0.23);
  EXPECT_LE(std::ceil(100 / map.resolution_m) * std::ceil(20 / map.resolution_m), 40000);
  EXPECT_NEAR(map.seeded_m2, 100 * kTool_m, 2 * 100 * map.resolution_m);
}

TEST(AsSeededTest, NonFinitePoseBreaksTheStretch) {
  std::vector<SeedingPose> run;
  AppendPass(10, 0, 50, true, &run);
  run.push_back({Pose2D{NAN, 10, 0}, true});
  AppendPass(10, 50.1, 100, true, &run);
  const AsSeededMap map = *MapAsSeeded(run, kField, Params());
  EXPECT_NEAR(map.seeded_m2, (50 + 49.9) * kTool_m, 1e-6);
}

TEST(AsSeededTest, RefusesBadParameters) {
  AsSeededParams params = Params();
  params.tool_width_m = 0;
  EXPECT_EQ(MapAsSeeded({}, kField, params).status().code(), StatusCode::kInvalidArgument);
  params = Params();
  params.resolution_m = NAN;
  EXPECT_EQ(MapAsSeeded({}, kField, params).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(MapAsSeeded({}, {}, Params()).status().code(), StatusCode::kInvalidArgument);
}

TEST(AsSeededTest, PlannedPosesHaveTheToolDownOnSwathsAndHeadlands) {
  Mission mission;
  mission.segments = {Segment::Line(SegmentType::kSwath, 1, {0, 0}, {1, 0}),
                      Segment::Line(SegmentType::kTransit, 0, {1, 0}, {2, 0}),
                      Segment::Line(SegmentType::kHeadland, 1, {2, 0}, {3, 0})};
  for (int k = 0; k <= 3; ++k)
    mission.path.push_back({Vec2(k, 0), 0, 0, double(k), 1, k == 0 ? 0 : k - 1});
  const std::vector<SeedingPose> poses = PlannedSeedingPoses(mission);
  ASSERT_EQ(poses.size(), 4u);
  EXPECT_TRUE(poses[1].tool_down);
  EXPECT_FALSE(poses[2].tool_down);
  EXPECT_TRUE(poses[3].tool_down);
  mission.path[2].segment = 7;
  EXPECT_TRUE(PlannedSeedingPoses(mission).empty());
}

}  // namespace
}  // namespace furrow
