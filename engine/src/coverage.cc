// GCC 12 reports false "may be used uninitialized" warnings inside Boost.Geometry's overlay and
// rtree code once inlined here; they are in Boost, not in this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "engine/coverage.h"

#include <algorithm>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <exception>
#include <limits>
#include <utility>

#include "bg.h"

namespace furrow {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using bgx::Box;
using bgx::Point;
using BgPolygon = bgx::Polygon;
using BgMulti = bgx::MultiPolygon;
using bgx::SegmentBg;

constexpr double kZeroLength_m = 1e-9;
constexpr double kFootprintSagitta_m = 0.999e-3;  // "below 1 mm"
constexpr double kClearanceSagitta_m = 0.999e-4;  // "below 0.1 mm"

// Number of equal chords that keep the sagitta of an arc of `radius` and `sweep` below `sagitta`.
long ChordCount(double radius_m, double sweep_rad, double sagitta_m) {
  const double sweep = std::abs(sweep_rad);
  // Never fewer than one chord per quarter turn, so short sectors stay well shaped.
  long n = std::max(1L, static_cast<long>(std::ceil(sweep / (M_PI / 2))));
  if (radius_m > sagitta_m) {
    const double max_angle = 2 * std::acos(1 - sagitta_m / radius_m);
    n = std::max(n, static_cast<long>(std::ceil(sweep / max_angle)));
  }
  return n;
}

double StartAngle(const Segment& seg) {
  const Vec2 r = seg.start - seg.center;
  return std::atan2(r.y(), r.x());
}

// Appends the points of the arc of `radius` about `c` from angle a0 to a1 (n chords, both ends).
void AppendArc(const Vec2& c, double radius_m, double a0, double a1, long n, bgx::Ring* ring) {
  for (long j = 0; j <= n; ++j) {
    const double a = a0 + (a1 - a0) * static_cast<double>(j) / static_cast<double>(n);
    ring->push_back(Point(c.x() + radius_m * std::cos(a), c.y() + radius_m * std::sin(a)));
  }
}

// The footprint in Boost.Geometry form: counter-clockwise, closed. Empty for degenerate input.
BgPolygon FootprintBg(const Segment& seg, double hw) {
  BgPolygon poly;
  if (!(hw > 0) || !(seg.length_m > kZeroLength_m) || !std::isfinite(seg.length_m)) return poly;
  bgx::Ring& outer = poly.outer();
  if (seg.kind == SegmentKind::kLine || !(seg.radius_m > 0)) {
    const Vec2 d = (seg.end - seg.start) / (seg.end - seg.start).norm();
    const Vec2 n(-d.y() * hw, d.x() * hw);  // left normal, scaled
    outer.reserve(5);
    outer.push_back(bgx::ToBg(seg.start - n));
    outer.push_back(bgx::ToBg(seg.end - n));
    outer.push_back(bgx::ToBg(seg.end + n));
    outer.push_back(bgx::ToBg(seg.start + n));
    outer.push_back(outer.front());
    return poly;
  }
  const double r_out = seg.radius_m + hw;
  const double r_in = seg.radius_m - hw;  // <= 0: the inner edge collapses to the centre
  const double sweep = std::min(std::abs(seg.sweep_rad), 2 * M_PI);  // a footprint covers once
  const double a_start = StartAngle(seg);
  // Walk the outer edge counter-clockwise, whatever the direction of travel.
  const double lo = seg.sweep_rad > 0 ? a_start : a_start - sweep;
  const double hi = lo + sweep;
  const long n = ChordCount(r_out, sweep, kFootprintSagitta_m);
  if (sweep >= 2 * M_PI - 1e-12) {
    // A full circle: a disc, or an annulus (a polygon with a clockwise hole).
    AppendArc(seg.center, r_out, lo, lo + 2 * M_PI, n, &outer);
    outer.back() = outer.front();
    if (r_in > 0) {
      poly.inners().emplace_back();
      AppendArc(seg.center, r_in, lo + 2 * M_PI, lo, n, &poly.inners().back());
      poly.inners().back().back() = poly.inners().back().front();
    }
    return poly;
  }
  outer.reserve(2 * n + 3);
  AppendArc(seg.center, r_out, lo, hi, n, &outer);
  if (r_in > 0) {
    AppendArc(seg.center, r_in, hi, lo, n, &outer);
  } else {
    outer.push_back(bgx::ToBg(seg.center));  // a circular sector of radius r_out
  }
  outer.push_back(outer.front());
  return poly;
}

// Boundary edges of the free space, indexed for "what is near this box" queries.
using EdgeTree = bgi::rtree<SegmentBg, bgi::rstar<16>>;

EdgeTree BuildEdgeTree(const BgMulti& free_space) {
  std::vector<SegmentBg> edges;
  auto add_ring = [&edges](const bgx::Ring& ring) {
    for (size_t i = 0; i + 1 < ring.size(); ++i) edges.emplace_back(ring[i], ring[i + 1]);
  };
  for (const BgPolygon& p : free_space) {
    add_ring(p.outer());
    for (const auto& h : p.inners()) add_ring(h);
  }
  return EdgeTree(edges.begin(), edges.end());  // packing: fast bulk load
}

bool BoxTouchesBoundary(const EdgeTree& edges, const Box& box) {
  for (auto it = edges.qbegin(bgi::intersects(box)); it != edges.qend(); ++it) {
    if (bg::intersects(*it, box)) return true;
  }
  return false;
}

// Cascaded union: merges neighbours pairwise so every union joins two results of similar size.
BgMulti UnionAll(std::vector<BgMulti> parts) {
  if (parts.empty()) return {};
  while (parts.size() > 1) {
    size_t out = 0;
    for (size_t i = 0; i < parts.size(); i += 2) {
      if (i + 1 < parts.size()) {
        BgMulti merged;
        bg::union_(parts[i], parts[i + 1], merged);
        parts[out++] = std::move(merged);
      } else {
        parts[out++] = std::move(parts[i]);
      }
    }
    parts.resize(out);
  }
  return std::move(parts.front());
}

// Sutherland-Hodgman clip of a convex closed ring to an axis-parallel box: exact for convex
// input and far cheaper than a general overlay. Crossing points are interpolated from the
// lexicographically smaller end of each edge, so that two rings sharing an edge (in either
// direction) get bit-identical crossings.
bgx::Ring ClipConvexToBox(const bgx::Ring& ring, const Box& box) {
  std::vector<Point> cur(ring.begin(), ring.end() - 1), next;  // open ring
  auto clip = [&](int axis, double bound, bool keep_below) {
    next.clear();
    const size_t n = cur.size();
    auto coord = [axis](const Point& p) { return axis == 0 ? p.x() : p.y(); };
    auto inside = [&](const Point& p) {
      return keep_below ? coord(p) <= bound : coord(p) >= bound;
    };
    for (size_t i = 0; i < n; ++i) {
      const Point& a = cur[i];
      const Point& b = cur[(i + 1) % n];
      const bool ia = inside(a), ib = inside(b);
      if (ia) next.push_back(a);
      if (ia != ib) {
        const bool a_first = a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
        const Point& p = a_first ? a : b;
        const Point& q = a_first ? b : a;
        const double t = (bound - coord(p)) / (coord(q) - coord(p));
        Point x(p.x() + t * (q.x() - p.x()), p.y() + t * (q.y() - p.y()));
        if (axis == 0)
          x.x(bound);
        else
          x.y(bound);
        next.push_back(x);
      }
    }
    cur.swap(next);
  };
  clip(0, box.min_corner().x(), false);
  if (!cur.empty()) clip(0, box.max_corner().x(), true);
  if (!cur.empty()) clip(1, box.min_corner().y(), false);
  if (!cur.empty()) clip(1, box.max_corner().y(), true);
  bgx::Ring out(cur.begin(), cur.end());
  if (!out.empty()) out.push_back(out.front());
  return out;
}

struct Piece {
  BgMulti shape;
  Box box;
};

// Rounds coordinates to a power-of-two grid and drops repeated points. Boost.Geometry's overlay
// (1.74) can return grossly wrong unions for pieces whose shared edges and tile-border vertices
// agree only to the last bits; on a common grid they are bit-identical, which it handles.
class Snapper {
 public:
  explicit Snapper(double extent_m) {
    int e = 0;
    std::frexp(std::max(extent_m, 1.0), &e);
    quantum_ = std::ldexp(1.0, e - 40);  // about 1e-9 m for a 1 km field
  }
  double operator()(double v) const { return std::round(v / quantum_) * quantum_; }
  template <typename Geometry>
  void Apply(Geometry* g) const {
    bg::for_each_point(*g, [this](Point& p) {
      p.x((*this)(p.x()));
      p.y((*this)(p.y()));
    });
    bg::unique(*g);
  }

