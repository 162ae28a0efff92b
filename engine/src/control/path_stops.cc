#include "control/path_stops.h"

#include <algorithm>

namespace furrow {

namespace {
// Keeps a search window strictly inside a stop interval, so that it ends before a stop.
constexpr double kStopMargin_m = 1e-9;
}  // namespace

std::vector<double> PathStops(const std::vector<PathSample>& path) {
  std::vector<double> stops_s;
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    if (path[i].speed_mps <= 0) stops_s.push_back(path[i].s_m);
  }
  if (!path.empty()) stops_s.push_back(path.back().s_m);
  return stops_s;
}

StopInterval StopsAround(const std::vector<double>& stops_s, double s_m) {
  StopInterval interval;
  if (stops_s.empty()) return interval;
  const auto after = std::upper_bound(stops_s.begin(), stops_s.end(), s_m);
  interval.behind_s_m = after == stops_s.begin() ? 0.0 : *(after - 1);
  interval.ahead_s_m = after == stops_s.end() ? stops_s.back() : *after;
  return interval;
}

int ReferenceSample(const std::vector<PathSample>& path, double s_m) {
  const auto after =
      std::upper_bound(path.begin(), path.end(), s_m + kStopMargin_m,
                       [](double s, const PathSample& sample) { return s < sample.s_m; });
  const int last_piece = static_cast<int>(path.size()) - 2;
  return std::clamp(static_cast<int>(after - path.begin()) - 1, 0, last_piece);
}

PathError ErrorBetweenStops(const PathCursor& cursor, const std::vector<double>& stops_s, int index,
                            const Pose2D& pose, double window_m) {
  const double s = cursor.path()[index].s_m;
  const StopInterval around = StopsAround(stops_s, s);
  PathError error;
  error.closest = cursor.Project(pose.position(), index,
                                 std::clamp(s - around.behind_s_m - kStopMargin_m, 0.0, window_m),
                                 std::clamp(around.ahead_s_m - s - kStopMargin_m, 0.0, window_m));
  error.lateral_m = LateralError(error.closest, pose.position());
  error.heading_rad = WrapAngle(pose.theta_rad - error.closest.body_heading_rad());
  return error;
}

int ReachedStop(const std::vector<PathSample>& path, const PathPoint& point, const Vec2& p,
                double capture_m) {
  const int next = point.index + 1;
  if (next + 1 >= static_cast<int>(path.size()) || path[next].speed_mps > 0) return -1;
  const bool reached =
      (p - path[next].position).norm() < capture_m || point.s_m >= path[next].s_m - kStopMargin_m;
  return reached ? next : -1;
}

}  // namespace furrow
