#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/control.h"

namespace furrow {

PathPoint PathCursor::Interpolate(int index, double t) const {
  const std::vector<PathSample>& path = *path_;
  const PathSample& a = path[index];
  const PathSample& b = path[index + 1];
  PathPoint p;
  const Vec2 chord = b.position - a.position;
  p.position = a.position + t * chord;
  // The piece's own start heading: b's heading mirrored about the chord (exact for lines and
  // arcs), since a's heading belongs to the previous segment when a is a kink.
  const double h_b = b.heading_rad;
  const double c = chord.squaredNorm() > 0 ? std::atan2(chord.y(), chord.x()) : h_b;
  const double h_a = c - WrapAngle(h_b - c);
  p.heading_rad = WrapAngle(h_a + t * WrapAngle(h_b - h_a));
  // The piece (index, index + 1) belongs to the segment of its far end.
  p.curvature_1pm = b.curvature_1pm;
  p.segment = b.segment;
  p.reverse = b.reverse;
  p.s_m = a.s_m + t * (b.s_m - a.s_m);
  p.speed_mps = a.speed_mps + t * (b.speed_mps - a.speed_mps);
  p.index = index;
  return p;
}

PathPoint PathCursor::Project(const Vec2& p, int from_index, double back_m, double ahead_m) const {
  const std::vector<PathSample>& path = *path_;
  const int last_piece = static_cast<int>(path.size()) - 2;
  int i = std::clamp(from_index, 0, last_piece);
  const double s0 = path[i].s_m;
  while (i > 0 && path[i].s_m > s0 - back_m) --i;
  int best = i;
  double best_t = 0, best_d2 = std::numeric_limits<double>::infinity();
  for (; i <= last_piece && path[i].s_m <= s0 + ahead_m; ++i) {
    const Vec2 a = path[i].position;
    const Vec2 ab = path[i + 1].position - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d2 = (a + t * ab - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
      best_t = t;
    }
  }
  return Interpolate(best, best_t);
}

PathPoint PathCursor::At(double s_m, int hint_index) const {
  const std::vector<PathSample>& path = *path_;
  const int last_piece = static_cast<int>(path.size()) - 2;
  const double s = std::clamp(s_m, path.front().s_m, path.back().s_m);
  int i = std::clamp(hint_index, 0, last_piece);
  while (i > 0 && path[i].s_m > s) --i;
  while (i < last_piece && path[i + 1].s_m < s) ++i;
  const double ds = path[i + 1].s_m - path[i].s_m;
  return Interpolate(i, ds > 0 ? std::clamp((s - path[i].s_m) / ds, 0.0, 1.0) : 0.0);
}

double LateralError(const PathPoint& ref, const Vec2& p) {
  const Vec2 d = p - ref.position;
  return -std::sin(ref.heading_rad) * d.x() + std::cos(ref.heading_rad) * d.y();
}

}  // namespace furrow
