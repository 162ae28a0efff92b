#include "engine/transit.h"

#include <gtest/gtest.h>

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/linestring.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <cmath>

namespace furrow {
namespace {

namespace bg = boost::geometry;
using BgPoint = bg::model::d2::point_xy<double>;

Ring Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

double Length(const std::vector<Vec2>& path) {
  double len = 0;
  for (size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
  return len;
}

// Minimum distance from the polyline to the polygon (0 if they intersect).
double Distance(const std::vector<Vec2>& path, const Polygon& obstacle) {
  bg::model::linestring<BgPoint> line;
  for (const auto& p : path) line.push_back({p.x(), p.y()});
  bg::model::polygon<BgPoint> poly;
  for (const auto& p : obstacle.outer) poly.outer().push_back({p.x(), p.y()});
  bg::correct(poly);  // closes and orients the ring
  return bg::distance(line, poly);
}

void ExpectValidPath(const TransitPlanner& planner, const std::vector<Vec2>& path, const Vec2& from,
                     const Vec2& to) {
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), from);
  EXPECT_EQ(path.back(), to);
  for (size_t i = 1; i < path.size(); ++i) {
    EXPECT_TRUE(planner.Visible(path[i - 1], path[i])) << "segment " << i;
  }
}

TEST(TransitTest, DirectPathInEmptySquare) {
  auto planner = TransitPlanner::Create({{Rect(0, 0, 100, 100), {}}}, 0.5);
  ASSERT_TRUE(planner.ok()) << planner.status().ToString();
  const Vec2 a(10, 10), b(90, 80);
  EXPECT_TRUE(planner->Visible(a, b));
  auto path = planner->ShortestPath(a, b);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  ASSERT_EQ(path->size(), 2u);
  EXPECT_EQ((*path)[0], a);
  EXPECT_EQ((*path)[1], b);
  // C is the square shrunk by the clearance (less the tolerance).
  ASSERT_EQ(planner->config_space().size(), 1u);
  EXPECT_NEAR(std::abs(SignedArea(planner->config_space()[0].outer)), 99.001 * 99.001,
              1e-6 * 99 * 99);
}

TEST(TransitTest, PathAroundSquareObstacleIsShortestAndKeepsClearance) {
  const double clearance = 1.0;
  const Polygon obstacle{Rect(40, 40, 60, 60), {}};
  auto planner = TransitPlanner::Create({{Rect(0, 0, 100, 100), {obstacle.outer}}}, clearance);
  ASSERT_TRUE(planner.ok()) << planner.status().ToString();
  const Vec2 from(20, 50), to(80, 50);
  EXPECT_FALSE(planner->Visible(from, to));
  auto path = planner->ShortestPath(from, to);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  ExpectValidPath(*planner, *path, from, to);
  EXPECT_GT(path->size(), 3u);  // bends around the rounded corners

  // Around the obstacle grown by the clearance (rounded corners of radius `clearance`): tangent
  // from `from` to the corner circle at (40, 60), arc, the top side, arc, tangent to `to`.
  const double dist_to_corner = std::hypot(20.0, 10.0);
  const double tangent = std::sqrt(dist_to_corner * dist_to_corner - clearance * clearance);
  const double arc_rad = std::atan2(10.0, 20.0) + std::asin(clearance / dist_to_corner);
  const double expected = 2 * tangent + 20 + 2 * clearance * arc_rad;
  EXPECT_NEAR(Length(*path), expected, 5e-3);
  EXPECT_GE(Distance(*path, obstacle), clearance - 1e-3);
}

TEST(TransitTest, PathAroundSeveralObstaclesKeepsClearance) {
  const double clearance = 0.6;
  std::vector<Ring> holes;
  std::vector<Polygon> obstacles;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) {
      // Staggered rectangles and a rotated diamond: reflex and oblique corners.
      const double x = 15 + 20 * i, y = 15 + 30 * j + (i % 2) * 8;
      Ring r = (i + j) % 3 == 0 ? Ring{{x, y - 6}, {x + 5, y}, {x, y + 6}, {x - 5, y}}
                                : Rect(x - 4, y - 7, x + 4, y + 7);
      holes.push_back(r);
      obstacles.push_back({r, {}});
    }
  }
  auto planner = TransitPlanner::Create({{Rect(0, 0, 90, 100), holes}}, clearance);
  ASSERT_TRUE(planner.ok()) << planner.status().ToString();
  const std::vector<std::pair<Vec2, Vec2>> queries = {
      {{2, 2}, {88, 98}}, {{2, 50}, {88, 50}}, {{15, 2}, {75, 98}}, {{25, 30}, {65, 80}}};
  for (const auto& [from, to] : queries) {
    auto path = planner->ShortestPath(from, to);
    ASSERT_TRUE(path.ok()) << path.status().ToString();
    ExpectValidPath(*planner, *path, from, to);
    EXPECT_GE(Length(*path), (to - from).norm() - 1e-9);
    for (const auto& obstacle : obstacles) {
      EXPECT_GE(Distance(*path, obstacle), clearance - 1e-3);
    }
    // Symmetric problem, symmetric answer.
    auto back = planner->ShortestPath(to, from);
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR(Length(*back), Length(*path), 1e-6);
  }
}

