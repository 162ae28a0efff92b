// GCC 12 gives false "may be used uninitialized" warnings inside Boost.Geometry's validity code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "engine/coverage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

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

// Uncovered area of `field` by a raster of cell centres at pitch h, the footprints tested
// exactly (rectangles, and annular or circular sectors with true arcs).
double RasterUncovered(const Polygon& field, const std::vector<Segment>& segs, double hw,
                       double h) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Vec2& p : field.outer) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  const int nx = static_cast<int>(std::ceil((x1 - x0) / h));
  const int ny = static_cast<int>(std::ceil((y1 - y0) / h));
  std::vector<char> covered(static_cast<size_t>(nx) * ny, 0);
  for (const Segment& s : segs) {
    const bool line = s.kind == SegmentKind::kLine;
    const double reach = line ? hw : s.radius_m + hw;
    const Vec2 lo = line ? Vec2(s.start.cwiseMin(s.end)) : s.center;
    const Vec2 hi = line ? Vec2(s.start.cwiseMax(s.end)) : s.center;
    const int i0 = std::max(0, static_cast<int>((lo.x() - reach - x0) / h) - 1);
    const int i1 = std::min(nx - 1, static_cast<int>((hi.x() + reach - x0) / h) + 1);
    const int j0 = std::max(0, static_cast<int>((lo.y() - reach - y0) / h) - 1);
    const int j1 = std::min(ny - 1, static_cast<int>((hi.y() + reach - y0) / h) + 1);
    const Vec2 d = line ? Vec2((s.end - s.start).normalized()) : Vec2(0, 0);
    const Vec2 r0 = s.start - s.center;
    const double a0 = std::atan2(r0.y(), r0.x());
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const Vec2 p(x0 + (i + 0.5) * h, y0 + (j + 0.5) * h);
        bool in = false;
        if (line) {
          const Vec2 q = p - s.start;
          const double t = q.dot(d), n = d.x() * q.y() - d.y() * q.x();
          in = t >= 0 && t <= s.length_m && std::abs(n) <= hw;
        } else {
          const Vec2 q = p - s.center;
          const double r = q.norm();
          double a = (std::atan2(q.y(), q.x()) - a0) * (s.sweep_rad < 0 ? -1 : 1);
          a = std::fmod(a, 2 * M_PI);
          if (a < 0) a += 2 * M_PI;
          in = r <= s.radius_m + hw && r >= s.radius_m - hw && a <= std::abs(s.sweep_rad);
        }
        if (in) covered[static_cast<size_t>(j) * nx + i] = 1;
      }
    }
  }
  std::vector<std::pair<Vec2, Vec2>> edges;
  auto add = [&edges](const Ring& r) {
    for (size_t k = 0; k < r.size(); ++k) edges.emplace_back(r[k], r[(k + 1) % r.size()]);
  };
  add(field.outer);
  for (const Ring& hole : field.holes) add(hole);
  double uncovered = 0;
  for (int j = 0; j < ny; ++j) {
    const double y = y0 + (j + 0.5) * h;
    std::vector<double> xs;
    for (const auto& [a, b] : edges) {
      if ((a.y() > y) != (b.y() > y)) {
        xs.push_back(a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
      }
    }
    std::sort(xs.begin(), xs.end());
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int i0 = std::max(0, static_cast<int>(std::ceil((xs[k] - x0) / h - 0.5)));
      const int i1 = std::min(nx - 1, static_cast<int>(std::floor((xs[k + 1] - x0) / h - 0.5)));
      for (int i = i0; i <= i1; ++i)
        uncovered += covered[static_cast<size_t>(j) * nx + i] ? 0 : h * h;
    }
  }
  return uncovered;
}

// Appends a headland around `ring` (counter-clockwise for an obstacle seen from outside, so the
// offset goes outwards): straight runs at offset hw joined round each corner by 2 cm chords, as
// the planner's headland polylines are.
void AppendHeadland(const Ring& ring, double hw, std::vector<Segment>* segs) {
  std::vector<Vec2> pts;
  const size_t n = ring.size();
  for (size_t k = 0; k < n; ++k) {
    const Vec2 prev = ring[(k + n - 1) % n], c = ring[k], next = ring[(k + 1) % n];
    const Vec2 d0 = (c - prev).normalized(), d1 = (next - c).normalized();
    const double a0 = std::atan2(-d0.x(), d0.y()) + M_PI;  // outward normal of the edge in
    double a1 = std::atan2(-d1.x(), d1.y()) + M_PI;        // and of the edge out
    while (a1 < a0) a1 += 2 * M_PI;
    const int steps = std::max(1, static_cast<int>(std::ceil((a1 - a0) * hw / 0.02)));
    for (int s = 0; s <= steps; ++s) {
      const double a = a0 + (a1 - a0) * s / steps;
      pts.push_back(c + hw * Vec2(std::cos(a), std::sin(a)));
    }
  }
  for (size_t k = 0; k < pts.size(); ++k) {
    segs->push_back(Segment::Line(SegmentType::kHeadland, 1, pts[k], pts[(k + 1) % pts.size()]));
  }
}

