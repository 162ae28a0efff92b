#include "engine/simulation.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "engine/path.h"
#include "engine/tracker.h"

namespace furrow {

namespace {

constexpr std::pair<const char*, PathControllerKind> kPathNames[] = {
    {"tracking-law", PathControllerKind::kTrackingLaw},
    {"tuned-law", PathControllerKind::kTunedTrackingLaw},
    {"pure-pursuit", PathControllerKind::kPurePursuit},
    {"stanley", PathControllerKind::kStanley},
};
constexpr std::pair<const char*, LoopKind> kLoopNames[] = {
    {"ideal", LoopKind::kIdeal},
    {"pid", LoopKind::kPid},
    {"improved-pid", LoopKind::kImprovedPid},
    {"improved-pid-filtered", LoopKind::kImprovedPidFiltered},
    {"ff-pi", LoopKind::kFeedforwardPi},
};

// The mission is checked by MissionTracker::Create().
Status ValidateConfig(const SimulationConfig& config) {
  const std::pair<const char*, double> positive[] = {
      {"speed_scale_mps", config.speed_scale_mps},
      {"turn_scale_radps", config.turn_scale_radps},
      {"search_ahead_m", config.progress.search_ahead_m},
      {"creep_speed_mps", config.progress.creep_speed_mps},
      {"end_tolerance_m", config.progress.end_tolerance_m},
      {"stop_capture_m", config.progress.stop_capture_m},
      {"stop_align_tolerance_rad", config.progress.stop_align_tolerance_rad},
      {"stop_align_rate_radps", config.progress.stop_align_rate_radps},
      {"stop_align_gain_1ps", config.progress.stop_align_gain_1ps},
      {"stop_turn_speed_mps", config.progress.stop_turn_speed_mps},
      {"max_lateral_error_m", config.progress.max_lateral_error_m},
      {"timeout_factor", config.progress.timeout_factor},
      {"min_timeout_s", config.progress.min_timeout_s},
      {"pid ti_s", config.pid.ti_s},
      {"improved pid ti3_s", config.improved_pid.ti3_s},
      {"improved pid fallback ti_s", config.improved_pid.fallback.ti_s},
      {"filtered pid ti3_s", config.improved_pid_filtered.ti3_s},
      {"filtered pid fallback ti_s", config.improved_pid_filtered.fallback.ti_s},
      {"trim pi ti_s", config.trim_pi.ti_s},
  };
  for (const auto& [name, value] : positive) {
    if (!std::isfinite(value) || value <= 0) {
      return Status::InvalidArgument(std::string("simulation ") + name +
                                     " must be positive and finite");
    }
  }
  return Status::Ok();
}

}  // namespace

std::unique_ptr<PathController> MakePathController(const SimulationConfig& config) {
  switch (config.controller.path) {
    case PathControllerKind::kPurePursuit:
      return std::make_unique<PurePursuitController>(config.pure_pursuit);
    case PathControllerKind::kStanley:
      return std::make_unique<StanleyController>(config.stanley);
    case PathControllerKind::kTunedTrackingLaw:
      return std::make_unique<TrackingLawController>(config.tuned_law);
    case PathControllerKind::kTrackingLaw:
      break;
  }
  return std::make_unique<TrackingLawController>(config.law);
}

std::unique_ptr<VelocityLoop> MakeVelocityLoop(const SimulationConfig& config) {
  switch (config.controller.loop) {
    case LoopKind::kPid:
      return std::make_unique<IncrementalPid>(config.pid, config.period_s);
    case LoopKind::kImprovedPid:
      return std::make_unique<SwitchingPid>(config.improved_pid, config.period_s);
    case LoopKind::kImprovedPidFiltered:
      return std::make_unique<SwitchingPid>(config.improved_pid_filtered, config.period_s);
    case LoopKind::kFeedforwardPi:
      return std::make_unique<IncrementalPid>(config.trim_pi, config.period_s);
    case LoopKind::kIdeal:
      break;
  }
  return nullptr;
}

TrackingLawParams TunedTrackingLawDefaults() {
  TrackingLawParams p;
  p.k1_1ps = 4;
  p.k3 = 1;
  p.preview_s = 0.2;  // the turn actuator's lag time constant (PlantParams)
  return p;
}

SwitchingPidParams FilteredSwitchingPidDefaults() {
  SwitchingPidParams p;
  p.filter_time_constant_s = 0.1;
  p.hold_samples = 3;
  p.integral_in_every_case = true;
  return p;
}

StatusOr<ControllerSpec> ParseController(std::string_view name) {
  ControllerSpec spec;
  const size_t plus = name.find('+');
  const std::string_view path = name.substr(0, plus);
  const std::string_view loop = plus == std::string_view::npos ? "" : name.substr(plus + 1);
  auto find_loop = [](std::string_view n, LoopKind* out) {
    for (const auto& [loop_name, kind] : kLoopNames) {
      if (n == loop_name) {
        *out = kind;
        return true;
      }
    }
    return false;
  };
  bool known = false;
  if (plus == std::string_view::npos && find_loop(path, &spec.loop)) {
    spec.path = PathControllerKind::kTrackingLaw;
    known = true;
  } else {
    for (const auto& [path_name, kind] : kPathNames) {
      if (path == path_name) {
        spec.path = kind;
        spec.loop = LoopKind::kPid;
        known = loop.empty() || find_loop(loop, &spec.loop);
      }
    }
  }
  if (!known) {
    return Status::InvalidArgument(
        "unknown controller '" + std::string(name) +
        "' (expected pid, improved-pid, improved-pid-filtered, ideal, ff-pi, pure-pursuit, "
        "stanley, tuned-law, or PATH+LOOP with PATH tracking-law|tuned-law|pure-pursuit|stanley "
        "and LOOP ideal|pid|improved-pid|improved-pid-filtered|ff-pi)");
  }
  return spec;
}

std::string ControllerName(const ControllerSpec& spec) {
  std::string loop, path;
  for (const auto& [n, kind] : kLoopNames) {
    if (kind == spec.loop) loop = n;
  }
  for (const auto& [n, kind] : kPathNames) {
    if (kind == spec.path) path = n;
  }
  if (spec.path == PathControllerKind::kTrackingLaw) return loop;
  return spec.loop == LoopKind::kPid ? path : path + "+" + loop;
}

const char* RunOutcomeName(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kReachedEnd:
      return "reached_end";
    case RunOutcome::kLateralErrorAbort:
      return "lateral_error";
    case RunOutcome::kTimeout:
      return "timeout";
    case RunOutcome::kIncomplete:
      return "incomplete";
  }
  return "?";
}

