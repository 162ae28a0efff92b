// Transit planning in the configuration space C (free space eroded by the robot's clearance).
//
// C is built once with a Boost.Geometry negative buffer. Shortest paths in a polygonal domain
// bend only at reflex vertices of C, so those are the graph nodes; A* evaluates visibility
// lazily (an edge is tested only when it is popped from the open list) and prunes edges that
// cannot be part of a taut path (tangent at both ends, turning around the obstacle).
#include "engine/transit.h"

#include <algorithm>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <queue>
#include <sstream>
#include <utility>

#include "bg.h"

namespace furrow {
namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using bgx::Point;
using bgx::SegmentBg;
using EdgeValue = std::pair<SegmentBg, int>;  // boundary segment, index into Impl::edges
using EdgeTree = bgi::rtree<EdgeValue, bgi::rstar<16>>;

constexpr int kMinPointsPerCircle = 36;
constexpr int kMaxPointsPerCircle = 720;

double Cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Like bg::strategy::buffer::join_round, but the arc is approximated by its CIRCUMSCRIBED
// polygon (vertices at r / cos(step / 2), every edge tangent to the true circle) instead of the
// inscribed one. With inscribed chords a path hugging the arc would come closer than the
// clearance to the obstacle corner by up to r (1 - cos(5 deg)), ~2 mm at r = 0.5 m; with
// circumscribed edges every point of C keeps the full buffer distance. Create picks the step
// small enough that the polygon's vertices stay within the tolerance of the true arc too.
class JoinRoundOutside {
 public:
  explicit JoinRoundOutside(std::size_t points_per_circle)
      : points_per_circle_(points_per_circle) {}

  template <typename P, typename DistanceType, typename RangeOut>
  bool apply(const P& /*ip*/, const P& vertex, const P& perp1, const P& perp2,
             const DistanceType& buffer_distance, RangeOut& range_out) const {
    if (bg::equals(perp1, perp2)) return false;
    const double two_pi = 2 * M_PI;
    const double bd = std::abs(static_cast<double>(buffer_distance));
    const double vx = bg::get<0>(vertex), vy = bg::get<1>(vertex);
    const double angle1 = std::atan2(bg::get<1>(perp1) - vy, bg::get<0>(perp1) - vx);
    double angle2 = std::atan2(bg::get<1>(perp2) - vy, bg::get<0>(perp2) - vx);
    while (angle2 > angle1) angle2 -= two_pi;
    const double angle_diff = angle1 - angle2;
    const std::size_t n = std::max<std::size_t>(
        static_cast<std::size_t>(std::ceil(points_per_circle_ * angle_diff / two_pi)), 1);
    const double step = angle_diff / static_cast<double>(n);
    const double radius = bd / std::cos(step / 2);
    range_out.push_back(perp1);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = angle1 - (static_cast<double>(i) + 0.5) * step;
      P p;
      bg::set<0>(p, vx + radius * std::cos(a));
      bg::set<1>(p, vy + radius * std::sin(a));
      range_out.push_back(p);
    }
    range_out.push_back(perp2);
    return true;
  }

  template <typename NumericType>
  NumericType max_distance(const NumericType& distance) const {
    return distance / std::cos(M_PI / static_cast<double>(points_per_circle_));
  }

 private:
  std::size_t points_per_circle_;
};

struct Edge {
  Vec2 a, b;
  int component = 0;  // index of the polygon of C the edge belongs to
};

// A reflex vertex of C with its ring neighbours (C's interior lies on their left).
struct Node {
  Vec2 pos, prev, next;
  int component = 0;
};

}  // namespace

struct TransitPlanner::Impl {
  MultiPolygon config_space;
  std::vector<Edge> edges;
  EdgeTree tree;
  std::vector<Node> nodes;
  double tolerance_m = 1e-3;
  double eps_m = 1e-9;  // numerical zero for orientation tests, scaled to the field's extent
  double max_x = 0;
  // Per node v, lazily: the nodes w of v's component such that the line from v to w is tangent
  // at w (WedgeSide(nodes[v].pos, w) != 2), ascending. Only those can follow v on a shortest
  // path; the list saves Search a pass over all nodes for every expanded node.
  mutable std::vector<std::vector<int>> tangent_from;
  mutable std::unique_ptr<std::once_flag[]> tangent_once;
  // Per node: its position and prev - pos, next - pos (as WedgeSide computes them), packed.
  // Per component of C, its nodes ascending: index, position and prev - pos, next - pos (as
  // WedgeSide computes them), packed for TangentFrom.
  struct ComponentGeom {
    std::vector<int> index;
    std::vector<double> x, y, px, py, nx, ny;
  };
  std::vector<ComponentGeom> component_geom;

