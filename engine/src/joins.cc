#include "joins.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>

namespace furrow {

namespace {

// Joints turning less than this are straight: a run without a larger turn is kept as it is.
constexpr double kStraightRad = 1e-6;
// Arcs are checked as chords whose sagitta is at most this (the chords keep this much more).
constexpr double kChordSagittaM = 1e-4;
// Candidate poses before and after each corner, in turning radii along the edges; the largest
// is also how far the rows next to a run may be trimmed.
constexpr double kCornerOffsetsR[] = {1, 2, 5};
// And farther, where a pass or the run ends (a pass may have to leave a narrow end out).
constexpr double kPassEndOffsetsR[] = {10, 20};
constexpr double kMaxTrimR = 5;
// Corners turning more than this get no fillet candidates: the fillet's legs grow without bound
// towards a U-turn, and the fixed offsets serve there. Nor do corners turning less than the
// least, those of sampled arcs (headlands round convex corners, transits round C's), where the
// corner's own pose serves: there they would triple the candidates (planning +20 %).
constexpr double kFilletMinTurnRad = M_PI / 8;
constexpr double kFilletMaxTurnRad = 0.75 * M_PI;
// How much of a headland pass's ends a join may leave out, in turning radii: the least that
// lets a join through (a pass ending in a corner too narrow to turn in loses that corner); the
// last resort, where no pass can be followed, gives the run's headland up to reach its end.
constexpr double kPassEndsR[] = {1, 2, 5, 20, std::numeric_limits<double>::infinity()};
// From each candidate, the pieces to this many candidates ahead are tried (and to every goal).
constexpr int kScanWindow = 12;
// A piece may be this much longer than the polyline it replaces (a U-turn, not a loop).
constexpr double kDetourTurns = 0.75;
// How far a piece may leave the headland pass it replaces, in max(radius, half-width); and on
// a pass's straight stretches, farther than the largest corner offset from its corners, where
// the pass can be driven as it is: each metre off the pass there is a strip left unseeded.
constexpr double kHeadlandDeviation = 0.5;
constexpr double kHeadlandStraightDeviation = 0.01;
// Samples of a replaced headland pass, in turning radii.
constexpr double kHeadlandSampleR = 0.5;
// Points closer than this are one candidate.
constexpr double kSameM = 1e-7;

// The lines a join may replace: transits, headland passes, and rows shorter than the turning
// radius (pieces at a cell's narrow ends, which a car cannot drive on their own).
bool IsRunLine(const Segment& s, double radius_m) {
  return s.kind == SegmentKind::kLine &&
         (s.type == SegmentType::kTransit || s.type == SegmentType::kHeadland ||
          s.length_m < radius_m);
}

double Direction(const Vec2& a, const Vec2& b) {
  return std::atan2(b.y() - a.y(), b.x() - a.x());
}

double DistanceToSegment(const Segment& s, const Vec2& p) {
  if (s.kind == SegmentKind::kLine) {
    const Vec2 d = s.end - s.start;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - s.start).dot(d) / len2, 0.0, 1.0) : 0.0;
    return (s.start + t * d - p).norm();
  }
  const Vec2 r0 = s.start - s.center, rp = p - s.center;
  double angle = std::atan2(r0.x() * rp.y() - r0.y() * rp.x(), r0.dot(rp));  // from the start
  if (s.sweep_rad < 0) angle = -angle;
  if (angle < 0) angle += 2 * M_PI;
  if (angle <= std::abs(s.sweep_rad)) return std::abs(rp.norm() - s.radius_m);
  return std::min((p - s.start).norm(), (p - s.end).norm());
}

}  // namespace

bool CentreStaysInC(const Clearance& walls, double min_distance_m, const Segment& segment) {
  // C is the free space eroded by the half-width: a path that starts in it (the joins start on
  // the planned path) stays in it as long as it keeps that distance from every wall.
  if (segment.kind == SegmentKind::kLine) {
    return walls.SegmentDistance(segment.start, segment.end, min_distance_m) >= min_distance_m;
  }
  // An arc lies within the sagitta of its chords, on their outer side.
  const double r = segment.radius_m;
  const double step = 2 * std::acos(std::max(0.0, 1 - kChordSagittaM / r));
  const int chords = std::max(1, static_cast<int>(std::ceil(std::abs(segment.sweep_rad) / step)));
  const double need = min_distance_m + kChordSagittaM;
  Vec2 a = segment.start;
  for (int k = 1; k <= chords; ++k) {
    const Vec2 b = k == chords ? segment.end
                               : Vec2(segment.center + Rotate(segment.start - segment.center,
                                                              segment.sweep_rad * k / chords));
    if (walls.SegmentDistance(a, b, need) < need) return false;
    a = b;
  }
  return true;
}

