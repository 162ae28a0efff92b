#include "engine/field.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "bg.h"

namespace furrow {

namespace {

using Part = ErrorLocation::Part;

std::string RingName(int obstacle_index) {
  return obstacle_index < 0 ? std::string("boundary")
                            : "obstacle " + std::to_string(obstacle_index);
}

// A failure of one ring: "<ring>: <detail>", located at the ring (and a vertex, -1 for none).
Status RingFailure(StatusCode code, int obstacle_index, const std::string& detail,
                   int vertex = -1) {
  ErrorLocation where;
  where.part = obstacle_index < 0 ? Part::kBoundary : Part::kObstacle;
  where.index = obstacle_index;
  where.vertex = vertex;
  where.detail = detail;
  return Status(code, RingName(obstacle_index) + ": " + detail).WithLocation(std::move(where));
}

// A ring's own defect: a code, what is wrong, and the vertex at fault (-1 for the ring).
struct RingDefect {
  StatusCode code = StatusCode::kInvalidArgument;
  std::string detail;
  int vertex = -1;
};

// Checks numbers, drops repeated consecutive vertices and a closing repeat, and requires three
// distinct vertices.
std::optional<RingDefect> CleanRing(const Ring& ring, const FieldLimits& limits, Ring* out) {
  out->clear();
  out->reserve(ring.size());
  for (size_t i = 0; i < ring.size(); ++i) {
    const Vec2& p = ring[i];
    const int vertex = static_cast<int>(i);
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      return RingDefect{StatusCode::kInvalidArgument,
                        "vertex " + std::to_string(i) + " has a non-finite coordinate", vertex};
    }
    if (std::abs(p.x()) > limits.max_abs_coordinate_m ||
        std::abs(p.y()) > limits.max_abs_coordinate_m) {
      return RingDefect{StatusCode::kOutOfRange,
                        "vertex " + std::to_string(i) + " lies beyond " +
                            std::to_string(limits.max_abs_coordinate_m) + " m from the origin",
                        vertex};
    }
    if (out->empty() || (p - out->back()).norm() > 1e-9) out->push_back(p);
  }
  while (out->size() > 1 && (out->front() - out->back()).norm() <= 1e-9) out->pop_back();
  if (out->size() < 3)
    return RingDefect{StatusCode::kInvalidArgument, "fewer than 3 distinct vertices"};
  if (SignedArea(*out) < 0)
    std::reverse(out->begin(), out->end());  // counter-clockwise from here on
  return std::nullopt;
}

// Self-intersections first: a figure-of-eight can have zero signed area.
std::optional<RingDefect> CheckSimple(const bgx::Polygon& polygon) {
  boost::geometry::validity_failure_type failure;
  const bool valid = boost::geometry::is_valid(polygon, failure);
  if ((!valid && failure == boost::geometry::failure_self_intersections) ||
      boost::geometry::intersects(polygon.outer())) {
    return RingDefect{StatusCode::kInvalidArgument,
                      "edges intersect each other (self-intersection)"};
  }
  if (std::abs(boost::geometry::area(polygon)) < 1e-9) {
    return RingDefect{StatusCode::kInvalidArgument, "zero area"};
  }
  if (valid) return std::nullopt;
  switch (failure) {
    case boost::geometry::failure_spikes:
      return RingDefect{StatusCode::kInvalidArgument,
                        "has a spike (an edge doubles back on itself)"};
    case boost::geometry::failure_wrong_topological_dimension:
    case boost::geometry::failure_few_points:
      return RingDefect{StatusCode::kInvalidArgument, "fewer than 3 distinct vertices"};
    default:
      return RingDefect{StatusCode::kInvalidArgument,
                        std::string("not a simple polygon (") +
                            boost::geometry::validity_failure_type_message(failure) + ")"};
  }
}

// CleanRing, then CheckSimple: the ring as a polygon, or its defect.
std::optional<RingDefect> CleanSimpleRing(const Ring& ring, const FieldLimits& limits, Ring* out,
                                          bgx::Polygon* polygon) {
  if (std::optional<RingDefect> defect = CleanRing(ring, limits, out)) return defect;
  polygon->outer() = bgx::ToBgRing(*out);
  return CheckSimple(*polygon);
}

}  // namespace

StatusOr<Ring> ValidateSimpleRing(const Ring& ring, const std::string& name) {
  Ring clean;
  bgx::Polygon polygon;
  if (std::optional<RingDefect> defect = CleanSimpleRing(ring, FieldLimits{}, &clean, &polygon)) {
    return Status(defect->code, name + ": " + defect->detail);
  }
  return clean;
}

