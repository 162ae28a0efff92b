// MissionTracker: one mission's control step, the body of furrow::Simulate()'s loop, so that
// the agent drives a robot with exactly the stack `furrow simulate` evaluates.
//
// Contract: Create() samples nothing itself: `mission` comes with its path (MissionFromSegments)
// of at least two samples, else kInvalidArgument. Each Update() is one control period at
// mission time `time_s`: the reference is the measured position's projection, advancing with
// progress and passing stops (kinks) as Simulate() does (turning toward the next piece first);
// the errors are the TRUE pose's against the closest planned path point. It finishes with
// RunOutcome kReachedEnd within ProgressParams::end_tolerance_m of the end, or aborts with
// kLateralErrorAbort / kTimeout by the same rules and limits as Simulate(). After a finishing
// Update() the command is zero and further calls are not meaningful.
#pragma once

#include <memory>
#include <vector>

#include "engine/control.h"
#include "engine/mission.h"
#include "engine/simulation.h"
#include "engine/status.h"

namespace furrow::agent {

struct TrackStep {
  bool finished = false;
  RunOutcome outcome = RunOutcome::kReachedEnd;  // when finished
  VelocityCommand command;                       // for the coming period (zero when finished)
  double lateral_error_m = 0;                    // true pose, + = left of the path
  double heading_error_rad = 0;
  int segment = 0;        // of the closest path point
  double progress = 0;    // reference arc length / path length, 0..1
  bool pivoting = false;  // turning toward the next piece after a stop
};

// `base` with the mission robot's limits applied as `furrow simulate` applies them: the law's
// speed limits and the wheelbase of the plant and of Stanley.
SimulationConfig ConfigForRobot(SimulationConfig base, const RobotParams& robot);

class MissionTracker {
 public:
  static StatusOr<std::unique_ptr<MissionTracker>> Create(Mission mission,
                                                          const SimulationConfig& config);

  TrackStep Update(const Measurement& measured, const Pose2D& true_pose, double time_s);

  const Mission& mission() const { return mission_; }
  double length_m() const { return cursor_.length_m(); }
  double timeout_s() const { return timeout_s_; }

 private:
  MissionTracker(Mission mission, const SimulationConfig& config);

  const Mission mission_;  // the cursor points into its path
  const SimulationConfig config_;
  const PathCursor cursor_;
  const std::vector<double> stops_s_;
  const double timeout_s_;
  std::unique_ptr<PathController> controller_;
  int ref_index_ = 0;
  bool aligning_ = false;
};

}  // namespace furrow::agent