// A line of the run's polyline: a transit, a headland pass's piece, or the end of the row
// before (or the start of the row after) that the join may trim.
struct Joiner::Edge {
  Vec2 a, b;
  SegmentType type;
  int cell = 0;
  double s0 = 0;  // arc length of a along the polyline
  // Headland only: how far its pass runs on before a and after b, and how far straight on.
  double pass_before_m = 0, pass_after_m = 0;
  double straight_before_m = 0, straight_after_m = 0;
  double length() const { return (b - a).norm(); }
  double heading() const { return Direction(a, b); }
};

struct Joiner::Candidate {
  Pose pose;
  double s = 0;
  int edge_before = 0, edge_after = 0;  // the edges it ends and starts (the same inside one)
  bool start = false, goal = false;
};

Joiner::Joiner(const Clearance& walls, double min_distance_m, double min_turn_radius_m,
               double half_width_m, double frame_angle_rad)
    : walls_(walls),
      min_distance_m_(min_distance_m),
      curves_(min_turn_radius_m),
      radius_m_(min_turn_radius_m),
      headland_deviation_m_(kHeadlandDeviation * std::max(min_turn_radius_m, half_width_m)),
      straight_deviation_m_(kHeadlandStraightDeviation * std::max(min_turn_radius_m, half_width_m)),
      frame_angle_rad_(frame_angle_rad) {}

Status Joiner::Refusal(const Vec2& from, const Vec2& to) const {
  std::ostringstream detail;
  detail << "no path turning no tighter than " << radius_m_ << " m joins "
         << FormatPoint(Rotate(from, frame_angle_rad_)) << " to "
         << FormatPoint(Rotate(to, frame_angle_rad_))
         << " inside the space the robot may use; use a smaller min_turn_radius_m or kinematics "
            "\"differential\"";
  ErrorLocation where;
  where.part = ErrorLocation::Part::kParameter;
  where.name = "robot.min_turn_radius_m";
  where.detail = detail.str();
  return Status::InvalidArgument("robot min_turn_radius_m: " + detail.str())
      .WithLocation(std::move(where));
}

