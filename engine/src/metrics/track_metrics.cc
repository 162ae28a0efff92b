// MetricsFromTrack(): the reported poses become the samples of a SimulationResult with the
// errors recomputed as Simulate() does, and ComputeMetrics() takes it from there.
#include <algorithm>
#include <cmath>

#include "control/path_stops.h"
#include "engine/metrics.h"

namespace furrow {

namespace {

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

// For each path sample, the stop sample that ends its stop interval (the first sample at the
// first stop after it); -1 in the last interval.
std::vector<int> NextStopSamples(const std::vector<PathSample>& path,
                                 const std::vector<double>& stops_s) {
  std::vector<int> next(path.size(), -1);
  size_t stop = 0;  // into stops_s, whose last entry is the path's end
  int stop_sample = 0;
  for (size_t i = 0; i < path.size(); ++i) {
    while (stop + 1 < stops_s.size() && stops_s[stop] <= path[i].s_m) ++stop;
    if (stop + 1 >= stops_s.size()) break;
    while (path[stop_sample].s_m < stops_s[stop]) ++stop_sample;
    next[i] = stop_sample;
  }
  return next;
}

double Distance(const PathError& error, const Pose2D& pose) {
  return (error.closest.position - pose.position()).norm();
}

// The closest-point search of one track, pose after pose.
class TrackProjector {
 public:
  explicit TrackProjector(const std::vector<PathSample>& path)
      : path_(path),
        cursor_(path),
        stops_s_(PathStops(path)),
        next_stop_(NextStopSamples(path, stops_s_)) {}

  // The error of `p`, `moved_m` from the previous pose; sets *aligning while the robot turns
  // toward the next piece after a stop.
  PathError Next(const TrackedPose& p, double moved_m, bool* aligning) {
    const double previous_behind_s = StopsAround(stops_s_, path_[index_].s_m).behind_s_m;
    const bool positioned = p.path_s_m && std::isfinite(*p.path_s_m);
    bool at_stop = false;
    PathError error = positioned ? AtReference(p, *p.path_s_m) : Searched(p, moved_m, &at_stop);
    index_ = error.closest.index;
    // A stop passed since the previous pose starts the turn toward the next piece.
    const bool passed = StopsAround(stops_s_, path_[index_].s_m).behind_s_m > previous_behind_s;
    *aligning = (*aligning || passed || at_stop) &&
                std::abs(error.heading_rad) > progress_.stop_align_tolerance_rad;
    return error;
  }

  double length_m() const { return cursor_.length_m(); }

 private:
  // Around the reported reference, as the tracker measured the pose.
  PathError AtReference(const TrackedPose& p, double s_m) const {
    return ErrorBetweenStops(cursor_, stops_s_, ReferenceSample(path_, s_m), p.pose,
                             kTruthWindow_m);
  }

  // Without a reference: within the window and the distance moved of the previous pose's
  // closest point, never crossing a stop until the pose reaches it. *at_stop: the pose is at
  // the next stop without having passed it (turning there, short of it by its noisy position).
  PathError Searched(const TrackedPose& p, double moved_m, bool* at_stop) const {
    const double window_m = kTruthWindow_m + moved_m;
    PathError error = ErrorBetweenStops(cursor_, stops_s_, index_, p.pose, window_m);
    int stop = ReachedStop(path_, error.closest, p.pose.position(), progress_.stop_capture_m);
    const int next = next_stop_[index_];
    if (stop < 0 && next >= 0 && path_[next].s_m - path_[index_].s_m <= window_m) {
      // A robot whose own (noisy) position reached the stop may have turned a little short
      // of it: it has passed once it is nearer the pieces after the stop than those before.
      const PathError after = ErrorBetweenStops(cursor_, stops_s_, next, p.pose, window_m);
      if (Distance(after, p.pose) < Distance(error, p.pose)) stop = next;
    }
    if (stop >= 0) return ErrorBetweenStops(cursor_, stops_s_, stop, p.pose, window_m);
    *at_stop = next >= 0 && (p.pose.position() - path_[next].position).norm() < kStopZone_m;
    return error;
  }

  const std::vector<PathSample>& path_;
  const PathCursor cursor_;
  const std::vector<double> stops_s_;
  const std::vector<int> next_stop_;
  const ProgressParams progress_;
  int index_ = 0;  // the previous pose's closest sample
};

}  // namespace

RunMetrics MetricsFromTrack(const Mission& mission, const std::vector<TrackedPose>& track,
                            double settle_band_m) {
  SimulationResult run;
  run.outcome = RunOutcome::kIncomplete;
  if (PathUsable(mission)) {
    const std::vector<PathSample>& path = mission.path;
    TrackProjector projector(path);
    bool aligning = false;
    const TrackedPose* previous = nullptr;
    PathError last;
    run.samples.reserve(track.size());
    for (const TrackedPose& p : track) {
      if (!Finite(p)) continue;
      const double moved_m =
          previous == nullptr ? 0.0 : (p.pose.position() - previous->pose.position()).norm();
      const PathError error = projector.Next(p, moved_m, &aligning);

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
      const bool at_end = projector.length_m() - last.closest.s_m <= kEndReach_m &&
                          (previous->pose.position() - path.back().position).norm() <= kEndReach_m;
      if (at_end) run.outcome = RunOutcome::kReachedEnd;
    }
  }
  return ComputeMetrics(mission, run, settle_band_m);
}

}  // namespace furrow
