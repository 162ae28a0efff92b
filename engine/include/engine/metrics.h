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
// instead of a simulation. A pose that carries its tracker's reference arc length (path_s_m,
// as furrow-agent reports it) is measured as the tracker measured it: against the closest
// point of the planned path within 0.5 m of arc length of the sample at or before that
// reference, between the stops around it (a reference on a stop has passed it). So a gap in
// the track, or a path that passes close to itself, never attaches a pose to the wrong piece;
// its heading is left out from the pose at which the reference passed a stop until the heading
// is within ProgressParams::stop_align_tolerance_rad of the path's. A pose without it (rows
// stored before robots reported it; a non-finite value counts as none) is searched from the
// previous pose's closest point: within 0.5 m plus the distance moved since the previous pose,
// never crossing a stop (kink) of the path until the pose reaches it (within
// ProgressParams::stop_capture_m, or projecting onto it); its heading is left out after a stop
// as above, and also while it turns within 0.1 m of a stop it has not reached. A long gap in
// such a track can lose the path. Tracked length = the sum of the distances between
// consecutive poses; run time = last t_s - first t_s; planned length = the path's length;
// settling from the errors and the distances between poses, as ComputeMetrics(). Saturation
// shares are 0 (poses do not tell). Outcome: kReachedEnd when the last pose's closest point is
// within 0.5 m of arc length of the path's end and the pose within 0.5 m of the end point,
// kIncomplete otherwise (also for an empty track, which gives zero lengths, time and errors).
// Poses with a non-finite t_s, pose or speed are skipped. Sort the track by time (or sequence)
// before the call. Cost: one pass over the path, then per pose a binary search for its
// reference (or a walk over the window), so a million poses take about a second.
#pragma once

#include <optional>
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
  // Arc length along the mission path of the reference point the robot's tracker used
  // (TrackStep::reference), when the robot reported it.
  std::optional<double> path_s_m = std::nullopt;
};

RunMetrics MetricsFromTrack(const Mission& mission, const std::vector<TrackedPose>& track,
                            double settle_band_m = 0.05);

}  // namespace furrow