std::vector<Joiner::Candidate> Joiner::Candidates(const std::vector<Edge>& edges, const Pose& start,
                                                  const Pose& end, bool trim_start,
                                                  bool trim_end) const {
  std::vector<Candidate> out;
  const int last = static_cast<int>(edges.size()) - 1;
  out.push_back({start, 0, 0, 0});
  for (int e = 0; e <= last; ++e) {
    const Edge& edge = edges[e];
    const double len = edge.length();
    bool corner_before = e == 0, corner_after = e == last;
    bool end_before = e == 0 || edges[e - 1].type != edge.type;
    bool end_after = e == last || edges[e + 1].type != edge.type;
    double turn_before = 0, turn_after = 0;  // the corners' turns (radians, unsigned)
    if (e > 0) {
      const double turn = WrapAngle(edge.heading() - edges[e - 1].heading());
      turn_before = std::abs(turn);
      corner_before = std::abs(turn) > kStraightRad;
      double heading = edges[e - 1].heading() + turn / 2;  // the corner's bisector
      if (e == 1 && trim_start) heading = edges[0].heading();
      if (e == last && trim_end) heading = edge.heading();
      out.push_back({{edge.a, heading}, edge.s0, e - 1, e});
    }
    if (e < last) {
      turn_after = std::abs(WrapAngle(edges[e + 1].heading() - edge.heading()));
      corner_after = turn_after > kStraightRad;
    }
    const Vec2 u = (edge.b - edge.a) / len;
    auto offset = [&](double d, bool at_start) {
      if (d >= len - kSameM) return;
      if (at_start) {
        out.push_back({{edge.a + d * u, edge.heading()}, edge.s0 + d, e, e});
      } else {
        out.push_back({{edge.b - d * u, edge.heading()}, edge.s0 + len - d, e, e});
      }
    };
    auto offsets = [&](double k, bool before, bool after) {
      if (before) offset(k * radius_m_, true);
      if (after) offset(k * radius_m_, false);
    };
    for (double k : kCornerOffsetsR) offsets(k, corner_before, corner_after);
    for (double k : kPassEndOffsetsR) offsets(k, end_before, end_after);
    // The tangent points of the corner's fillet (an arc of the radius), the piece that keeps
    // closest to the corner, which the fixed offsets miss (r tan(turn / 2) from it: 1.02 radii
    // for a pass turning 91 degrees).
    auto fillet = [&](double turn, bool at_start) {
      if (turn > kFilletMinTurnRad && turn < kFilletMaxTurnRad) {
        offset(radius_m_ * std::tan(turn / 2), at_start);
      }
    };
    fillet(turn_before, true);
    fillet(turn_after, false);
  }
  out.push_back({end, edges[last].s0 + edges[last].length(), last, last});
  std::stable_sort(out.begin(), out.end(),
                   [](const Candidate& a, const Candidate& b) { return a.s < b.s; });
  std::vector<Candidate> unique;
  for (size_t k = 0; k < out.size(); ++k) {
    // Of coincident candidates the first is kept (a corner before its offsets), and the end.
    if (!unique.empty() && out[k].s - unique.back().s < kSameM) {
      if (k + 1 == out.size()) unique.back() = out[k];
      continue;
    }
    unique.push_back(out[k]);
  }
  const double first_end = edges[0].length() + kSameM;
  const double last_start = edges[last].s0 - kSameM;
  for (size_t i = 0; i < unique.size(); ++i) {
    unique[i].start = i == 0 || (trim_start && unique[i].s <= first_end);
    unique[i].goal = i + 1 == unique.size() || (trim_end && unique[i].s >= last_start);
  }
  return unique;
}

bool Joiner::FollowsHeadland(const std::vector<Edge>& edges, const Candidate& a, const Candidate& b,
                             const std::vector<Segment>& pieces, double exempt,
                             double straight_deviation_m) const {
  // Samples of the headland between a and b, at least `exempt` from the passes' ends, must lie
  // near the pieces; on a straight stretch, away from its corners, on them.
  if (!std::isfinite(exempt)) return true;
  const double step = kHeadlandSampleR * radius_m_;
  const double corner_m = kCornerOffsetsR[std::size(kCornerOffsetsR) - 1] * radius_m_;
  for (int e = a.edge_after; e <= b.edge_before; ++e) {
    const Edge& edge = edges[e];
    if (edge.type != SegmentType::kHeadland) continue;
    const double len = edge.length();
    const double before = edge.pass_before_m, after = edge.pass_after_m;
    const double lo = std::max(a.s - edge.s0, exempt - before);
    const double hi = std::min(b.s - edge.s0, len - (exempt - after));
    for (double t = std::max(lo, 0.0); t <= std::min(hi, len); t += step) {
      const Vec2 p = edge.a + (edge.b - edge.a) * (t / len);
      const bool straight =
          std::min(edge.straight_before_m + t, edge.straight_after_m + len - t) > corner_m;
      const double allowed_m = straight ? straight_deviation_m : headland_deviation_m_;
      double best = std::numeric_limits<double>::max();
      for (const Segment& s : pieces) best = std::min(best, DistanceToSegment(s, p));
      if (best > allowed_m) return false;
    }
  }
  return true;
}