TEST(CoverageTest, MatchesRasterOnSlantedRowsWithHeadlands) {
  // Like the planner's random-field missions that MeasureCoverage once under-reported by up to
  // 1.1 points (Boost.Geometry overlays of clipped pieces losing whole rings): slanted rows with
  // semicircle turns, rows crossing an obstacle, and headland polylines of 2 cm chords round its
  // corners whose footprints fan out and overlap many times.
  const double hw = 0.5, side = 20;
  for (double angle : {0.1745, 0.83, 2.4}) {
    Polygon field = Rotated(Rect(0, 0, side, side), angle);
    Ring obstacle = {{8, 7}, {12.5, 8.2}, {9.3, 12.4}};
    for (Vec2& p : obstacle) p = Rotate(p, angle);
    std::vector<Segment> segs = Lawnmower(side, hw, angle);
    AppendHeadland(obstacle, hw, &segs);
    field.holes.push_back({obstacle[2], obstacle[1], obstacle[0]});  // clockwise hole
    const CoverageReport rep = MeasureCoverage({field}, segs, hw);
    const double free_area =
        side * side -
        0.5 * std::abs((obstacle[1] - obstacle[0]).x() * (obstacle[2] - obstacle[0]).y() -
                       (obstacle[1] - obstacle[0]).y() * (obstacle[2] - obstacle[0]).x());
    EXPECT_NEAR(rep.free_area_m2, free_area, 1e-6);
    const double raster = 1 - RasterUncovered(field, segs, hw, 0.02) / free_area;
    EXPECT_NEAR(rep.coverage_ratio, raster, 1e-3) << "angle " << angle;
  }
}

