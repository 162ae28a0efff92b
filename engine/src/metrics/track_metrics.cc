// MetricsFromTrack(): the reported poses become the samples of a SimulationResult with the
// errors recomputed as Simulate() does, and ComputeMetrics() takes it from there.
#include <cmath>

#include "control/path_stops.h"
#include "engine/metrics.h"

namespace furrow {

namespace {

// Closest-point window around the previous pose's closest point, as Simulate()'s.
constexpr double kWindow_m = 0.5;
// Around a stop, poses turning in place count as aligning even before they pass it: a robot
// passes a stop by its own measured position (ProgressParams::stop_capture_m), which sensor
// noise puts a few centimetres from its true position.
constexpr double kStopZone_m = 0.1;
// How close to the path's end the last pose must be for the run to count as completed.
constexpr double kEndReach_m = 0.5;

bool Finite(const TrackedPose& p) {
  return std::isfinite(p.t_s) && std::isfinite(p.pose.x_m) && std::isfinite(p.pose.y_m) &&
         std::isfinite(p.pose.theta_rad) && std::isfinite(p.speed_mps);
}

bool PathUsable(const Mission& mission) {
  if (mission.path.size() < 2) return false;
  for (const PathSample& s : mission.path) {
    if (s.segment < 0 || s.segment >= static_cast<int>(mission.segments.size())) return false;
  }
  return true;
}

// The stop sample that ends the stop interval of sample `index`; -1 in the last interval.
int NextStopSample(const PathCursor& cursor, const std::vector<double>& stops_s, int index) {
  const double stop_s = StopsAround(stops_s, cursor.path()[index].s_m).ahead_s_m;
  if (stop_s >= stops_s.back()) return -1;
  return cursor.At(stop_s, index).index + 1;
}

double Distance(const PathError& error, const Pose2D& pose) {
  return (error.closest.position - pose.position()).norm();
}

}  // namespace

RunMetrics MetricsFromTrack(const Mission& mission, const std::vector<TrackedPose>& track,
                            double settle_band_m) {
  SimulationResult run;
  run.outcome = RunOutcome::kIncomplete;
  if (PathUsable(mission)) {
    const std::vector<PathSample>& path = mission.path;
    const PathCursor cursor(path);
    const std::vector<double> stops_s = PathStops(path);
    const ProgressParams progress;
    int index = 0;
    bool aligning = false;
    const TrackedPose* previous = nullptr;
    PathError last;
    for (const TrackedPose& p : track) {
      if (!Finite(p)) continue;
      const double moved_m =
          previous == nullptr ? 0.0 : (p.pose.position() - previous->pose.position()).norm();
      const double window_m = kWindow_m + moved_m;
      PathError error = ErrorBetweenStops(cursor, stops_s, index, p.pose, window_m);
      int stop = ReachedStop(path, error.closest, p.pose.position(), progress.stop_capture_m);
      const int next = NextStopSample(cursor, stops_s, index);
      if (stop < 0 && next >= 0 && path[next].s_m - path[index].s_m <= window_m) {
        // A robot whose own (noisy) position reached the stop may have turned a little short
        // of it: it has passed once it is nearer the pieces after the stop than those before.
        const PathError after = ErrorBetweenStops(cursor, stops_s, next, p.pose, window_m);
        if (Distance(after, p.pose) < Distance(error, p.pose)) stop = next;
      }
      if (stop >= 0) {
        error = ErrorBetweenStops(cursor, stops_s, stop, p.pose, window_m);
        aligning = true;
      }
      index = error.closest.index;
      // The path's heading is undefined at a stop: a robot turning there before it counts as
      // passed (short of it, by its own noisy position) is aligning too.
      const bool at_stop =
          stop < 0 && next >= 0 && (p.pose.position() - path[next].position).norm() < kStopZone_m;
      aligning =
          (aligning || at_stop) && std::abs(error.heading_rad) > progress.stop_align_tolerance_rad;

      SimSample sample;
      sample.t_s = p.t_s;
      sample.pose = p.pose;
      sample.speed_mps = p.speed_mps;
      sample.lateral_error_m = error.lateral_m;
      sample.heading_error_rad = error.heading_rad;
      sample.segment = error.closest.segment;
      sample.pivoting = aligning;
      run.tracked_length_m += moved_m;
      sample.odometer_m = run.tracked_length_m;
      run.samples.push_back(sample);
      previous = &p;
      last = error;
    }
    if (!run.samples.empty()) {
      run.run_time_s = run.samples.back().t_s - run.samples.front().t_s;
      const bool at_end = cursor.length_m() - last.closest.s_m <= kEndReach_m &&
                          (previous->pose.position() - path.back().position).norm() <= kEndReach_m;
      if (at_end) run.outcome = RunOutcome::kReachedEnd;
    }
  }
  return ComputeMetrics(mission, run, settle_band_m);
}

}  // namespace furrow
