#include "engine/tracker.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "control/path_stops.h"
#include "engine/path.h"

namespace furrow {

PlantKind PlantForRobot(const RobotParams& robot) {
  return robot.kinematics == Kinematics::kCar ? PlantKind::kBicycle : PlantKind::kUnicycle;
}

SimulationConfig ConfigForRobot(SimulationConfig base, const RobotParams& robot) {
  base.law.max_speed_mps = robot.max_speed_mps;
  base.law.max_angular_speed_radps = robot.max_angular_speed_radps;
  base.plant.wheelbase_m = base.stanley.wheelbase_m = robot.wheelbase_m;
  return base;
}

StatusOr<std::unique_ptr<MissionTracker>> MissionTracker::Create(Mission mission,
                                                                 const SimulationConfig& config) {
  if (mission.path.size() < 2) {
    return Status::InvalidArgument("mission has no sampled path (need at least two samples)");
  }
  if (mission.segments.empty()) return Status::InvalidArgument("mission has no segments");
  for (const PathSample& s : mission.path) {
    if (s.segment < 0 || s.segment >= static_cast<int>(mission.segments.size())) {
      return Status::InvalidArgument("path sample refers to a missing segment");
    }
  }
  return std::unique_ptr<MissionTracker>(new MissionTracker(std::move(mission), config));
}

MissionTracker::MissionTracker(Mission mission, const SimulationConfig& config)
    : mission_(std::move(mission)),
      config_(config),
      cursor_(mission_.path),
      stops_s_(PathStops(mission_.path)),
      timeout_s_(std::max(config.progress.min_timeout_s,
                          config.progress.timeout_factor * PathDuration(mission_.path))),
      controller_(MakePathController(config)) {}

Status MissionTracker::StartAt(double s_m) {
  if (!(s_m >= 0 && s_m < cursor_.length_m() - config_.progress.end_tolerance_m)) {
    return Status::InvalidArgument("start position " + std::to_string(s_m) +
                                   " m is not on the path before its end (" +
                                   std::to_string(cursor_.length_m()) + " m)");
  }
  ref_index_ = cursor_.At(s_m, 0).index;
  return Status::Ok();
}

TrackStep MissionTracker::Update(const Measurement& measured, const Pose2D& true_pose,
                                 double time_s) {
  const std::vector<PathSample>& path = mission_.path;
  const ProgressParams& progress = config_.progress;
  // The projection never looks past the next stop: a stop is passed only when reached.
  const double s_from = path[ref_index_].s_m;
  const double ahead = std::clamp(StopsAround(stops_s_, s_from).ahead_s_m - s_from - 1e-9, 0.0,
                                  progress.search_ahead_m);
  PathPoint ref = cursor_.Project(measured.pose.position(), ref_index_, 0, ahead);
  if (const int stop = ReachedStop(path, ref, measured.pose.position(), progress.stop_capture_m);
      stop >= 0) {
    ref = cursor_.Project(measured.pose.position(), stop, 0, progress.search_ahead_m);
    aligning_ = true;
  }
  ref_index_ = ref.index;
  // Between the stops around the reference, where the path may double back on itself.
  const PathError truth =
      ErrorBetweenStops(cursor_, stops_s_, ref_index_, true_pose, kTruthWindow_m);

  TrackStep step;
  step.reference = ref;
  step.lateral_error_m = truth.lateral_m;
  step.heading_error_rad = truth.heading_rad;
  step.segment = truth.closest.segment;
  step.progress = std::clamp(ref.s_m / cursor_.length_m(), 0.0, 1.0);

  const bool at_end = cursor_.length_m() - ref.s_m <= progress.end_tolerance_m;
  const bool lost = std::abs(truth.lateral_m) > progress.max_lateral_error_m;
  const bool late = time_s > timeout_s_;
  if (at_end || lost || late) {
    step.finished = true;
    step.outcome = at_end ? RunOutcome::kReachedEnd
                          : (lost ? RunOutcome::kLateralErrorAbort : RunOutcome::kTimeout);
    if (at_end) step.progress = 1;
    return step;
  }

  ControlReference control_ref;
  control_ref.point = ref;
  control_ref.speed_mps = std::max(ref.speed_mps, progress.creep_speed_mps);
  control_ref.angular_speed_radps = control_ref.speed_mps * ref.curvature_1pm;
  control_ref.next_stop_s_m = StopsAround(stops_s_, path[ref_index_].s_m).ahead_s_m;
  control_ref.cursor = &cursor_;
  const double align_error = WrapAngle(ref.body_heading_rad() - measured.pose.theta_rad);
  aligning_ = aligning_ && std::abs(align_error) > progress.stop_align_tolerance_rad;
  const double travel = ref.reverse ? -1 : 1;  // the sign of the speed
  if (aligning_) {
    // On the spot on the unicycle; on the tightest arc on the car-like robot, in the direction
    // of travel.
    const double align_speed_mps =
        config_.plant.kind == PlantKind::kUnicycle ? 0.0 : travel * progress.stop_turn_speed_mps;
    step.command = {align_speed_mps,
                    std::clamp(progress.stop_align_gain_1ps * align_error,
                               -progress.stop_align_rate_radps, progress.stop_align_rate_radps)};
  } else if (ref.reverse) {
    // Backwards at speed v with the body at theta is forwards at -v facing theta + pi, with the
    // same turn rate: the controller tracks that mirrored robot, and its speed is negated.
    Measurement mirrored = measured;
    mirrored.pose.theta_rad = WrapAngle(measured.pose.theta_rad + M_PI);
    mirrored.speed_mps = -measured.speed_mps;
    const ControlOutput out = controller_->Compute(mirrored, control_ref);
    step.command = {-out.command.speed_mps, out.command.angular_speed_radps};
    step.law_saturated = out.saturated;
  } else {
    const ControlOutput out = controller_->Compute(measured, control_ref);
    step.command = out.command;
    step.law_saturated = out.saturated;
  }
  step.pivoting = aligning_;
  return step;
}

}  // namespace furrow
