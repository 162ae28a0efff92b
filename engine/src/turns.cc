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
  if (d >= 2 * r - 1e-9) {
    shape.checks.push_back({Vec2(0, d / 2), d / 2});
    shape.pieces.push_back(arc(Vec2(0, d / 2), d / 2, -M_PI / 2, M_PI));
    shape.reach_m = d / 2;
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

TurnShape KTurn(double radius_m, double spacing_m) {
  const double r = radius_m, d = spacing_m;
  const double alpha = std::acos(std::clamp((2 * r - d) / (4 * r), -1.0, 1.0));
  const double sa = std::sin(alpha), ca = std::cos(alpha);
  const Vec2 c1(0, r), c2(2 * r * sa, r - 2 * r * ca), c3(0, r - 4 * r * ca);
  TurnShape shape;
  Segment back = Segment::Arc(SegmentType::kTurn, 0, c2, r, alpha + M_PI / 2, M_PI - 2 * alpha);
  back.reverse = true;
  shape.pieces = {Segment::Arc(SegmentType::kTurn, 0, c1, r, -M_PI / 2, alpha), back,
                  Segment::Arc(SegmentType::kTurn, 0, c3, r, M_PI / 2 - alpha, alpha)};
  // Points along each arc, s apart at most: a disc of the half-width + s / 2 around each covers
  // the band between two of them.
  for (const Segment& piece : shape.pieces) {
    const int n = 16;
    const double s = piece.length_m / n;
    for (int i = 0; i <= n; ++i) shape.checks.push_back({piece.PointAt(i * s), s / 2});
  }
  shape.reach_m = r * sa;
  return shape;
}

double TurnTime(const TurnShape& shape, const RobotParams& robot) {
  const double cruise = std::min(robot.cruise_speed_mps, robot.max_speed_mps);
  double t_s = 0;
  for (size_t i = 0; i < shape.pieces.size(); ++i) {
    const Segment& piece = shape.pieces[i];
    const double k = std::abs(piece.Curvature());
    const double v = k > 0 ? std::min(cruise, robot.max_angular_speed_radps / k) : cruise;
    t_s += piece.length_m / v;
    if (i > 0 && piece.reverse != shape.pieces[i - 1].reverse) t_s += v / robot.max_accel_mps2;
  }
  return t_s;
}

TurnShape ReversingTurnPlanner::Shape(double spacing_m) const {
  TurnShape arc = arcs_.Shape(spacing_m);
  if (spacing_m >= 2 * robot_.min_turn_radius_m) return arc;
  TurnShape k = KTurn(robot_.min_turn_radius_m, spacing_m);
  return TurnTime(k, robot_) < TurnTime(arc, robot_) ? k : arc;
}

std::unique_ptr<TurnPlanner> MakeTurnPlanner(const RobotParams& robot) {
  if (robot.kinematics == Kinematics::kCar && robot.reverse_allowed) {
    return std::make_unique<ReversingTurnPlanner>(robot);
  }
  return std::make_unique<ArcTurnPlanner>(robot.min_turn_radius_m);
}

}  // namespace furrow