std::vector<Segment> Joiner::Piece(const std::vector<Edge>& edges, const Candidate& a,
                                   const Candidate& b, double pass_end_m,
                                   double straight_deviation_m,
                                   std::vector<signed char>* words_clear) const {
  // One type for the piece: the edges' when they all share it, else a transit, which may take
  // only the ends of the passes next to it (the turning room that joins need).
  const Edge& from = edges[a.edge_after];
  bool same = true;
  double headland_m = 0;
  for (int e = a.edge_after; e <= b.edge_before; ++e) {
    same = same && edges[e].type == from.type && edges[e].cell == from.cell;
    if (edges[e].type != SegmentType::kHeadland) continue;
    const double lo = std::max(a.s, edges[e].s0);
    const double hi = std::min(b.s, edges[e].s0 + edges[e].length());
    headland_m += std::max(0.0, hi - lo);
  }
  if (!same && headland_m > 2 * pass_end_m + kSameM) return {};
  const SegmentType type = same ? from.type : SegmentType::kTransit;
  const int cell = same || from.cell == edges[b.edge_before].cell ? from.cell : 0;
  // The shortest word first; where it leaves the free space, the other words. Whether a word
  // keeps to C does not depend on the allowance: `words_clear` remembers it (-1 not known).
  std::vector<std::vector<Segment>> words = curves_.Words(a.pose, b.pose, type, cell);
  words_clear->resize(words.size(), -1);
  for (size_t k = 0; k < words.size(); ++k) {
    std::vector<Segment>& pieces = words[k];
    double length = 0;
    for (const Segment& s : pieces) length += s.length_m;
    if (length > (b.s - a.s) + 2 * M_PI * radius_m_ * kDetourTurns + kSameM) continue;
    if (!FollowsHeadland(edges, a, b, pieces, pass_end_m, straight_deviation_m)) continue;
    signed char& clear = (*words_clear)[k];
    if (clear < 0) {
      clear = std::all_of(pieces.begin(), pieces.end(), [this](const Segment& s) {
        return CentreStaysInC(walls_, min_distance_m_, s);
      });
    }
    if (!clear) continue;
    // Coincident poses: a piece of no length keeps the run's types where they were.
    if (pieces.empty()) {
      pieces.push_back(Segment::Line(type, cell, a.pose.position, b.pose.position));
    }
    return pieces;
  }
  return {};
}

