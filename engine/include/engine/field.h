// The field model: a boundary polygon with obstacle polygons, in metres, local frame.
//
// Contract: ValidateField() accepts a field only if the planner can work on it, and otherwise
// returns kInvalidArgument / kOutOfRange with a message naming the ring and the vertex or
// obstacle at fault. Accepted fields are normalised: boundary counter-clockwise, obstacles
// clockwise, closing duplicates and repeated consecutive vertices removed, and overlapping or
// touching obstacles merged into one (their union), since they block the same ground.
// FreeSpace() is the boundary minus the obstacles, which may be several polygons when obstacles
// touch the boundary.
#pragma once

#include <string>
#include <vector>

#include "engine/geometry.h"
#include "engine/status.h"

namespace furrow {

struct FieldLimits {
  int max_vertices = 20000;  // over the boundary and all obstacles
  int max_obstacles = 1000;
  // Obstacles x boundary vertices: each obstacle is checked against the whole boundary (a
  // 16,000-vertex comb with 1,000 obstacles took minutes under the sanitizers), so the two
  // maxima above may not be reached together.
  double max_obstacle_boundary_vertex_checks = 2e6;
  double max_extent_m = 20000;  // bounding-box side
  double max_abs_coordinate_m = 1e7;
};

struct Field {
  std::string name;
  Ring boundary;
  std::vector<Ring> obstacles;
};

// A validated field: normalised rings plus the free space derived from them.
struct ValidField {
  Field field;              // normalised copy; obstacles as given (after de-duplication)
  MultiPolygon free_space;  // boundary minus the union of the obstacles
  double free_area_m2 = 0;
};

StatusOr<ValidField> ValidateField(const Field& field, const FieldLimits& limits = {});

// The checks ValidateField applies to each ring, for any polygon (a robot's outline): finite
// vertices, three distinct at least, no self-intersection, non-zero area; the message starts
// with `name`. Returns the ring without repeated vertices, counter-clockwise.
StatusOr<Ring> ValidateSimpleRing(const Ring& ring, const std::string& name);

}  // namespace furrow
