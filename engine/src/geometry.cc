#include "engine/geometry.h"

#include <cmath>
#include <cstdio>

namespace furrow {

double WrapAngle(double angle_rad) {
  double a = std::fmod(angle_rad + M_PI, 2 * M_PI);
  if (a <= 0) a += 2 * M_PI;
  return a - M_PI;
}

double SignedArea(const Ring& ring) {
  double twice = 0;
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[(i + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return twice / 2;
}

std::string FormatPoint(const Vec2& p) {
  char text[64];
  std::snprintf(text, sizeof text, "(%.3f, %.3f)", p.x(), p.y());
  return text;
}

}  // namespace furrow