  // Side (+1 left, -1 right, 0 undecided) of node w's obstacle wedge seen along the line x->w;
  // 2 when the wedge straddles the line (the line is not tangent at w).
  int WedgeSide(const Vec2& x, int w) const;
  const std::vector<int>& TangentFrom(int v) const;

  // Component of C containing p (or within tolerance of it), or -1. `inside` (optional) tells
  // whether p is in C proper rather than only within the tolerance of it.
  int Locate(const Vec2& p, bool* inside = nullptr) const;
  int CrossingComponent(const Vec2& p) const;
  bool Near(const Vec2& p) const { return Locate(p) >= 0; }
  // Visibility without the endpoint tests (the caller knows both ends are in C).
  bool SegmentInside(const Vec2& a, const Vec2& b) const;
  StatusOr<std::vector<Vec2>> Search(const Vec2& from, bool from_inside, const Vec2& to,
                                     bool to_inside, int component) const;
};

int TransitPlanner::Impl::Locate(const Vec2& p, bool* inside) const {
  const int component = CrossingComponent(p);
  if (inside != nullptr) *inside = component >= 0;
  if (component >= 0) return component;
  // Within tolerance of the boundary: counts as inside (swath ends touch the walls).
  const double tol = tolerance_m;
  const bgx::Box near_box(Point(p.x() - tol, p.y() - tol), Point(p.x() + tol, p.y() + tol));
  std::vector<EdgeValue> hits;
  tree.query(bgi::intersects(near_box), std::back_inserter(hits));
  for (const auto& h : hits) {
    const Edge& e = edges[h.second];
    const Vec2 d = e.b - e.a;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - e.a).dot(d) / len2, 0.0, 1.0) : 0.0;
    if ((e.a + t * d - p).norm() <= tol) return e.component;
  }
  return -1;
}

int TransitPlanner::Impl::CrossingComponent(const Vec2& p) const {
  // Crossing number along a ray to +X, counted per component (half-open rule on y).
  std::vector<EdgeValue> hits;
  const bgx::Box ray(Point(p.x(), p.y() - eps_m), Point(max_x + 1, p.y() + eps_m));
  tree.query(bgi::intersects(ray), std::back_inserter(hits));
  std::vector<int> crossing_components;
  for (const auto& h : hits) {
    const Edge& e = edges[h.second];
    if ((e.a.y() > p.y()) == (e.b.y() > p.y())) continue;
    const double x = e.a.x() + (p.y() - e.a.y()) * (e.b.x() - e.a.x()) / (e.b.y() - e.a.y());
    if (x > p.x()) crossing_components.push_back(e.component);
  }
  std::sort(crossing_components.begin(), crossing_components.end());
  for (size_t i = 0; i < crossing_components.size();) {
    size_t j = i;
    while (j < crossing_components.size() && crossing_components[j] == crossing_components[i]) ++j;
    if ((j - i) % 2 == 1) return crossing_components[i];
    i = j;
  }
  return -1;
}

bool TransitPlanner::Impl::SegmentInside(const Vec2& a, const Vec2& b) const {
  const double tol = tolerance_m;
  const Vec2 ab = b - a;
  const double len = ab.norm();
  if (len <= tol) return true;
  std::vector<EdgeValue> hits;
  tree.query(bgi::intersects(SegmentBg(bgx::ToBg(a), bgx::ToBg(b))), std::back_inserter(hits));
  // Parameters along a-b where the segment meets the boundary. Between two successive ones the
  // segment does not meet the boundary, so one sample decides the whole piece.
  std::vector<double> events = {0.0, 1.0};
  for (const auto& h : hits) {
    const Edge& e = edges[h.second];
    const Vec2 pq = e.b - e.a;
    const double pq_len = pq.norm();
    if (pq_len <= 0) continue;
    const double dp = Cross(ab, e.a - a) / len;  // signed distances to the other's line
    const double dq = Cross(ab, e.b - a) / len;
    const double da = Cross(pq, a - e.a) / pq_len;
    const double db = Cross(pq, b - e.a) / pq_len;
    const bool edge_straddles = std::abs(dp) > tol && std::abs(dq) > tol && (dp > 0) != (dq > 0);
    const bool seg_straddles = std::abs(da) > tol && std::abs(db) > tol && (da > 0) != (db > 0);
    // A crossing strictly inside both segments (away from their ends by more than the
    // tolerance) always leaves C.
    if (edge_straddles && seg_straddles) return false;
    // Otherwise a touch (at a vertex, along an edge, or at a query point on the border).
    const double denom = Cross(ab, pq);
    if (std::abs(denom) > 1e-12 * len * pq_len) {
      events.push_back(std::clamp(Cross(e.a - a, pq) / denom, 0.0, 1.0));
    }
    if (std::abs(dp) <= tol)
      events.push_back(std::clamp((e.a - a).dot(ab) / (len * len), 0.0, 1.0));
    if (std::abs(dq) <= tol)
      events.push_back(std::clamp((e.b - a).dot(ab) / (len * len), 0.0, 1.0));
  }
  std::sort(events.begin(), events.end());
  for (size_t i = 0; i + 1 < events.size(); ++i) {
    const double t0 = events[i], t1 = events[i + 1];
    if ((t1 - t0) * len < tol) continue;  // too short to leave C by more than the tolerance
    if (!Near(a + 0.5 * (t0 + t1) * ab)) return false;
  }
  return true;
}

