// Planar geometry vocabulary shared by every engine stage.
//
// Contract: all coordinates are metres in a local Cartesian frame (X east/long side, Y north/short
// side); angles are radians, counter-clockwise from +X, unless a name says `_deg`. A Ring is a
// simple polygon's vertex list without the closing repeat; orientation is free on input and
// normalised by the field model.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace furrow {

using Vec2 = Eigen::Vector2d;
using Ring = std::vector<Vec2>;

// Rotates p by angle_rad about the origin.
inline Vec2 Rotate(const Vec2& p, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

// Signed area (positive for counter-clockwise rings).
double SignedArea(const Ring& ring);

// "(x, y)" with millimetres, for messages that name a place.
std::string FormatPoint(const Vec2& p);

}  // namespace furrow

namespace furrow {

// A polygon with holes: `outer` counter-clockwise, `holes` clockwise once normalised.
struct Polygon {
  Ring outer;
  std::vector<Ring> holes;
};
using MultiPolygon = std::vector<Polygon>;

}  // namespace furrow
