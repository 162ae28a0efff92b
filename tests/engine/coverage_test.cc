// GCC 12 gives false "may be used uninitialized" warnings inside Boost.Geometry's validity code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "engine/coverage.h"

#include <gtest/gtest.h>

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <chrono>
#include <cmath>

namespace furrow {
namespace {

namespace bg = boost::geometry;
using BgPoint = bg::model::d2::point_xy<double>;
using BgPolygon = bg::model::polygon<BgPoint, false, true>;

BgPolygon ToBoost(const Polygon& poly) {
  BgPolygon out;
  for (const auto& p : poly.outer) out.outer().emplace_back(p.x(), p.y());
  if (!poly.outer.empty()) out.outer().emplace_back(poly.outer[0].x(), poly.outer[0].y());
  for (const auto& h : poly.holes) {
    out.inners().emplace_back();
    for (const auto& p : h) out.inners().back().emplace_back(p.x(), p.y());
    if (!h.empty()) out.inners().back().emplace_back(h[0].x(), h[0].y());
  }
  return out;
}

Polygon Rect(double x0, double y0, double x1, double y1) {
  Polygon p;
  p.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return p;
}

Polygon Rotated(const Polygon& poly, double angle_rad) {
  Polygon out;
  for (const auto& p : poly.outer) out.outer.push_back(Rotate(p, angle_rad));
  for (const auto& h : poly.holes) {
    out.holes.emplace_back();
    for (const auto& p : h) out.holes.back().push_back(Rotate(p, angle_rad));
  }
  return out;
}

// Boustrophedon over [0, side]^2: rows at spacing 2 hw, semicircle turns of radius hw whose
// footprints (half discs of radius 2 hw) end at the field's edge; rotated by angle_rad.
std::vector<Segment> Lawnmower(double side_m, double hw, double angle_rad = 0) {
  const double spacing = 2 * hw;
  const int rows = static_cast<int>(std::floor(side_m / spacing + 1e-9));
  const double x_lo = spacing, x_hi = side_m - spacing;
  std::vector<Segment> segs;
  for (int i = 0; i < rows; ++i) {
    const double y = hw + i * spacing;
    const bool east = i % 2 == 0;
    const Vec2 a(east ? x_lo : x_hi, y), b(east ? x_hi : x_lo, y);
    segs.push_back(
        Segment::Line(SegmentType::kSwath, 1, Rotate(a, angle_rad), Rotate(b, angle_rad)));
    if (i + 1 < rows) {
      const Vec2 c(east ? x_hi : x_lo, y + hw);
      // Both turns start below their centre: east rows turn left, west rows turn right.
      segs.push_back(Segment::Arc(SegmentType::kTurn, 1, Rotate(c, angle_rad), hw,
                                  -M_PI / 2 + angle_rad, east ? M_PI : -M_PI));
    }
  }
  return segs;
}

TEST(CoverageTest, LineFootprintIsExactRectangle) {
  const Segment s = Segment::Line(SegmentType::kSwath, 1, {1, 2}, {4, 6});
  const Polygon fp = SegmentFootprint(s, 0.15);
  ASSERT_EQ(fp.outer.size(), 4u);
  EXPECT_NEAR(SignedArea(fp.outer), 2 * 0.15 * 5, 1e-12);  // counter-clockwise
  EXPECT_TRUE(bg::is_valid(ToBoost(fp)));
}

TEST(CoverageTest, ArcFootprintMatchesAnnularSector) {
  for (double sweep : {M_PI / 3, -M_PI, 1.5 * M_PI}) {
    const double r = 2.0, hw = 0.5;
    const Segment s = Segment::Arc(SegmentType::kTurn, 1, {3, -1}, r, 0.7, sweep);
    const Polygon fp = SegmentFootprint(s, hw);
    const double analytic = std::abs(sweep) / 2 * ((r + hw) * (r + hw) - (r - hw) * (r - hw));
    EXPECT_NEAR(SignedArea(fp.outer), analytic, 0.005 * analytic) << "sweep " << sweep;
    EXPECT_TRUE(bg::is_valid(ToBoost(fp))) << "sweep " << sweep;
    // Chords with sagitta below 1 mm: every vertex on the two circles, chords short enough.
    for (size_t i = 0; i < fp.outer.size(); ++i) {
      const Vec2& p = fp.outer[i];
      const Vec2& q = fp.outer[(i + 1) % fp.outer.size()];
      const double rp = (p - s.center).norm(), rq = (q - s.center).norm();
      EXPECT_TRUE(std::abs(rp - (r + hw)) < 1e-9 || std::abs(rp - (r - hw)) < 1e-9);
      if (std::abs(rp - rq) < 1e-9) {
        const double half = (q - p).norm() / 2;
        EXPECT_LT(rp - std::sqrt(rp * rp - half * half), 1e-3);
      }
    }
  }
}

TEST(CoverageTest, ArcFootprintWithRadiusBelowHalfWidthIsValidSector) {
  const double r = 0.1, hw = 0.3, sweep = -M_PI;
  const Segment s = Segment::Arc(SegmentType::kTurn, 1, {0, 0}, r, M_PI / 2, sweep);
  const Polygon fp = SegmentFootprint(s, hw);
  std::string why;
  EXPECT_TRUE(bg::is_valid(ToBoost(fp), why)) << why;
  const double analytic = std::abs(sweep) / 2 * (r + hw) * (r + hw);
  EXPECT_NEAR(SignedArea(fp.outer), analytic, 0.005 * analytic);
  // Radius exactly the half width (the paper's semicircle turn) and a full circle.
  const Polygon half =
      SegmentFootprint(Segment::Arc(SegmentType::kTurn, 1, {0, 0}, hw, 0, M_PI), hw);
  EXPECT_TRUE(bg::is_valid(ToBoost(half), why)) << why;
  const Polygon disc =
      SegmentFootprint(Segment::Arc(SegmentType::kTurn, 1, {0, 0}, r, 0, 2 * M_PI), hw);
  EXPECT_TRUE(bg::is_valid(ToBoost(disc), why)) << why;
  const Polygon ring =
      SegmentFootprint(Segment::Arc(SegmentType::kTurn, 1, {0, 0}, 1, 0, 2 * M_PI), hw);
  EXPECT_TRUE(bg::is_valid(ToBoost(ring), why)) << why;
  EXPECT_EQ(ring.holes.size(), 1u);
}

TEST(CoverageTest, DegenerateSegmentsHaveEmptyFootprints) {
  EXPECT_TRUE(
      SegmentFootprint(Segment::Line(SegmentType::kSwath, 1, {1, 1}, {1, 1}), 0.15).outer.empty());
  EXPECT_TRUE(
      SegmentFootprint(Segment::Arc(SegmentType::kTurn, 1, {0, 0}, 1, 0, 0), 0.15).outer.empty());
  const MultiPolygon field = {Rect(0, 0, 10, 10)};
  const CoverageReport rep = MeasureCoverage(field, {}, 0.15);
  EXPECT_NEAR(rep.free_area_m2, 100, 1e-9);
  EXPECT_EQ(rep.coverage_ratio, 0);
}

TEST(CoverageTest, LawnmowerCoversSquareField) {
  const double side = 100, hw = 0.5;
  for (double angle : {0.0, 0.3, 0.5236, 1.0, 2.2, -0.7}) {
    const MultiPolygon field = {Rotated(Rect(0, 0, side, side), angle)};
    const auto segs = Lawnmower(side, hw, angle);
    const CoverageReport rep = MeasureCoverage(field, segs, hw);
    // Rows cover (side - 4 hw) x side; each of the 99 turns adds a half disc of radius 2 hw.
    const double analytic = (side - 4 * hw) * side + 99 * M_PI / 2 * (2 * hw) * (2 * hw);
    EXPECT_NEAR(rep.free_area_m2, side * side, 1e-6);
    EXPECT_GT(rep.coverage_ratio, 0.99) << "angle " << angle;
    EXPECT_NEAR(rep.covered_area_m2, analytic, 1e-4 * analytic) << "angle " << angle;
    // Footprints only abut (turn discs touch at single points): no overlap.
    EXPECT_LT(rep.overlap_ratio, 1e-6) << "angle " << angle;
    EXPECT_GE(MinClearance(field, segs), hw - 1e-9);
  }
}

TEST(CoverageTest, OverlapOfCloseSwathsMatchesAnalytic) {
  // 10 rows of 50 m at spacing 0.8 m, 1 m wide: 9 strips of 0.2 m are swept twice.
  const double hw = 0.5, d = 0.8, len = 50;
  std::vector<Segment> segs;
  for (int i = 0; i < 10; ++i) {
    segs.push_back(Segment::Line(SegmentType::kSwath, 1, {5, 5 + i * d}, {5 + len, 5 + i * d}));
  }
  const MultiPolygon field = {Rect(0, 0, 100, 100)};
  const CoverageReport rep = MeasureCoverage(field, segs, hw);
  const double covered = (9 * d + 2 * hw) * len;
  EXPECT_NEAR(rep.covered_area_m2, covered, 1e-6 * covered);
  EXPECT_NEAR(rep.overlap_ratio, 9 * (2 * hw - d) * len / covered, 1e-6);
  EXPECT_NEAR(rep.coverage_ratio, covered / 1e4, 1e-9);
}

TEST(CoverageTest, FootprintsAreClippedToFreeSpace) {
  // A field with a 2 m square obstacle; one swath crosses the obstacle and leaves the field.
  Polygon field = Rect(0, 0, 20, 10);
  field.holes.push_back({{9, 4}, {9, 6}, {11, 6}, {11, 4}});
  const std::vector<Segment> segs = {
      Segment::Line(SegmentType::kSwath, 1, {-5, 5}, {15, 5}),
      Segment::Line(SegmentType::kSwath, 1, {-5, 5}, {15, 5}),  // driven twice
  };
  const CoverageReport rep = MeasureCoverage({field}, segs, 0.5);
  EXPECT_NEAR(rep.free_area_m2, 196, 1e-9);
  EXPECT_NEAR(rep.covered_area_m2, 13, 1e-9);  // x in [0, 9] and [11, 15], 1 m wide
  EXPECT_NEAR(rep.overlap_ratio, 1.0, 1e-9);
}

TEST(CoverageTest, MinClearanceToWall) {
  const MultiPolygon field = {Rect(0, 0, 10, 10)};
  EXPECT_NEAR(MinClearance(field, {Segment::Line(SegmentType::kSwath, 1, {1, 0.2}, {9, 0.2})}), 0.2,
              1e-6);
  // An oblique segment whose end (2, 0.3) is nearest the bottom wall, and an arc whose top
  // (between chord vertices) passes 0.4 m below the top wall.
  EXPECT_NEAR(MinClearance(field, {Segment::Line(SegmentType::kSwath, 1, {2, 0.3}, {8, 3})}), 0.3,
              1e-6);
  EXPECT_NEAR(MinClearance(field, {Segment::Arc(SegmentType::kTurn, 1, {5, 5}, 4.6, 0.3, 2.0)}),
              0.4, 1e-4);
  // An obstacle: clearance to the hole's edge.
  Polygon holed = Rect(0, 0, 10, 10);
  holed.holes.push_back({{4, 4}, {4, 6}, {6, 6}, {6, 4}});
  EXPECT_NEAR(MinClearance({holed}, {Segment::Line(SegmentType::kSwath, 1, {1, 3.5}, {9, 3.5})}),
              0.5, 1e-6);
  // The obstacle's corner (6, 6) is nearest to the middle of the segment x + y = 13.
  EXPECT_NEAR(
      MinClearance({holed}, {Segment::Line(SegmentType::kSwath, 1, {4.5, 8.5}, {8.5, 4.5})}),
      1 / std::sqrt(2.0), 1e-6);
}

TEST(CoverageTest, MinClearanceNegativeOutside) {
  Polygon holed = Rect(0, 0, 10, 10);
  holed.holes.push_back({{4, 4}, {4, 6}, {6, 6}, {6, 4}});
  const MultiPolygon field = {holed};
  EXPECT_LT(MinClearance(field, {Segment::Line(SegmentType::kSwath, 1, {5, 1}, {12, 1})}), 0);
  EXPECT_NEAR(MinClearance(field, {Segment::Line(SegmentType::kSwath, 1, {5, 1}, {12, 1})}), -2,
              1e-9);
  // Wholly outside, or inside the obstacle.
  EXPECT_LT(MinClearance(field, {Segment::Line(SegmentType::kSwath, 1, {11, 1}, {12, 1})}), 0);
  EXPECT_LT(MinClearance(field, {Segment::Line(SegmentType::kSwath, 1, {4.5, 5}, {5.5, 5})}), 0);
  // Crossing the obstacle with both ends in the free space.
  EXPECT_LT(MinClearance(field, {Segment::Line(SegmentType::kSwath, 1, {1, 5}, {9, 5})}), 0);
}

TEST(CoverageTest, LargeLawnmowerIsFast) {
  // 1 km x 1 km at 3 m: 333 rows and 332 semicircle turns.
  const double side = 1000, hw = 1.5;
  const MultiPolygon field = {Rect(0, 0, side, side)};
  const auto segs = Lawnmower(side, hw);
  const auto t0 = std::chrono::steady_clock::now();
  const CoverageReport rep = MeasureCoverage(field, segs, hw);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("coverage_ms", std::to_string(ms));
  std::printf("MeasureCoverage 1 km^2, %zu segments: %.1f ms, coverage %.5f, overlap %.2e\n",
              segs.size(), ms, rep.coverage_ratio, rep.overlap_ratio);
  EXPECT_GT(rep.coverage_ratio, 0.99);
  EXPECT_LT(rep.overlap_ratio, 1e-6);
}

}  // namespace
}  // namespace furrow
