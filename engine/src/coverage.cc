// GCC 12 reports false "may be used uninitialized" warnings inside Boost.Geometry's overlay and
// rtree code once inlined here; they are in Boost, not in this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "engine/coverage.h"

#include <algorithm>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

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

// ---- Union area by boundary integration ------------------------------------------------------
//
// The covered area is the area of R = (union of footprints) & free space, computed from R's
// boundary with Green's theorem (area = 1/2 of the sum of p x q over its directed edges): no
// polygon overlay is built. Every footprint is split into convex pieces, counter-clockwise. A
// piece's edge lies on R's boundary where it is strictly inside the free space and no other piece
// covers it; a free-space edge (interior on its left) lies on it where some piece covers it. A
// piece covers an edge where the edge is strictly inside all its half-planes, which a Cyrus-Beck
// clip gives as one parameter interval. Edges that coincide within a tolerance are decided by
// their directions: opposite pieces meet there (the edge is interior), pieces on the same side
// are duplicates and only the first of them keeps the edge, and a free-space edge wins over a
// piece's. The result degrades gracefully: a misjudged stretch of edge costs its length times the
// tolerance, never a whole ring as an overlay failure can.

struct V2 {
  double x, y;
};
inline V2 operator-(V2 a, V2 b) {
  return {a.x - b.x, a.y - b.y};
}
inline double Cross(V2 a, V2 b) {
  return a.x * b.y - a.y * b.x;
}
inline double Dot(V2 a, V2 b) {
  return a.x * b.x + a.y * b.y;
}
inline V2 Lerp(V2 a, V2 b, double t) {
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
}

// A convex piece of a footprint: counter-clockwise vertices and, for each edge i (from v[i] to
// v[i + 1]), its unit normal pointing inside and offset: signed distance(p) = n[i] . p - c[i].
struct HalfPlane {
  V2 n;
  double c;
};
struct ConvexPiece {
  std::vector<V2> v;
  std::vector<HalfPlane> h;  // h[i]: edge i's inward unit normal n and offset c
  Box box;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // the box, for the quick overlap tests
  size_t footprint = 0;
};

// Appends the convex pieces of a segment's footprint (the same chords as FootprintBg), in
// coordinates relative to `origin`. Pieces of one footprint share bit-identical vertices.
void AppendPieces(const Segment& seg, double hw, V2 origin, size_t footprint,
                  std::vector<ConvexPiece>* out) {
  if (!(hw > 0) || !(seg.length_m > kZeroLength_m) || !std::isfinite(seg.length_m)) return;
  auto rel = [origin](const Vec2& p) { return V2{p.x() - origin.x, p.y() - origin.y}; };
  std::vector<std::vector<V2>> polys;
  if (seg.kind == SegmentKind::kLine || !(seg.radius_m > 0)) {
    const Vec2 d = (seg.end - seg.start) / (seg.end - seg.start).norm();
    const Vec2 n(-d.y() * hw, d.x() * hw);
    polys.push_back({rel(seg.start - n), rel(seg.end - n), rel(seg.end + n), rel(seg.start + n)});
  } else {
    const double r_out = seg.radius_m + hw;
    const double r_in = seg.radius_m - hw;
    const double sweep = std::min(std::abs(seg.sweep_rad), 2 * M_PI);
    const double lo = seg.sweep_rad > 0 ? StartAngle(seg) : StartAngle(seg) - sweep;
    const long n = ChordCount(r_out, sweep, kFootprintSagitta_m);
    const bool full = sweep >= 2 * M_PI - 1e-12;
    auto arc = [&](double r) {
      std::vector<V2> pts;
      pts.reserve(n + 1);
      for (long j = 0; j <= n; ++j) {
        const double a = lo + sweep * static_cast<double>(j) / static_cast<double>(n);
        pts.push_back(rel(seg.center + r * Vec2(std::cos(a), std::sin(a))));
      }
      if (full) pts.back() = pts.front();
      return pts;
    };
    const std::vector<V2> outer = arc(r_out);
    if (r_in > 0) {
      // An annular sector: one quadrilateral per chord.
      const std::vector<V2> inner = arc(r_in);
      for (long j = 0; j < n; ++j)
        polys.push_back({outer[j], outer[j + 1], inner[j + 1], inner[j]});
    } else {
      // A circular sector: fans of at most a half turn about the centre are convex.
      const V2 centre = rel(seg.center);
      const long per = std::max(1L, static_cast<long>(std::floor(n * M_PI / sweep + 1e-9)));
      for (long j = 0; j < n; j += per) {
        std::vector<V2> fan(outer.begin() + j, outer.begin() + std::min(n, j + per) + 1);
        fan.push_back(centre);
        polys.push_back(std::move(fan));
      }
    }
  }
  for (std::vector<V2>& poly : polys) {
    ConvexPiece piece;
    piece.footprint = footprint;
    double area2 = 0;
    const size_t m = poly.size();
    for (size_t i = 0; i < m; ++i) area2 += Cross(poly[i], poly[(i + 1) % m]);
    if (!(area2 > 0)) continue;
    double x0 = poly[0].x, x1 = x0, y0 = poly[0].y, y1 = y0;
    for (size_t i = 0; i < m; ++i) {
      const V2 a = poly[i], b = poly[(i + 1) % m];
      x0 = std::min(x0, a.x);
      x1 = std::max(x1, a.x);
      y0 = std::min(y0, a.y);
      y1 = std::max(y1, a.y);
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      if (!(len > 0)) continue;  // repeated vertex: no edge
      piece.v.push_back(a);
      const V2 nn{-(b.y - a.y) / len, (b.x - a.x) / len};
      piece.h.push_back({nn, Dot(nn, a)});
    }
    if (piece.v.size() < 3) continue;
    piece.box = Box(Point(x0, y0), Point(x1, y1));
    piece.x0 = x0;
    piece.y0 = y0;
    piece.x1 = x1;
    piece.y1 = y1;
    out->push_back(std::move(piece));
  }
}

