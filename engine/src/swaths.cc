#include "swaths.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <tuple>

#include "engine/body_clearance.h"

namespace furrow {

namespace {

constexpr double kMinRowLength = 1e-3;

// A car's row keeps this many turning radii when its ends move inward to the headland passes:
// a turning diameter at each end to straighten out along it, where the joins enter and leave it.
constexpr double kCarRowKeepR = 4;

// Maps the local U-turn frame (start at the origin heading +X, end at (0, d) heading -X) into the
// sweep frame: mirrored in X for turns on the left wall, in Y for rows worked downwards.
struct TurnFrame {
  double x, y;  // where the turn starts
  double sx, sy;
  Vec2 Map(const Vec2& local) const { return {x + sx * local.x(), y + sy * local.y()}; }
  Segment Place(const Segment& local, int cell) const {
    Segment s = local;
    s.cell = cell;
    s.start = Map(local.start);
    s.end = Map(local.end);
    s.center = Map(local.center);
    s.sweep_rad = local.sweep_rad * sx * sy;
    return s;
  }
};

// The normal of the wall a-b pointing into the cell on `side` (-1 left wall, +1 right wall).
Vec2 Inward(const Vec2& a, const Vec2& b, int side) {
  const Vec2 u = (b - a).normalized();
  return side > 0 ? Vec2(-u.y(), u.x()) : Vec2(u.y(), -u.x());
}

// How far the offset line turns round a wall corner, from the normal before to the one after.
double CornerTurn(const Vec2& n_prev, const Vec2& n) {
  return std::atan2(n_prev.x() * n.y() - n_prev.y() * n.x(), n_prev.dot(n));
}

// The offset lines of two walls meeting towards the cell cross at one point, unless the corner
// is too sharp for it to be near the walls.
bool CornerMeets(const Vec2& n_prev, const Vec2& n) {
  return 1 + n_prev.dot(n) > 0.05;
}

// Arc steps whose chords stay within the tangency slack of an arc of radius `offset_m`.
double ArcStep(double offset_m) {
  return 2 * std::acos(std::max(0.0, 1 - kTangencySlackM / offset_m));
}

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

std::vector<size_t> SkipRowOrder(size_t rows, size_t jump) {
  // The block ("skip") fieldwork pattern, as in the B-patterns of Bochtis & Vougioukas (2008),
  // "Minimising the non-working distance travelled by machines operating in a headland field
  // pattern", Biosystems Engineering 101(1): the rows are worked in blocks of 2k (k = jump),
  // each block as its two halves interleaved, k-1, 2k-1, k-2, 2k-2, ..., 0, k (jumps k and
  // k+1), the next block entered 2k-1 rows on. The last block takes the rows left over (2k to
  // 4k-1 of them, n): its halves of h = ceil(n/2) rows interleaved the same way when n is even;
  // when n is odd, from its first row: 0, h, 1, h+1, ..., h-1 (jumps h and h-1 >= k).
  std::vector<size_t> order;
  if (jump < 2 || rows < 2 * jump) return order;
  order.reserve(rows);
  size_t base = 0;
  while (rows - base >= 4 * jump) {
    for (size_t i = jump; i-- > 0;) order.insert(order.end(), {base + i, base + i + jump});
    base += 2 * jump;
  }
  const size_t n = rows - base, h = (n + 1) / 2;
  if (n % 2 == 0) {
    for (size_t i = h; i-- > 0;) order.insert(order.end(), {base + i, base + i + h});
  } else {
    for (size_t i = 0; i < h; ++i) {
      order.push_back(base + i);
      if (i + 1 < h) order.push_back(base + h + i);
    }
  }
  return order;
}

CellPlanner::CellPlanner(const Clearance& clearance, const TransitPlanner& transit,
                         const TurnPlanner& turns, const PlanParams& params)
    : clearance_(clearance),
      transit_(transit),
      turns_(turns),
      width_m_(params.swath_width_m),
      clearance_m_(CentreClearance(params.robot, params.swath_width_m) - kTangencySlackM),
      lane_clearance_m_(LaneClearance(params.robot, params.swath_width_m) - kTangencySlackM),
      lane_reach_m_(BodyReach(params.robot.Outline())),
      row_keep_m_(params.robot.kinematics == Kinematics::kCar
                      ? kCarRowKeepR * params.robot.min_turn_radius_m
                      : 0),
      headlands_(params.headlands) {}

std::vector<CellPlanner::Span> CellPlanner::FreeSpans(const SweepCell& cell, double y,
                                                      double clearance_m, double reach_m) const {
  std::vector<Span> spans;
  const double xl = cell.XLeftAt(y), xr = cell.XRightAt(y);
  if (xr - xl < kMinRowLength) return spans;
  const double look_m = clearance_m + reach_m;
  auto forbidden = clearance_.ForbiddenOnRow(y, xl - look_m, xr + look_m, clearance_m);
  for (auto& [a, b] : forbidden) a -= reach_m, b += reach_m;
  std::sort(forbidden.begin(), forbidden.end());
  double cursor = xl;
  auto consider = [&spans, y](double a, double b) {
    if (b - a > kMinRowLength) spans.push_back({y, a, b, true});
  };
  for (const auto& [a, b] : forbidden) {
    if (a > cursor) consider(cursor, std::min(a, xr));
    cursor = std::max(cursor, b);
    if (cursor >= xr) break;
  }
  if (cursor < xr) consider(cursor, xr);
  return spans;
}

CellPlanner::Span CellPlanner::FreeSpan(const SweepCell& cell, double y, double clearance_m) const {
  Span longest;
  longest.y = y;
  for (const Span& s : FreeSpans(cell, y, clearance_m)) {
    if (!longest.ok || s.hi - s.lo > longest.hi - longest.lo) longest = s;
  }
  return longest;
}

std::vector<std::pair<double, double>> CellPlanner::TurnBlocked(const Span& from, const Span& to,
                                                                int side, double x_lo,
                                                                double x_hi) const {
  const double d = std::abs(to.y - from.y);
  const double sy = to.y > from.y ? 1 : -1;
  const double sx = side;
  // Each check moves along its own row, so these are ForbiddenOnRow's intervals, shifted. One
  // query per check, however far inward the turn has to move.
  std::vector<std::pair<double, double>> blocked;
  for (const TurnShape::Check& check : turns_.Shape(d).checks) {
    // A turn from a row that grazes a wall at its clearance grazes it too: tangency is allowed.
    const double need = check.extra_radius_m + clearance_m_ - kTangencySlackM;
    const double shift = sx * check.center.x();
    const double y = from.y + sy * check.center.y();
    // ForbiddenOnRow sees the walls within its x-range: widen it by the radius.
    for (const auto& [a, b] :
         clearance_.ForbiddenOnRow(y, x_lo + shift - need, x_hi + shift + need, need)) {
      blocked.emplace_back(a - shift, b - shift);
    }
  }
  return blocked;
}

bool CellPlanner::TurnFitsAt(const Span& from, const Span& to, int side, double x) const {
  for (const auto& [a, b] : TurnBlocked(from, to, side, x, x)) {
    if (a < x && b > x) return false;
  }
  return true;
}

bool CellPlanner::FitTurn(const Span& from, const Span& to, int side, double* x_turn) const {
  const double start = side > 0 ? std::min(from.hi, to.hi) : std::max(from.lo, to.lo);
  const double limit = side > 0 ? std::max(from.lo, to.lo) : std::min(from.hi, to.hi);
  if (side > 0 ? start <= limit : start >= limit) return false;
  // The turn positions x (between limit and start) where some check comes too close to a wall.
  std::vector<std::pair<double, double>> blocked =
      TurnBlocked(from, to, side, std::min(start, limit), std::max(start, limit));
  // Walk inward from the row ends: the first position outside every interval, a hair beyond the
  // interval's end so that rounding leaves the footprint tangent, not inside.
  constexpr double kBeyondM = 1e-7;
  double x = start;
  std::sort(blocked.begin(), blocked.end(), [side](const auto& p, const auto& q) {
    return side > 0 ? p.second > q.second : p.first < q.first;
  });
  for (const auto& [a, b] : blocked) {
    if (side > 0 ? b <= x - kBeyondM : a >= x + kBeyondM) break;  // sorted: none later reaches x
    if (a < x + kBeyondM && b > x - kBeyondM) x = side > 0 ? a - kBeyondM : b + kBeyondM;
  }
  *x_turn = x;
  return side > 0 ? x > limit + kMinRowLength : x < limit - kMinRowLength;
}

std::vector<Segment> CellPlanner::TurnSegments(const Span& from, const Span& to, int side,
                                               double x_turn, int cell) const {
  const double d = std::abs(to.y - from.y);
  const TurnFrame frame{x_turn, from.y, static_cast<double>(side), to.y > from.y ? 1.0 : -1.0};
  std::vector<Segment> segments;
  for (const Segment& piece : turns_.Shape(d).pieces) segments.push_back(frame.Place(piece, cell));
  return segments;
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

Ring CellPlanner::WallChain(const SweepCell& cell, int side) {
  Ring chain;
  for (const auto& slice : cell.left_right) {
    const Vec2 p(side > 0 ? slice.x_right : slice.x_left, slice.y);
    if (chain.empty() || (p - chain.back()).norm() > 1e-9) chain.push_back(p);
  }
  return chain;
}

int CellPlanner::EdgePieces(double length_m) const {
  const double step = std::clamp(width_m_ / 2, 0.05, 0.5);
  return std::max(1, static_cast<int>(std::ceil(length_m / step)));
}

std::vector<std::vector<Vec2>> CellPlanner::Headland(const SweepCell& cell, int side,
                                                     double offset_m) const {
  // Walk the wall chain bottom to top and put samples at `offset_m` from it on the cell's side:
  // along each edge, and on an arc around each vertex where the wall turns away from the cell.
  // A sample or chord that comes closer than the offset to any other wall breaks the pass.
  const Ring chain = WallChain(cell, side);
  const double arc_step = ArcStep(offset_m);
  std::vector<Vec2> samples;
  for (size_t e = 0; e + 1 < chain.size(); ++e) {
    const Vec2 a = chain[e], b = chain[e + 1];
    const Vec2 n = Inward(a, b, side);
    if (e > 0) {
      const Vec2 n_prev = Inward(chain[e - 1], a, side);
      if ((b - a).dot(n_prev) > 0) {
        // The wall turns towards the cell: the two offset lines meet at one point.
        if (CornerMeets(n_prev, n))
          samples.push_back(a + offset_m * (n_prev + n) / (1 + n_prev.dot(n)));
      } else {
        const double turn = CornerTurn(n_prev, n);
        const int arcs = static_cast<int>(std::ceil(std::abs(turn) / arc_step));
        for (int k = 1; k < arcs; ++k) {
          samples.push_back(a + offset_m * Rotate(n_prev, turn * k / arcs));
        }
      }
    }
    const int pieces = EdgePieces((b - a).norm());
    for (int k = 0; k <= pieces; ++k)
      samples.push_back(a + (b - a) * (double(k) / pieces) + offset_m * n);
  }
  const double need = offset_m - kTangencySlackM;
  std::vector<std::vector<Vec2>> pieces(1);
  auto clear = [&](const Vec2& a, const Vec2& b) {
    return clearance_.SegmentDistance(a, b, offset_m) >= need - kTangencySlackM;
  };
  for (const Vec2& q : samples) {
    // Samples too close to another wall (inside a concave corner, near the cell's ends) are
    // skipped; the pass breaks only where the way on is blocked.
    if (!clearance_.Inside(q) || clearance_.Distance(q) < need - 1e-9) continue;
    if (!pieces.back().empty() && !clear(pieces.back().back(), q)) pieces.emplace_back();
    pieces.back().push_back(q);
  }
  std::vector<std::vector<Vec2>> out;
  for (const auto& piece : pieces) {
    if (piece.size() < 2) continue;
    // Greedy simplification: from piece[i], the farthest piece[j] such that every sample in
    // between lies within kCollinearM of the line i-j and the chord is clear. A sample k at
    // distance r from piece[i] allows the directions within asin(kCollinearM / r) of its own;
    // the chord to j must lie in all of them, so one pass keeps their intersection. The chord
    // gets longer as j grows, so the farthest clear one is found by bisection.
    constexpr double kCollinearM = 0.01;
    std::vector<Vec2> simple{piece.front()};
    size_t i = 0;
    while (i + 1 < piece.size()) {
      const Vec2 a = piece[i];
      // Directions are angles from the first sample farther than kCollinearM (samples nearer
      // than that, duplicates included, lie close to any line through piece[i]).
      std::optional<Vec2> base;
      double lo = -M_PI, hi = M_PI;  // directions allowed by the samples so far
      size_t last = i + 1;           // the farthest collinear sample
      for (size_t j = i + 1; j < piece.size(); ++j) {
        const Vec2 v = piece[j] - a;
        const double r = v.norm();
        if (r <= kCollinearM) {
          if (base) break;  // back near piece[i]: no direction to check
          last = j;
          continue;
        }
        if (!base) base = v;
        const double angle = std::atan2(base->x() * v.y() - base->y() * v.x(), base->dot(v));
        if (angle < lo || angle > hi) break;
        last = j;
        const double half = std::asin(kCollinearM / r);
        lo = std::max(lo, angle - half);
        hi = std::min(hi, angle + half);
      }
      size_t best = last;
      if (last > i + 1 && !clear(a, piece[last])) {
        size_t ok = i + 1, bad = last;  // consecutive samples' chords were checked clear
        while (bad - ok > 1) {
          const size_t mid = ok + (bad - ok) / 2;
          (clear(a, piece[mid]) ? ok : bad) = mid;
        }
        best = ok;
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

double CellPlanner::FoldBackReach(const Rows& rows) const {
  // The rows' spacing is at most the width: a bulb or K-turn between rows closer than that
  // reaches farther.
  const std::vector<Span>& r = rows.fold_back;
  double reach = turns_.Shape(width_m_).reach_m;
  for (size_t k = 1; k < r.size(); ++k)
    reach = std::max(reach, turns_.Shape(r[k].y - r[k - 1].y).reach_m);
  return reach;
}

std::vector<size_t> CellPlanner::SkipRows(const Rows& rows) const {
  const std::vector<Span>& r = rows.fold_back;
  double spacing = width_m_;
  for (size_t k = 1; k < r.size(); ++k) spacing = std::min(spacing, r[k].y - r[k - 1].y);
  return SkipRowOrder(r.size(), static_cast<size_t>(turns_.RowJump(spacing)));
}

double CellPlanner::SkipRowReach(const Rows& rows) const {
  // A turn spanning more than one row's spacing meets a slanted wall that much earlier.
  const std::vector<size_t> order = SkipRows(rows);
  double reach = 0;
  for (size_t j = 1; j < order.size(); ++j) {
    const double d = std::abs(rows.fold_back[order[j]].y - rows.fold_back[order[j - 1]].y);
    reach = std::max(reach, turns_.Shape(d).reach_m + d - width_m_);
  }
  return reach;
}

double CellPlanner::Rows::min_swath_length_m() const {
  double sum = 0;
  for (const Span& s : extra_pieces) sum += s.hi - s.lo;
  for (size_t k = 0; k < fold_back.size(); ++k) {
    double lo = fold_back[k].lo, hi = fold_back[k].hi;
    for (size_t pair : {k - 1, k}) {          // the turns with the row below and the row above
      if (pair >= turns[0].size()) continue;  // (k - 1 wraps for the first row)
      if (turns[0][pair].ok) lo = std::max(lo, turns[0][pair].x);
      if (turns[1][pair].ok) hi = std::min(hi, turns[1][pair].x);
    }
    sum += std::max(0.0, hi - lo);
  }
  return sum;
}

double CellPlanner::HeadlandBand() const {
  // The tool covers its width; the body's clearance may be wider than that.
  return std::min(width_m_, 2 * (clearance_m_ + kTangencySlackM));
}

double CellPlanner::SeededEdge(double passes) const {
  // Pass i runs at clearance_m_ + i * HeadlandBand() from the wall (the body's clearance keeps
  // the first one there); its tool seeds half the width farther in.
  return clearance_m_ + (passes - 1) * HeadlandBand() + width_m_ / 2;
}

double CellPlanner::PassesReaching(double distance_m) const {
  return 1 + std::max(0.0, std::ceil((distance_m - SeededEdge(1)) / HeadlandBand() - 0.02));
}

double CellPlanner::HeadlandPasses(const SweepCell& cell, const Rows& rows, int side,
                                   double reach_m) const {
  if (!headlands_ || rows.fold_back.size() < 2) return 0;
  // On a slanted wall a turn's disc touches the wall ahead of the rows' corners, which then lie
  // up to reach * sin(slant) farther out: add passes for that.
  double sin_slant = 0;
  for (size_t k = 1; k < cell.left_right.size(); ++k) {
    const auto& a = cell.left_right[k - 1];
    const auto& b = cell.left_right[k];
    const double dx = side > 0 ? b.x_right - a.x_right : b.x_left - a.x_left;
    sin_slant = std::max(sin_slant, std::abs(dx) / std::hypot(dx, b.y - a.y));
  }
  // The turn keeps the body's clearance beyond its path: the row ends' corners lie that far out.
  return PassesReaching((reach_m + clearance_m_ + kTangencySlackM) * (1 + sin_slant));
}

double CellPlanner::HeadlandSamples(const SweepCell& cell, const Rows& rows, double budget) const {
  double samples = 0;
  const double reach_m = std::max(FoldBackReach(rows), SkipRowReach(rows));
  for (int side : {-1, 1}) {
    const double passes = HeadlandPasses(cell, rows, side, reach_m);
    if (passes == 0) continue;
    // Headland()'s samples: those along the edges and where the wall turns towards the cell are
    // the same in every pass; the arcs round the corners where it turns away grow with the
    // pass's offset.
    const Ring chain = WallChain(cell, side);
    double per_pass = 0;
    std::vector<double> arc_turns;
    for (size_t e = 0; e + 1 < chain.size(); ++e) {
      const Vec2 a = chain[e], b = chain[e + 1];
      if (e > 0) {
        const Vec2 n_prev = Inward(chain[e - 1], a, side), n = Inward(a, b, side);
        if ((b - a).dot(n_prev) > 0) {
          per_pass += CornerMeets(n_prev, n) ? 1 : 0;
        } else {
          arc_turns.push_back(std::abs(CornerTurn(n_prev, n)));
        }
      }
      per_pass += EdgePieces((b - a).norm()) + 1;
    }
    samples += passes * per_pass;
    if (samples > budget) return samples;
    // At most budget / per_pass passes (per_pass >= 2) before the budget is exceeded.
    for (double i = 0; i < passes && !arc_turns.empty(); ++i) {
      const double arc_step = ArcStep(clearance_m_ + i * HeadlandBand());
      for (double turn : arc_turns) samples += std::max(0.0, std::ceil(turn / arc_step) - 1);
      if (samples > budget) return samples;
    }
  }
  return samples;
}

namespace {

// The gaps between the spans of `to` (left to right, disjoint) where a span of `from` runs:
// where a wall between two rows blocks one of them in the middle and not the other. (Where a
// row is only shorter than its neighbour, a wall slants across the rows' ends: headlands.)
std::vector<std::pair<double, double>> Gaps(const std::vector<CellPlanner::Span>& from,
                                            const std::vector<CellPlanner::Span>& to) {
  std::vector<std::pair<double, double>> out;
  for (size_t k = 0; k + 1 < to.size(); ++k) {
    for (const CellPlanner::Span& f : from) {
      const double lo = std::max(f.lo, to[k].hi), hi = std::min(f.hi, to[k + 1].lo);
      if (hi > lo) out.emplace_back(lo, hi);
    }
  }
  return out;
}

}  // namespace

std::vector<CellPlanner::Span> CellPlanner::ShadowRows(const SweepCell& cell,
                                                       const std::vector<Span>& lower,
                                                       const std::vector<Span>& upper) const {
  // Where a wall between two rows blocks one of them (an obstacle's flat side across the rows),
  // the other row's band leaves a strip up to the wall uncovered: a row piece as close to that
  // wall as the body's clearance allows covers it. `toward` is +1 when the upper row is blocked.
  std::vector<Span> out;
  if (lower.empty() || upper.empty()) return out;
  const double y_lower = lower.front().y, y_upper = upper.front().y;
  for (int toward : {1, -1}) {
    const auto& [runs, blocked] = toward > 0 ? std::tie(lower, upper) : std::tie(upper, lower);
    for (const std::pair<double, double>& gap : Gaps(runs, blocked)) {
      const double a = gap.first, b = gap.second;  // named: a lambda below captures them
      if (b - a < width_m_ / 2) continue;  // a wall's corner, not a side: headlands cover it
      // The piece of the row at height y over [a, b], if it runs along at least half of it.
      auto piece = [&](double y) {
        Span best;
        best.y = y;
        for (const Span& s : FreeSpans(cell, y, clearance_m_)) {
          const double lo = std::max(a, s.lo), hi = std::min(b, s.hi);
          if (hi - lo > std::max(best.hi - best.lo, (b - a) / 2)) best = {y, lo, hi, true};
        }
        return best;
      };
      double ok = toward > 0 ? y_lower : y_upper, bad = toward > 0 ? y_upper : y_lower;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (ok + bad);
        (piece(mid).ok ? ok : bad) = mid;
      }
      // Closer to the running row than a tenth of a swath: that row already covers the strip.
      if (std::abs(ok - (toward > 0 ? y_lower : y_upper)) < width_m_ / 10) continue;
      const Span fill = piece(ok);
      if (fill.ok) out.push_back(fill);
    }
  }
  return out;
}

CellPlanner::Rows CellPlanner::LaneOf(const SweepCell& cell) const {
  // The body driven straight along the row: the capsule of the lane's half-width around the
  // row, lengthened by the body's reach ahead and behind, keeps it and its margin clear.
  Rows out;
  for (int k = 0; k <= 64 && out.fold_back.empty(); ++k) {
    const double t = k == 0 ? 0.5 : k * 0.618034 - std::floor(k * 0.618034);
    const double y = cell.y_bottom + (cell.y_top - cell.y_bottom) * t;
    Span longest;
    for (const Span& s : FreeSpans(cell, y, lane_clearance_m_, lane_reach_m_)) {
      if (!longest.ok || s.hi - s.lo > longest.hi - longest.lo) longest = s;
    }
    if (longest.ok) out.fold_back.push_back(longest);
  }
  out.lane = !out.fold_back.empty();
  return out;
}

CellPlanner::Rows CellPlanner::RowsOf(const SweepCell& cell) const {
  // Row heights, bottom to top: the outermost half a swath inside the cell (where a neighbour's
  // rows continue), or, where a wall or a point the robot cannot reach bounds the cell, as far
  // out as a row still keeps the body's clearance.
  const double margin = width_m_ / 2;
  auto fits = [&](double y) { return FreeSpan(cell, y, clearance_m_).ok; };
  double y_lo = cell.y_bottom + margin, y_hi = cell.y_top - margin;
  // A cell thinner than one swath gets one row, wherever in it the robot fits.
  const bool thin = y_lo > y_hi;
  if (thin) y_lo = cell.y_bottom, y_hi = cell.y_top;
  double anchor = 0.5 * (y_lo + y_hi);
  for (int k = 1; !fits(anchor) && k <= 64; ++k) {
    anchor = y_lo + (y_hi - y_lo) * ((k * 0.618034) - std::floor(k * 0.618034));
  }
  if (!fits(anchor)) return LaneOf(cell);
  if (thin) y_lo = y_hi = anchor;
  auto edge = [&](double inside, double outside) {
    if (fits(outside)) return outside;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (inside + outside);
      (fits(mid) ? inside : outside) = mid;
    }
    return inside;
  };
  y_lo = edge(anchor, y_lo);
  y_hi = edge(anchor, y_hi);
  std::vector<double> ys;
  if (y_hi - y_lo < 1e-9) {
    ys.push_back(y_lo);
  } else {
    const int n = static_cast<int>(std::ceil((y_hi - y_lo) / width_m_ - 1e-9)) + 1;
    const double spacing = (y_hi - y_lo) / (n - 1);
    for (int k = 0; k < n; ++k) ys.push_back(y_lo + k * spacing);
  }
  Rows out;
  std::vector<std::vector<Span>> spans_of_row;
  for (double y : ys) spans_of_row.push_back(FreeSpans(cell, y, clearance_m_));
  // An outermost row that a point on the cell's edge (an obstacle's corner on the cut line)
  // splits is worked piece by piece: in the fold-back, the turn at the split would cut the row
  // beside it short in the middle of the cell, far from the headlands.
  size_t first = 0, last = spans_of_row.size();
  auto split = [&](size_t k) { return spans_of_row[k].size() > 1; };
  while (first < last && (spans_of_row[first].empty() || split(first))) ++first;
  while (last > first && (spans_of_row[last - 1].empty() || split(last - 1))) --last;
  if (first == last) {  // every row is split: the one with the longest piece starts the pattern
    double longest_m = 0;
    for (size_t k = 0; k < spans_of_row.size(); ++k) {
      for (const Span& s : spans_of_row[k]) {
        if (s.hi - s.lo > longest_m) longest_m = s.hi - s.lo, first = k, last = k + 1;
      }
    }
  }
  for (size_t k = 0; k < spans_of_row.size(); ++k) {
    const std::vector<Span>& spans = spans_of_row[k];
    if (spans.empty()) continue;
    auto longest = std::max_element(spans.begin(), spans.end(), [](const Span& a, const Span& b) {
      return a.hi - a.lo < b.hi - b.lo;
    });
    const bool in_fold_back = k >= first && k < last;
    if (in_fold_back) out.fold_back.push_back(*longest);
    for (auto it = spans.begin(); it != spans.end(); ++it) {
      if (it != longest || !in_fold_back) out.extra_pieces.push_back(*it);
    }
  }
  for (size_t k = 0; k + 1 < spans_of_row.size(); ++k) {
    for (const Span& fill : ShadowRows(cell, spans_of_row[k], spans_of_row[k + 1])) {
      out.extra_pieces.push_back(fill);
    }
  }
  for (size_t k = 0; k + 1 < out.fold_back.size(); ++k) {
    for (int side : {-1, 1}) {
      Turn turn;
      turn.ok = FitTurn(out.fold_back[k], out.fold_back[k + 1], side, &turn.x);
      out.turns[side > 0 ? 1 : 0].push_back(turn);
    }
  }
  return out;
}

StatusOr<std::vector<CellPattern>> CellPlanner::Patterns(const SweepCell& cell,
                                                         const Rows& cell_rows) const {
  const std::vector<Span>& rows = cell_rows.fold_back;
  if (rows.empty()) return std::vector<CellPattern>{};
  const size_t m = rows.size();
  const std::vector<size_t> skip = SkipRows(cell_rows);

  // The turns between rows that are not neighbours, fitted when a pattern first asks.
  std::map<std::tuple<size_t, size_t, int>, Turn> fitted;
  const TurnOf turn_of = [&](size_t a, size_t b, int side) {
    const size_t lo = std::min(a, b), hi = std::max(a, b);
    if (hi == lo + 1) return cell_rows.turns[side > 0 ? 1 : 0][lo];
    auto [it, inserted] = fitted.try_emplace({lo, hi, side});
    if (inserted) it->second.ok = FitTurn(rows[lo], rows[hi], side, &it->second.x);
    return it->second;
  };
  // The fold-backs: four start corners, for the rows one after the other and in skip-row order.
  struct Candidate {
    Placement placement;
    bool skip_rows;
    int passes[2];
  };
  std::vector<Candidate> candidates;
  for (bool skip_rows : {false, true}) {
    if (skip_rows && skip.empty()) break;
    const double reach_m = skip_rows ? SkipRowReach(cell_rows) : FoldBackReach(cell_rows);
    int max_passes[2];
    for (int side : {-1, 1}) {
      max_passes[side > 0 ? 1 : 0] =
          static_cast<int>(HeadlandPasses(cell, cell_rows, side, reach_m));
    }
    for (int corner = 0; corner < 4; ++corner) {
      const bool upwards = corner < 2;
      std::vector<size_t> order(m);
      for (size_t j = 0; j < m; ++j) {
        const size_t row = skip_rows ? skip[j] : j;
        order[j] = upwards ? row : m - 1 - row;
      }
      Candidate c{
          Place(cell_rows, std::move(order), corner % 2 == 0 ? 1 : -1, turn_of), skip_rows, {}};
      PassesNeeded(cell, cell_rows, c.placement, max_passes, c.passes);
      if (headlands_) AlignRowEnds(cell, cell_rows, c.passes, &c.placement);
      candidates.push_back(std::move(c));
    }
  }

  // Headland passes per wall ([0] left, [1] right), as many as some pattern needs.
  Passes headlands[2];
  for (const Candidate& c : candidates) {
    for (int side : {-1, 1}) {
      const int s = side > 0 ? 1 : 0;
      for (int i = static_cast<int>(headlands[s].size()); i < c.passes[s]; ++i) {
        headlands[s].push_back(Headland(cell, side, clearance_m_ + i * HeadlandBand()));
      }
    }
  }

  std::vector<CellPattern> patterns;
  for (const Candidate& c : candidates) {
    // The headlands are walked away from the last row: down when it is in the upper half.
    const size_t last = c.placement.order.back();
    const bool walk_down = c.skip_rows ? 2 * last >= m : last + 1 == m;
    StatusOr<CellPattern> pattern =
        FoldBack(cell, cell_rows, c.placement, c.passes, walk_down, headlands);
    if (!pattern.ok()) return pattern.status();
    pattern->skip_rows = c.skip_rows;
    pattern->lane = cell_rows.lane;
    CellPattern reversed = *pattern;
    reversed.segments = Reversed(pattern->segments);
    patterns.push_back(std::move(*pattern));
    patterns.push_back(std::move(reversed));
  }
  return patterns;
}

CellPlanner::Placement CellPlanner::Place(const Rows& cell_rows, std::vector<size_t> order,
                                          int first_dir, const TurnOf& turn_of) const {
  const std::vector<Span>& rows = cell_rows.fold_back;
  Placement p;
  p.order = std::move(order);
  p.first_dir = first_dir;
  const size_t m = p.order.size();
  p.turn.assign(m > 0 ? m - 1 : 0, 1);
  p.turn_x.assign(p.turn.size(), 0);
  p.start_x.resize(m);
  p.end_x.resize(m);
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t j = 0; j < m; ++j) {
      const Span& s = rows[p.order[j]];
      p.start_x[j] = p.dir(j) > 0 ? s.lo : s.hi;
      p.end_x[j] = p.dir(j) > 0 ? s.hi : s.lo;
    }
    for (size_t j = 0; j + 1 < m; ++j) {
      if (!p.turn[j]) continue;
      const Turn fitted = turn_of(p.order[j], p.order[j + 1], p.dir(j));
      if (!fitted.ok) {
        p.turn[j] = 0;
        continue;
      }
      p.end_x[j] = p.start_x[j + 1] = p.turn_x[j] = fitted.x;
    }
    for (size_t j = 0; j < m; ++j) {
      if (p.dir(j) * (p.end_x[j] - p.start_x[j]) > kMinRowLength) continue;
      if (j > 0 && p.turn[j - 1]) p.turn[j - 1] = 0, changed = true;
      if (j + 1 < m && p.turn[j]) p.turn[j] = 0, changed = true;
    }
  }
  return p;
}

double CellPlanner::ChainDistance(const Ring& chain, const Vec2& p) {
  if (chain.empty()) return std::numeric_limits<double>::max();
  auto segment_distance = [&p](const Vec2& a, const Vec2& b) {
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (a + t * ab - p).norm();
  };
  // Edges are visited outwards from p's height; an edge whose nearer end is farther in y than
  // the best distance so far cannot be nearer.
  const size_t mid =
      static_cast<size_t>(std::lower_bound(chain.begin(), chain.end(), p.y(),
                                           [](const Vec2& v, double y) { return v.y() < y; }) -
                          chain.begin());
  double best = (chain[std::min(mid, chain.size() - 1)] - p).norm();
  for (size_t i = mid; i + 1 < chain.size() && chain[i].y() - p.y() < best; ++i) {
    best = std::min(best, segment_distance(chain[i], chain[i + 1]));
  }
  for (size_t i = std::min(mid, chain.size() - 1); i > 0 && p.y() - chain[i].y() < best; --i) {
    best = std::min(best, segment_distance(chain[i - 1], chain[i]));
  }
  return best;
}

void CellPlanner::PassesNeeded(const SweepCell& cell, const Rows& cell_rows,
                               const Placement& placement, const int max_passes[2],
                               int passes[2]) const {
  double reach[2] = {0, 0};  // the farthest corner of the tool at a row end from each wall
  const double half = width_m_ / 2;
  const Ring chains[2] = {WallChain(cell, -1), WallChain(cell, 1)};
  for (size_t j = 0; j + 1 < placement.order.size(); ++j) {
    if (!placement.turn[j]) continue;
    const int s = placement.dir(j) > 0 ? 1 : 0;
    for (size_t row : {placement.order[j], placement.order[j + 1]}) {
      const double y = cell_rows.fold_back[row].y;
      for (double dy : {-half, half}) {
        reach[s] = std::max(reach[s], ChainDistance(chains[s], Vec2(placement.end_x[j], y + dy)));
      }
    }
  }
  for (int s : {0, 1}) {
    passes[s] = static_cast<int>(std::min<double>(PassesReaching(reach[s]), max_passes[s]));
  }
}

double CellPlanner::InwardToHeadland(const Ring& chain, double x0, int inward, double y,
                                     double target_m, double max_m) const {
  const double half = width_m_ / 2;
  // The row end u inward still lies within the headland passes: its tool's corners no farther than
  // `target_m` from the wall, and no other wall nearer to them than this one (the passes break
  // there, near the cell's ends).
  auto within = [&](double u) {
    for (double dy : {-half, half}) {
      const Vec2 corner(x0 + inward * u, y + dy);
      const double d = ChainDistance(chain, corner);
      if (d > target_m || clearance_.Distance(corner) < d - 1e-6) return false;
    }
    return true;
  };
  if (max_m <= 0 || !within(0)) return 0;
  if (within(max_m)) return max_m;
  double lo = 0, hi = max_m;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (within(mid) ? lo : hi) = mid;
  }
  return lo;
}

void CellPlanner::AlignRowEnds(const SweepCell& cell, const Rows& cell_rows, const int passes[2],
                               Placement* placement) const {
  Placement& p = *placement;
  const size_t m = p.order.size();
  const Ring chains[2] = {WallChain(cell, -1), WallChain(cell, 1)};
  auto target = [&](int side) { return SeededEdge(passes[side > 0 ? 1 : 0]); };
  auto chain = [&](int side) -> const Ring& { return chains[side > 0 ? 1 : 0]; };
  auto length = [&](size_t j) {
    return p.dir(j) * (p.end_x[j] - p.start_x[j]) - 2 * kMinRowLength;
  };
  for (size_t j = 0; j < m; ++j) {
    const int dir = p.dir(j);
    if (j + 1 == m || !p.turn[j]) continue;
    // A turn: each of its row ends moves inward; the turn sits at the outer of the two, and the
    // other row's end joins it by a straight along its row, tool up. Where the turn does not fit
    // there (a wall may poke in further along the rows), it stays where it was fitted.
    const Span &from = cell_rows.fold_back[p.order[j]], &to = cell_rows.fold_back[p.order[j + 1]];
    const double x0 = p.turn_x[j];
    const double u_max = std::min(length(j), length(j + 1)) - row_keep_m_;
    const double u_from = InwardToHeadland(chain(dir), x0, -dir, from.y, target(dir), u_max);
    const double u_to = InwardToHeadland(chain(dir), x0, -dir, to.y, target(dir), u_max);
    double u_turn = std::min(u_from, u_to);
    if (u_turn > 0 && !TurnFitsAt(from, to, dir, x0 - dir * u_turn)) u_turn = 0;
    p.end_x[j] = x0 - dir * u_from;
    p.start_x[j + 1] = x0 - dir * u_to;
    p.turn_x[j] = x0 - dir * u_turn;
  }
}

StatusOr<CellPattern> CellPlanner::FoldBack(const SweepCell& cell, const Rows& cell_rows,
                                            const Placement& placement, const int passes[2],
                                            bool walk_down, const Passes headlands[2]) const {
  const std::vector<Span>& rows = cell_rows.fold_back;
  const std::vector<size_t>& order = placement.order;
  const size_t m = order.size();
  const std::vector<char>& turn = placement.turn;
  const std::vector<double>&start_x = placement.start_x, &end_x = placement.end_x;
  auto dir_of = [&placement](size_t j) { return placement.dir(j); };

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
      const double x_turn = placement.turn_x[j];
      auto lead = [&](double y, double x_from, double x_to) {
        if (std::abs(x_to - x_from) < 1e-9) return;
        segs.push_back(
            Segment::Line(SegmentType::kTurn, cell.number, Vec2(x_from, y), Vec2(x_to, y)));
        pattern.inner_non_working_m += segs.back().length_m;
      };
      lead(s.y, end_x[j], x_turn);
      for (const Segment& t : TurnSegments(s, next, dir_of(j), x_turn, cell.number)) {
        segs.push_back(t);
        pattern.inner_non_working_m += t.length_m;
      }
      lead(next.y, x_turn, start_x[j + 1]);
    }
  }
  // Headlands: the wall where the fold-back ended first, pass after pass, then the other wall;
  // each pass reverses the direction of the one before.
  const int end_side = dir_of(m - 1);
  for (int side : {end_side, -end_side}) {
    const int s = side > 0 ? 1 : 0;
    for (int i = 0; i < passes[s]; ++i) {
      std::vector<std::vector<Vec2>> pieces = headlands[s][i];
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
  // Left-over row pieces, nearest first.
  std::vector<Span> pending = cell_rows.extra_pieces;
  while (!pending.empty()) {
    const Vec2 here = segs.back().end;
    size_t best = 0;
    bool from_lo = true;
    double best_d = std::numeric_limits<double>::max();
    for (size_t k = 0; k < pending.size(); ++k) {
      for (bool lo_end : {true, false}) {
        const double d = (Vec2(lo_end ? pending[k].lo : pending[k].hi, pending[k].y) - here).norm();
        if (d < best_d) best_d = d, best = k, from_lo = lo_end;
      }
    }
    const Span piece = pending[best];
    pending.erase(pending.begin() + static_cast<long>(best));
    const Vec2 a(from_lo ? piece.lo : piece.hi, piece.y), b(from_lo ? piece.hi : piece.lo, piece.y);
    if (Status st = add_transit(here, a); !st.ok()) return st;
    segs.push_back(Segment::Line(SegmentType::kSwath, cell.number, a, b));
  }
  return pattern;
}

}  // namespace furrow
