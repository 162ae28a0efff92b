// Private: Dubins curves, the shortest forward paths of bounded curvature between two poses,
// as the mission's line and arc segments, from their closed forms (Shkel and Lumelsky 2001).
// tests/engine/dubins_test.cc checks them against OMPL's DubinsStateSpace; the engine does not
// call OMPL itself: its Debian build keeps assertions on, and its LSL assertion aborts on
// nearly coincident poses (seen in the 100 ha benchmark), which a daemon must not do.
//
// Contract: Words(from, to) gives every one of the six words (LSL, RSR, LSR, RSL, RLR, LRL)
// that exists for the two poses, shortest first. Each starts at `from.position` heading
// `from.heading_rad`, ends at `to.position` (within 1e-6 m) heading `to.heading_rad`, is
// tangent-continuous, and every arc has radius exactly `radius_m`; pieces shorter than 1e-9 m
// are dropped, so a straight join is one line and coincident poses give one empty word.
// Shortest() is the first word. Thread-safe (const calls only).
#pragma once

#include <vector>

#include "engine/mission.h"

namespace furrow {

struct Pose {
  Vec2 position = Vec2::Zero();
  double heading_rad = 0;
};

class DubinsCurves {
 public:
  explicit DubinsCurves(double radius_m) : radius_m_(radius_m) {}

  std::vector<std::vector<Segment>> Words(const Pose& from, const Pose& to, SegmentType type,
                                          int cell) const;
  std::vector<Segment> Shortest(const Pose& from, const Pose& to, SegmentType type, int cell) const;
  double radius_m() const { return radius_m_; }

 private:
  double radius_m_;
};

}  // namespace furrow
