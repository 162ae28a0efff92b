// Closed-loop simulation: a path controller and inner velocity loops drive the simulated plant
// along a mission's sampled path.
//
// Contract: Simulate() is pure and deterministic for a given config (seed included). Each
// control period (default 20 ms):
//  1. the sensors are read;
//  2. the reference is the projection of the MEASURED position onto the path, searched forward
//     from the previous reference within `search_ahead_m` and never past the next stop, so it
//     advances with the robot's progress, never by a clock; a stop inside the path (a kink,
//     where the speed profile is zero) is passed when the robot comes within `stop_capture_m`
//     of it or projects onto it; the robot then turns toward the next piece (on the spot on
//     the unicycle, on its tightest forward arc on the bicycle) before the path controller
//     resumes;
//  3. the reference speed is the path's profile with a creep floor, so stops and the end are
//     reached;
//  4. the path controller gives the desired (v, w), the inner loops turn it into actuator
//     signals (LoopKind::kIdeal: the plant's kinematic inverse with ideal actuators), and the
//     plant advances one period.
// Steps 2 and 3, the path controller, the errors and the end rules are MissionTracker's
// (engine/tracker.h), which furrow-agent runs on robots.
// Every period records one SimSample whose errors are those of the TRUE pose against the
// closest point of the planned path within 0.5 m of arc length of the reference and between
// the stops around it (not the time-indexed point, not the noisy measurement).
// The run ends when the reference is within `end_tolerance_m` of the path's end
// (kReachedEnd), or aborts when the true lateral error exceeds `max_lateral_error_m`
// (kLateralErrorAbort) or the time exceeds max(min_timeout_s, timeout_factor x planned
// duration) (kTimeout). Errors: kInvalidArgument for a mission without a sampled path or a bad
// config.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/control.h"
#include "engine/mission.h"
#include "engine/plant.h"
#include "engine/status.h"