TEST(TransitTest, UnreachablePointsAreNotFound) {
  const Ring hole = Rect(40, 40, 60, 60);
  auto planner = TransitPlanner::Create({{Rect(0, 0, 100, 100), {hole}}}, 1.0);
  ASSERT_TRUE(planner.ok());
  // Inside the obstacle, too close to the obstacle, too close to the outer wall, outside.
  for (const Vec2& p : {Vec2(50, 50), Vec2(39.5, 50), Vec2(0.5, 50), Vec2(-5, 50)}) {
    auto path = planner->ShortestPath(Vec2(20, 20), p);
    ASSERT_FALSE(path.ok()) << p.transpose();
    EXPECT_EQ(path.status().code(), StatusCode::kNotFound);
    EXPECT_NE(path.status().message().find("outside the configuration space"), std::string::npos);
    EXPECT_EQ(planner->ShortestPath(p, Vec2(20, 20)).status().code(), StatusCode::kNotFound);
  }
}

TEST(TransitTest, DisconnectedPartsAreNotFound) {
  // Two rooms joined by a corridor of width `gap` at y = 60.
  auto rooms = [](double gap) {
    return MultiPolygon{{Ring{{0, 0},
                              {45, 0},
                              {45, 60},
                              {55, 60},
                              {55, 0},
                              {100, 0},
                              {100, 100},
                              {55, 100},
                              {55, 60 + gap},
                              {45, 60 + gap},
                              {45, 100},
                              {0, 100}},
                         {}}};
  };
  // 1.5 m is too narrow for a robot of half-width 1 m: C falls apart into the two rooms.
  auto planner = TransitPlanner::Create(rooms(1.5), 1.0);
  ASSERT_TRUE(planner.ok());
  EXPECT_EQ(planner->config_space().size(), 2u);
  auto path = planner->ShortestPath(Vec2(20, 50), Vec2(80, 50));
  ASSERT_FALSE(path.ok());
  EXPECT_EQ(path.status().code(), StatusCode::kNotFound);
  EXPECT_NE(path.status().message().find("do not connect"), std::string::npos);

  // A 3 m corridor lets it through.
  auto wide = TransitPlanner::Create(rooms(3), 1.0);
  ASSERT_TRUE(wide.ok());
  EXPECT_EQ(wide->config_space().size(), 1u);
  auto through = wide->ShortestPath(Vec2(20, 50), Vec2(80, 50));
  ASSERT_TRUE(through.ok()) << through.status().ToString();
  ExpectValidPath(*wide, *through, Vec2(20, 50), Vec2(80, 50));
  EXPECT_GT(through->size(), 2u);
}

