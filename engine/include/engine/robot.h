// The robot as the planner and the controllers see it: one place for its parameters and units.
//
// Contract: defaults are the paper's seeding robot (section 3). Check() names the first member
// that is not positive and finite (kInvalidArgument), that lies outside its plausible range
// below (kOutOfRange, the message states the range), or that breaks a rule between members
// (cruise above max speed); the message reads "robot <member> ...". Validate() is its status.
#pragma once

#include "engine/status.h"

namespace furrow {

// An inclusive range of plausible values.
struct PlausibleRange {
  double min = 0;
  double max = 0;
};

struct RobotParams {
  // Plausible for a field robot, from a slow seeding robot to a tractor-drawn drill: a value
  // outside is a typo or a unit mistake, and would plan speeds that round to 0 or ramps and turns
  // that take hours. cruise_speed_mps must also not exceed max_speed_mps.
  static constexpr PlausibleRange kSpeedRangeMps{0.05, 10};  // max_speed_mps, cruise_speed_mps
  static constexpr PlausibleRange kAngularSpeedRangeRadps{0.05, 10};
  static constexpr PlausibleRange kAccelRangeMps2{0.05, 10};

  double width_m = 0.3;        // footprint width; the planner keeps width/2 clear each side
  double length_m = 0.4;       // body length
  double wheelbase_m = 0.3;    // front to rear axle (car-like plant)
  double max_speed_mps = 3.0;  // paper: 3 m/s
  double max_angular_speed_radps = 2.0;  // paper: 2 rad/s
  double min_turn_radius_m = 0.15;       // paper's semicircle at 0.3 m spacing
  // The paper's robot averaged 990 m in 27 min, about 0.61 m/s; we cruise at 0.6 m/s.
  double cruise_speed_mps = 0.6;
  double max_accel_mps2 = 0.5;  // bounds the reference speed profile's ramps

  // What Check() found: the member at fault (nullptr when none) and why.
  struct Issue {
    const char* member = nullptr;
    Status status;
  };
  Issue Check() const;
  Status Validate() const { return Check().status; }
};

}  // namespace furrow