namespace furrow {

enum class PathControllerKind { kTrackingLaw, kTunedTrackingLaw, kPurePursuit, kStanley };
enum class LoopKind { kIdeal, kPid, kImprovedPid, kImprovedPidFiltered, kFeedforwardPi };

struct ControllerSpec {
  PathControllerKind path = PathControllerKind::kTrackingLaw;
  LoopKind loop = LoopKind::kImprovedPid;
};

// Names: "ideal" (tracking law, ideal actuators), "pid" (tracking law + eq. 3),
// "improved-pid" (tracking law + eq. 4), "improved-pid-filtered" (tracking law + eq. 4 with
// filtered case selection and hysteresis), "ff-pi" (tracking law + feedforward with a PI trim,
// ours), "pure-pursuit" and "stanley" (with the traditional
// PID loops); "PATH+LOOP" picks both, PATH one of tracking-law, tuned-law, pure-pursuit and
// stanley, e.g. "stanley+ideal", "tuned-law+ff-pi" (our best).
StatusOr<ControllerSpec> ParseController(std::string_view name);
// The controller furrow-agent and `furrow simulate` run unless told otherwise: the best in the
// experiment (`furrow experiment` keeps every controller).
constexpr const char* kDefaultControllerName = "tuned-law+ff-pi";
std::string ControllerName(const ControllerSpec& spec);  // the canonical name ParseController reads

TrackingLawParams TunedTrackingLawDefaults();

// The variant "improved-pid-filtered": the paper's eq. 4 gains, the case chosen on the error
// low-passed with 0.1 s, a case adopted only after it held 3 samples (60 ms), and the
// integral increment of eq. 3 kept in every case (see SwitchingPidParams).
SwitchingPidParams FilteredSwitchingPidDefaults();

struct ProgressParams {
  double search_ahead_m = 0.5;    // forward window of the reference projection
  double creep_speed_mps = 0.05;  // floor of the reference speed
  double end_tolerance_m = 0.05;  // along the path, from its end
  // A stop inside the path (a kink, where the speed profile comes to rest) is passed once the
  // measured position comes within this distance of it, or projects onto it (overshoot): the
  // reference then moves on to the next piece.
  double stop_capture_m = 0.03;
  // After passing a stop the robot first turns toward the next piece, with
  // w = clamp(gain x heading error, +-rate), until its measured heading is within
  // stop_align_tolerance_rad: on the spot (v = 0) on the unicycle; the car-like robot cannot,
  // and drives forward at stop_turn_speed_mps on its tightest arc (the rate clamp and the
  // steering limit), leaving the path by about its turning radius.
  double stop_align_tolerance_rad = 0.1;
  double stop_align_rate_radps = 1.0;
  double stop_align_gain_1ps = 2.0;
  double stop_turn_speed_mps = 0.2;
  double max_lateral_error_m = 1.0;  // abort beyond this true lateral error
  double timeout_factor = 3.0;       // x the planned duration (PathDuration)
  double min_timeout_s = 60;
};

struct SimulationConfig {
  ControllerSpec controller;
  PlantParams plant;
  SensorParams sensors;
  TrackingLawParams law;
  // "tuned-law" (ours): eq. 2 with k1 = 4 1/s, k3 = 1, so that the heading loop gain
  // k1 k3 = 4 1/s stays below the turn actuator's bandwidth (1 / 0.2 s) instead of 32 1/s, and
  // a 0.2 s preview of the feedforward turn rate (the actuator's lag).
  TrackingLawParams tuned_law = TunedTrackingLawDefaults();
  PurePursuitParams pure_pursuit;
  StanleyParams stanley;
  PidGains pid;
  SwitchingPidParams improved_pid;
  SwitchingPidParams improved_pid_filtered = FilteredSwitchingPidDefaults();
  // "ff-pi" (ours, not the paper's): u = the kinematic inverse of the desired (v, w) from the
  // nominal actuator gains, plus an incremental PI trim (no derivative) on the same errors.
  PidGains trim_pi{0.5, 0.2, 0};
  // The inner loops' error normalisation: e = (desired - measured) / scale.
  double speed_scale_mps = 3.0;   // the paper's v_max
  double turn_scale_radps = 2.0;  // the paper's w_max
  ProgressParams progress;
  double period_s = 0.02;
  int substeps = 4;
  std::uint64_t seed = 1;
  // Start pose relative to the path's first sample, in its frame: x along, y to the left.
  Pose2D start_offset;
};

struct SimSample {
  double t_s = 0;
  Pose2D pose;                     // true pose
  double speed_mps = 0;            // true ground speed
  double angular_speed_radps = 0;  // true yaw rate
  VelocityCommand desired;         // from the path controller
  ActuatorCommand u;
  Vec2 ref_position = Vec2::Zero();  // the controller's reference (from the measurement)
  double ref_s_m = 0;
  double lateral_error_m = 0;          // true pose vs the closest path point, + = left of the path
  double heading_error_rad = 0;        // true heading - path heading at the closest point
  int segment = 0;                     // segment of the closest path point
  int case_drive = 0, case_steer = 0;  // the switching PID's case per channel (0 otherwise)
  bool actuator_saturated = false;     // |u| reached 1 on a channel
  bool law_saturated = false;          // the path controller clipped its command
  bool pivoting = false;               // turning on the spot at a stop (unicycle)
  double odometer_m = 0;
};

// kIncomplete: a reported track (MetricsFromTrack) that ends short of the path's end; Simulate()
// never returns it.
enum class RunOutcome { kReachedEnd, kLateralErrorAbort, kTimeout, kIncomplete };
// "reached_end", "lateral_error", "timeout", "incomplete"
const char* RunOutcomeName(RunOutcome outcome);

struct SimulationResult {
  RunOutcome outcome = RunOutcome::kReachedEnd;
  double run_time_s = 0;
  double tracked_length_m = 0;
  std::vector<SimSample> samples;
};

StatusOr<SimulationResult> Simulate(const Mission& mission, const SimulationConfig& config);

// The path controller and one inner loop (per channel; nullptr for LoopKind::kIdeal) that
// Simulate() builds from `config.controller`, for callers that run the loop themselves.
std::unique_ptr<PathController> MakePathController(const SimulationConfig& config);
std::unique_ptr<VelocityLoop> MakeVelocityLoop(const SimulationConfig& config);

// A hand-made mission for the tracking engine: `segments` (contiguous) sampled with
// SamplePath(segments, params.robot, params.sample_step_m); no cells, no stats.
Mission MissionFromSegments(std::vector<Segment> segments, const PlanParams& params = {});

}  // namespace furrow
