#include "clearance.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace furrow {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

Clearance::Clearance(const MultiPolygon& free_space) : free_space_(bgx::ToBg(free_space)) {
  std::vector<Value> segments;
  auto add_ring = [&segments](const Ring& ring) {
    for (size_t i = 0, n = ring.size(); i < n; ++i) {
      segments.emplace_back(bgx::ToBg(ring[i]), bgx::ToBg(ring[(i + 1) % n]));
    }
  };
  for (const Polygon& poly : free_space) {
    add_ring(poly.outer);
    for (const Ring& hole : poly.holes) add_ring(hole);
  }
  walls_ = decltype(walls_)(segments.begin(), segments.end());  // packing construction
}

double Clearance::Distance(const Vec2& p) const {
  const bgx::Point q = bgx::ToBg(p);
  double best = std::numeric_limits<double>::max();
  for (auto it = walls_.qbegin(bgi::nearest(q, 1)); it != walls_.qend(); ++it) {
    best = std::min(best, bg::distance(q, *it));
  }
  return best;
}

std::vector<std::pair<double, double>> Clearance::ForbiddenOnRow(double y, double x0, double x1,
                                                                 double radius_m) const {
  std::vector<std::pair<double, double>> out;
  const bgx::Box box({x0, y - radius_m}, {x1, y + radius_m});
  std::vector<Value> near;
  walls_.query(bgi::intersects(box), std::back_inserter(near));
  const double r2 = radius_m * radius_m;
  for (const Value& s : near) {
    const Vec2 p = bgx::FromBg(s.first), q = bgx::FromBg(s.second);
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    auto extend = [&lo, &hi](double a, double b) {
      if (a < b) {
        lo = std::min(lo, a);
        hi = std::max(hi, b);
      }
    };
    // The capsule around the segment is convex, so its slice is one interval: the union of the
    // slices of the two end discs and of the swept body.
    for (const Vec2& c : {p, q}) {
      const double dy = y - c.y();
      if (dy * dy < r2) {
        const double half = std::sqrt(r2 - dy * dy);
        extend(c.x() - half, c.x() + half);
      }
    }
    const Vec2 d = q - p;
    const double len = d.norm();
    if (len > 1e-12) {
      const Vec2 u = d / len;
      const Vec2 n(-u.y(), u.x());
      // |n . (X - p)| < r and 0 <= u . (X - p) <= len, with X = (x, y).
      double a = -std::numeric_limits<double>::max(), b = -a;
      auto clip = [&a, &b, y, &p](const Vec2& dir, double lo_v, double hi_v) {
        const double k = dir.x();
        const double c0 = dir.y() * (y - p.y()) - dir.x() * p.x();
        if (std::abs(k) < 1e-12) {
          if (c0 < lo_v || c0 > hi_v) b = a - 1;  // empty
          return;
        }
        double t0 = (lo_v - c0) / k, t1 = (hi_v - c0) / k;
        if (t0 > t1) std::swap(t0, t1);
        a = std::max(a, t0);
        b = std::min(b, t1);
      };
      clip(n, -radius_m, radius_m);
      clip(u, 0, len);
      extend(a, b);
    }
    if (lo < hi) out.emplace_back(lo, hi);
  }
  return out;
}

double Clearance::SegmentDistance(const Vec2& a, const Vec2& b, double radius_m) const {
  const bgx::SegmentBg seg(bgx::ToBg(a), bgx::ToBg(b));
  const bgx::Box box({std::min(a.x(), b.x()) - radius_m, std::min(a.y(), b.y()) - radius_m},
                     {std::max(a.x(), b.x()) + radius_m, std::max(a.y(), b.y()) + radius_m});
  double best = radius_m;
  for (auto it = walls_.qbegin(bgi::intersects(box)); it != walls_.qend(); ++it) {
    best = std::min(best, bg::distance(seg, *it));
  }
  return best;
}

bool Clearance::Inside(const Vec2& p) const {
  return bg::covered_by(bgx::ToBg(p), free_space_);
}

}  // namespace furrow