// 113 segments of a planner mission on a random field (trial 24 of the random-field sweep,
// reduced to a subset that still failed): rows and semicircle turns at 10 degrees, headland runs
// of 2 cm chords round the corners of a triangular obstacle, transits. The tiled
// Boost.Geometry overlays used before lost 5.8 m^2 here (68.95 % instead of 70.07 %).
struct MissionRow {
  int type, kind;
  double sx, sy, ex, ey, cx, cy, radius, sweep;
};
constexpr MissionRow kTrial24[] = {
    {1, 1, -0x1.b0f4ce46cb75ep+1, 0x1.8637ad46d6e33p+3, -0x1.b1ea4714b10cdp+1, 0x1.88ab08e9e2f4ap+3,
     -0x1.71edb72dc93dbp+1, 0x1.88fef0969851ap+3, 0x1p-1, -0x1.3b7cee01e7098p-3},
    {1, 1, -0x1.b1ea4714b10cdp+1, 0x1.88ab08e9e2f4ap+3, -0x1.173d2933d4317p+2, 0x1.832d5aab741ecp+3,
     -0x1.f1e6d6fb98dcp+1, 0x1.8857213d2d979p+3, 0x1p-1, 0x1.b98f53047fb2bp+1},
    {1, 1, -0x1.173d2933d4317p+2, 0x1.832d5aab741ecp+3, -0x1.16035b5d5ad8cp+2, 0x1.80cad7697c145p+3,
     -0x1.3586e6e9dbf4ep+2, 0x1.7e039419baa5ep+3, 0x1p-1, -0x1.3b7cee01e7098p-3},
    {0, 0, -0x1.16035b5d5ad8cp+2, 0x1.80cad7697c145p+3, -0x1.39ffbd019c38ap+1, 0x1.4d211bf58c44ap+0,
     0, 0, 0, 0},
    {1, 1, -0x1.39ffbd019c38ap+1, 0x1.4d211bf58c44ap+0, -0x1.378c2154a9876p+1, 0x1.3a0d01e5cbf1dp+0,
     -0x1.f5f14bd13400ep+0, 0x1.635b367397b83p+0, 0x1p-1, 0x1.3b7cee01e7068p-3},
    {1, 1, -0x1.378c2154a9876p+1, 0x1.3a0d01e5cbf1dp+0, -0x1.b41c2ca7a0dd7p+1, 0x1.0e1f8ff25542cp+0,
     -0x1.741f9cc0b90e4p+1, 0x1.10becd58002b7p+0, 0x1p-1, -0x1.b98f53047fb25p+1},
    {1, 1, -0x1.b41c2ca7a0dd8p+1, 0x1.0e1f8ff25542ap+0, -0x1.b511a57586747p+1, 0x1.21ba6d0ab5cd8p+0,
     -0x1.f418bc8e88acap+1, 0x1.0b80528caa59fp+0, 0x1p-1, 0x1.3b7cee01e7068p-3},
    {0, 0, -0x1.b511a57586747p+1, 0x1.21ba6d0ab5cd8p+0, -0x1.4979bb65ccfccp+2, 0x1.5ece15106b445p+3,
     0, 0, 0, 0},
    {1, 1, -0x1.4979bb65ccfccp+2, 0x1.5ece15106b445p+3, -0x1.49f477ccbfc84p+2, 0x1.614170b37755ap+3,
     -0x1.29f62fd94be0ap+2, 0x1.619558602cb2cp+3, 0x1p-1, -0x1.3b7cee01e7068p-3},
    {1, 1, -0x1.49f477ccbfc84p+2, 0x1.614170b37755ap+3, -0x1.883c7d763b735p+2, 0x1.5bc3c275087fcp+3,
     -0x1.69f2bfc033afdp+2, 0x1.60ed8906c1f88p+3, 0x1p-1, 0x1.b98f53047fb25p+1},
    {1, 1, -0x1.883c7d763b734p+2, 0x1.5bc3c275087fbp+3, -0x1.8702af9fc21aap+2, 0x1.59613f3310756p+3,
     -0x1.a6863b2c4336cp+2, 0x1.5699fbe34f06fp+3, 0x1p-1, -0x1.3b7cee01e7068p-3},
    {0, 0, -0x1.8702af9fc21aap+2, 0x1.59613f3310756p+3, -0x1.18fd28d1667b6p+2, 0x1.0b2f6b64ec326p+0,
     0, 0, 0, 0},
    {1, 1, -0x1.18fd28d1667b6p+2, 0x1.0b2f6b64ec326p+0, -0x1.17c35afaed22dp+2, 0x1.f036a2aa57beep-1,
     -0x1.f2f33a89cabeap+1, 0x1.216985e2f7a5fp+0, 0x1p-1, 0x1.3b7cee01e7098p-3},
    {1, 1, -0x1.17c35afaed22dp+2, 0x1.f036a2aa57becp-1, -0x1.560b60a468cdcp+2, 0x1.985bbec36a60ap-1,
     -0x1.360d18b0f4e63p+2, 0x1.9d9a398ec031bp-1, 0x1p-1, -0x1.b98f53047fb2bp+1},
    {1, 1, -0x1.560b60a468cdcp+2, 0x1.985bbec36a60cp-1, -0x1.56861d0b5b994p+2, 0x1.bf9178f42b768p-1,
     -0x1.7609a897dcb56p+2, 0x1.931d43f8148f7p-1, 0x1p-1, 0x1.3b7cee01e7098p-3},
    {0, 0, -0x1.56861d0b5b994p+2, 0x1.bf9178f42b768p-1, -0x1.c4ac98bd2f7a6p+2, 0x1.5451dd523610ep+3,
     0, 0, 0, 0},
    {2, 0, -0x1.c4ac98bd2f7a6p+2, 0x1.5451dd523610ep+3, -0x1.d52ab6539f012p+2, 0x1.4e75aa4f506acp+3,
     0, 0, 0, 0},
    {3, 0, -0x1.d52ab6539f012p+2, 0x1.4e75aa4f506acp+3, -0x1.0096e2f0eb87p+2, 0x1.99fe14c2aa539p+3,
     0, 0, 0, 0},
    {3, 0, -0x1.0096e2f0eb87p+2, 0x1.99fe14c2aa539p+3, -0x1.948728556eeb2p+1, 0x1.927f09b904583p+3,
     0, 0, 0, 0},
    {2, 0, -0x1.948728556eeb2p+1, 0x1.927f09b904583p+3, -0x1.b694783cb484ep+1, 0x1.73a63dd858d8cp+3,
     0, 0, 0, 0},
    {3, 0, -0x1.b694783cb484ep+1, 0x1.73a63dd858d8cp+3, -0x1.e89b28deccc17p+1, 0x1.7719d3ba27f7ep+3,
     0, 0, 0, 0},
    {3, 0, -0x1.e89b28deccc17p+1, 0x1.7719d3ba27f7ep+3, -0x1.b017fc516fb34p+2, 0x1.34600fc33f7f6p+3,
     0, 0, 0, 0},
    {2, 0, -0x1.b017fc516fb34p+2, 0x1.34600fc33f7f6p+3, -0x1.5c9cf6d47d376p+2,
     -0x1.07b5d8b0b8628p+2, 0, 0, 0, 0},
    {3, 0, -0x1.5c9cf6d47d376p+2, -0x1.07b5d8b0b8628p+2, -0x1.16c4d4d0f862cp+2,
     0x1.67a0300c2fab4p-1, 0, 0, 0, 0},
    {3, 0, -0x1.16c4d4d0f862cp+2, 0x1.67a0300c2fab4p-1, -0x1.16772ea596c54p+2, 0x1.7171a7bb13b27p-1,
     0, 0, 0, 0},
    {1, 1, -0x1.a3ba3da646a9ep+2, -0x1.3082d6f84d7a8p+3, -0x1.64d713a4e204ap+2,
     -0x1.2af77b31d100bp+3, -0x1.83e9c895fcdb4p+2, -0x1.2eca314d27abap+3, 0x1p-1,
     0x1.a335df6f79c5ap+1},
    {1, 1, -0x1.64d713a4e204ap+2, -0x1.2af77b31d100bp+3, -0x1.6547ea40484a4p+2,
     -0x1.29ec08663bc43p+3, -0x1.45c45eb3c72e2p+2, -0x1.2724c5167a55cp+3, 0x1p-1,
     -0x1.1162a2b36f42p-4},
    {0, 0, -0x1.6547ea40484a4p+2, -0x1.29ec08663bc43p+3, -0x1.19d3915385dafp+3,
     0x1.1f46563b14e04p+3, 0, 0, 0, 0},
    {1, 1, -0x1.19d3915385dafp+3, 0x1.1f46563b14e04p+3, -0x1.1a0bfca138fdap+3, 0x1.2051c906aa1cap+3,
     -0x1.29955719c669p+3, 0x1.1c7f12eb5371dp+3, 0x1p-1, 0x1.1162a2b36f24p-4},
    {1, 1, -0x1.1a0bfca138fdap+3, 0x1.2051c906aa1cap+3, -0x1.f534cf410d561p+2, 0x1.25dd24cd26967p+3,
     -0x1.0a82a228ab925p+3, 0x1.24247f2200c76p+3, 0x1p-1, -0x1.a335df6f79c3cp+1},
    {1, 1, -0x1.f534cf410d562p+2, 0x1.25dd24cd26967p+3, -0x1.f4e7e5bd44a3ap+2, 0x1.24ce87288af71p+3,
     -0x1.d5645a30c3878p+2, 0x1.2795ca784c658p+3, 0x1p-1, 0x1.1162a2b36f24p-4},
    {0, 0, -0x1.f4e7e5bd44a3ap+2, 0x1.24ce87288af71p+3, -0x1.14a5f7388ba0fp+2,
     -0x1.571b6c4bc9eebp+3, 0, 0, 0, 0},
    {2, 0, -0x1.14a5f7388ba0fp+2, -0x1.571b6c4bc9eebp+3, -0x1.8cab204f9b78p+1,
     -0x1.44aba383fdde2p+3, 0, 0, 0, 0},
    {3, 0, -0x1.8cab204f9b78p+1, -0x1.44aba383fdde2p+3, -0x1.66945ecd6463fp+0,
     -0x1.5b2434f277dfep+3, 0, 0, 0, 0},
    {3, 0, -0x1.66945ecd6463fp+0, -0x1.5b2434f277dfep+3, 0x1.cf3d34ee0ca59p-1,
     -0x1.45abd1a192c4ap+3, 0, 0, 0, 0},
    {2, 0, 0x1.cf3d34ee0ca59p-1, -0x1.45abd1a192c4ap+3, 0x1.2f27698386b58p+0, -0x1.64657f0855ce2p+3,
     0, 0, 0, 0},
    {3, 0, 0x1.2f27698386b58p+0, -0x1.64657f0855ce2p+3, -0x1.7557c27cf0238p+0,
     -0x1.7d018de24d4fep+3, 0, 0, 0, 0},
    {3, 0, -0x1.7557c27cf0238p+0, -0x1.7d018de24d4fep+3, -0x1.bd94305c659e5p+1,
     -0x1.623dfed5bfb2dp+3, 0, 0, 0, 0},
    {2, 0, -0x1.bd94305c659e5p+1, -0x1.623dfed5bfb2dp+3, -0x1.20f14da056ad3p+2, -0x1.6a727bad693p+2,
     0, 0, 0, 0},
    {3, 0, -0x1.20f14da056ad3p+2, -0x1.6a727bad693p+2, 0x1.a947de654cd88p-3, -0x1.0c9a328bd778bp+2,
     0, 0, 0, 0},
    {2, 0, 0x1.a947de654cd88p-3, -0x1.0c9a328bd778bp+2, -0x1.6c100e893ddbp-4, -0x1.9ef646ba0fc79p+1,
     0, 0, 0, 0},
    {3, 0, -0x1.6c100e893ddbp-4, -0x1.9ef646ba0fc79p+1, -0x1.33ebcccda60b7p+2,
     -0x1.2d536c7e999b2p+2, 0, 0, 0, 0},
    {2, 0, -0x1.33ebcccda60b7p+2, -0x1.2d536c7e999b2p+2, -0x1.19004747353edp+2,
     -0x1.24f791a8625dfp+2, 0, 0, 0, 0},
    {0, 0, -0x1.19004747353edp+2, -0x1.24f791a8625dfp+2, -0x1.a6c7a312b49dep+1,
     -0x1.57e035ae5d45ap+3, 0, 0, 0, 0},
    {1, 1, -0x1.a6c7a312b49dep+1, -0x1.57e035ae5d45ap+3, -0x1.a5d22a44cf06ep+1,
     -0x1.5a5391516957p+3, -0x1.e5ceba2bb6d62p+1, -0x1.5aa778fe1eb41p+3, 0x1p-1,
     -0x1.3b7cee01e7098p-3},
    {1, 1, -0x1.a5d22a44cf06ep+1, -0x1.5a5391516957p+3, -0x1.29421ef1d7b1p+1, -0x1.54d5e312fa812p+3,
     -0x1.65d59a5de737cp+1, -0x1.59ffa9a4b3f9fp+3, 0x1p-1, 0x1.b98f53047fb2bp+1},
    {1, 1, -0x1.29421ef1d7b1p+1, -0x1.54d5e312fa812p+3, -0x1.2bb5ba9eca622p+1,
     -0x1.52735fd10276cp+3, -0x1.d95d470b90541p+0, -0x1.4fac1c8141085p+3, 0x1p-1,
     -0x1.3b7cee01e7098p-3},
    {0, 0, -0x1.2bb5ba9eca622p+1, -0x1.52735fd10276cp+3, -0x1.ac75a8b7a420ep+1,
     -0x1.37d038f4bd3bep+2, 0, 0, 0, 0},
    {1, 1, -0x1.ac75a8b7a420ep+1, -0x1.37d038f4bd3bep+2, -0x1.aee9446496d22p+1,
     -0x1.330b3270cd272p+2, -0x1.eb7cbfd0a6592p+1, -0x1.3d5ebf944018cp+2, 0x1p-1,
     0x1.3b7cee01e7068p-3},
    {1, 1, -0x1.aee9446496d24p+1, -0x1.330b3270cd274p+2, -0x1.325939119f7c2p+1,
     -0x1.280fd5f3ef7b7p+2, -0x1.7255c8f8874b4p+1, -0x1.28b7a54d5a359p+2, 0x1p-1,
     -0x1.b98f53047fb25p+1},
    {1, 1, -0x1.325939119f7c2p+1, -0x1.280fd5f3ef7b6p+2, -0x1.3163c043b9e52p+1,
     -0x1.2cf68d3a079e1p+2, -0x1.e4b952556f59ep+0, -0x1.2768069a84c13p+2, 0x1p-1,
     0x1.3b7cee01e7068p-3},
    {0, 0, -0x1.3163c043b9e52p+1, -0x1.2cf68d3a079e1p+2, -0x1.416d8de2169bep+0,
     -0x1.639b0e1739975p+3, 0, 0, 0, 0},
    {1, 1, -0x1.416d8de2169bep+0, -0x1.639b0e1739975p+3, -0x1.3f829c464b6e1p+0,
     -0x1.660e69ba45a8ap+3, -0x1.bf7bbc141b0c4p+0, -0x1.66625166fb05cp+3, 0x1p-1,
     -0x1.3b7cee01e7068p-3},
    {1, 1, -0x1.3f829c464b6dfp+0, -0x1.660e69ba45a8ap+3, -0x1.198a16817306cp-2,
     -0x1.6090bb7bd6d2dp+3, -0x1.7f12f8f0f79fp-1, -0x1.65ba820d904b9p+3, 0x1p-1,
     0x1.b98f53047fb25p+1},
    {1, 1, -0x1.198a168173074p-2, -0x1.6090bb7bd6d2cp+3, -0x1.2d26f3e90891p-2,
     -0x1.5e2e3839dec87p+3, 0x1.962389be12608p-3, -0x1.5b66f4ea1d5ap+3, 0x1p-1,
     -0x1.3b7cee01e7068p-3},
    {0, 0, -0x1.2d26f3e90891p-2, -0x1.5e2e3839dec87p+3, -0x1.77ae8aea02f74p+0,
     -0x1.1274e7de1e273p+2, 0, 0, 0, 0},
    {1, 1, -0x1.77ae8aea02f74p+0, -0x1.1274e7de1e273p+2, -0x1.7c95c243e859ep+0,
     -0x1.0dafe15a2e128p+2, -0x1.f5bcb91c0767ap+0, -0x1.18036e7da1041p+2, 0x1p-1,
     0x1.3b7cee01e7098p-3},
    {1, 1, -0x1.7c95c243e859ep+0, -0x1.0dafe15a2e128p+2, -0x1.06eb573bf35b7p-1,
     -0x1.02b484dd5066bp+2, -0x1.036ecb6bc94c1p+0, -0x1.035c5436bb20dp+2, 0x1p-1,
     -0x1.b98f53047fb2bp+1},
    {1, 1, -0x1.06eb573bf35b7p-1, -0x1.02b484dd5066bp+2, -0x1.031574045cff9p-1,
     -0x1.079b3c2368897p+2, -0x1.be45e81507b8p-7, -0x1.020cb583e5ac8p+2, 0x1p-1,
     0x1.3b7cee01e7098p-3},
    {0, 0, -0x1.031574045cff9p-1, -0x1.079b3c2368897p+2, 0x1.81dbbb16db596p-1,
     -0x1.6867fe860306dp+3, 0, 0, 0, 0},
    {2, 0, 0x1.81dbbb16db596p-1, -0x1.6867fe860306dp+3, 0x1.b830a95c0064dp+0, -0x1.5f694f77214fap+3,
     0, 0, 0, 0},
    {0, 0, 0x1.b830a95c0064dp+0, -0x1.5f694f77214fap+3, -0x1.1c1ccad441b44p+1, 0x1.6b76dffcf1de7p+3,
     0, 0, 0, 0},
    {1, 1, -0x1.1c1ccad441b44p+1, 0x1.6b76dffcf1de7p+3, -0x1.20d8d4446b7e1p+1, 0x1.6f4a5b911f41bp+3,
     -0x1.5b23e1ed43ec7p+1, 0x1.68af9cad307p+3, 0x1p-1, 0x1.00fe81c5cb234p-2},
    {1, 1, -0x1.20d8d4446b7ep+1, 0x1.6f4a5b911f41ap+3, -0x1.4d7b3b97c4f0ap+0, 0x1.74ac517e6a613p+3,
     -0x1.cd1b8d37261f7p+0, 0x1.75e51a750e136p+3, 0x1p-1, -0x1.d25f55b5b59a5p+1},
    {1, 1, -0x1.4d7b3b97c4f0cp+0, 0x1.74ac517e6a614p+3, -0x1.4be9182a68326p+0, 0x1.70ac45380540cp+3,
     -0x1.9bb5d3f0c784p-1, 0x1.73738887c6af3p+3, 0x1p-1, 0x1.00fe81c5cb234p-2},
    {0, 0, -0x1.4be9182a68326p+0, 0x1.70ac45380540cp+3, 0x1.3e24b4d9f5272p+1, -0x1.3db1290fe83eap+3,
     0, 0, 0, 0},
    {1, 1, 0x1.3e24b4d9f5272p+1, -0x1.3db1290fe83eap+3, 0x1.3eedc690a3866p+1, -0x1.41b135564d5f4p+3,
     0x1.fe3b3b81e5ddfp+0, -0x1.40786c5fa9ad1p+3, 0x1p-1, -0x1.00fe81c5cb278p-2},
    {1, 1, 0x1.3eedc690a3865p+1, -0x1.41b135564d5f4p+3, 0x1.b908fd092c8bep+1, -0x1.3c4f3f69023fbp+3,
     0x1.7ebdef60541dbp+1, -0x1.42e9fe4cf1116p+3, 0x1p-1, 0x1.d25f55b5b59b6p+1},
    {1, 1, 0x1.b908fd092c8bfp+1, -0x1.3c4f3f69023fbp+3, 0x1.b44cf39902c2p+1, -0x1.387bc3d4d4dc6p+3,
     0x1.f3540ab204fa2p+1, -0x1.35b48085136dfp+3, 0x1p-1, -0x1.00fe81c5cb278p-2},
    {0, 0, 0x1.b44cf39902c2p+1, -0x1.387bc3d4d4dc6p+3, -0x1.bfcb7534c59dp-3, 0x1.59cb11461bf99p+3,
     0, 0, 0, 0},
    {1, 1, -0x1.bfcb7534c59dp-3, 0x1.59cb11461bf99p+3, -0x1.05c6061bb11d4p-2, 0x1.5d9e8cda495cdp+3,
     -0x1.6c0f39b13a48p-1, 0x1.5703cdf65a8b2p+3, 0x1p-1, 0x1.00fe81c5cb234p-2},
    {1, 1, -0x1.05c6061bb11dp-2, 0x1.5d9e8cda495ccp+3, 0x1.6589d6d44b886p-1, 0x1.630082c7947c5p+3,
     0x1.9924ce5624abp-3, 0x1.64394bbe382e7p+3, 0x1p-1, -0x1.d25f55b5b59a5p+1},
    {1, 1, 0x1.6589d6d44b884p-1, 0x1.630082c7947c6p+3, 0x1.68ae1daf05052p-1, 0x1.5f0076812f5bdp+3,
     0x1.32653d0986f2dp+0, 0x1.61c7b9d0f0ca4p+3, 0x1p-1, 0x1.00fe81c5cb234p-2},
    {0, 0, 0x1.68ae1daf05052p-1, 0x1.5f0076812f5bdp+3, 0x1.12f4b6445ca98p+2, -0x1.2cd4594b12e8fp+3,
     0, 0, 0, 0},
    {1, 1, 0x1.12f4b6445ca98p+2, -0x1.2cd4594b12e8fp+3, 0x1.13593f1fb3d92p+2, -0x1.30d4659178098p+3,
     0x1.e6e2556fb71aep+1, -0x1.2f9b9c9ad4576p+3, 0x1p-1, -0x1.00fe81c5cb278p-2},
    {1, 1, 0x1.13593f1fb3d91p+2, -0x1.30d4659178097p+3, 0x1.5066da5bf85bep+2, -0x1.2b726fa42ce9ep+3,
     0x1.334153878c24cp+2, -0x1.320d2e881bbbap+3, 0x1p-1, 0x1.d25f55b5b59b6p+1},
    {1, 1, 0x1.5066da5bf85bfp+2, -0x1.2b726fa42ce9fp+3, 0x1.4e08d5a3e376fp+2, -0x1.279ef40fff86ap+3,
     0x1.6d8c61306493p+2, -0x1.24d7b0c03e183p+3, 0x1p-1, -0x1.00fe81c5cb278p-2},
    {0, 0, 0x1.4e08d5a3e376fp+2, -0x1.279ef40fff86ap+3, 0x1.c846b85b52016p+0, 0x1.481f428f46149p+3,
     0, 0, 0, 0},
    {1, 1, 0x1.c846b85b52016p+0, 0x1.481f428f46149p+3, 0x1.becea57afe6d7p+0, 0x1.4bf2be237377dp+3,
     0x1.4a388a294d91p+0, 0x1.4557ff3f84a62p+3, 0x1p-1, 0x1.00fe81c5cb278p-2},
    {1, 1, 0x1.becea57afe6d9p+0, 0x1.4bf2be237377dp+3, 0x1.59828936083c6p+1, 0x1.5154b410be976p+3,
     0x1.19b2606657a4fp+1, 0x1.528d7d0762499p+3, 0x1p-1, -0x1.d25f55b5b59b6p+1},
    {1, 1, 0x1.59828936083c4p+1, 0x1.5154b410be976p+3, 0x1.5a4b9aecb69b8p+1, 0x1.4d54a7ca5976dp+3,
     0x1.9952b205b8d3ap+1, 0x1.501beb1a1ae54p+3, 0x1p-1, 0x1.00fe81c5cb278p-2},
    {0, 0, 0x1.5a4b9aecb69b8p+1, 0x1.4d54a7ca5976dp+3, 0x1.80ab0f6f60a0dp+2, -0x1.0a7731e89bc98p+3,
     0, 0, 0, 0},
    {1, 1, 0x1.80ab0f6f60a0dp+2, -0x1.0a7731e89bc98p+3, 0x1.810f984ab7d08p+2, -0x1.0e773e2f00ea2p+3,
     0x1.612783e2df84cp+2, -0x1.0d3e75385d37fp+3, 0x1p-1, -0x1.00fe81c5cb234p-2},
    {1, 1, 0x1.810f984ab7d06p+2, -0x1.0e773e2f00ea1p+3, 0x1.be1d3386fc534p+2, -0x1.09154841b5ca7p+3,
     0x1.a0f7acb2901c2p+2, -0x1.0fb00725a49c2p+3, 0x1p-1, 0x1.d25f55b5b59a5p+1},
    {1, 1, 0x1.be1d3386fc534p+2, -0x1.09154841b5ca8p+3, 0x1.bbbf2ecee76e6p+2, -0x1.0541ccad88674p+3,
     0x1.db42ba5b688a7p+2, -0x1.027a895dc6f8dp+3, 0x1p-1, -0x1.00fe81c5cb234p-2},
    {0, 0, 0x1.bbbf2ecee76e6p+2, -0x1.0541ccad88674p+3, 0x1.e4436fae9e5b3p+1, 0x1.367373d8702f9p+3,
     0, 0, 0, 0},
    {1, 1, 0x1.e4436fae9e5b3p+1, 0x1.367373d8702f9p+3, 0x1.df87663e74914p+1, 0x1.3a46ef6c9d92fp+3,
     0x1.a53c58959c22fp+1, 0x1.33ac3088aec12p+3, 0x1p-1, 0x1.00fe81c5cb278p-2},
    {1, 1, 0x1.df87663e74914p+1, 0x1.3a46ef6c9d92ep+3, 0x1.2cd14e5b7ecb6p+2, 0x1.3fa8e559e8b27p+3,
     0x1.0ce939f3a67fcp+2, 0x1.40e1ae508c649p+3, 0x1p-1, -0x1.d25f55b5b59b6p+1},
    {1, 1, 0x1.2cd14e5b7ecb6p+2, 0x1.3fa8e559e8b28p+3, 0x1.2d35d736d5fbp+2, 0x1.3ba8d9138391ep+3,
     0x1.4cb962c357172p+2, 0x1.3e701c6345004p+3, 0x1p-1, 0x1.00fe81c5cb278p-2},
    {0, 0, 0x1.2d35d736d5fbp+2, 0x1.3ba8d9138391ep+3, 0x1.ead537056a846p+2, -0x1.bc1575bd09961p+2,
     0, 0, 0, 0},
    {1, 1, 0x1.efe3c6a02fa2ep+2, 0x1.16ef51fef1c92p+3, 0x1.1678b0ee3a12ep+3, 0x1.1c5147ec3ce8bp+3,
     0x1.0684a6ba4dedp+3, 0x1.1d8a10e2e09aep+3, 0x1p-1, -0x1.d25f55b5b59b6p+1},
    {1, 1, 0x1.1678b0ee3a12ep+3, 0x1.1c5147ec3ce8bp+3, 0x1.16aaf55be5aaap+3, 0x1.18513ba5d7c82p+3,
     0x1.266cbb222638bp+3, 0x1.1b187ef599369p+3, 0x1p-1, 0x1.00fe81c5cb278p-2},
    {0, 0, 0x1.16aaf55be5aaap+3, 0x1.18513ba5d7c82p+3, 0x1.5f94c318bf25cp+3, -0x1.0a639994ad9c5p+2,
     0, 0, 0, 0},
    {1, 1, 0x1.5f94c318bf25cp+3, -0x1.0a639994ad9c5p+2, 0x1.5fc707866abd9p+3, -0x1.1263b22177dd4p+2,
     0x1.4fd2fd527e97bp+3, -0x1.0ff2203430793p+2, 0x1p-1, -0x1.00fe81c5cb234p-2},
    {1, 1, 0x1.5fc707866abd9p+3, -0x1.1263b22177dd4p+2, 0x1.7e4dd5248cffp+3, -0x1.079fc646e19e2p+2,
     0x1.6fbb11ba56e36p+3, -0x1.14d5440ebf417p+2, 0x1p-1, 0x1.d25f55b5b59a5p+1},
    {1, 1, 0x1.7e4dd5248cfefp+3, -0x1.079fc646e19e2p+2, 0x1.7d1ed2c8828c8p+3, -0x1.fff19e3d0daf8p+1,
     0x1.8ce0988ec31a9p+3, -0x1.f4d490fe07f5cp+1, 0x1p-1, -0x1.00fe81c5cb234p-2},
    {0, 0, 0x1.7d1ed2c8828c8p+3, -0x1.fff19e3d0daf8p+1, 0x1.3928ea8c5f9a8p+3, 0x1.017007b3ee80ep+3,
     0, 0, 0, 0},
    {1, 1, 0x1.3928ea8c5f9a8p+3, 0x1.017007b3ee80ep+3, 0x1.37f9e83055281p+3, 0x1.054383481be43p+3,
     0x1.296724c61f0c7p+3, 0x1.fd5188c85a24fp+2, 0x1p-1, 0x1.00fe81c5cb278p-2},
    {1, 1, 0x1.37f9e83055281p+3, 0x1.054383481be43p+3, 0x1.5680b5ce77696p+3, 0x1.0aa579356703cp+3,
     0x1.468cab9a8b43ap+3, 0x1.0bde422c0ab5fp+3, 0x1p-1, -0x1.d25f55b5b59b6p+1},
    {1, 1, 0x1.5680b5ce77696p+3, 0x1.0aa579356703cp+3, 0x1.56b2fa3c23013p+3, 0x1.06a56cef01e33p+3,
     0x1.6674c002638f4p+3, 0x1.096cb03ec351ap+3, 0x1p-1, 0x1.00fe81c5cb278p-2},
    {0, 0, 0x1.56b2fa3c23013p+3, 0x1.06a56cef01e33p+3, 0x1.94a9d6e3c4178p+3, -0x1.63155700ff3ebp+1,
     0, 0, 0, 0},
    {1, 1, 0x1.94a9d6e3c4178p+3, -0x1.63155700ff3ebp+1, 0x1.94dc1b516faf5p+3, -0x1.7315881a93c0dp+1,
     0x1.84e8111d83898p+3, -0x1.6e32644004f87p+1, 0x1p-1, -0x1.00fe81c5cb234p-2},
    {1, 1, 0x1.94dc1b516faf4p+3, -0x1.7315881a93c0dp+1, 0x1.b362e8ef91f0cp+3, -0x1.5d8db06567428p+1,
     0x1.a4d025855bd52p+3, -0x1.77f8abf522891p+1, 0x1p-1, 0x1.d25f55b5b59a5p+1},
    {1, 1, 0x1.b362e8ef91f0cp+3, -0x1.5d8db06567428p+1, 0x1.b233e693877e5p+3, -0x1.4e3fc214b1b59p+1,
     0x1.c1f5ac59c80c5p+3, -0x1.4322b4d5abfbdp+1, 0x1p-1, -0x1.00fe81c5cb234p-2},
    {0, 0, 0x1.b233e693877e5p+3, -0x1.4e3fc214b1b59p+1, 0x1.8cb0b32fc6765p+3, 0x1.025d0956ba256p+2,
     0, 0, 0, 0},
    {2, 0, 0x1.8cb0b32fc6765p+3, 0x1.025d0956ba256p+2, 0x1.cfd3362111c14p+3, -0x1.3b4c3937afcc8p+1,
     0, 0, 0, 0},
    {0, 0, 0x1.cfd3362111c14p+3, -0x1.3b4c3937afcc8p+1, 0x1.cfd4a24bbab5ep+3, -0x1.3b6c7e62558b8p+1,
     0, 0, 0, 0},
    {2, 0, 0x1.cfd4a24bbab5ep+3, -0x1.3b6c7e62558b8p+1, 0x1.cc1e16345463fp+3, -0x1.47da7aed4500ap+1,
     0, 0, 0, 0},
    {3, 0, 0x1.cc1e16345463fp+3, -0x1.47da7aed4500ap+1, 0x1.6cf0f6fd417d8p+2, -0x1.3a523e8288da9p+3,
     0, 0, 0, 0},
    {3, 0, 0x1.6cf0f6fd417d8p+2, -0x1.3a523e8288da9p+3, 0x1.2f27698386b58p+0, -0x1.64657f0855ce2p+3,
     0, 0, 0, 0},
    {2, 0, 0x1.2f27698386b58p+0, -0x1.64657f0855ce2p+3, 0x1.cf3d34ee0ca5dp-1, -0x1.45abd1a192c4ap+3,
     0, 0, 0, 0},
    {3, 0, 0x1.cf3d34ee0ca5dp-1, -0x1.45abd1a192c4ap+3, 0x1.4e2a1b9c5dd38p+2, -0x1.1d78da0c370cep+3,
     0, 0, 0, 0},
    {3, 0, 0x1.4e2a1b9c5dd38p+2, -0x1.1d78da0c370cep+3, 0x1.9f9bfd21b7011p+3, -0x1.35efa61f9050ap+1,
     0, 0, 0, 0},
};