StatusOr<ValidField> ValidateField(const Field& field, const FieldLimits& limits) {
  namespace bg = boost::geometry;
  if (static_cast<int>(field.obstacles.size()) > limits.max_obstacles) {
    return Status::OutOfRange("field has " + std::to_string(field.obstacles.size()) +
                              " obstacles; the limit is " + std::to_string(limits.max_obstacles));
  }
  size_t vertices = field.boundary.size();
  for (const auto& o : field.obstacles) vertices += o.size();
  if (vertices > static_cast<size_t>(limits.max_vertices)) {
    return Status::OutOfRange("field has " + std::to_string(vertices) + " vertices; the limit is " +
                              std::to_string(limits.max_vertices));
  }

  const double checks =
      static_cast<double>(field.obstacles.size()) * static_cast<double>(field.boundary.size());
  if (checks > limits.max_obstacle_boundary_vertex_checks) {
    return Status::OutOfRange(
        "field has " + std::to_string(field.obstacles.size()) + " obstacles and " +
        std::to_string(field.boundary.size()) + " boundary vertices; their product is limited to " +
        std::to_string(static_cast<long long>(limits.max_obstacle_boundary_vertex_checks)));
  }

  ValidField out;
  out.field.name = field.name;
  bgx::Polygon boundary_bg;
  if (std::optional<RingDefect> defect =
          CleanSimpleRing(field.boundary, limits, &out.field.boundary, &boundary_bg)) {
    return RingFailure(defect->code, -1, defect->detail, defect->vertex);
  }
  bgx::Box box;
  bg::envelope(boundary_bg, box);
  const double extent = std::max(box.max_corner().x() - box.min_corner().x(),
                                 box.max_corner().y() - box.min_corner().y());
  if (extent > limits.max_extent_m) {
    const std::string message = "boundary spans " + std::to_string(extent) + " m; the limit is " +
                                std::to_string(limits.max_extent_m) + " m";
    ErrorLocation where;
    where.part = Part::kBoundary;
    where.detail = message;
    return Status::OutOfRange(message).WithLocation(std::move(where));
  }

  bgx::MultiPolygon blocked;
  std::vector<bgx::MultiPolygon> pieces;  // each obstacle, then partial unions
  for (size_t i = 0; i < field.obstacles.size(); ++i) {
    const int index = static_cast<int>(i);
    Ring ring;
    bgx::Polygon obstacle;
    if (std::optional<RingDefect> defect =
            CleanSimpleRing(field.obstacles[i], limits, &ring, &obstacle)) {
      return RingFailure(defect->code, index, defect->detail, defect->vertex);
    }
    if (!bg::covered_by(obstacle, boundary_bg)) {
      if (!bg::intersects(obstacle, boundary_bg) || bg::touches(obstacle, boundary_bg)) {
        return RingFailure(StatusCode::kInvalidArgument, index, "lies outside the boundary");
      }
      // Name a vertex that is outside, to make the error actionable.
      for (const Vec2& p : ring) {
        if (!bg::covered_by(bgx::ToBg(p), boundary_bg)) {
          return RingFailure(StatusCode::kInvalidArgument, index,
                             "crosses the boundary (vertex " + FormatPoint(p) + " is outside)");
        }
      }
      return RingFailure(StatusCode::kInvalidArgument, index, "crosses the boundary");
    }
    std::reverse(ring.begin(), ring.end());  // obstacles clockwise, as holes
    out.field.obstacles.push_back(ring);
    pieces.push_back(bgx::MultiPolygon{obstacle});
  }
  // Overlapping and touching obstacles are merged: their union blocks the same ground. Merged
  // pairwise, level by level: adding them one by one to a growing union took time quadratic in
  // their number (seconds for 1,000 obstacles).
  while (pieces.size() > 1) {
    std::vector<bgx::MultiPolygon> next((pieces.size() + 1) / 2);
    for (size_t i = 0; i + 1 < pieces.size(); i += 2) {
      bg::union_(pieces[i], pieces[i + 1], next[i / 2]);
    }
    if (pieces.size() % 2 == 1) next.back() = std::move(pieces.back());
    pieces = std::move(next);
  }
  if (!pieces.empty()) blocked = std::move(pieces.front());

  bgx::MultiPolygon free_space;
  bgx::MultiPolygon boundary_mp{boundary_bg};
  bg::difference(boundary_mp, blocked, free_space);
  out.free_area_m2 = bg::area(free_space);
  if (out.free_area_m2 < 1e-6) {
    ErrorLocation where;
    where.part = Part::kObstacles;
    where.detail = "they cover the whole field, no free area is left";
    return Status::InvalidArgument("obstacles: " + where.detail).WithLocation(std::move(where));
  }
  out.free_space = bgx::FromBg(free_space);
  return out;
}

}  // namespace furrow
