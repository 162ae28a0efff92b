#include "engine/decomposition.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace furrow {
namespace {

Ring Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

ValidField Valid(const Field& f) {
  StatusOr<ValidField> v = ValidateField(f);
  EXPECT_TRUE(v.ok()) << v.status().ToString();
  return *v;
}

Field PaperField() {
  return {
      "paper", Rect(0, 0, 24, 15), {Rect(6, 3, 9, 9), Rect(0, 13.5, 6, 15), Rect(6, 9, 12, 15)}};
}

double TotalArea(const Decomposition& d) {
  double a = 0;
  for (const SweepCell& c : d.cells) a += c.Area();
  return a;
}

// Cell bounds as (x0, y0, x1, y1) for rectangular cells.
std::vector<std::array<double, 4>> Boxes(const Decomposition& d) {
  std::vector<std::array<double, 4>> out;
  for (const SweepCell& c : d.cells) {
    out.push_back({c.left_right.front().x_left, c.y_bottom, c.left_right.front().x_right, c.y_top});
  }
  return out;
}

TEST(DecompositionTest, PaperFieldGivesTheFiveCellsOfTheNotes) {
  const Decomposition d = Decompose(Valid(PaperField()), 0);
  ASSERT_EQ(d.cells.size(), 5u);
  const std::vector<std::array<double, 4>> expected = {
      {0, 0, 24, 3}, {0, 3, 6, 9}, {9, 3, 24, 9}, {0, 9, 6, 13.5}, {12, 9, 24, 15}};
  const auto boxes = Boxes(d);
  for (size_t i = 0; i < expected.size(); ++i) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(boxes[i][k], expected[i][k], 1e-9) << "cell " << i + 1;
    EXPECT_EQ(d.cells[i].number, static_cast<int>(i) + 1);
  }
  EXPECT_NEAR(TotalArea(d), 297, 1e-9);
  // Cell 1 (bottom strip) touches cells 2 and 3; 2 touches 4; 3 touches 5.
  EXPECT_EQ(d.cells[0].neighbours, (std::vector<int>{2, 3}));
  EXPECT_EQ(d.cells[1].neighbours, (std::vector<int>{1, 4}));
  EXPECT_EQ(d.cells[2].neighbours, (std::vector<int>{1, 5}));
  EXPECT_EQ(d.cells[3].neighbours, (std::vector<int>{2}));
  EXPECT_EQ(d.cells[4].neighbours, (std::vector<int>{3}));
}

TEST(DecompositionTest, OneObstacleGivesFourCells) {
  const Decomposition d = Decompose(Valid({"", Rect(0, 0, 10, 10), {Rect(4, 4, 6, 6)}}), 0);
  EXPECT_EQ(d.cells.size(), 4u);
  EXPECT_NEAR(TotalArea(d), 96, 1e-9);
}

TEST(DecompositionTest, ObstaclesInGeneralPositionGiveThreeKPlusOne) {
  const Decomposition d = Decompose(
      Valid(
          {"", Rect(0, 0, 30, 20), {Rect(3, 2, 6, 5), Rect(10, 7, 14, 12), Rect(20, 13, 25, 17)}}),
      0);
  EXPECT_EQ(d.cells.size(), 10u);
}

TEST(DecompositionTest, ObstaclesSharingAY) {
  const Decomposition d =
      Decompose(Valid({"", Rect(0, 0, 20, 10), {Rect(3, 4, 6, 7), Rect(12, 4, 15, 7)}}), 0);
  // Below, between and above the pair: bottom strip, three middle cells, top strip.
  EXPECT_EQ(d.cells.size(), 5u);
  EXPECT_NEAR(TotalArea(d), 200 - 18, 1e-9);
}

TEST(DecompositionTest, ObstacleTouchingTheBoundary) {
  const Decomposition d = Decompose(Valid({"", Rect(0, 0, 10, 10), {Rect(0, 4, 3, 6)}}), 0);
  EXPECT_EQ(d.cells.size(), 3u);
  EXPECT_NEAR(TotalArea(d), 94, 1e-9);
}

