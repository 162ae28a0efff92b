#include "turns.h"

#include <algorithm>
#include <cmath>

namespace furrow {

namespace {

// Bulb turn geometry for spacing d below twice the radius R: the large arc's centre lies c ahead
// of the rows, beta is where the small arcs meet it.
struct Bulb {
  double c, beta;
  Bulb(double d, double radius) {
    const double k = d / 2 + radius;
    c = std::sqrt(std::max(0.0, 4 * radius * radius - k * k));
    beta = std::atan2(k, c);
  }
};

}  // namespace

TurnShape ArcTurnPlanner::Shape(double spacing_m) const {
  const double d = spacing_m, r = radius_m_;
  auto arc = [](const Vec2& center, double radius, double start, double sweep) {
    return Segment::Arc(SegmentType::kTurn, 0, center, radius, start, sweep);
  };
  TurnShape shape;
  if (d <= 2 * r + 1e-9 && d >= 2 * r - 1e-9) {
    shape.checks.push_back({Vec2(0, d / 2), d / 2});
    shape.pieces.push_back(arc(Vec2(0, d / 2), d / 2, -M_PI / 2, M_PI));
    shape.reach_m = d / 2;
    return shape;
  }
  if (d > 2 * r) {
    // Discs around the arcs' centres, and around points of the line x = 0 between them at most r
    // apart: a disc of r + half-width + s^2 / (8 r) around each covers the straight's band
    // between two of them, s apart (sqrt((r + h)^2 + (s/2)^2) <= r + h + s^2 / (8 (r + h))).
    const double straight = d - 2 * r;
    const int gaps = std::max(1, static_cast<int>(std::ceil(straight / r)));
    const double s = straight / gaps;
    for (int i = 0; i <= gaps; ++i) {
      shape.checks.push_back({Vec2(0, r + i * s), r + s * s / (8 * r)});
    }
    shape.pieces = {arc(Vec2(0, r), r, -M_PI / 2, M_PI / 2),
                    Segment::Line(SegmentType::kTurn, 0, Vec2(r, r), Vec2(r, d - r)),
                    arc(Vec2(0, d - r), r, 0, M_PI / 2)};
    shape.reach_m = r;
    return shape;
  }
  const Bulb bulb(d, r);
  shape.checks.push_back({Vec2(bulb.c, d / 2), r});
  for (double t : {0.25, 0.5, 0.75, 1.0}) {
    const double a = M_PI / 2 - t * (M_PI / 2 - bulb.beta);
    const Vec2 p1 = Vec2(0, -r) + r * Vec2(std::cos(a), std::sin(a));
    shape.checks.push_back({p1, 0});
    shape.checks.push_back({Vec2(p1.x(), d - p1.y()), 0});
  }
  const double small = M_PI / 2 - bulb.beta;
  shape.pieces = {arc(Vec2(0, -r), r, M_PI / 2, -small),
                  arc(Vec2(bulb.c, d / 2), r, bulb.beta - M_PI, 2 * M_PI - 2 * bulb.beta),
                  arc(Vec2(0, d + r), r, -bulb.beta, -small)};
  shape.reach_m = bulb.c + r;
  return shape;
}

int ArcTurnPlanner::RowJump(double spacing_m) const {
  // The semicircle's test in Shape(), on k rows' spacing (capped: more rows than any cell has).
  const double k = std::ceil((2 * radius_m_ - 1e-9) / spacing_m);
  return static_cast<int>(std::clamp(k, 1.0, 1e6));
}

std::unique_ptr<TurnPlanner> MakeTurnPlanner(const RobotParams& robot) {
  return std::make_unique<ArcTurnPlanner>(robot.min_turn_radius_m);
}

}  // namespace furrow
