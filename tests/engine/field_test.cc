#include "engine/field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace furrow {
namespace {

Ring Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

Field Square() {
  return {"square", Rect(0, 0, 10, 10), {}};
}

void ExpectError(const Field& f, const std::string& fragment, const FieldLimits& limits = {}) {
  StatusOr<ValidField> v = ValidateField(f, limits);
  ASSERT_FALSE(v.ok()) << "expected an error containing '" << fragment << "'";
  EXPECT_NE(v.status().message().find(fragment), std::string::npos) << v.status().message();
}

TEST(FieldTest, AcceptsSquareAndNormalisesOrientation) {
  Field f = Square();
  std::reverse(f.boundary.begin(), f.boundary.end());  // clockwise input
  StatusOr<ValidField> v = ValidateField(f);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_GT(SignedArea(v->field.boundary), 0);
  EXPECT_NEAR(v->free_area_m2, 100, 1e-9);
}

TEST(FieldTest, DropsClosingAndRepeatedVertices) {
  Field f = Square();
  f.boundary.push_back(f.boundary.front());
  f.boundary.insert(f.boundary.begin() + 1, f.boundary[1]);
  StatusOr<ValidField> v = ValidateField(f);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(v->field.boundary.size(), 4u);
}

TEST(FieldTest, RejectsFewerThanThreeDistinctVertices) {
  ExpectError({"", {{0, 0}, {1, 1}, {1, 1}, {0, 0}}, {}}, "boundary: fewer than 3 distinct");
}

TEST(FieldTest, RejectsNonFiniteCoordinates) {
  Field f = Square();
  f.boundary[2].x() = std::numeric_limits<double>::quiet_NaN();
  ExpectError(f, "boundary: vertex 2 has a non-finite coordinate");
}

TEST(FieldTest, RejectsSelfIntersection) {
  ExpectError({"", {{0, 0}, {10, 10}, {10, 0}, {0, 10}}, {}}, "boundary: edges intersect");
}

TEST(FieldTest, RejectsZeroArea) {
  ExpectError({"", {{0, 0}, {5, 0}, {10, 0}}, {}}, "boundary: zero area");
}

TEST(FieldTest, RejectsObstacleOutside) {
  Field f = Square();
  f.obstacles.push_back(Rect(20, 20, 22, 22));
  ExpectError(f, "obstacle 0: lies outside the boundary");
}

TEST(FieldTest, RejectsObstacleCrossingBoundary) {
  Field f = Square();
  f.obstacles.push_back(Rect(8, 4, 12, 6));
  ExpectError(f, "obstacle 0: crosses the boundary");
}

TEST(FieldTest, RejectsBadObstacleRing) {
  Field f = Square();
  f.obstacles.push_back(Rect(2, 2, 4, 4));
  f.obstacles.push_back({{5, 5}, {7, 7}, {7, 5}, {5, 7}});
  ExpectError(f, "obstacle 1: edges intersect");
}

TEST(FieldTest, MergesOverlappingObstacles) {
  Field f = Square();
  f.obstacles.push_back(Rect(2, 2, 5, 5));
  f.obstacles.push_back(Rect(4, 4, 7, 7));
  StatusOr<ValidField> v = ValidateField(f);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_NEAR(v->free_area_m2, 100 - (9 + 9 - 1), 1e-9);
  ASSERT_EQ(v->free_space.size(), 1u);
  EXPECT_EQ(v->free_space[0].holes.size(), 1u);
}

TEST(FieldTest, AcceptsObstacleTouchingBoundary) {
  Field f = Square();
  f.obstacles.push_back(Rect(0, 4, 3, 6));
  StatusOr<ValidField> v = ValidateField(f);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_NEAR(v->free_area_m2, 94, 1e-9);
}

TEST(FieldTest, RejectsObstaclesCoveringEverything) {
  Field f = Square();
  f.obstacles.push_back(Rect(0, 0, 10, 10));
  ExpectError(f, "cover the whole field");
}

TEST(FieldTest, EnforcesLimits) {
  FieldLimits limits;
  limits.max_obstacles = 1;
  Field f = Square();
  f.obstacles = {Rect(1, 1, 2, 2), Rect(3, 3, 4, 4)};
  ExpectError(f, "2 obstacles; the limit is 1", limits);

  limits = {};
  limits.max_vertices = 5;
  ExpectError(f, "12 vertices; the limit is 5", limits);

  limits = {};
  limits.max_extent_m = 5;
  ExpectError(Square(), "boundary spans 10", limits);

  Field far = {"", Rect(0, 0, 10, 1e8), {}};
  ExpectError(far, "lies beyond");
}

// Found by fuzz_plan: a 16,000-vertex comb boundary with 1,000 obstacles (both within their own
// limits) took minutes to validate, every obstacle being checked against the whole boundary.
TEST(FieldTest, LimitsObstaclesTimesBoundaryVertices) {
  FieldLimits limits;
  limits.max_obstacle_boundary_vertex_checks = 7;
  Field f = Square();
  f.obstacles = {Rect(1, 1, 2, 2), Rect(3, 3, 4, 4)};  // 2 x 4 boundary vertices
  ExpectError(f, "2 obstacles and 4 boundary vertices; their product is limited to 7", limits);
  limits.max_obstacle_boundary_vertex_checks = 8;
  EXPECT_TRUE(ValidateField(f, limits).ok());
}

// Each failure carries its location (ring, obstacle index, vertex) and its detail, so that
// callers point at the place without reading the message.
TEST(FieldTest, FailuresAreLocated) {
  using Part = ErrorLocation::Part;
  struct Case {
    const char* what;
    Field field;
    Part part;
    int index;
    int vertex;
    const char* detail;
  };
  Field nan_vertex = Square();
  nan_vertex.boundary[2].x() = std::numeric_limits<double>::quiet_NaN();
  Field bow_tie_obstacle = Square();
  bow_tie_obstacle.obstacles = {Rect(2, 2, 4, 4), {{5, 5}, {7, 7}, {7, 5}, {5, 7}}};
  Field far_vertex = Square();
  far_vertex.obstacles = {Rect(2, 2, 4, 4), Rect(5, 5, 6, 6), Rect(7, 7, 8, 8)};
  far_vertex.obstacles[2][3].y() = 1e9;
  Field crossing = Square();
  crossing.obstacles = {Rect(8, 4, 12, 6)};
  Field covered = Square();
  covered.obstacles = {Rect(0, 0, 10, 10)};
  const Case cases[] = {
      {"non-finite boundary vertex", nan_vertex, Part::kBoundary, -1, 2,
       "vertex 2 has a non-finite coordinate"},
      {"self-intersecting boundary",
       {"", {{0, 0}, {10, 10}, {10, 0}, {0, 10}}, {}},
       Part::kBoundary,
       -1,
       -1,
       "edges intersect each other (self-intersection)"},
      {"bow-tie obstacle", bow_tie_obstacle, Part::kObstacle, 1, -1,
       "edges intersect each other (self-intersection)"},
      {"obstacle vertex far away", far_vertex, Part::kObstacle, 2, 3, "vertex 3 lies beyond"},
      {"obstacle crossing the boundary", crossing, Part::kObstacle, 0, -1,
       "crosses the boundary (vertex"},
      {"obstacles covering the field", covered, Part::kObstacles, -1, -1,
       "they cover the whole field, no free area is left"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const StatusOr<ValidField> v = ValidateField(c.field);
    ASSERT_FALSE(v.ok());
    const ErrorLocation* where = v.status().location();
    ASSERT_NE(where, nullptr) << v.status().ToString();
    EXPECT_EQ(where->part, c.part);
    EXPECT_EQ(where->index, c.index);
    EXPECT_EQ(where->vertex, c.vertex);
    EXPECT_EQ(where->detail.rfind(c.detail, 0), 0u) << where->detail;
    // The message still reads "<ring>: <detail>" for people.
    EXPECT_NE(v.status().message().find(where->detail), std::string::npos);
  }
  // A limit over the whole field has no location.
  FieldLimits limits;
  limits.max_obstacles = 0;
  Field one = Square();
  one.obstacles = {Rect(2, 2, 4, 4)};
  EXPECT_EQ(ValidateField(one, limits).status().location(), nullptr);
}

TEST(FieldTest, ValidateSimpleRingNamesTheRing) {
  const StatusOr<Ring> bow_tie = ValidateSimpleRing({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, "outline");
  ASSERT_FALSE(bow_tie.ok());
  EXPECT_EQ(bow_tie.status().message(), "outline: edges intersect each other (self-intersection)");
  const StatusOr<Ring> clockwise = ValidateSimpleRing({{0, 0}, {0, 1}, {1, 1}, {1, 0}}, "outline");
  ASSERT_TRUE(clockwise.ok());
  EXPECT_GT(SignedArea(*clockwise), 0);
}

}  // namespace
}  // namespace furrow