int TransitPlanner::Impl::WedgeSide(const Vec2& x, int w) const {
  const double eps = eps_m;
  const Node& node = nodes[w];
  const Vec2 d = node.pos - x;
  // Fast path, with the same answer: when both cross products are clearly away from the
  // threshold eps * len, their signs decide without the square root and the divisions.
  const double len2 = d.squaredNorm();
  const double thr2 = eps * eps * len2 * (1 + 1e-6);
  if (len2 > 4 * eps * eps) {
    const double cp = Cross(d, node.prev - node.pos);
    const double cn = Cross(d, node.next - node.pos);
    if (cp * cp > thr2 && cn * cn > thr2) {
      if ((cp > 0) != (cn > 0)) return 2;
      return cp > 0 ? 1 : -1;
    }
  }
  const double len = d.norm();
  if (len <= eps) return 0;
  const double sp = Cross(d, node.prev - node.pos) / len;
  const double sn = Cross(d, node.next - node.pos) / len;
  const int a = sp > eps ? 1 : (sp < -eps ? -1 : 0);
  const int b = sn > eps ? 1 : (sn < -eps ? -1 : 0);
  if (a != 0 && b != 0 && a != b) return 2;
  return a != 0 ? a : b;
}

const std::vector<int>& TransitPlanner::Impl::TangentFrom(int v) const {
  std::call_once(tangent_once[v], [&] {
    const double eps = eps_m;
    const Vec2& pv = nodes[v].pos;
    std::vector<int>& out = tangent_from[v];
    // WedgeSide(pv, w) != 2 over the component's nodes, its fast path inlined on packed data.
    const ComponentGeom& cg = component_geom[nodes[v].component];
    const double eps2 = eps * eps;
    for (size_t k = 0; k < cg.index.size(); ++k) {
      const double dx = cg.x[k] - pv.x(), dy = cg.y[k] - pv.y();
      const double len2 = dx * dx + dy * dy;
      const double thr2 = eps2 * len2 * (1 + 1e-6);
      const double cp = dx * cg.py[k] - dy * cg.px[k];
      const double cn = dx * cg.ny[k] - dy * cg.nx[k];
      if (len2 > 4 * eps2 && cp * cp > thr2 && cn * cn > thr2) {
        if ((cp > 0) == (cn > 0)) out.push_back(cg.index[k]);
      } else if (WedgeSide(pv, cg.index[k]) != 2) {
        out.push_back(cg.index[k]);
      }
    }
    out.shrink_to_fit();
  });
  return tangent_from[v];
}

namespace {

struct OpenEntry {
  double f, g;
  int to, from;
  bool operator>(const OpenEntry& o) const {
    if (f != o.f) return f > o.f;
    return g < o.g;  // prefer deeper entries on ties: they reach the goal sooner
  }
};

}  // namespace

