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
  const double d = spacing_m;
  TurnShape shape;
  if (d >= 2 * radius_m_ - 1e-9) {
    shape.checks.push_back({Vec2(0, d / 2), d / 2});
    shape.arcs.push_back({Vec2(0, d / 2), d / 2, -M_PI / 2, M_PI});
    shape.reach_m = d / 2;
    return shape;
  }
  const Bulb bulb(d, radius_m_);
  shape.checks.push_back({Vec2(bulb.c, d / 2), radius_m_});
  for (double t : {0.25, 0.5, 0.75, 1.0}) {
    const double a = M_PI / 2 - t * (M_PI / 2 - bulb.beta);
    const Vec2 p1 = Vec2(0, -radius_m_) + radius_m_ * Vec2(std::cos(a), std::sin(a));
    shape.checks.push_back({p1, 0});
    shape.checks.push_back({Vec2(p1.x(), d - p1.y()), 0});
  }
  const double small = M_PI / 2 - bulb.beta;
  shape.arcs = {{Vec2(0, -radius_m_), radius_m_, M_PI / 2, -small},
                {Vec2(bulb.c, d / 2), radius_m_, bulb.beta - M_PI, 2 * M_PI - 2 * bulb.beta},
                {Vec2(0, d + radius_m_), radius_m_, -bulb.beta, -small}};
  shape.reach_m = bulb.c + radius_m_;
  return shape;
}

std::unique_ptr<TurnPlanner> MakeTurnPlanner(const RobotParams& robot) {
  return std::make_unique<ArcTurnPlanner>(robot.min_turn_radius_m);
}

}  // namespace furrow