Status Joiner::JoinRun(const std::vector<Segment>& run, Segment* prev, Segment* next,
                       std::vector<Segment>* out) const {
  std::vector<Edge> edges;
  auto add = [&edges](const Vec2& a, const Vec2& b, SegmentType type, int cell) {
    const double s0 = edges.empty() ? 0 : edges.back().s0 + edges.back().length();
    edges.push_back({a, b, type, cell, s0, 0, 0, 0, 0});
  };
  const double max_trim = kMaxTrimR * radius_m_;
  auto trimmable = [](const Segment* s) {
    return s != nullptr && s->kind == SegmentKind::kLine && s->length_m > 4 * kSameM;
  };
  const bool trim_start = trimmable(prev), trim_end = trimmable(next);
  if (trim_start) {
    const double t = std::min(max_trim, 0.5 * prev->length_m);
    const Vec2 u = (prev->end - prev->start) / prev->length_m;
    add(prev->end - t * u, prev->end, prev->type, prev->cell);
  }
  for (const Segment& s : run) add(s.start, s.end, s.type, s.cell);
  if (trim_end) {
    const double t = std::min(max_trim, 0.5 * next->length_m);
    const Vec2 u = (next->end - next->start) / next->length_m;
    add(next->start, next->start + t * u, next->type, next->cell);
  }
  auto straight_on = [](const Edge& a, const Edge& b) {
    return std::abs(WrapAngle(b.heading() - a.heading())) <= kStraightRad;
  };
  for (size_t e = 1; e < edges.size(); ++e) {
    Edge &edge = edges[e], &before = edges[e - 1];
    if (edge.type != SegmentType::kHeadland || before.type != SegmentType::kHeadland) continue;
    edge.pass_before_m = before.pass_before_m + before.length();
    if (straight_on(before, edge))
      edge.straight_before_m = before.straight_before_m + before.length();
  }
  for (size_t e = edges.size() - 1; e-- > 0;) {
    Edge &edge = edges[e], &after = edges[e + 1];
    if (edge.type != SegmentType::kHeadland || after.type != SegmentType::kHeadland) continue;
    edge.pass_after_m = after.pass_after_m + after.length();
    if (straight_on(edge, after)) edge.straight_after_m = after.straight_after_m + after.length();
  }
  Pose start{edges.front().a, edges.front().heading()};
  if (prev != nullptr && !trim_start) start.heading_rad = prev->HeadingAt(prev->length_m);
  Pose end{edges.back().b, edges.back().heading()};
  if (next != nullptr && !trim_end) end.heading_rad = next->HeadingAt(0);

  // At the mission's own ends the path may also start later or end earlier (a corner too narrow
  // to turn in is left out there).
  const std::vector<Candidate> cands =
      Candidates(edges, start, end, trim_start || prev == nullptr, trim_end || next == nullptr);
  const int n = static_cast<int>(cands.size());
  // Depth first from each candidate, farthest pieces first; the candidates only go forward, so
  // whether a goal can be reached from one is remembered. Where no piece keeps to the passes'
  // ends' allowance, larger allowances are tried there, nearest pieces first (the least left out).
  std::vector<signed char> reaches(n, -1);
  std::vector<int> successor(n, -1);
  std::vector<std::vector<Segment>> piece_to(n);
  int frontier = 0;  // the farthest candidate reached, for the refusal
  std::map<std::pair<int, int>, std::vector<signed char>> words_clear;
  std::function<bool(int)> reach = [&](int i) -> bool {
    if (cands[i].goal) return true;
    if (reaches[i] >= 0) return reaches[i] == 1;
    frontier = std::max(frontier, i);
    for (size_t level = 0; level < std::size(kPassEndsR); ++level) {
      // Wider windows with the allowance: a pass left out has candidates beyond the first.
      const int window_end = std::min(n - 1, i + (kScanWindow << (2 * level)));
      // Goals first: the nearest where the row after is trimmed, the farthest where the
      // mission ends (the least left out either way).
      std::vector<int> options;
      for (int j = i + 1; j < n; ++j) {
        if (cands[j].goal) options.push_back(j);
      }
      if (next == nullptr) std::reverse(options.begin(), options.end());
      for (int k = 0; k < window_end - i; ++k) {
        const int j = level == 0 ? window_end - k : i + 1 + k;
        if (!cands[j].goal) options.push_back(j);
      }
      // Pieces that keep to the passes' straight stretches first, then any within the allowance.
      for (double straight_m : {straight_deviation_m_, headland_deviation_m_}) {
        for (int j : options) {
          std::vector<Segment> pieces =
              Piece(edges, cands[i], cands[j], kPassEndsR[level] * radius_m_, straight_m,
                    &words_clear[{i, j}]);
          if (pieces.empty() || !reach(j)) continue;
          successor[i] = j;
          piece_to[i] = std::move(pieces);
          reaches[i] = 1;
          return true;
        }
      }
    }
    reaches[i] = 0;
    return false;
  };
  // The latest start first where the row before is trimmed, the earliest where the mission
  // starts: the least left out.
  int first = -1;
  for (int k = 0; k < n && first < 0; ++k) {
    const int i = prev == nullptr ? k : n - 1 - k;
    if (cands[i].start && !cands[i].goal && reach(i)) first = i;
  }
  if (first < 0) {
    const Vec2& stuck = cands[frontier].pose.position;
    return Refusal(stuck, cands[std::min(frontier + 1, n - 1)].pose.position);
  }
  if (trim_start) {
    *prev = Segment::Line(prev->type, prev->cell, prev->start, cands[first].pose.position);
  }
  int i = first;
  for (; !cands[i].goal; i = successor[i]) {
    for (Segment& s : piece_to[i]) out->push_back(std::move(s));
  }
  if (trim_end) *next = Segment::Line(next->type, next->cell, cands[i].pose.position, next->end);
  return Status::Ok();
}

Status Joiner::JoinPart(std::vector<Segment> run, Segment* next, std::vector<Segment>* out) const {
  Segment* prev = out->empty() ? nullptr : &out->back();
  // At the mission's ends the heading is free: a row too short to drive is left out there, and
  // so is a transit that only led to or from it (the mission starts at the transit's end).
  auto left_out = [this](const Segment& s) {
    return s.type == SegmentType::kTransit ||
           (s.type == SegmentType::kSwath && s.length_m < radius_m_);
  };
  auto keeps_one = [&run, prev, next] {
    return run.size() > 1 || prev != nullptr || next != nullptr;
  };
  while (prev == nullptr && !run.empty() && keeps_one() && left_out(run.front())) {
    run.erase(run.begin());
  }
  while (next == nullptr && !run.empty() && keeps_one() && left_out(run.back())) run.pop_back();
  if (run.empty()) return Status::Ok();
  // A part that is already straight and tangent at both ends stays as it is.
  double heading = prev != nullptr ? prev->HeadingAt(prev->length_m) : run.front().HeadingAt(0);
  bool straight = true;
  for (const Segment& s : run) {
    straight = straight && std::abs(WrapAngle(s.HeadingAt(0) - heading)) <= kStraightRad;
    heading = s.HeadingAt(0);
  }
  if (next != nullptr) {
    straight = straight && std::abs(WrapAngle(next->HeadingAt(0) - heading)) <= kStraightRad;
  }
  if (straight) {
    out->insert(out->end(), run.begin(), run.end());
    return Status::Ok();
  }
  Status joined = JoinRun(run, prev, next, out);
  if (joined.ok() || prev == nullptr || prev->type != SegmentType::kTurn) return joined;
  // A run that cannot be entered from the row-end turn before it (a row cut short by a slanted
  // wall, too short to straighten out on): the turn becomes part of the run, as its chord, and
  // the join starts from the row before the turn.
  std::vector<Segment> longer;
  Vec2 turn_end = out->back().end;
  while (!out->empty() && out->back().type == SegmentType::kTurn) out->pop_back();
  if (out->empty()) return joined;
  longer.push_back(
      Segment::Line(SegmentType::kTransit, run.front().cell, out->back().end, turn_end));
  longer.insert(longer.end(), run.begin(), run.end());
  return JoinRun(longer, &out->back(), next, out);
}