// How an edge that coincides with an edge of a covering piece is decided.
enum class EdgeOwner { kFreeSpace, kPiece };

// The parameter interval of edge a->b strictly inside `piece`, or false when it is empty.
// `self` is the index of the edge's own piece (kFreeSpace edges: ignored).
bool CoveredInterval(const ConvexPiece& piece, size_t piece_index, V2 a, V2 b, V2 dir,
                     EdgeOwner owner, size_t self, double tol, double* t_lo, double* t_hi) {
  double lo = 0, hi = 1;
  for (const HalfPlane& hp : piece.h) {
    const double s0 = Dot(hp.n, a) - hp.c;
    const double s1 = Dot(hp.n, b) - hp.c;
    if (std::abs(s0) <= tol && std::abs(s1) <= tol) {
      // Along this edge of the piece: does the piece count as covering it?
      const V2 along{hp.n.y, -hp.n.x};  // the piece edge's direction
      const bool same = Dot(along, dir) > 0;
      const bool covers = owner == EdgeOwner::kFreeSpace ? same : (!same || piece_index < self);
      if (!covers) return false;
      continue;
    }
    if (s0 <= 0 && s1 <= 0) return false;
    if (s0 > 0 && s1 > 0) continue;
    const double t = s0 / (s0 - s1);
    if (s0 < s1) {
      lo = std::max(lo, t);
    } else {
      hi = std::min(hi, t);
    }
    if (!(lo < hi)) return false;
  }
  *t_lo = lo;
  *t_hi = hi;
  return true;
}

