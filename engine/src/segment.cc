#include <cmath>

#include "engine/mission.h"

namespace furrow {

const char* SegmentTypeName(SegmentType type) {
  switch (type) {
    case SegmentType::kSwath:
      return "swath";
    case SegmentType::kTurn:
      return "turn";
    case SegmentType::kTransit:
      return "transit";
    case SegmentType::kHeadland:
      return "headland";
  }
  return "?";
}

const char* SegmentKindName(SegmentKind kind) {
  return kind == SegmentKind::kLine ? "line" : "arc";
}

const char* CellOrderName(CellOrderMethod order) {
  return order == CellOrderMethod::kPaper ? "paper" : "ga";
}

Segment Segment::Line(SegmentType type, int cell, const Vec2& a, const Vec2& b) {
  Segment s;
  s.type = type;
  s.kind = SegmentKind::kLine;
  s.cell = cell;
  s.start = a;
  s.end = b;
  s.length_m = (b - a).norm();
  return s;
}

Segment Segment::Arc(SegmentType type, int cell, const Vec2& center, double radius_m,
                     double start_angle_rad, double sweep_rad) {
  Segment s;
  s.type = type;
  s.kind = SegmentKind::kArc;
  s.cell = cell;
  s.center = center;
  s.radius_m = radius_m;
  s.sweep_rad = sweep_rad;
  s.start = center + radius_m * Vec2(std::cos(start_angle_rad), std::sin(start_angle_rad));
  const double end_angle = start_angle_rad + sweep_rad;
  s.end = center + radius_m * Vec2(std::cos(end_angle), std::sin(end_angle));
  s.length_m = radius_m * std::abs(sweep_rad);
  return s;
}

Vec2 Segment::PointAt(double s_m) const {
  if (kind == SegmentKind::kLine) {
    if (length_m <= 0) return start;
    return start + (end - start) * (s_m / length_m);
  }
  const Vec2 r0 = start - center;
  const double angle = std::atan2(r0.y(), r0.x()) + std::copysign(s_m / radius_m, sweep_rad);
  return center + radius_m * Vec2(std::cos(angle), std::sin(angle));
}

double Segment::HeadingAt(double s_m) const {
  if (kind == SegmentKind::kLine) {
    const Vec2 d = end - start;
    return std::atan2(d.y(), d.x());
  }
  const Vec2 r = PointAt(s_m) - center;
  const double radial = std::atan2(r.y(), r.x());
  return WrapAngle(radial + (sweep_rad > 0 ? M_PI / 2 : -M_PI / 2));
}

double Segment::Curvature() const {
  if (kind == SegmentKind::kLine || radius_m <= 0) return 0;
  return (sweep_rad > 0 ? 1.0 : -1.0) / radius_m;
}

MissionStats SummarizeSegments(const std::vector<Segment>& segments) {
  MissionStats stats;
  bool in_turn = false;
  for (const Segment& s : segments) {
    stats.path_length_m += s.length_m;
    switch (s.type) {
      case SegmentType::kSwath:
      case SegmentType::kHeadland:
        stats.working_length_m += s.length_m;
        break;
      case SegmentType::kTurn:
        stats.turn_length_m += s.length_m;
        break;
      case SegmentType::kTransit:
        stats.transit_length_m += s.length_m;
        break;
    }
    if (s.type == SegmentType::kTurn && !in_turn) ++stats.turns;
    in_turn = s.type == SegmentType::kTurn;
  }
  return stats;
}

}  // namespace furrow