Status Joiner::JoinRunLines(const std::vector<Segment>& lines, Segment* next,
                            std::vector<Segment>* out) const {
  // The middle of a long line of a run is kept as it is (a join may trim its ends): the joins
  // work on the stretches around the corners, so their cost does not grow with the lines.
  const double keep_m = kPassEndOffsetsR[std::size(kPassEndOffsetsR) - 1] * radius_m_;
  std::vector<Segment> part;
  for (const Segment& s : lines) {
    if (s.length_m <= kSameM) continue;
    if (s.length_m <= 2 * keep_m + 4 * kSameM) {
      part.push_back(s);
      continue;
    }
    const Vec2 u = (s.end - s.start) / s.length_m;
    const Vec2 a = s.start + keep_m * u, b = s.end - keep_m * u;
    part.push_back(Segment::Line(s.type, s.cell, s.start, a));
    Segment middle = Segment::Line(s.type, s.cell, a, b);
    if (Status st = JoinPart(part, &middle, out); !st.ok()) return st;
    out->push_back(middle);
    part = {Segment::Line(s.type, s.cell, b, s.end)};
  }
  if (part.empty()) return Status::Ok();
  return JoinPart(part, next, out);
}

StatusOr<std::vector<Segment>> Joiner::Join(std::vector<Segment> segments) const {
  std::vector<Segment> out;
  out.reserve(segments.size());
  const size_t n = segments.size();
  // Rows taken into the run before them (see below), and the start of the last run that took
  // one: a run takes in one row at most (a car that cannot enter the next row either is refused
  // there rather than leaving the rows after it out).
  std::vector<char> in_run(n, 0);
  size_t took_row = n;
  auto run_line = [&](size_t k) { return in_run[k] || IsRunLine(segments[k], radius_m_); };
  for (size_t i = 0; i < n;) {
    if (!run_line(i)) {
      out.push_back(segments[i++]);
      continue;
    }
    size_t j = i;
    while (j < n && run_line(j)) ++j;
    // What joining the run may change at the end of `out`: the row-end turns before it and the
    // line before them.
    size_t kept = out.size();
    while (kept > 0 && out[kept - 1].type == SegmentType::kTurn) --kept;
    kept = kept > 0 ? kept - 1 : 0;
    const std::vector<Segment> tail(out.begin() + static_cast<long>(kept), out.end());
    const std::vector<Segment> lines(segments.begin() + static_cast<long>(i),
                                     segments.begin() + static_cast<long>(j));
    Status joined = JoinRunLines(lines, j < n ? &segments[j] : nullptr, &out);
    if (!joined.ok()) {
      // A row the car cannot turn into from the run before it (the opposite piece of a row a
      // few centimetres away, in a corner too tight to turn in) becomes part of that run: the
      // join enters it farther along or passes it by, and the run is joined again.
      const bool row_after = j < n && segments[j].type == SegmentType::kSwath &&
                             segments[j].kind == SegmentKind::kLine;
      if (!row_after || took_row == i) return joined;
      took_row = i;
      out.resize(kept);
      out.insert(out.end(), tail.begin(), tail.end());
      in_run[j] = 1;
      continue;
    }
    i = j;
  }
  return out;
}

}  // namespace furrow