TEST(CoverageTest, MatchesRasterOnPlannerMission) {
  Polygon field;
  field.outer = {{0x1.e25e9c25d4431p+3, -0x1.50cd6205b3c22p+1},
                 {0x1.691a40e67f6bp+3, 0x1.23867a46ba2f1p+3},
                 {-0x1.06bb39ac992c7p+2, 0x1.ab6f509c7ff91p+3},
                 {-0x1.891172d836bdap+3, 0x1.e2eaf7f1a05cp+2},
                 {-0x1.b26bbf118d5c2p+3, -0x1.dbf811eeb6d84p+2},
                 {-0x1.7cb913941ac95p+0, -0x1.8def5c6ac89fbp+3},
                 {0x1.7c539afad2d6cp+2, -0x1.48be33acc959cp+3}};
  field.holes.push_back({{-0x1.e5a06e04f4d1p-3, -0x1.61da58ac62f3fp+1},
                         {-0x1.3d689003a8ba9p+2, -0x1.0ec57577c3316p+2},
                         {-0x1.ef20dc0047cbap+1, 0x1.2f2349d3d9344p-1}});
  std::vector<Segment> segs;
  for (const MissionRow& r : kTrial24) {
    const auto type = static_cast<SegmentType>(r.type);
    if (r.kind == 0) {
      segs.push_back(Segment::Line(type, 1, {r.sx, r.sy}, {r.ex, r.ey}));
      continue;
    }
    Segment s;
    s.type = type;
    s.kind = SegmentKind::kArc;
    s.start = {r.sx, r.sy};
    s.end = {r.ex, r.ey};
    s.center = {r.cx, r.cy};
    s.radius_m = r.radius;
    s.sweep_rad = r.sweep;
    s.length_m = r.radius * std::abs(r.sweep);
    segs.push_back(s);
  }
  const double hw = 0.5;
  const CoverageReport rep = MeasureCoverage({field}, segs, hw);
  const double raster = 1 - RasterUncovered(field, segs, hw, 0.02) / rep.free_area_m2;
  EXPECT_NEAR(rep.coverage_ratio, raster, 1e-3);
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