TEST(TransitTest, PointsOnTheBorderOfCAreAccepted) {
  const double clearance = 1.0;
  auto planner =
      TransitPlanner::Create({{Rect(0, 0, 100, 100), {Rect(40, 40, 60, 60)}}}, clearance);
  ASSERT_TRUE(planner.ok());
  // Exactly the clearance from a wall, from a corner of the field, from an obstacle side and
  // from an obstacle corner (on the rounded part of C's border).
  const double d = clearance / std::sqrt(2.0);
  for (const Vec2& p : {Vec2(1, 50), Vec2(1, 1), Vec2(99, 99), Vec2(39, 50), Vec2(50, 61),
                        Vec2(40 - d, 60 + d), Vec2(60 + d, 40 - d)}) {
    auto path = planner->ShortestPath(p, Vec2(20, 20));
    ASSERT_TRUE(path.ok()) << p.transpose() << ": " << path.status().ToString();
    ExpectValidPath(*planner, *path, p, Vec2(20, 20));
  }
  // Along the border: from one wall-tangent point to another on the same wall.
  EXPECT_TRUE(planner->Visible(Vec2(1, 1), Vec2(1, 99)));
  EXPECT_TRUE(planner->Visible(Vec2(39, 39), Vec2(39, 61)));   // tangent to the grown obstacle
  EXPECT_FALSE(planner->Visible(Vec2(39, 39), Vec2(61, 61)));  // through it
  // Just beyond the tolerance is outside.
  EXPECT_FALSE(planner->ShortestPath(Vec2(0.99, 50), Vec2(20, 20)).ok());
}

TEST(TransitTest, UShapedFieldForcesDetour) {
  // A U: two 20 m wide arms joined at the bottom; the arms' tops cannot see each other.
  const Ring u = {{0, 0}, {60, 0}, {60, 60}, {40, 60}, {40, 20}, {20, 20}, {20, 60}, {0, 60}};
  const double clearance = 0.5;
  auto planner = TransitPlanner::Create({{u, {}}}, clearance);
  ASSERT_TRUE(planner.ok());
  const Vec2 from(10, 55), to(50, 55);
  EXPECT_FALSE(planner->Visible(from, to));
  auto path = planner->ShortestPath(from, to);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  ExpectValidPath(*planner, *path, from, to);
  // Wraps the notch's bottom corners, rounded by the clearance: tangent from `from` to the corner
  // circle at (20, 20), arc, straight along y = 20 - clearance, arc, tangent to `to`.
  const double dist_to_corner = (Vec2(20, 20) - from).norm();
  const double tangent = std::sqrt(dist_to_corner * dist_to_corner - clearance * clearance);
  const double arc_rad = std::atan2(35.0, 10.0) + std::asin(clearance / dist_to_corner);
  EXPECT_NEAR(Length(*path), 2 * (tangent + clearance * arc_rad) + 20, 5e-3);
  for (const auto& p : *path) EXPECT_LE(p.y(), 55 + 1e-9);
  // The notch between the arms stays clear of the path by the clearance.
  const Polygon notch{Rect(20, 20, 40, 61), {}};
  EXPECT_GE(Distance(*path, notch), clearance - 1e-3);
}

TEST(TransitTest, MultiPolygonInputAndCopies) {
  const MultiPolygon fields = {{Rect(0, 0, 10, 10), {}}, {Rect(20, 0, 30, 10), {}}};
  auto planner = TransitPlanner::Create(fields, 0.5);
  ASSERT_TRUE(planner.ok());
  const TransitPlanner copy = *planner;  // cheap: shares the precomputed data
  EXPECT_EQ(&copy.config_space(), &planner->config_space());
  EXPECT_TRUE(copy.ShortestPath(Vec2(1, 1), Vec2(9, 9)).ok());
  EXPECT_TRUE(copy.ShortestPath(Vec2(21, 1), Vec2(29, 9)).ok());
  EXPECT_EQ(copy.ShortestPath(Vec2(1, 1), Vec2(29, 9)).status().code(), StatusCode::kNotFound);
}

TEST(TransitTest, InvalidArguments) {
  EXPECT_EQ(TransitPlanner::Create({{Rect(0, 0, 1, 1), {}}}, -1).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(TransitPlanner::Create({{Ring{{0, 0}, {1, 0}}, {}}}, 0.1).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace furrow
