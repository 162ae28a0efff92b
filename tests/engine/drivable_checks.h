// Checks that a car's mission is drivable, shared by the joins tests, the drivable property test
// and the radius sweep: tangent-continuous, no stop inside, curvature bounded, the centre in C,
// and the whole body with its margin inside the free area.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/body_clearance.h"
#include "engine/coverage.h"
#include "engine/field.h"
#include "engine/mission.h"
#include "engine/src/control/path_stops.h"

namespace furrow::testing {

// The largest heading change at a joint of the mission's segments (radians).
inline double LargestJointTurn(const std::vector<Segment>& segments) {
  double largest = 0;
  const Segment* before = nullptr;
  for (const Segment& s : segments) {
    if (s.length_m <= 1e-9) continue;
    if (before != nullptr) {
      largest = std::max(largest,
                         std::abs(WrapAngle(s.HeadingAt(0) - before->HeadingAt(before->length_m))));
    }
    before = &s;
  }
  return largest;
}

// A car's mission: tangent-continuous, no stop inside (PathStops gives only the end), every arc
// within the curvature bound, the centre in C (it keeps CentreClearance(), the disc holding the
// body at any heading and the margin, within 1 mm).
inline void ExpectCurvatureBounded(const Field& field, const Mission& m) {
  ASSERT_FALSE(m.segments.empty());
  EXPECT_LE(LargestJointTurn(m.segments), 1e-6);
  EXPECT_EQ(PathStops(m.path).size(), 1u) << "a stop inside the mission";
  const double max_curvature = 1 / m.params.robot.min_turn_radius_m + 1e-6;
  for (size_t i = 0; i < m.segments.size(); ++i) {
    EXPECT_LE(std::abs(m.segments[i].Curvature()), max_curvature) << "segment " << i;
  }
  const double centre_clearance = CentreClearance(m.params.robot, m.params.swath_width_m);
  EXPECT_GE(MinClearance(ValidateField(field)->free_space, m.segments), centre_clearance - 1e-3)
      << "the centre leaves C";
}

// The body (robot.Outline()) swept along the segments keeps the robot's clearance_m from every
// wall (engine/body_clearance.h), as the planner's verify stage requires.
inline void ExpectBodyInside(const Field& field, const Mission& m) {
  const BodyClearance body =
      MeasureBodyClearance(ValidateField(field)->free_space, m.params.robot.Outline(), m.segments);
  EXPECT_TRUE(body.Holds(m.params.robot.clearance_m))
      << "the body comes " << body.min_clearance_m << " m from a wall at (" << body.where.x()
      << ", " << body.where.y() << "), segment " << body.segment << "; clearance_m "
      << m.params.robot.clearance_m;
}

}  // namespace furrow::testing
