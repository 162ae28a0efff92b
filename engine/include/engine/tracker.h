// MissionTracker: one mission's tracking logic per control period, the single implementation
// that both furrow::Simulate() (against the simulated plant) and furrow-agent (against a real or
// simulated robot) run, so a robot is driven by exactly the stack `furrow simulate` evaluates.
//
// Contract: pure computation — no I/O, no threads, no clock (time is passed in). Create() takes
// a mission with its sampled path (MissionFromSegments) of at least two samples, each referring
// to one of its segments, else kInvalidArgument; the config is used as given (Simulate()
// validates it). Call Update() once per control period with the MEASURED pose (what the
// controller sees), the TRUE pose (what the errors are taken from; the measured one when the
// truth is unknown) and the mission time. It returns:
//  - the velocity command for the coming period: the path controller's on the reference, or
//    the turn toward the next piece after a stop (see ProgressParams); zero when finished;
//  - the reference: the measured position's projection, searched forward from the previous
//    one within search_ahead_m and never past the next stop, a stop being passed when reached;
//  - the TRUE pose's errors against the closest planned path point within 0.5 m of arc length
//    of the reference and between the stops around it, and that point's segment;
//  - progress (reference arc length / path length, 0..1; it may step back a little within a
//    piece as the projection follows the robot);
//  - whether the run finished and how: kReachedEnd when the reference is within end_tolerance_m
//    of the path's end, kLateralErrorAbort when |true lateral error| > max_lateral_error_m,
//    kTimeout when time_s > timeout_s() = max(min_timeout_s, timeout_factor x PathDuration).
// After a finishing Update() further calls are not meaningful.
// StartAt(s_m), called before the first Update(), starts the reference at arc length s_m
// instead of the path's start (a run resumed part-way); kInvalidArgument unless
// 0 <= s_m < length_m() - end_tolerance_m (a start at the end leaves nothing to drive).
#pragma once

#include <memory>
#include <vector>

#include "engine/control.h"
#include "engine/mission.h"
#include "engine/simulation.h"
#include "engine/status.h"

namespace furrow {

struct TrackStep {
  bool finished = false;
  RunOutcome outcome = RunOutcome::kReachedEnd;  // when finished
  VelocityCommand command;                       // for the coming period (zero when finished)
  bool law_saturated = false;                    // the path controller clipped `command`
  bool pivoting = false;                         // turning toward the next piece after a stop
  PathPoint reference;                           // the measured position's projection
  double lateral_error_m = 0;                    // true pose, + = left of the path
  double heading_error_rad = 0;                  // true heading - path heading, wrapped
  int segment = 0;                               // of the closest path point
  double progress = 0;                           // reference arc length / path length, 0..1
};

// `base` with the mission robot's limits applied as `furrow simulate` applies them: the law's
// speed limits and the wheelbase of the plant and of Stanley.
SimulationConfig ConfigForRobot(SimulationConfig base, const RobotParams& robot);

// The plant that drives like `robot`: the bicycle for kinematics car (it cannot pivot), the
// unicycle for differential; what `furrow simulate` and the agent's simulator use unless told.
PlantKind PlantForRobot(const RobotParams& robot);

class MissionTracker {
 public:
  static StatusOr<std::unique_ptr<MissionTracker>> Create(Mission mission,
                                                          const SimulationConfig& config);

  // The cursor points into mission_: neither copied nor moved.
  MissionTracker(const MissionTracker&) = delete;
  MissionTracker& operator=(const MissionTracker&) = delete;

  Status StartAt(double s_m);
  TrackStep Update(const Measurement& measured, const Pose2D& true_pose, double time_s);

  const Mission& mission() const { return mission_; }
  double length_m() const { return cursor_.length_m(); }
  double timeout_s() const { return timeout_s_; }

 private:
  MissionTracker(Mission mission, const SimulationConfig& config);

  const Mission mission_;
  const SimulationConfig config_;
  const PathCursor cursor_;
  const std::vector<double> stops_s_;  // PathStops(): the kinks inside the path, then its end
  const double timeout_s_;
  std::unique_ptr<PathController> controller_;
  int ref_index_ = 0;
  bool aligning_ = false;
};

}  // namespace furrow