TEST(DecompositionTest, ObstaclesTouchingEachOther) {
  const Decomposition d =
      Decompose(Valid({"", Rect(0, 0, 10, 10), {Rect(2, 2, 5, 5), Rect(5, 3, 8, 7)}}), 0);
  EXPECT_NEAR(TotalArea(d), 100 - 9 - 12, 1e-9);
  EXPECT_GE(d.cells.size(), 4u);
}

TEST(DecompositionTest, NonConvexBoundarySplitsAtTheNotch) {
  const Field u = {"u", {{0, 0}, {10, 0}, {10, 10}, {7, 10}, {7, 3}, {3, 3}, {3, 10}, {0, 10}}, {}};
  const Decomposition d = Decompose(Valid(u), 0);
  ASSERT_EQ(d.cells.size(), 3u);
  EXPECT_NEAR(d.cells[0].Area(), 30, 1e-9);
  EXPECT_NEAR(d.cells[1].Area(), 21, 1e-9);
  EXPECT_NEAR(d.cells[2].Area(), 21, 1e-9);
}

TEST(DecompositionTest, NonCriticalVerticesDoNotSplit) {
  // A hexagon: its side vertices are not events, so it stays one cell.
  const Field hex = {"hex", {{2, 0}, {8, 0}, {10, 5}, {8, 10}, {2, 10}, {0, 5}}, {}};
  const Decomposition d = Decompose(Valid(hex), 0);
  ASSERT_EQ(d.cells.size(), 1u);
  EXPECT_NEAR(d.cells[0].XLeftAt(5), 0, 1e-9);
  EXPECT_NEAR(d.cells[0].XRightAt(2.5), 9, 1e-9);
}

TEST(DecompositionTest, RotatedSweepKeepsAreaAndCells) {
  const Field f = {"", Rect(0, 0, 20, 10), {Rect(5, 3, 8, 6)}};
  for (double deg : {0.0, 17.0, 45.0, 90.0, 133.0}) {
    const Decomposition d = Decompose(Valid(f), deg * M_PI / 180);
    EXPECT_NEAR(TotalArea(d), 191, 1e-6) << deg;
    const std::vector<Cell> cells = CellsInFieldFrame(d);
    double area = 0;
    for (const Cell& c : cells) area += std::abs(SignedArea(c.polygon.outer));
    EXPECT_NEAR(area, 191, 1e-6) << deg;
  }
}

TEST(DecompositionTest, AreasAddUpOnRandomFields) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 100; ++trial) {
    // Star-shaped boundary with a few random rectangular and triangular obstacles.
    Ring boundary;
    const int n = 5 + trial % 8;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      const double r = 30 + 20 * u(rng);
      boundary.push_back({r * std::cos(a), r * std::sin(a)});
    }
    Field f{"", boundary, {}};
    for (int k = 0; k < 3; ++k) {
      const double cx = -10 + 20 * u(rng), cy = -10 + 20 * u(rng);
      f.obstacles.push_back({{cx, cy}, {cx + 3, cy + 0.5}, {cx + 1, cy + 3}});
    }
    StatusOr<ValidField> v = ValidateField(f);
    ASSERT_TRUE(v.ok()) << v.status().ToString();
    const Decomposition d = Decompose(*v, u(rng) * M_PI);
    EXPECT_NEAR(TotalArea(d), v->free_area_m2, 1e-6 * v->free_area_m2) << trial;
    for (const SweepCell& c : d.cells) {
      for (const auto& s : c.left_right) EXPECT_LE(s.x_left, s.x_right + 1e-9);
    }
  }
}

TEST(DecompositionTest, AutoAngleFollowsTheLongSide) {
  Ring strip;
  const double a = 20 * M_PI / 180;
  for (const Vec2& p : Rect(0, 0, 100, 5)) strip.push_back(Rotate(p, a));
  const double best = BestSweepAngle(Valid({"", strip, {}}));
  EXPECT_NEAR(best, a, 1e-6);
}

}  // namespace
}  // namespace furrow
