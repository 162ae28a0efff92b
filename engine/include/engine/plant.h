// The simulated robot: kinematics, actuators and sensors.
//
// Contract: pure and deterministic. Plant::Step() advances one control period under a held
// normalised ActuatorCommand, in `substeps` equal sub-steps: each actuator's output follows
// its saturated target u * full_scale through dead time, a first-order lag (exact exponential
// over the sub-step) and a rate limit; the pose integrates along the arc of the sub-step's
// mean speed and turn rate (second order), plus the slip and the lateral drift. Dead time is
// resolved to the sub-step. With `ideal_actuators` the targets apply at once (no dead time,
// lag or rate limit; saturation stays). Measure() adds seeded Gaussian noise drawn by
// NormalRng, whose output depends only on the seed (no std:: distributions, so results are
// identical across standard libraries).
//
// Defaults, sized for the paper's 10 kg car-like robot (documented in notes/tracking.md):
//  drive: u = 1 -> 3 m/s (the paper's v_max); DC gear motor with the robot's inertia,
//         time constant 0.2 s, acceleration limit 2 m/s^2 (about 20 N of traction);
//  steering (bicycle): u = 1 -> 1.2 rad (the 0.15 m turn at 0.3 m wheelbase needs 1.107 rad),
//         servo time constant 0.08 s, rate limit 4 rad/s (about 0.26 s per 60 degrees);
//  turning (unicycle): u = 1 -> 2 rad/s (the paper's w_max), time constant 0.2 s (the same
//         drive motors), angular acceleration limit 8 rad/s^2;
//  dead time 20 ms on both channels (one frame of bus and PWM latency);
//  sensors: position 1 cm, heading 0.005 rad, speed 0.01 m/s, turn rate 0.01 rad/s (1 sigma).
#pragma once

#include <cstdint>
#include <deque>
#include <random>
#include <string_view>
#include <utility>

#include "engine/control.h"
#include "engine/geometry.h"
#include "engine/status.h"

namespace furrow {

enum class PlantKind { kUnicycle, kBicycle };
const char* PlantKindName(PlantKind kind);  // "unicycle", "bicycle"
StatusOr<PlantKind> ParsePlantKind(std::string_view name);

struct PlantParams {
  PlantKind kind = PlantKind::kBicycle;
  double wheelbase_m = 0.3;
  double drive_full_scale_mps = 3.0;
  double drive_time_constant_s = 0.2;
  double drive_accel_limit_mps2 = 2.0;
  double steering_limit_rad = 1.2;
  double steering_time_constant_s = 0.08;
  double steering_rate_limit_radps = 4.0;
  double turn_full_scale_radps = 2.0;
  double turn_time_constant_s = 0.2;
  double turn_accel_limit_radps2 = 8.0;
  double dead_time_s = 0.02;
  bool ideal_actuators = false;
  double slip_ratio = 0;          // ground speed = (1 - slip) * wheel speed; in [0, 1)
  Vec2 drift_mps = Vec2::Zero();  // world-frame drift velocity (a slope)

  Status Validate() const;
};

// The sign with which the steering signal acts on the turn rate: on the bicycle, the front wheels
// turn the robot the other way when it backs up (w = v tan(steer) / wheelbase), so a velocity
// loop on the turn rate sees its error multiplied by this. It starts in the direction the
// mission starts in and follows the commanded speed with a hysteresis of kSwitchMps, so that a
// law easing back near rest does not flip it.
class SteeringSense {
 public:
  static constexpr double kSwitchMps = 0.1;
  explicit SteeringSense(PlantKind kind, bool backwards = false)
      : kind_(kind), backwards_(backwards) {}
  double Update(double commanded_speed_mps) {
    if (commanded_speed_mps < -kSwitchMps) backwards_ = true;
    if (commanded_speed_mps > kSwitchMps) backwards_ = false;
    return kind_ == PlantKind::kBicycle && backwards_ ? -1.0 : 1.0;
  }

 private:
  PlantKind kind_;
  bool backwards_;
};

struct SensorParams {
  double position_sd_m = 0.01;
  double heading_sd_rad = 0.005;
  double speed_sd_mps = 0.01;
  double angular_speed_sd_radps = 0.01;
};

// Standard normal draws: Box-Muller on the raw 64-bit output of std::mt19937_64.
class NormalRng {
 public:
  explicit NormalRng(std::uint64_t seed) : engine_(seed) {}
  double Next();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

struct PlantState {
  Pose2D pose;
  double wheel_speed_mps = 0;      // drive actuator output (what the encoder sees)
  double steer = 0;                // bicycle: wheel angle, rad; unicycle: turn rate, rad/s
  double speed_mps = 0;            // ground speed (after slip)
  double angular_speed_radps = 0;  // true yaw rate
  double odometer_m = 0;           // distance travelled over ground
  double time_s = 0;
};

class Plant {
 public:
  // Fails with kInvalidArgument on bad parameters, period or sub-step count.
  static StatusOr<Plant> Create(const PlantParams& params, const Pose2D& start, double period_s,
                                int substeps);

  void Step(const ActuatorCommand& command);
  const PlantState& state() const { return state_; }
  Measurement Measure(const SensorParams& sensors, NormalRng& rng) const;
  // The command whose steady state is `cmd` (the kinematic inverse, no dynamics).
  ActuatorCommand Inverse(const VelocityCommand& cmd) const;

 private:
  Plant(const PlantParams& params, const Pose2D& start, double period_s, int substeps);
  const ActuatorCommand& EffectiveCommand(double time_s);

  PlantParams p_;
  double period_s_;
  int substeps_;
  double h_s_;
  double drive_decay_, steer_decay_;  // exp(-h / tau) per sub-step
  double drive_rate_, steer_rate_;    // rate limits per sub-step, output units
  double steer_full_scale_;
  PlantState state_;
  std::deque<std::pair<double, ActuatorCommand>> pending_;  // (issue time, command)
};

}  // namespace furrow