double SegmentDistance(V2 p, V2 a, V2 b) {
  const V2 d = b - a, q = p - a;
  const double len2 = Dot(d, d);
  const double t = len2 > 0 ? std::clamp(Dot(q, d) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(q.x - t * d.x, q.y - t * d.y);
}

// The free space in relative coordinates: its edges (interior on the left), indexed.
struct FreeSpace {
  double x_max = 0;  // right of every vertex
  std::vector<std::pair<V2, V2>> edges;
  bgi::rtree<std::pair<Box, size_t>, bgi::rstar<16>> tree;
};

// Whether p, not on the boundary, is inside the free space: crossings of a ray towards +x.
bool InFree(const FreeSpace& free, V2 p, double x_max) {
  bool in = false;
  const Box ray(Point(p.x, p.y), Point(x_max, p.y));
  for (auto it = free.tree.qbegin(bgi::intersects(ray)); it != free.tree.qend(); ++it) {
    const V2 a = free.edges[it->second].first, b = free.edges[it->second].second;
    if ((a.y > p.y) == (b.y > p.y)) continue;
    const double x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
    if (x > p.x) in = !in;
  }
  return in;
}

// bg::intersects(EdgeBox(a, b, pad), piece.box) without building the box (closed intervals).
struct EdgeBounds {
  double x0, y0, x1, y1;
  EdgeBounds(V2 a, V2 b, double pad)
      : x0(std::min(a.x, b.x) - pad),
        y0(std::min(a.y, b.y) - pad),
        x1(std::max(a.x, b.x) + pad),
        y1(std::max(a.y, b.y) + pad) {}
  bool Meets(const ConvexPiece& p) const {
    return !(p.x0 > x1 || p.x1 < x0 || p.y0 > y1 || p.y1 < y0);
  }
};

Box EdgeBox(V2 a, V2 b, double pad) {
  return Box(Point(std::min(a.x, b.x) - pad, std::min(a.y, b.y) - pad),
             Point(std::max(a.x, b.x) + pad, std::max(a.y, b.y) + pad));
}

// Appends to `inside` the parameter intervals of edge a->b strictly inside the free space (at
// least `tol` from its boundary).
void InsideFree(const FreeSpace& free, V2 a, V2 b, double tol,
                std::vector<std::pair<double, double>>* inside) {
  inside->clear();
  thread_local std::vector<size_t> near;
  near.clear();
  for (auto it = free.tree.qbegin(bgi::intersects(EdgeBox(a, b, tol))); it != free.tree.qend();
       ++it) {
    near.push_back(it->second);
  }
  auto classify = [&](double t) {  // 1 inside, 0 on the boundary, -1 outside
    const V2 p = Lerp(a, b, t);
    for (size_t e : near) {
      if (SegmentDistance(p, free.edges[e].first, free.edges[e].second) <= tol) return 0;
    }
    return InFree(free, p, free.x_max) ? 1 : -1;
  };
  if (near.empty()) {
    if (classify(0.5) > 0) inside->emplace_back(0.0, 1.0);
    return;
  }
  thread_local std::vector<double> ts;
  ts.assign({0.0, 1.0});
  const V2 d = b - a;
  const double len = std::hypot(d.x, d.y);
  for (size_t e : near) {
    const V2 p = free.edges[e].first, q = free.edges[e].second;
    const V2 f = q - p;
    // Ends of the free-space edge near this edge split it, and so does a proper crossing.
    for (const V2& end : {p, q}) {
      if (std::abs(Cross(d, end - a)) <= tol * len) ts.push_back(Dot(end - a, d) / (len * len));
    }
    const double den = Cross(d, f);
    if (den != 0) {
      const double t = Cross(p - a, f) / den, u = Cross(p - a, d) / den;
      if (u >= 0 && u <= 1) ts.push_back(t);
    }
  }
  std::sort(ts.begin(), ts.end());
  for (size_t k = 0; k + 1 < ts.size(); ++k) {
    const double t0 = std::max(0.0, ts[k]), t1 = std::min(1.0, ts[k + 1]);
    if (!(t1 > t0)) continue;
    if (classify((t0 + t1) / 2) <= 0) continue;
    if (!inside->empty() && inside->back().second == t0) {
      inside->back().second = t1;
    } else {
      inside->emplace_back(t0, t1);
    }
  }
}

// Twice the signed area swept by the sub-edge of a->b over [t0, t1], seen from the origin.
double Contribution(V2 a, V2 b, double t0, double t1) {
  return Cross(Lerp(a, b, t0), Lerp(a, b, t1));
}

// Sorts and merges intervals in place.
void MergeIntervals(std::vector<std::pair<double, double>>* iv) {
  std::sort(iv->begin(), iv->end());
  size_t out = 0;
  for (const auto& x : *iv) {
    if (out > 0 && x.first <= (*iv)[out - 1].second) {
      (*iv)[out - 1].second = std::max((*iv)[out - 1].second, x.second);
    } else {
      (*iv)[out++] = x;
    }
  }
  iv->resize(out);
}

// Twice the area of (union of pieces[ids]) & free space. `side`: per piece, 1 when wholly and
// strictly inside the free space, -1 when wholly outside, 0 when it may meet the boundary.
// `candidates(i)` lists the pieces whose boxes meet piece i's; `free_edges` lists the free-space
// edges with, for each, the pieces whose boxes meet it.
template <typename Candidates>
double UnionArea2(const std::vector<ConvexPiece>& pieces, const std::vector<size_t>& ids,
                  const std::vector<signed char>& side, const FreeSpace& free,
                  const std::vector<std::pair<size_t, std::vector<size_t>>>& free_edges,
                  Candidates&& candidates, double tol) {
  double twice = 0;
  std::vector<std::pair<double, double>> inside, covered;
  std::vector<size_t> near;
  for (size_t i : ids) {
    const ConvexPiece& piece = pieces[i];
    if (side[i] < 0) continue;
    near.clear();
    candidates(i, &near);
    const size_t m = piece.v.size();
    for (size_t k = 0; k < m; ++k) {
      const V2 a = piece.v[k], b = piece.v[(k + 1) % m];
      const V2 dir = b - a;
      if (side[i] > 0) {
        inside.assign(1, {0.0, 1.0});
      } else {
        InsideFree(free, a, b, tol, &inside);
        if (inside.empty()) continue;
      }
      const EdgeBounds eb(a, b, tol);
      covered.clear();
      for (size_t j : near) {
        if (j == i || !eb.Meets(pieces[j])) continue;
        double lo, hi;
        if (CoveredInterval(pieces[j], j, a, b, dir, EdgeOwner::kPiece, i, tol, &lo, &hi)) {
          covered.emplace_back(lo, hi);
        }
      }
      MergeIntervals(&covered);
      // Add the parts of `inside` not in `covered`.
      size_t c = 0;
      for (const auto& [s0, s1] : inside) {
        double t = s0;
        while (c < covered.size() && covered[c].second <= t) ++c;
        for (size_t cc = c; cc < covered.size() && covered[cc].first < s1; ++cc) {
          if (covered[cc].first > t) twice += Contribution(a, b, t, covered[cc].first);
          t = std::max(t, covered[cc].second);
        }
        if (t < s1) twice += Contribution(a, b, t, s1);
      }
    }
  }
  for (const auto& [e, near_pieces] : free_edges) {
    const V2 a = free.edges[e].first, b = free.edges[e].second;
    const V2 dir = b - a;
    const EdgeBounds eb(a, b, tol);
    covered.clear();
    for (size_t j : near_pieces) {
      if (!eb.Meets(pieces[j])) continue;
      double lo, hi;
      if (CoveredInterval(pieces[j], j, a, b, dir, EdgeOwner::kFreeSpace, 0, tol, &lo, &hi)) {
        covered.emplace_back(lo, hi);
      }
    }
    MergeIntervals(&covered);
    for (const auto& [t0, t1] : covered) twice += Contribution(a, b, t0, t1);
  }
  return twice;
}

}  // namespace

