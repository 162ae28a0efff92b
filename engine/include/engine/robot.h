// The robot as the planner and the controllers see it: one place for its parameters and units.
//
// Contract: defaults are the paper's seeding robot (section 3); Validate() names the first
// parameter that is not positive and finite.
#pragma once

#include "engine/status.h"

namespace furrow {

struct RobotParams {
  double width_m = 0.3;        // footprint width; the planner keeps width/2 clear each side
  double length_m = 0.4;       // body length
  double wheelbase_m = 0.3;    // front to rear axle (car-like plant)
  double max_speed_mps = 3.0;  // paper: 3 m/s
  double max_angular_speed_radps = 2.0;  // paper: 2 rad/s
  double min_turn_radius_m = 0.15;       // paper's semicircle at 0.3 m spacing
  // The paper's robot averaged 990 m in 27 min, about 0.61 m/s; we cruise at 0.6 m/s.
  double cruise_speed_mps = 0.6;
  double max_accel_mps2 = 0.5;  // bounds the reference speed profile's ramps

  Status Validate() const;
};

}  // namespace furrow