 private:
  double quantum_ = 1e-9;
};

// The direction (modulo a quarter turn) that carries most of the line length: the swaths'.
double DominantDirection(const std::vector<Segment>& segments) {
  constexpr int kBins = 1800;  // 0.05 degree
  std::vector<double> weight(kBins, 0.0);
  for (const Segment& seg : segments) {
    if (seg.kind != SegmentKind::kLine || !(seg.length_m > kZeroLength_m)) continue;
    const Vec2 d = seg.end - seg.start;
    double a = std::fmod(std::atan2(d.y(), d.x()), M_PI / 2);
    if (a < 0) a += M_PI / 2;
    weight[std::min(kBins - 1, static_cast<int>(a / (M_PI / 2) * kBins))] += seg.length_m;
  }
  const int best =
      static_cast<int>(std::max_element(weight.begin(), weight.end()) - weight.begin());
  if (!(weight[best] > 0)) return 0;
  // The longest line in that bin gives the exact angle.
  double angle = 0, longest = 0;
  for (const Segment& seg : segments) {
    if (seg.kind != SegmentKind::kLine || !(seg.length_m > longest)) continue;
    const Vec2 d = seg.end - seg.start;
    double a = std::fmod(std::atan2(d.y(), d.x()), M_PI / 2);
    if (a < 0) a += M_PI / 2;
    if (std::min(kBins - 1, static_cast<int>(a / (M_PI / 2) * kBins)) != best) continue;
    angle = a;
    longest = seg.length_m;
  }
  return angle;
}

// `seg` rotated by -angle about the origin. Lines within 1e-9 rad of an axis are made exactly
// axis-parallel (moving their ends by at most 1e-9 of their length), so that parallel swaths
// that abut share bit-identical edges.
Segment RotatedSegment(const Segment& seg, double angle_rad) {
  Segment out = seg;
  out.start = Rotate(seg.start, -angle_rad);
  out.end = Rotate(seg.end, -angle_rad);
  out.center = Rotate(seg.center, -angle_rad);
  if (seg.kind == SegmentKind::kLine) {
    const Vec2 d = out.end - out.start;
    if (std::abs(d.y()) <= 1e-9 * std::abs(d.x())) {
      out.start.y() = out.end.y() = (out.start.y() + out.end.y()) / 2;
    } else if (std::abs(d.x()) <= 1e-9 * std::abs(d.y())) {
      out.start.x() = out.end.x() = (out.start.x() + out.end.x()) / 2;
    }
  }
  return out;
}

double MaxPartArea(const std::vector<BgMulti>& parts) {
  double a = 0;
  for (const BgMulti& p : parts) a = std::max(a, bg::area(p));
  return a;
}

// Area of the union of `parts`, all inside a region of area `region_m2` and of total area
// `sum_m2`. Boost.Geometry 1.74's union occasionally drops a ring of such pieces (seen on random
// fields: a tile lost 1 m^2 of 28). Its failures are losses, so the union is computed twice, as
// a balanced cascade and one part at a time, and the larger area wins, clamped to the bounds
// every union respects (at least the largest part, at most the region and the sum).
double UnionArea(std::vector<BgMulti> parts, double sum_m2, double region_m2) {
  if (parts.empty()) return 0;
  if (parts.size() == 1) return bg::area(parts.front());
  const double lo = MaxPartArea(parts), hi = std::min(sum_m2, region_m2);
  BgMulti acc;
  for (const BgMulti& p : parts) {
    BgMulti merged;
    bg::union_(acc, p, merged);
    acc = std::move(merged);
  }
  const double sequential = bg::area(acc);
  const double cascade = bg::area(UnionAll(std::move(parts)));
  return std::min(std::max(std::max(sequential, cascade), lo), hi);
}

// Area of the union of pieces whose bounding boxes are given. Pieces whose boxes, shrunk by a
// nanometre, meet no other piece's box cannot overlap anything (abutting swaths and turns are
// the common case): their areas just add. Only groups of pieces with overlapping boxes are
// united, each group on its own.
double GroupedUnionArea(std::vector<BgMulti> shapes, const std::vector<Box>& boxes,
                        double region_m2) {
  const size_t n = shapes.size();
  constexpr double kShrink_m = 1e-9;
  std::vector<size_t> parent(n), order(n);
  for (size_t i = 0; i < n; ++i) parent[i] = order[i] = i;
  auto find = [&parent](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  // Sweep along x: only boxes whose x ranges overlap are compared.
  std::sort(order.begin(), order.end(), [&boxes](size_t a, size_t b) {
    return boxes[a].min_corner().x() < boxes[b].min_corner().x();
  });
  for (size_t a = 0; a < n; ++a) {
    const Box& ba = boxes[order[a]];
    for (size_t b = a + 1; b < n; ++b) {
      const Box& bb = boxes[order[b]];
      if (bb.min_corner().x() + kShrink_m >= ba.max_corner().x() - kShrink_m) break;
      if (bb.min_corner().y() + kShrink_m >= ba.max_corner().y() - kShrink_m ||
          ba.min_corner().y() + kShrink_m >= bb.max_corner().y() - kShrink_m) {
        continue;
      }
      parent[find(order[a])] = find(order[b]);
    }
  }
  std::vector<std::vector<BgMulti>> groups(n);
  std::vector<double> sums(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const size_t root = find(i);
    sums[root] += bg::area(shapes[i]);
    groups[root].push_back(std::move(shapes[i]));
  }
  double area = 0;
  for (size_t i = 0; i < n; ++i) {
    if (groups[i].empty()) continue;
    if (groups[i].size() == 1) {
      area += sums[i];
      continue;
    }
    // Pieces driven twice are bit-identical after snapping; Boost 1.74's union mishandles such
    // duplicates next to other pieces (it lost 20 % of a tile in a random-field mission), and
    // they add nothing to the union: keep one of each.
    std::vector<std::pair<std::vector<std::pair<double, double>>, size_t>> keys;
    keys.reserve(groups[i].size());
    for (size_t k = 0; k < groups[i].size(); ++k) {
      std::vector<std::pair<double, double>> key;
      bg::for_each_point(groups[i][k], [&key](const Point& p) { key.emplace_back(p.x(), p.y()); });
      std::sort(key.begin(), key.end());
      key.erase(std::unique(key.begin(), key.end()), key.end());
      keys.emplace_back(std::move(key), k);
    }
    std::sort(keys.begin(), keys.end());
    std::vector<BgMulti> unique_parts;
    double unique_sum = 0;
    for (size_t k = 0; k < keys.size(); ++k) {
      if (k > 0 && keys[k].first == keys[k - 1].first) continue;
      unique_sum += bg::area(groups[i][keys[k].second]);
      unique_parts.push_back(std::move(groups[i][keys[k].second]));
    }
    area += unique_parts.size() == 1 ? unique_sum
                                     : UnionArea(std::move(unique_parts), unique_sum, region_m2);
  }
  return area;
}

}  // namespace

Polygon SegmentFootprint(const Segment& segment, double half_width_m) {
  return bgx::FromBg(FootprintBg(segment, half_width_m));
}

CoverageReport MeasureCoverage(const MultiPolygon& free_space, const std::vector<Segment>& segments,
                               double half_width_m) {
  CoverageReport report;
  // Everything is measured in a frame where the dominant swath direction is the x axis: Boost's
  // overlay is exact on axis-parallel shared edges and fragile on slanted, nearly coincident ones.
  const double frame_rad = DominantDirection(segments);
  MultiPolygon free_rotated = free_space;
  for (Polygon& poly : free_rotated) {
    for (Vec2& p : poly.outer) p = Rotate(p, -frame_rad);
    for (Ring& h : poly.holes) {
      for (Vec2& p : h) p = Rotate(p, -frame_rad);
    }
  }
  const BgMulti free_bg = bgx::ToBg(free_rotated);
  report.free_area_m2 = bg::area(free_bg);
  if (!(report.free_area_m2 > 0) || segments.empty() || !(half_width_m > 0)) return report;

  try {
    const EdgeTree edges = BuildEdgeTree(free_bg);
    Box free_box;
    bg::envelope(free_bg, free_box);
    const Snapper snap(
        std::max({std::abs(free_box.min_corner().x()), std::abs(free_box.min_corner().y()),
                  std::abs(free_box.max_corner().x()), std::abs(free_box.max_corner().y())}));

    std::vector<BgPolygon> prints;
    std::vector<Box> boxes;
    std::vector<char> convex;  // rectangles: clipped by ClipConvexToBox
    prints.reserve(segments.size());
    boxes.reserve(segments.size());
    for (const Segment& seg : segments) {
      BgPolygon p = FootprintBg(RotatedSegment(seg, frame_rad), half_width_m);
      snap.Apply(&p);
      if (p.outer().size() < 4) continue;
      Box b;
      bg::envelope(p, b);
      if (!bg::intersects(b, free_box)) continue;  // nothing of it can be in the free space
      convex.push_back(seg.kind == SegmentKind::kLine || !(seg.radius_m > 0));
      prints.push_back(std::move(p));
      boxes.push_back(b);
    }
    if (prints.empty()) return report;

    // Tiles: footprints are clipped to a uniform grid over the free space's box and united per
    // tile, so every union stays small; clipped pieces partition each footprint, so the areas of
    // the tiles add up. About four footprints per tile keeps unions cheap without clipping every
    // footprint into many tiles.
    const double x0 = snap(free_box.min_corner().x()), y0 = snap(free_box.min_corner().y());
    const double x1 = free_box.max_corner().x(), y1 = free_box.max_corner().y();
    const double wx = x1 - x0, wy = y1 - y0;
    const double tiles_wanted = std::max(1.0, static_cast<double>(prints.size()) / 4.0);
    const double tile_m = std::max(std::sqrt(wx * wy / tiles_wanted), 4 * half_width_m);
    const int nx = std::max(1, static_cast<int>(std::ceil(wx / tile_m)));
    const int ny = std::max(1, static_cast<int>(std::ceil(wy / tile_m)));
    const double tx = wx / nx, ty = wy / ny;
    // Tile borders on the grid, the last ones past the free space so that nothing is lost.
    auto border_x = [&](int i) { return i == nx ? snap(x1) + 1 : snap(x0 + i * tx); };
    auto border_y = [&](int i) { return i == ny ? snap(y1) + 1 : snap(y0 + i * ty); };
    auto tile_box = [&](int ix, int iy) {
      return Box(Point(border_x(ix), border_y(iy)), Point(border_x(ix + 1), border_y(iy + 1)));
    };
    auto clamp_index = [](double v, int n) {
      return std::min(n - 1, std::max(0, static_cast<int>(v)));
    };

    std::vector<std::vector<Piece>> tiles(static_cast<size_t>(nx) * ny);
    for (size_t f = 0; f < prints.size(); ++f) {
      const Box& b = boxes[f];
      const int ix0 = clamp_index(std::floor((b.min_corner().x() - x0) / tx), nx);
      const int ix1 = clamp_index(std::floor((b.max_corner().x() - x0) / tx), nx);
      const int iy0 = clamp_index(std::floor((b.min_corner().y() - y0) / ty), ny);
      const int iy1 = clamp_index(std::floor((b.max_corner().y() - y0) / ty), ny);
      // Widen by one tile: the index estimate ignores the snapped borders.
      for (int iy = std::max(0, iy0 - 1); iy <= std::min(ny - 1, iy1 + 1); ++iy) {
        for (int ix = std::max(0, ix0 - 1); ix <= std::min(nx - 1, ix1 + 1); ++ix) {
          const Box tb = tile_box(ix, iy);
          if (!bg::intersects(b, tb)) continue;
          Piece piece;
          if (bg::covered_by(b, tb)) {
            piece.shape.push_back(prints[f]);
            piece.box = b;
          } else if (convex[f]) {
            BgPolygon clipped;
            clipped.outer() = ClipConvexToBox(prints[f].outer(), tb);
            snap.Apply(&clipped);
            if (clipped.outer().size() < 4) continue;
            piece.shape.push_back(std::move(clipped));
            if (!(bg::area(piece.shape) > 0)) continue;
            bg::envelope(piece.shape, piece.box);
          } else {
            bg::intersection(prints[f], tb, piece.shape);
            snap.Apply(&piece.shape);
            if (!(bg::area(piece.shape) > 0)) continue;
            bg::envelope(piece.shape, piece.box);
          }
          tiles[static_cast<size_t>(iy) * nx + ix].push_back(std::move(piece));
        }
      }
    }

    double covered = 0, swept = 0;
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        std::vector<Piece>& pieces = tiles[static_cast<size_t>(iy) * nx + ix];
        if (pieces.empty()) continue;
        const Box tb = tile_box(ix, iy);
        std::vector<BgMulti> shapes;
        std::vector<Box> shape_boxes;
        shapes.reserve(pieces.size());
        shape_boxes.reserve(pieces.size());
        double tile_swept = 0;
        if (!BoxTouchesBoundary(edges, tb)) {
          // The tile is wholly inside or wholly outside the free space.
          Point centre;
          bg::centroid(tb, centre);
          if (!bg::covered_by(centre, free_bg)) continue;
          for (Piece& p : pieces) {
            tile_swept += bg::area(p.shape);
            shapes.push_back(std::move(p.shape));
            shape_boxes.push_back(p.box);
          }
          swept += tile_swept;
          covered += GroupedUnionArea(std::move(shapes), shape_boxes, bg::area(tb));
          continue;
        }
        BgMulti free_tile;
        bg::intersection(free_bg, tb, free_tile);
        snap.Apply(&free_tile);
        if (free_tile.empty()) continue;
        for (Piece& p : pieces) {
          if (!BoxTouchesBoundary(edges, p.box)) {
            // Its box meets no boundary edge: any vertex tells on which side it lies.
            if (!bg::covered_by(p.shape.front().outer().front(), free_bg)) continue;
            tile_swept += bg::area(p.shape);
            shapes.push_back(std::move(p.shape));
            shape_boxes.push_back(p.box);
          } else {
            BgMulti clipped;
            bg::intersection(p.shape, free_tile, clipped);
            snap.Apply(&clipped);
            if (!(bg::area(clipped) > 0)) continue;
            tile_swept += bg::area(clipped);
            shape_boxes.emplace_back();
            bg::envelope(clipped, shape_boxes.back());
            shapes.push_back(std::move(clipped));
          }
        }
        swept += tile_swept;
        covered += GroupedUnionArea(std::move(shapes), shape_boxes, bg::area(free_tile));
      }
    }
    report.covered_area_m2 = covered;
    report.coverage_ratio = covered / report.free_area_m2;
    report.overlap_ratio = covered > 0 ? std::max(0.0, swept - covered) / covered : 0;
  } catch (const std::exception&) {
    // Boost.Geometry signals degenerate overlay input with exceptions; the engine never lets one
    // escape. A report with zero coverage makes the failure visible to the caller.
    report.covered_area_m2 = 0;
    report.coverage_ratio = 0;
    report.overlap_ratio = 0;
  }
  return report;
}

