// Stops of a sampled path and the closest-point search bounded by them, shared by the
// simulation (Simulate) and the metrics of reported tracks (MetricsFromTrack). Engine-internal.
//
// A stop is a sample inside the path where the speed profile comes to rest: a kink (a transit
// or headland corner). The path may double back on itself there, so a closest-point search
// never crosses one: it stays between the last stop at or before the reference sample and the
// first stop after it. A stop is passed when the position reaches it (see ReachedStop).
#pragma once

#include <vector>

#include "engine/control.h"
#include "engine/mission.h"

namespace furrow {

// A pose's errors are taken against the closest path point within this arc length of its
// tracker's reference (MissionTracker, and so Simulate() and furrow-agent; MetricsFromTrack).
inline constexpr double kTruthWindow_m = 0.5;

// Arc lengths of the stops inside `path` (not its first sample), then of its end, ascending.
std::vector<double> PathStops(const std::vector<PathSample>& path);

struct StopInterval {
  double behind_s_m = 0;  // the last stop at or before s (the path's start if none)
  double ahead_s_m = 0;   // the first stop after s (the path's end if none)
};
StopInterval StopsAround(const std::vector<double>& stops_s, double s_m);

// The sample at or before arc length s_m (clamped to the path's pieces) from which a tracker
// whose reference lies at s_m searches: on a stop, the stop's own sample, since a reference
// reaches a stop only by passing it (ReachedStop).
int ReferenceSample(const std::vector<PathSample>& path, double s_m);

// The tracking error of a pose against one path point.
struct PathError {
  PathPoint closest;
  double lateral_m = 0;    // + = left of the path
  double heading_rad = 0;  // pose heading - body heading at `closest`, wrapped
};

// The error of `pose` against the closest path point within window_m of arc length of sample
// `index`, between the stops around that sample (`stops_s` from PathStops).
PathError ErrorBetweenStops(const PathCursor& cursor, const std::vector<double>& stops_s, int index,
                            const Pose2D& pose, double window_m);

// The index of the stop sample that follows `point` when `p` has reached it: `p` is within
// capture_m of it, or `point` (a projection that may not cross it) lies on it. -1 otherwise;
// the path's end is not a stop to pass.
int ReachedStop(const std::vector<PathSample>& path, const PathPoint& point, const Vec2& p,
                double capture_m);

}  // namespace furrow
