#include "swaths.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

namespace furrow {

namespace {

constexpr double kMinRowLength = 1e-3;
constexpr double kTangencySlack = 0.5e-3;  // half of the 1 mm tangency tolerance

// Maps the local U-turn frame (start at the origin heading +X, end at (0, d) heading -X) into the
// sweep frame: mirrored in X for turns on the left wall, in Y for rows worked downwards.
struct TurnFrame {
  double x, y;  // where the turn starts
  double sx, sy;
  Vec2 Map(const Vec2& local) const { return {x + sx * local.x(), y + sy * local.y()}; }
  Segment Arc(int cell, const Vec2& center, double radius, double start_angle, double sweep) const {
    const double mapped = std::atan2(sy * std::sin(start_angle), sx * std::cos(start_angle));
    return Segment::Arc(SegmentType::kTurn, cell, Map(center), radius, mapped, sweep * sx * sy);
  }
};

// Bulb turn geometry for spacing d below twice the radius R: two small arcs turning away from
// the next row and one large arc around a centre ahead of the rows.
struct Bulb {
  double c, beta;
  Bulb(double d, double radius) {
    const double k = d / 2 + radius;
    c = std::sqrt(std::max(0.0, 4 * radius * radius - k * k));
    beta = std::atan2(k, c);
  }
};

}  // namespace

std::vector<Segment> Reversed(const std::vector<Segment>& segments) {
  std::vector<Segment> out;
  out.reserve(segments.size());
  for (auto it = segments.rbegin(); it != segments.rend(); ++it) {
    Segment s = *it;
    std::swap(s.start, s.end);
    s.sweep_rad = -s.sweep_rad;
    out.push_back(s);
  }
  return out;
}

CellPlanner::CellPlanner(const Clearance& clearance, const TransitPlanner& transit,
                         const PlanParams& params)
    : clearance_(clearance),
      transit_(transit),
      width_m_(params.swath_width_m),
      clearance_m_(params.robot.width_m / 2 - kTangencySlack),
      radius_m_(params.robot.min_turn_radius_m),
      headlands_(params.headlands) {}

CellPlanner::Span CellPlanner::FreeSpan(const SweepCell& cell, double y, double clearance_m) const {
  Span span;
  span.y = y;
  const double xl = cell.XLeftAt(y), xr = cell.XRightAt(y);
  if (xr - xl < kMinRowLength) return span;
  auto forbidden = clearance_.ForbiddenOnRow(y, xl - clearance_m, xr + clearance_m, clearance_m);
  std::sort(forbidden.begin(), forbidden.end());
  // Free pieces of [xl, xr] between the forbidden intervals; keep the longest.
  double cursor = xl;
  auto consider = [&span](double a, double b) {
    if (b - a > kMinRowLength && (!span.ok || b - a > span.hi - span.lo)) {
      span.lo = a;
      span.hi = b;
      span.ok = true;
    }
  };
  for (const auto& [a, b] : forbidden) {
    if (a > cursor) consider(cursor, std::min(a, xr));
    cursor = std::max(cursor, b);
    if (cursor >= xr) break;
  }
  if (cursor < xr) consider(cursor, xr);
  return span;
}

bool CellPlanner::FitTurn(const Span& from, const Span& to, int side, double* x_turn) const {
  const double d = std::abs(to.y - from.y);
  const double sy = to.y > from.y ? 1 : -1;
  const double sx = side;
  // Points of the turn (local frame) and the clearance each needs: a full disc around an arc's
  // centre covers the arc and its footprint.
  std::vector<std::pair<Vec2, double>> checks;
  if (d >= 2 * radius_m_ - 1e-9) {
    checks.push_back({Vec2(0, d / 2), d / 2 + clearance_m_});
  } else {
    const Bulb bulb(d, radius_m_);
    checks.push_back({Vec2(bulb.c, d / 2), radius_m_ + clearance_m_});
    for (double t : {0.25, 0.5, 0.75, 1.0}) {
      const double a = M_PI / 2 - t * (M_PI / 2 - bulb.beta);
      const Vec2 p1 = Vec2(0, -radius_m_) + radius_m_ * Vec2(std::cos(a), std::sin(a));
      checks.push_back({p1, clearance_m_});
      checks.push_back({Vec2(p1.x(), d - p1.y()), clearance_m_});
    }
  }
  double x = side > 0 ? std::min(from.hi, to.hi) : std::max(from.lo, to.lo);
  const double limit = side > 0 ? std::max(from.lo, to.lo) : std::min(from.hi, to.hi);
  for (int iter = 0; iter < 200; ++iter) {
    double worst = 0;
    for (const auto& [local, need] : checks) {
      const Vec2 p(x + sx * local.x(), from.y + sy * local.y());
      worst = std::max(worst, need - clearance_.Distance(p));
    }
    if (worst <= 0) {
      *x_turn = x;
      return side > 0 ? x > limit + kMinRowLength : x < limit - kMinRowLength;
    }
    // Moving the turn by delta changes every distance by at most delta: this step is safe.
    x -= sx * (worst + 1e-7);
    if (side > 0 ? x <= limit : x >= limit) return false;
  }
  return false;
}

std::vector<Segment> CellPlanner::TurnSegments(const Span& from, const Span& to, int side,
                                               double x_turn, int cell) const {
  const double d = std::abs(to.y - from.y);
  const TurnFrame frame{x_turn, from.y, static_cast<double>(side), to.y > from.y ? 1.0 : -1.0};
  if (d >= 2 * radius_m_ - 1e-9) {
    return {frame.Arc(cell, Vec2(0, d / 2), d / 2, -M_PI / 2, M_PI)};
  }
  const Bulb b(d, radius_m_);
  const double small = M_PI / 2 - b.beta;
  return {frame.Arc(cell, Vec2(0, -radius_m_), radius_m_, M_PI / 2, -small),
          frame.Arc(cell, Vec2(b.c, d / 2), radius_m_, b.beta - M_PI, 2 * M_PI - 2 * b.beta),
          frame.Arc(cell, Vec2(0, d + radius_m_), radius_m_, -b.beta, -small)};
}

StatusOr<double> CellPlanner::AppendTransit(const Vec2& a, const Vec2& b, int cell,
                                            std::vector<Segment>* out) const {
  if ((b - a).norm() < 1e-9) return 0.0;
  StatusOr<std::vector<Vec2>> path = transit_.ShortestPath(a, b);
  if (!path.ok()) return path.status();
  double length = 0;
  for (size_t i = 1; i < path->size(); ++i) {
    out->push_back(Segment::Line(SegmentType::kTransit, cell, (*path)[i - 1], (*path)[i]));
    length += out->back().length_m;
  }
  return length;
}

std::vector<std::vector<Vec2>> CellPlanner::Headland(const SweepCell& cell, double y0, double y1,
                                                     int side, double offset_m) const {
  // Sample the border at `offset_m` from the wall, refine where a chord cuts a corner, then
  // merge chords that stay within 1 cm of the samples.
  const double step = std::clamp(width_m_ / 2, 0.05, 1.0);
  const int n = std::max(1, static_cast<int>(std::ceil((y1 - y0) / step)));
  auto border = [&](double y, Vec2* p) {
    const Span s = FreeSpan(cell, y, offset_m);
    if (!s.ok) return false;
    *p = Vec2(side > 0 ? s.hi : s.lo, y);
    return true;
  };
  auto clear = [&](const Vec2& a, const Vec2& b) {
    return clearance_.SegmentDistance(a, b, offset_m) >= offset_m - 1e-4;
  };
  // Start on the cell's bottom and top lines where they are cut lines (nothing blocks them),
  // so that the corners next to the neighbouring cells are covered too.
  Vec2 probe;
  if (border(cell.y_bottom, &probe)) y0 = cell.y_bottom;
  if (border(cell.y_top, &probe)) y1 = cell.y_top;
  std::vector<std::vector<Vec2>> pieces(1);
  std::function<void(const Vec2&, const Vec2&, int)> refine = [&](const Vec2& a, const Vec2& b,
                                                                  int depth) {
    if (clear(a, b)) {
      pieces.back().push_back(b);
      return;
    }
    Vec2 mid;
    if (depth < 6 && border(0.5 * (a.y() + b.y()), &mid)) {
      refine(a, mid, depth + 1);
      refine(mid, b, depth + 1);
      return;
    }
    pieces.emplace_back();  // no way through: the headland breaks here
    pieces.back().push_back(b);
  };
  Vec2 prev;
  bool have_prev = false;
  for (int i = 0; i <= n; ++i) {
    Vec2 p;
    if (!border(y0 + (y1 - y0) * i / n, &p)) {
      if (!pieces.back().empty()) pieces.emplace_back();
      have_prev = false;
      continue;
    }
    if (!have_prev) {
      pieces.back().push_back(p);
    } else {
      refine(prev, p, 0);
    }
    prev = p;
    have_prev = true;
  }
  std::vector<std::vector<Vec2>> out;
  for (const auto& piece : pieces) {
    if (piece.size() < 2) continue;
    std::vector<Vec2> simple{piece.front()};
    size_t i = 0;
    while (i + 1 < piece.size()) {
      size_t best = i + 1;
      for (size_t j = i + 2; j < piece.size(); ++j) {
        const Vec2 a = piece[i], b = piece[j];
        const Vec2 u = (b - a).normalized();
        bool close = true;
        for (size_t k = i + 1; k < j && close; ++k) {
          const Vec2 v = piece[k] - a;
          close = std::abs(u.x() * v.y() - u.y() * v.x()) <= 0.01;
        }
        if (!close || !clear(a, b)) break;
        best = j;
      }
      simple.push_back(piece[best]);
      i = best;
    }
    double length = 0;
    for (size_t k = 1; k < simple.size(); ++k) length += (simple[k] - simple[k - 1]).norm();
    if (length >= width_m_ / 2) out.push_back(std::move(simple));
  }
  return out;
}

double CellPlanner::TurnReach() const {
  const double d = width_m_;
  if (d >= 2 * radius_m_ - 1e-9) return d / 2 + clearance_m_ + kTangencySlack;
  return Bulb(d, radius_m_).c + radius_m_ + clearance_m_ + kTangencySlack;
}

StatusOr<std::vector<CellPattern>> CellPlanner::Patterns(const SweepCell& cell) const {
  // Row heights, bottom to top.
  const double margin = std::max(width_m_ / 2, clearance_m_ + kTangencySlack);
  const double height = cell.y_top - cell.y_bottom;
  std::vector<double> ys;
  if (height <= 2 * margin + 1e-9) {
    ys.push_back(cell.y_bottom + height / 2);
  } else {
    const int n = static_cast<int>(std::ceil((height - 2 * margin) / width_m_ - 1e-9)) + 1;
    const double spacing = (height - 2 * margin) / (n - 1);
    for (int k = 0; k < n; ++k) ys.push_back(cell.y_bottom + margin + k * spacing);
  }
  std::vector<Span> rows;
  for (double y : ys) {
    const Span s = FreeSpan(cell, y, clearance_m_);
    if (s.ok) rows.push_back(s);
  }
  if (rows.empty()) return std::vector<CellPattern>{};

  // Headland passes per wall ([0] left, [1] right), enough to cover what the turns reach.
  std::vector<std::vector<std::vector<Vec2>>> headlands[2];
  if (headlands_ && rows.size() > 1) {
    const double band = 2 * (clearance_m_ + kTangencySlack);
    const int passes = std::max(1, static_cast<int>(std::ceil(TurnReach() / band - 1e-6)));
    for (int side : {-1, 1}) {
      for (int i = 0; i < passes; ++i) {
        headlands[side > 0 ? 1 : 0].push_back(
            Headland(cell, rows.front().y, rows.back().y, side, clearance_m_ + i * band));
      }
    }
  }

  // Turn positions between rows k and k+1 on each side, shared by all start corners.
  std::map<std::pair<size_t, int>, std::pair<bool, double>> turn_cache;
  auto turn_at = [&](size_t lower, int side) {
    auto key = std::make_pair(lower, side);
    auto it = turn_cache.find(key);
    if (it == turn_cache.end()) {
      double x = 0;
      const bool ok = FitTurn(rows[lower], rows[lower + 1], side, &x);
      it = turn_cache.emplace(key, std::make_pair(ok, x)).first;
    }
    return it->second;
  };

  std::vector<CellPattern> patterns;
  for (int corner = 0; corner < 4; ++corner) {
    const bool upwards = corner < 2;
    const int first_dir = (corner % 2 == 0) ? 1 : -1;
    const size_t m = rows.size();
    std::vector<size_t> order(m);
    for (size_t j = 0; j < m; ++j) order[j] = upwards ? j : m - 1 - j;
    auto dir_of = [first_dir](size_t j) { return (j % 2 == 0) ? first_dir : -first_dir; };
    // Connector j joins order[j] to order[j+1]: a turn when one fits and leaves both rows a
    // positive length, otherwise a transit between the rows' free ends.
    std::vector<char> turn(m > 0 ? m - 1 : 0, 1);
    std::vector<double> start_x(m), end_x(m);
    for (bool changed = true; changed;) {
      changed = false;
      for (size_t j = 0; j < m; ++j) {
        const Span& s = rows[order[j]];
        start_x[j] = dir_of(j) > 0 ? s.lo : s.hi;
        end_x[j] = dir_of(j) > 0 ? s.hi : s.lo;
      }
      for (size_t j = 0; j + 1 < m; ++j) {
        if (!turn[j]) continue;
        const auto [ok, x] = turn_at(std::min(order[j], order[j + 1]), dir_of(j));
        if (!ok) {
          turn[j] = 0;
          continue;
        }
        end_x[j] = x;
        start_x[j + 1] = x;
      }
      for (size_t j = 0; j < m; ++j) {
        if (dir_of(j) * (end_x[j] - start_x[j]) > kMinRowLength) continue;
        if (j > 0 && turn[j - 1]) turn[j - 1] = 0, changed = true;
        if (j + 1 < m && turn[j]) turn[j] = 0, changed = true;
      }
    }

    CellPattern pattern;
    std::vector<Segment>& segs = pattern.segments;
    auto add_transit = [&](const Vec2& a, const Vec2& b) -> Status {
      StatusOr<double> length = AppendTransit(a, b, cell.number, &segs);
      if (!length.ok()) return length.status();
      pattern.inner_non_working_m += *length;
      return Status::Ok();
    };
    for (size_t j = 0; j < m; ++j) {
      const Span& s = rows[order[j]];
      const Vec2 a(start_x[j], s.y), b(end_x[j], s.y);
      if (j > 0 && !turn[j - 1]) {
        if (Status st = add_transit(segs.back().end, a); !st.ok()) return st;
      }
      segs.push_back(Segment::Line(SegmentType::kSwath, cell.number, a, b));
      if (j + 1 < m && turn[j]) {
        const Span& next = rows[order[j + 1]];
        for (const Segment& t : TurnSegments(s, next, dir_of(j), end_x[j], cell.number)) {
          segs.push_back(t);
          pattern.inner_non_working_m += t.length_m;
        }
        ++pattern.turns;
      }
    }
    // Headlands: the wall where the fold-back ended first, walked away from the last row, pass
    // after pass, then the other wall; each pass reverses the direction of the one before.
    const int end_side = dir_of(m - 1);
    bool walk_down = upwards;
    for (int side : {end_side, -end_side}) {
      for (auto pieces : headlands[side > 0 ? 1 : 0]) {
        if (walk_down) {
          std::reverse(pieces.begin(), pieces.end());
          for (auto& piece : pieces) std::reverse(piece.begin(), piece.end());
        }
        for (const auto& piece : pieces) {
          if (Status st = add_transit(segs.back().end, piece.front()); !st.ok()) return st;
          for (size_t k = 1; k < piece.size(); ++k) {
            segs.push_back(
                Segment::Line(SegmentType::kHeadland, cell.number, piece[k - 1], piece[k]));
          }
        }
        walk_down = !walk_down;
      }
    }
    patterns.push_back(pattern);
    CellPattern reversed = pattern;
    reversed.segments = Reversed(pattern.segments);
    patterns.push_back(std::move(reversed));
  }
  return patterns;
}

}  // namespace furrow