StatusOr<std::vector<Vec2>> TransitPlanner::Impl::Search(const Vec2& from, bool from_inside,
                                                         const Vec2& to, bool to_inside,
                                                         int component) const {
  const int n = static_cast<int>(nodes.size());
  const int source = n, target = n + 1;
  auto pos = [&](int i) -> const Vec2& {
    return i == source ? from : (i == target ? to : nodes[i].pos);
  };
  const double eps = eps_m;
  auto wedge_side = [&](const Vec2& x, int w) { return WedgeSide(x, w); };

  std::vector<double> g(n + 2, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n + 2, -1);
  std::vector<char> closed(n + 2, 0);
  std::priority_queue<OpenEntry, std::vector<OpenEntry>, std::greater<OpenEntry>> open;
  open.push({(to - from).norm(), 0.0, source, -1});

  while (!open.empty()) {
    const OpenEntry e = open.top();
    open.pop();
    if (closed[e.to]) continue;
    if (e.from >= 0 && !SegmentInside(pos(e.from), pos(e.to))) continue;
    closed[e.to] = 1;
    g[e.to] = e.g;
    parent[e.to] = e.from;
    if (e.to == target) break;

    const int v = e.to;
    const Vec2& pv = pos(v);
    // Which way the path must turn at v to wrap around v's obstacle (taut-string condition).
    int side = 0;
    Vec2 incoming = Vec2::Zero();
    if (v != source) {
      side = wedge_side(pos(parent[v]), v);
      if (side == 2) side = 0;  // reached straight from a query point just outside C
      incoming = pv - pos(parent[v]);
    }
    auto taut_at_v = [&](const Vec2& pw) {
      if (v == source || side == 0) return true;
      const Vec2 out = pw - pv;
      const double out_len = out.norm();
      if (out_len <= eps) return false;
      if (side * Cross(incoming, out) / incoming.norm() < -eps) return false;
      const Node& node = nodes[v];
      return side * Cross(out, node.prev - pv) / out_len >= -eps &&
             side * Cross(out, node.next - pv) / out_len >= -eps;
    };
    // A query point just outside C (within the tolerance) sees the nodes next to it only
    // through C's border, at no tangent: the pruning rules would cut it off, so skip them there.
    if (!closed[target] && (!to_inside || taut_at_v(to))) {
      const double gw = e.g + (to - pv).norm();
      open.push({gw, gw, target, v});
    }
    if (v == source) {
      for (int w = 0; w < n; ++w) {
        if (closed[w] || nodes[w].component != component) continue;
        const Vec2& pw = nodes[w].pos;
        if (from_inside) {
          if (wedge_side(pv, w) == 2)
            continue;  // not tangent at w: never a bend of a shortest path
        }
        const double gw = e.g + (pw - pv).norm();
        open.push({gw + (to - pw).norm(), gw, w, v});
      }
    } else {
      // Same candidates, in the same order, as testing every node of the component.
      for (const int w : TangentFrom(v)) {
        if (closed[w]) continue;
        const Vec2& pw = nodes[w].pos;
        if (!taut_at_v(pw)) continue;
        const double gw = e.g + (pw - pv).norm();
        open.push({gw + (to - pw).norm(), gw, w, v});
      }
    }
  }
  if (!closed[target]) {
    return Status::NotFound("no transit path from " + FormatPoint(from) + " to " + FormatPoint(to) +
                            " inside the configuration space");
  }
  std::vector<Vec2> path;
  for (int i = target; i >= 0; i = parent[i]) path.push_back(pos(i));
  std::reverse(path.begin(), path.end());
  return path;
}

