// Private: distances from the robot's centre to the walls (boundary and obstacle edges) of the
// free space, in one frame. The in-cell planner asks it where rows may run and where turns fit.
#pragma once

#include <boost/geometry/index/rtree.hpp>
#include <utility>
#include <vector>

#include "bg.h"

namespace furrow {

class Clearance {
 public:
  explicit Clearance(const MultiPolygon& free_space);

  // Distance from p to the nearest wall.
  double Distance(const Vec2& p) const;

  // Open x-intervals of the row at height y, within [x0, x1], where the centre would come closer
  // than `radius_m` to a wall. Unsorted, may overlap.
  std::vector<std::pair<double, double>> ForbiddenOnRow(double y, double x0, double x1,
                                                        double radius_m) const;

  // Smallest distance from the segment a-b to the walls (searching up to `radius_m` away; returns
  // radius_m when nothing is closer).
  double SegmentDistance(const Vec2& a, const Vec2& b, double radius_m) const;

  // True when p lies inside the free space (or on its border).
  bool Inside(const Vec2& p) const;

 private:
  using Value = bgx::SegmentBg;
  boost::geometry::index::rtree<Value, boost::geometry::index::rstar<16>> walls_;
  bgx::MultiPolygon free_space_;
};

}  // namespace furrow
