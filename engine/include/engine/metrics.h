// Metrics of one simulated run.
//
// Contract: ComputeMetrics() is pure. It classifies each sample by the type of the segment of
// its closest path point: turns (SegmentType::kTurn, the arcs that join swaths) are "turns";
// swaths, headland passes and transits (all lines) are "straights". Errors are the samples'
// true lateral and heading errors against the closest point of the planned path. Statistics
// are over absolute values: RMS, 95th percentile (nearest rank) and maximum.
// Heading statistics leave out the samples where the robot turns on the spot at a stop (the
// path's heading is undefined at a kink). Settling distance after a turn: the distance
// travelled from the turn's exit to the last sample on the segment that follows it with
// |lateral| >= settle_band_m (0 if none); one entry per turn left. Saturation shares count samples
// whose actuator signal reached |u| = 1 on a channel, or whose path controller clipped its command.
//
// MetricsFromTrack() is pure too: the same metrics from reported poses (a robot's telemetry)
// instead of a simulation. Each pose's errors are taken against the closest point of the planned
// path as in Simulate(): within 0.5 m (plus the distance moved since the previous pose) of arc
// length of the previous pose's closest point, never crossing a stop (kink) of the path until
// the pose reaches it (within ProgressParams::stop_capture_m, or projecting onto it). Heading
// statistics leave out the poses after a stop until the heading is within
// ProgressParams::stop_align_tolerance_rad of the path's, the turn toward the next piece that
// Simulate() marks `pivoting`. Tracked length = the sum of the distances between consecutive
// poses; run time = last t_s - first t_s; planned length = the path's length; settling from the
// errors and the distances between poses, as ComputeMetrics(). Saturation shares are 0 (poses
// do not tell). Outcome: kReachedEnd when the last pose's closest point is within 0.5 m of arc
// length of the path's end and the pose within 0.5 m of the end point, kIncomplete otherwise
// (also for an empty track, which gives zero lengths, time and errors). Poses with a non-finite
// member are skipped. Sort the track by time (or sequence) before the call.
#pragma once

#include <vector>

#include "engine/mission.h"
#include "engine/simulation.h"

namespace furrow {

struct ErrorStats {
  double rms = 0;
  double p95 = 0;
  double max = 0;
  int count = 0;
};

// Statistics of |values| (empty input gives zeros). Reorders `values`.
ErrorStats SummarizeErrors(std::vector<double>& values);

inline bool IsTurn(SegmentType type) {
  return type == SegmentType::kTurn;
}

struct RunMetrics {
  RunOutcome outcome = RunOutcome::kReachedEnd;
  double planned_length_m = 0;
  double tracked_length_m = 0;
  double run_time_s = 0;
  ErrorStats lateral, lateral_straights, lateral_turns;  // metres
  ErrorStats heading, heading_straights, heading_turns;  // radians
  double actuator_saturation_share = 0;
  double law_saturation_share = 0;
  std::vector<double> settling_distances_m;
  double mean_settling_m = 0;
  double max_settling_m = 0;
};

RunMetrics ComputeMetrics(const Mission& mission, const SimulationResult& run,
                          double settle_band_m = 0.05);

// One reported pose of a tracked run.
struct TrackedPose {
  double t_s = 0;
  Pose2D pose;
  double speed_mps = 0;
};

RunMetrics MetricsFromTrack(const Mission& mission, const std::vector<TrackedPose>& track,
                            double settle_band_m = 0.05);

}  // namespace furrow