StatusOr<TransitPlanner> TransitPlanner::Create(const MultiPolygon& free_space, double clearance_m,
                                                double tolerance_m) {
  if (!std::isfinite(clearance_m) || clearance_m < 0) {
    return Status::InvalidArgument("transit clearance must be a finite non-negative distance");
  }
  if (!std::isfinite(tolerance_m) || tolerance_m < 0) {
    return Status::InvalidArgument("transit tolerance must be a finite non-negative distance");
  }
  for (const auto& poly : free_space) {
    if (poly.outer.size() < 3) {
      return Status::InvalidArgument("free space polygon has fewer than 3 vertices");
    }
    for (const auto& hole : poly.holes) {
      if (hole.size() < 3)
        return Status::InvalidArgument("free space hole has fewer than 3 vertices");
    }
  }

  auto impl = std::make_shared<Impl>();
  impl->tolerance_m = tolerance_m;
  bgx::MultiPolygon in = bgx::ToBg(free_space);
  bgx::MultiPolygon c;
  // Erode by clearance minus half the tolerance so that points exactly at the clearance from a
  // wall lie inside C rather than on its numerically fuzzy border, while paths hugging C's
  // border still keep the clearance within the tolerance.
  const double erosion_m = clearance_m - 0.5 * tolerance_m;
  if (erosion_m > 0) {
    // Arc step such that the circumscribed vertices (erosion / cos(step / 2)) lie within half the
    // tolerance beyond the clearance: a point at exactly the clearance from an obstacle corner
    // is then still within the tolerance of C.
    const double cos_half_step = erosion_m / (clearance_m + 0.5 * tolerance_m);
    const double step_rad = 2 * std::acos(std::min(cos_half_step, 1.0));
    const int points_per_circle =
        step_rad > 0
            ? static_cast<int>(std::clamp(std::ceil(2 * M_PI / step_rad),
                                          double{kMinPointsPerCircle}, double{kMaxPointsPerCircle}))
            : kMaxPointsPerCircle;
    bg::buffer(in, c, bg::strategy::buffer::distance_symmetric<double>(-erosion_m),
               bg::strategy::buffer::side_straight(), JoinRoundOutside(points_per_circle),
               bg::strategy::buffer::end_flat(), bg::strategy::buffer::point_square());
  } else {
    c = in;
  }
  bg::unique(c);  // drop repeated vertices: they would make zero-length edges
  impl->config_space = bgx::FromBg(c);

  double extent = 1;
  impl->max_x = -std::numeric_limits<double>::infinity();
  std::vector<EdgeValue> values;
  auto add_ring = [&](const Ring& ring, int component) {
    const size_t m = ring.size();
    for (size_t i = 0; i < m; ++i) {
      const Vec2& p = ring[i];
      const Vec2& q = ring[(i + 1) % m];
      if (p == q) continue;
      values.emplace_back(SegmentBg(bgx::ToBg(p), bgx::ToBg(q)),
                          static_cast<int>(impl->edges.size()));
      impl->edges.push_back({p, q, component});
      extent = std::max({extent, std::abs(p.x()), std::abs(p.y())});
      impl->max_x = std::max(impl->max_x, p.x());
      // Reflex (right turn with the interior on the left): a possible bend of a shortest path.
      const Vec2& prev = ring[(i + m - 1) % m];
      if (Cross(p - prev, q - p) < 0) impl->nodes.push_back({p, prev, q, component});
    }
  };
  for (size_t k = 0; k < impl->config_space.size(); ++k) {
    const Polygon& poly = impl->config_space[k];
    add_ring(poly.outer, static_cast<int>(k));
    for (const auto& hole : poly.holes) add_ring(hole, static_cast<int>(k));
  }
  impl->eps_m = 1e-9 * extent;
  impl->tangent_from.resize(impl->nodes.size());
  impl->component_geom.resize(impl->config_space.size());
  for (size_t i = 0; i < impl->nodes.size(); ++i) {
    const Node& node = impl->nodes[i];
    const Vec2 ep = node.prev - node.pos, en = node.next - node.pos;
    Impl::ComponentGeom& cg = impl->component_geom[node.component];
    cg.index.push_back(static_cast<int>(i));
    cg.x.push_back(node.pos.x());
    cg.y.push_back(node.pos.y());
    cg.px.push_back(ep.x());
    cg.py.push_back(ep.y());
    cg.nx.push_back(en.x());
    cg.ny.push_back(en.y());
  }
  impl->tangent_once = std::make_unique<std::once_flag[]>(impl->nodes.size());
  impl->tree = EdgeTree(values.begin(), values.end());  // packed: best query performance
  TransitPlanner planner;
  planner.impl_ = std::move(impl);
  return planner;
}

StatusOr<std::vector<Vec2>> TransitPlanner::ShortestPath(const Vec2& from, const Vec2& to) const {
  if (!impl_)
    return Status::NotFound("transit planner not initialised (use TransitPlanner::Create)");
  bool from_inside = false, to_inside = false;
  const int from_component = impl_->Locate(from, &from_inside);
  if (from_component < 0) {
    return Status::NotFound("transit start " + FormatPoint(from) +
                            " is outside the configuration space (closer than the robot's "
                            "clearance to a wall or obstacle)");
  }
  const int to_component = impl_->Locate(to, &to_inside);
  if (to_component < 0) {
    return Status::NotFound("transit goal " + FormatPoint(to) +
                            " is outside the configuration space (closer than the robot's "
                            "clearance to a wall or obstacle)");
  }
  if (impl_->SegmentInside(from, to)) return std::vector<Vec2>{from, to};
  if (from_component != to_component) {
    return Status::NotFound("transit start " + FormatPoint(from) + " and goal " + FormatPoint(to) +
                            " lie in parts of the configuration space that do not connect");
  }
  return impl_->Search(from, from_inside, to, to_inside, from_component);
}

bool TransitPlanner::Visible(const Vec2& a, const Vec2& b) const {
  return impl_ && impl_->Near(a) && impl_->Near(b) && impl_->SegmentInside(a, b);
}

std::size_t TransitPlanner::graph_nodes() const {
  return impl_ ? impl_->nodes.size() : 0;
}

const MultiPolygon& TransitPlanner::config_space() const {
  static const MultiPolygon kEmpty;
  return impl_ ? impl_->config_space : kEmpty;
}

}  // namespace furrow