double MinClearance(const MultiPolygon& free_space, const std::vector<Segment>& segments) {
  const BgMulti free_bg = bgx::ToBg(free_space);
  if (free_bg.empty() || segments.empty()) return std::numeric_limits<double>::infinity();
  const EdgeTree edges = BuildEdgeTree(free_bg);
  if (edges.empty()) return std::numeric_limits<double>::infinity();

  // Each segment as a polyline: lines as they are, arcs by chords with a sagitta below 0.1 mm.
  std::vector<std::vector<Point>> polylines;
  polylines.reserve(segments.size());
  for (const Segment& seg : segments) {
    std::vector<Point> pts;
    if (seg.kind == SegmentKind::kArc && seg.radius_m > 0 && seg.sweep_rad != 0) {
      const long n = ChordCount(seg.radius_m, seg.sweep_rad, kClearanceSagitta_m);
      const double a0 = StartAngle(seg);
      pts.reserve(n + 1);
      for (long j = 0; j <= n; ++j) {
        const double a = a0 + seg.sweep_rad * static_cast<double>(j) / static_cast<double>(n);
        pts.emplace_back(seg.center.x() + seg.radius_m * std::cos(a),
                         seg.center.y() + seg.radius_m * std::sin(a));
      }
    } else {
      pts.push_back(bgx::ToBg(seg.start));
      pts.push_back(bgx::ToBg(seg.end));
    }
    polylines.push_back(std::move(pts));
  }

  // Upper bound from the vertices (nearest boundary edge of each), then the exact minimum over
  // chord/edge pairs that can beat it: the rtree returns only edges near each chord's box.
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> vertex_dist;
  for (const auto& pts : polylines) {
    for (const Point& p : pts) {
      for (auto it = edges.qbegin(bgi::nearest(p, 1)); it != edges.qend(); ++it) {
        const double d = bg::distance(p, *it);
        vertex_dist.push_back(d);
        best = std::min(best, d);
      }
    }
  }
  std::vector<SegmentBg> touching;  // chords that meet the boundary
  for (const auto& pts : polylines) {
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      const SegmentBg chord(pts[i], pts[i + 1]);
      Box b;
      bg::envelope(chord, b);
      const double pad = std::isfinite(best) ? best : 0;
      b.min_corner().x(b.min_corner().x() - pad);
      b.min_corner().y(b.min_corner().y() - pad);
      b.max_corner().x(b.max_corner().x() + pad);
      b.max_corner().y(b.max_corner().y() + pad);
      bool touches = false;
      for (auto it = edges.qbegin(bgi::intersects(b)); it != edges.qend(); ++it) {
        const double d = bg::distance(chord, *it);
        best = std::min(best, d);
        touches = touches || d == 0;
      }
      if (touches) touching.push_back(chord);
    }
  }

  auto nearest_edge_distance = [&edges](const Point& p) {
    double d = std::numeric_limits<double>::infinity();
    for (auto it = edges.qbegin(bgi::nearest(p, 1)); it != edges.qend(); ++it) {
      d = bg::distance(p, *it);
    }
    return d;
  };

  // Sign. With no chord meeting the boundary each polyline lies wholly inside or outside, and
  // its first vertex decides. Otherwise the vertices are tested, and so are the midpoints between
  // consecutive boundary crossings of every chord that meets the boundary (a chord can cross an
  // obstacle with both ends free). Outside, the value is minus the deepest such point's distance
  // to the boundary.
  double deepest_outside = -1;
  size_t v = 0;
  for (const auto& pts : polylines) {
    for (size_t i = 0; i < pts.size(); ++i) {
      if (best > 0 && i > 0) break;
      if (!bg::covered_by(pts[i], free_bg)) {
        // Wholly outside: every vertex counts.
        const size_t last = best > 0 ? pts.size() : i + 1;
        for (size_t j = i; j < last; ++j) {
          deepest_outside = std::max(deepest_outside, vertex_dist[v + j]);
        }
      }
    }
    v += pts.size();
  }
  for (const SegmentBg& chord : touching) {
    const Point& a = chord.first;
    const Point& b = chord.second;
    const double dx = b.x() - a.x(), dy = b.y() - a.y();
    const double len2 = dx * dx + dy * dy;
    if (!(len2 > 0)) continue;
    Box box;
    bg::envelope(chord, box);
    std::vector<double> ts = {0.0, 1.0};
    for (auto it = edges.qbegin(bgi::intersects(box)); it != edges.qend(); ++it) {
      std::vector<Point> hits;
      bg::intersection(chord, *it, hits);
      for (const Point& h : hits) {
        ts.push_back(((h.x() - a.x()) * dx + (h.y() - a.y()) * dy) / len2);
      }
    }
    std::sort(ts.begin(), ts.end());
    for (size_t k = 0; k + 1 < ts.size(); ++k) {
      if (ts[k + 1] - ts[k] < 1e-12) continue;
      const double t = (ts[k] + ts[k + 1]) / 2;
      const Point mid(a.x() + t * dx, a.y() + t * dy);
      if (!bg::covered_by(mid, free_bg)) {
        deepest_outside = std::max(deepest_outside, nearest_edge_distance(mid));
      }
    }
  }
  if (deepest_outside >= 0) return -std::max(deepest_outside, 1e-12);
  return best;
}

}  // namespace furrow
