// Private: Boost.Geometry types and conversions from the engine's public geometry.
#pragma once

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/linestring.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/segment.hpp>

#include "engine/geometry.h"

namespace furrow::bgx {

namespace bg = boost::geometry;
using Point = bg::model::d2::point_xy<double>;
using Polygon = bg::model::polygon<Point, /*clockwise=*/false, /*closed=*/true>;
using MultiPolygon = bg::model::multi_polygon<Polygon>;
using Ring = Polygon::ring_type;
using Linestring = bg::model::linestring<Point>;
using Box = bg::model::box<Point>;
using SegmentBg = bg::model::segment<Point>;

inline Point ToBg(const Vec2& p) {
  return {p.x(), p.y()};
}
inline Vec2 FromBg(const Point& p) {
  return {p.x(), p.y()};
}

inline Ring ToBgRing(const furrow::Ring& ring) {
  Ring out;
  out.reserve(ring.size() + 1);
  for (const auto& p : ring) out.push_back(ToBg(p));
  if (!ring.empty()) out.push_back(ToBg(ring.front()));
  return out;
}

inline furrow::Ring FromBgRing(const Ring& ring) {
  furrow::Ring out;
  if (ring.size() < 2) return out;
  out.reserve(ring.size() - 1);
  for (size_t i = 0; i + 1 < ring.size(); ++i) out.push_back(FromBg(ring[i]));
  return out;
}

inline Polygon ToBg(const furrow::Polygon& poly) {
  Polygon out;
  out.outer() = ToBgRing(poly.outer);
  for (const auto& h : poly.holes) out.inners().push_back(ToBgRing(h));
  bg::correct(out);
  return out;
}

inline MultiPolygon ToBg(const furrow::MultiPolygon& mp) {
  MultiPolygon out;
  for (const auto& p : mp) out.push_back(ToBg(p));
  return out;
}

inline furrow::Polygon FromBg(const Polygon& poly) {
  furrow::Polygon out;
  out.outer = FromBgRing(poly.outer());
  for (const auto& h : poly.inners()) out.holes.push_back(FromBgRing(h));
  return out;
}

inline furrow::MultiPolygon FromBg(const MultiPolygon& mp) {
  furrow::MultiPolygon out;
  for (const auto& p : mp) out.push_back(FromBg(p));
  return out;
}

}  // namespace furrow::bgx