Polygon SegmentFootprint(const Segment& segment, double half_width_m) {
  return bgx::FromBg(FootprintBg(segment, half_width_m));
}

CoverageReport MeasureCoverage(const MultiPolygon& free_space, const std::vector<Segment>& segments,
                               double half_width_m) {
  CoverageReport report;
  const BgMulti free_abs = bgx::ToBg(free_space);
  report.free_area_m2 = bg::area(free_abs);
  if (!(report.free_area_m2 > 0) || segments.empty() || !(half_width_m > 0)) return report;

  // Coordinates relative to the centre of the free space keep rounding errors small.
  Box free_box;
  bg::envelope(free_abs, free_box);
  const V2 origin{(free_box.min_corner().x() + free_box.max_corner().x()) / 2,
                  (free_box.min_corner().y() + free_box.max_corner().y()) / 2};
  const double extent = std::max(free_box.max_corner().x() - free_box.min_corner().x(),
                                 free_box.max_corner().y() - free_box.min_corner().y());
  // Edges closer than this are one edge: far above the rounding of footprint construction,
  // far below anything a robot can resolve.
  const double tol = std::max(1e-9, 1e-12 * extent) * 10;

  FreeSpace free;
  BgMulti free_rel = free_abs;
  bg::for_each_point(free_rel, [origin](Point& p) {
    p.x(p.x() - origin.x);
    p.y(p.y() - origin.y);
  });
  free.x_max = free_box.max_corner().x() - origin.x + 1;
  std::vector<std::pair<Box, size_t>> free_boxes;
  auto add_ring = [&](const bgx::Ring& ring) {
    for (size_t i = 0; i + 1 < ring.size(); ++i) {
      const V2 a{ring[i].x(), ring[i].y()}, b{ring[i + 1].x(), ring[i + 1].y()};
      if (a.x == b.x && a.y == b.y) continue;
      free_boxes.emplace_back(EdgeBox(a, b, 0), free.edges.size());
      free.edges.emplace_back(a, b);
    }
  };
  for (const BgPolygon& p : free_rel) {
    add_ring(p.outer());                           // counter-clockwise: interior on the left
    for (const auto& h : p.inners()) add_ring(h);  // clockwise: interior on the left
  }
  free.tree = decltype(free.tree)(free_boxes.begin(), free_boxes.end());

  std::vector<ConvexPiece> pieces;
  pieces.reserve(segments.size() * 2);
  for (size_t s = 0; s < segments.size(); ++s) {
    AppendPieces(segments[s], half_width_m, origin, s, &pieces);
  }
  if (pieces.empty()) return report;

  // Which pieces may meet the free space's boundary.
  std::vector<signed char> side(pieces.size(), 0);
  std::vector<std::pair<Box, size_t>> piece_boxes;
  piece_boxes.reserve(pieces.size());
  for (size_t i = 0; i < pieces.size(); ++i) {
    Box b = pieces[i].box;
    b.min_corner().x(b.min_corner().x() - tol);
    b.min_corner().y(b.min_corner().y() - tol);
    b.max_corner().x(b.max_corner().x() + tol);
    b.max_corner().y(b.max_corner().y() + tol);
    piece_boxes.emplace_back(b, i);
    if (free.tree.qbegin(bgi::intersects(b)) == free.tree.qend()) {
      const V2 p = pieces[i].v.front();
      side[i] = InFree(free, p, free.x_max) ? 1 : -1;
    }
  }
  const bgi::rtree<std::pair<Box, size_t>, bgi::rstar<16>> piece_tree(piece_boxes.begin(),
                                                                      piece_boxes.end());
  std::vector<std::pair<size_t, std::vector<size_t>>> free_edges;
  for (size_t e = 0; e < free.edges.size(); ++e) {
    std::vector<size_t> near;
    const Box eb = EdgeBox(free.edges[e].first, free.edges[e].second, tol);
    for (auto it = piece_tree.qbegin(bgi::intersects(eb)); it != piece_tree.qend(); ++it) {
      if (side[it->second] == 0) near.push_back(it->second);
    }
    if (!near.empty()) free_edges.emplace_back(e, std::move(near));
  }

  std::vector<size_t> all(pieces.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  const double covered =
      0.5 * UnionArea2(
                pieces, all, side, free, free_edges,
                [&](size_t i, std::vector<size_t>* near) {
                  for (auto it = piece_tree.qbegin(bgi::intersects(piece_boxes[i].first));
                       it != piece_tree.qend(); ++it) {
                    near->push_back(it->second);
                  }
                },
                tol);

  // Swept area: each footprint's area inside the free space, its pieces united on their own.
  std::vector<std::vector<size_t>> edges_of_piece(pieces.size());
  for (size_t f = 0; f < free_edges.size(); ++f) {
    for (size_t j : free_edges[f].second) edges_of_piece[j].push_back(f);
  }
  double swept = 0;
  for (size_t i = 0; i < pieces.size();) {
    size_t end = i;
    while (end < pieces.size() && pieces[end].footprint == pieces[i].footprint) ++end;
    std::vector<size_t> ids, near_edges;
    for (size_t k = i; k < end; ++k) {
      if (side[k] > 0) {
        const ConvexPiece& p = pieces[k];
        for (size_t v = 0; v < p.v.size(); ++v) {
          swept += 0.5 * Cross(p.v[v], p.v[(v + 1) % p.v.size()]);
        }
      } else if (side[k] == 0) {
        ids.push_back(k);
        near_edges.insert(near_edges.end(), edges_of_piece[k].begin(), edges_of_piece[k].end());
      }
    }
    if (!ids.empty()) {
      // Pieces of one footprint only abut, so those meeting the boundary can be measured apart
      // from the others.
      std::sort(near_edges.begin(), near_edges.end());
      near_edges.erase(std::unique(near_edges.begin(), near_edges.end()), near_edges.end());
      std::vector<std::pair<size_t, std::vector<size_t>>> own_edges;
      for (size_t f : near_edges) {
        std::vector<size_t> mine;
        for (size_t j : free_edges[f].second) {
          if (j >= i && j < end) mine.push_back(j);
        }
        own_edges.emplace_back(free_edges[f].first, std::move(mine));
      }
      swept += 0.5 * UnionArea2(
                         pieces, ids, side, free, own_edges,
                         [&](size_t, std::vector<size_t>* near) {
                           near->insert(near->end(), ids.begin(), ids.end());
                         },
                         tol);
    }
    i = end;
  }

  report.covered_area_m2 = std::clamp(covered, 0.0, report.free_area_m2);
  report.coverage_ratio = report.covered_area_m2 / report.free_area_m2;
  report.overlap_ratio =
      report.covered_area_m2 > 0
          ? std::max(0.0, swept - report.covered_area_m2) / report.covered_area_m2
          : 0;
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