StatusOr<SimulationResult> Simulate(const Mission& mission, const SimulationConfig& config) {
  StatusOr<std::unique_ptr<MissionTracker>> tracked = MissionTracker::Create(mission, config);
  if (!tracked.ok()) return tracked.status();
  MissionTracker& tracker = **tracked;
  if (Status s = ValidateConfig(config); !s.ok()) return s;
  const PathSample& first = mission.path.front();
  const Vec2 start = first.position + Rotate(config.start_offset.position(), first.heading_rad);
  // The body faces against the travel on a reverse start.
  const double body_rad = first.reverse ? first.heading_rad + M_PI : first.heading_rad;
  const Pose2D start_pose{start.x(), start.y(),
                          WrapAngle(body_rad + config.start_offset.theta_rad)};
  PlantParams plant_params = config.plant;
  const bool ideal = config.controller.loop == LoopKind::kIdeal;
  plant_params.ideal_actuators = plant_params.ideal_actuators || ideal;
  StatusOr<Plant> created =
      Plant::Create(plant_params, start_pose, config.period_s, config.substeps);
  if (!created.ok()) return created.status();
  Plant& plant = *created;

  std::unique_ptr<VelocityLoop> drive_loop = MakeVelocityLoop(config);
  std::unique_ptr<VelocityLoop> steer_loop = MakeVelocityLoop(config);
  SteeringSense steering_sense(config.plant.kind, first.reverse);
  NormalRng rng(config.seed);

  SimulationResult result;
  const double max_periods = tracker.timeout_s() / config.period_s;
  result.samples.reserve(static_cast<size_t>(std::min(max_periods, 4e6)) / 2);
  bool engaged = false;
  while (true) {
    const PlantState& state = plant.state();
    const Measurement measured = plant.Measure(config.sensors, rng);
    // The reference, the true errors, the end rules and the desired (v, w).
    const TrackStep step = tracker.Update(measured, state.pose, state.time_s);

    SimSample sample;
    sample.t_s = state.time_s;
    sample.pose = state.pose;
    sample.speed_mps = state.speed_mps;
    sample.angular_speed_radps = state.angular_speed_radps;
    sample.ref_position = step.reference.position;
    sample.ref_s_m = step.reference.s_m;
    sample.lateral_error_m = step.lateral_error_m;
    sample.heading_error_rad = step.heading_error_rad;
    sample.segment = step.segment;
    sample.odometer_m = state.odometer_m;

    if (step.finished) {
      result.outcome = step.outcome;
      result.run_time_s = state.time_s;
      result.tracked_length_m = state.odometer_m;
      result.samples.push_back(sample);
      break;
    }

    sample.pivoting = step.pivoting;
    sample.desired = step.command;
    sample.law_saturated = step.law_saturated;

    ActuatorCommand u;
    if (ideal) {
      u = plant.Inverse(step.command);
    } else {
      const double e_drive = (step.command.speed_mps - measured.speed_mps) / config.speed_scale_mps;
      const double e_steer = steering_sense.Update(step.command.speed_mps) *
                             (step.command.angular_speed_radps - measured.angular_speed_radps) /
                             config.turn_scale_radps;
      if (!engaged) {
        // Bumpless start from the actuators' current (resting) signals.
        drive_loop->Reset(0, e_drive);
        steer_loop->Reset(0, e_steer);
        engaged = true;
      }
      u.drive = drive_loop->Update(e_drive);
      u.steer = steer_loop->Update(e_steer);
      if (config.controller.loop == LoopKind::kFeedforwardPi) {
        // The loops only trim the kinematic inverse.
        const ActuatorCommand ff = plant.Inverse(step.command);
        u.drive = std::clamp(ff.drive + u.drive, -1.0, 1.0);
        u.steer = std::clamp(ff.steer + u.steer, -1.0, 1.0);
      }
      sample.case_drive = drive_loop->last_case();
      sample.case_steer = steer_loop->last_case();
    }
    sample.u = u;
    sample.actuator_saturated = std::abs(u.drive) >= 1 || std::abs(u.steer) >= 1;
    result.samples.push_back(sample);
    plant.Step(u);
  }
  return result;
}

Mission MissionFromSegments(std::vector<Segment> segments, const PlanParams& params) {
  Mission mission;
  mission.params = params;
  mission.path = SamplePath(segments, params.robot, params.sample_step_m);
  mission.segments = std::move(segments);
  return mission;
}

}  // namespace furrow
