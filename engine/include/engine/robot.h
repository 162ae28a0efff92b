// The robot model as the planner, the simulator, the agent and the API see it: one place for its
// kinematics, body, working width, margin and limits, with their units.
//
// Contract: defaults are the paper's seeding robot (section 3): car-like (front-steered, driven
// by the rear wheels), 0.4 m x 0.3 m, 3 m/s, 2 rad/s. Poses, planned paths and tracked
// trajectories are those of the robot's reference point: the middle of the rear axle for `car`
// (what the bicycle plant integrates and Stanley projects forward from), the middle of the
// drive axle for `differential` (the unicycle plant's point). The body outline is a polygon in
// the robot frame (x forward, y left, metres) around that point. The working width is the plan's
// swath_width_m (PlanParams), not a member here: the swaths are spaced by the tool's width.
// Check() names the first member that is not positive and finite (kInvalidArgument), that lies
// outside its plausible range below (kOutOfRange, the message states the range), or that
// breaks a rule between members; the message reads "robot <member> ...". Validate() is its
// status.
#pragma once

#include <optional>
#include <string_view>

#include "engine/geometry.h"
#include "engine/status.h"

namespace furrow {

// An inclusive range of plausible values.
struct PlausibleRange {
  double min = 0;
  double max = 0;
};

// How the robot turns. `car`: front-steered, a minimum turning radius and a steering-rate limit,
// reversing only when reverse_allowed. `differential`: may pivot on the spot and reverse.
enum class Kinematics { kCar, kDifferential };
const char* KinematicsName(Kinematics kinematics);  // "car", "differential"
std::optional<Kinematics> ParseKinematics(std::string_view name);

struct RobotParams {
  // Plausible for a field robot, from a slow seeding robot to a tractor-drawn drill: a value
  // outside is a typo or a unit mistake, and would plan speeds that round to 0 or ramps and turns
  // that take hours. cruise_speed_mps must also not exceed max_speed_mps.
  static constexpr PlausibleRange kSpeedRangeMps{0.05, 10};  // max_speed_mps, cruise_speed_mps
  static constexpr PlausibleRange kAngularSpeedRangeRadps{0.05, 10};  // also the steering rate
  static constexpr PlausibleRange kAccelRangeMps2{0.05, 10};
  // Footprint vertices: an outline, not a survey.
  static constexpr int kMaxFootprintVertices = 64;

  double width_m = 0.3;        // body width; the planner keeps the wider of it and the swath /2
  double length_m = 0.4;       // body length
  double wheelbase_m = 0.3;    // front to rear axle (car-like plant)
  double max_speed_mps = 3.0;  // paper: 3 m/s
  double max_angular_speed_radps = 2.0;  // paper: 2 rad/s
  double min_turn_radius_m = 0.15;       // paper's semicircle at 0.3 m spacing
  // The paper's robot averaged 990 m in 27 min, about 0.61 m/s; we cruise at 0.6 m/s.
  double cruise_speed_mps = 0.6;
  double max_accel_mps2 = 0.5;               // bounds the reference speed profile's ramps
  Kinematics kinematics = Kinematics::kCar;  // the paper's robot is car-like
  bool reverse_allowed = false;              // car only: may it drive backwards (cusps)
  // Front-wheel steering rate (car): the simulated servo's rate limit (plant.h, 4 rad/s).
  double max_steering_rate_radps = 4.0;
  // The body outline in the robot frame; empty: the box length_m x width_m (see Outline()).
  // When given, it must be simple, contain the reference point, and fit the box's width_m and
  // length_m (the planner keeps width_m / 2 clear each side).
  Ring footprint;
  // Safety margin kept between the body and the boundary or obstacles. 5 cm: the default
  // controller (tuned-law+ff-pi) on the bicycle plant over the paper mission keeps 95 % of its
  // samples within 2.6 cm of the path and its turns within 2.3 cm (docs/robot.md).
  double clearance_m = 0.05;

  // The body outline used everywhere: `footprint`, or the box length_m x width_m; for `car`
  // the box sits wheelbase_m / 2 ahead of the rear axle (the axles centred in the body), for
  // `differential` it is centred on the drive axle. Counter-clockwise.
  Ring Outline() const;

  // What Check() found: the member at fault (nullptr when none) and why.
  struct Issue {
    const char* member = nullptr;
    Status status;
  };
  Issue Check() const;
  Status Validate() const { return Check().status; }
};

}  // namespace furrow
