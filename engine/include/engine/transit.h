// Transit stage: shortest obstacle-free paths for the robot's centre between two points.
//
// Contract: the robot's centre must stay in the configuration space C, the free space eroded by
// `clearance_m` (the robot's half-width): then its footprint stays inside the boundary and out of
// every obstacle. TransitPlanner builds C once per field (Boost.Geometry buffer; the arcs around
// obstacle corners are polygons drawn just outside the true arcs, so every point of C, and every
// returned path, keeps the clearance to within `tolerance_m`) and answers shortest-path queries
// on the visibility graph of C's reflex vertices (A*, visibility tested lazily). Paths may run
// along C's border. Query points may lie on C's border (swath ends are tangent to walls): points
// within `tolerance_m` (1 mm) of C count as inside, and so do points exactly `clearance_m` from
// a wall or an obstacle corner. A query whose points are outside C, or in parts of C that do not
// connect, fails with kNotFound; C may have several parts, or none (the robot fits nowhere).
// Copies are cheap and share the precomputed data; the object is immutable, so concurrent
// queries are safe. A default-constructed planner has an empty C.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "engine/geometry.h"
#include "engine/status.h"

namespace furrow {

class TransitPlanner {
 public:
  static StatusOr<TransitPlanner> Create(const MultiPolygon& free_space, double clearance_m,
                                         double tolerance_m = 1e-3);

  // Shortest polyline from `from` to `to` (both included) that stays in C; the straight segment
  // {from, to} when the two points see each other (the common, fast case: a few R-tree queries).
  StatusOr<std::vector<Vec2>> ShortestPath(const Vec2& from, const Vec2& to) const;

  // True when the straight segment a-b stays in C (within the tolerance).
  bool Visible(const Vec2& a, const Vec2& b) const;

  // The configuration space C.
  const MultiPolygon& config_space() const;

  // Nodes of the visibility graph (reflex vertices of C): a shortest-path query costs up to
  // about their square.
  std::size_t graph_nodes() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace furrow
