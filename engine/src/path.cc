#include "engine/path.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace furrow {

namespace {

// Segments shorter than this carry no samples and take no part in kink detection.
constexpr double kZeroLength_m = 1e-9;
// A joint whose heading changes by more than this is a kink: the profile stops there.
constexpr double kKinkAngle_rad = M_PI / 180.0;

// Speed limit on a segment of curvature k: the robot's top speed, and the angular speed bound.
double CurvatureLimit(double curvature_1pm, double vmax_mps, double wmax_radps) {
  const double k = std::abs(curvature_1pm);
  if (k <= 0) return vmax_mps;
  return std::min(vmax_mps, wmax_radps / k);
}

// Heading at the start and at the end of a segment, computed without PointAt's round trip.
double StartHeading(const Segment& seg) {
  if (seg.kind == SegmentKind::kLine)
    return std::atan2(seg.end.y() - seg.start.y(), seg.end.x() - seg.start.x());
  const Vec2 r = seg.start - seg.center;
  return WrapAngle(std::atan2(r.y(), r.x()) + (seg.sweep_rad > 0 ? M_PI / 2 : -M_PI / 2));
}

double EndHeading(const Segment& seg) {
  if (seg.kind == SegmentKind::kLine) return StartHeading(seg);
  const Vec2 r = seg.end - seg.center;
  return WrapAngle(std::atan2(r.y(), r.x()) + (seg.sweep_rad > 0 ? M_PI / 2 : -M_PI / 2));
}

// Appends the samples of `seg` after its start point (which the previous segment, or the
// mission start, already emitted): n = ceil(len / step) equal pieces, the last ending exactly
// at seg.end. Every appended sample gets the segment's own limit in speed_mps.
void AppendSegmentSamples(const Segment& seg, int index, double s0_m, double step_m,
                          double limit_mps, std::vector<PathSample>* out) {
  const double len = seg.length_m;
  // The small slack keeps len = k * step from producing an extra piece through rounding.
  const long n = std::max(1L, static_cast<long>(std::ceil(len / step_m - 1e-9)));
  const double ds = len / static_cast<double>(n);
  const double k = seg.Curvature();
  PathSample p;
  p.curvature_1pm = k;
  p.segment = index;
  p.speed_mps = limit_mps;
  p.reverse = seg.reverse;
  if (seg.kind == SegmentKind::kLine) {
    const Vec2 d = seg.end - seg.start;
    p.heading_rad = std::atan2(d.y(), d.x());
    for (long j = 1; j < n; ++j) {
      const double s = ds * static_cast<double>(j);
      p.position = seg.start + d * (s / len);
      p.s_m = s0_m + s;
      out->push_back(p);
    }
  } else {
    const Vec2 r0 = seg.start - seg.center;
    const double a0 = std::atan2(r0.y(), r0.x());
    const double dir = seg.sweep_rad > 0 ? 1.0 : -1.0;
    const double dangle = dir * ds / seg.radius_m;
    for (long j = 1; j < n; ++j) {
      const double a = a0 + dangle * static_cast<double>(j);
      p.position = seg.center + seg.radius_m * Vec2(std::cos(a), std::sin(a));
      p.heading_rad = WrapAngle(a + dir * M_PI / 2);
      p.s_m = s0_m + ds * static_cast<double>(j);
      out->push_back(p);
    }
  }
  // The end point is taken from the segment itself so that joints and the mission's last point
  // are exact.
  p.position = seg.end;
  p.heading_rad = EndHeading(seg);
  p.s_m = s0_m + len;
  out->push_back(p);
}

// A whole-field path is hundreds of megabytes; touching it page by page costs more than
// computing it on VMs with slow page faults (2 s against 0.1 s for 3.3 million samples measured
// here). Asking for transparent huge pages on the still untouched buffer avoids that. A hint
// only: failure changes nothing.
void AdviseHugePages(void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = 2u << 20;
  if (bytes < 4 * kHuge) return;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace

Status ValidateSegments(const std::vector<Segment>& segments, double step_m, double max_samples) {
  if (segments.empty()) return Status::InvalidArgument("the path has no segments");
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    auto bad = [i](const char* member, const std::string& what) {
      ErrorLocation where;
      where.part = ErrorLocation::Part::kSegment;
      where.index = static_cast<int>(i);
      where.name = member;
      where.detail = what;
      return Status::InvalidArgument("segment " + std::to_string(i) + ": " + member + " " + what)
          .WithLocation(std::move(where));
    };
    const bool arc = s.kind == SegmentKind::kArc;
    for (const auto& [member, point] : {std::pair<const char*, const Vec2*>{"start", &s.start},
                                        {"end", &s.end},
                                        {"center", &s.center}}) {
      if ((arc || point != &s.center) && !point->allFinite()) return bad(member, "is not finite");
    }
    if (!std::isfinite(s.length_m) || s.length_m < 0) {
      return bad("length_m", "must be finite and non-negative");
    }
    if (!arc) {
      const double chord = (s.end - s.start).norm();
      if (std::abs(chord - s.length_m) > kSegmentToleranceM) {
        return bad("length_m", "does not match the distance from start to end (" +
                                   std::to_string(chord) + " m)");
      }
    } else {
      if (!std::isfinite(s.radius_m) || s.radius_m <= 0) {
        return bad("radius_m", "must be positive and finite");
      }
      if (!std::isfinite(s.sweep_rad) || s.sweep_rad == 0 ||
          std::abs(s.sweep_rad) > 2 * M_PI + 1e-9) {
        return bad("sweep_rad", "must be non-zero and at most 2 pi in magnitude");
      }
      if (std::abs((s.start - s.center).norm() - s.radius_m) > kSegmentToleranceM) {
        return bad("start", "is not on the arc's circle");
      }
      if ((s.center + Rotate(s.start - s.center, s.sweep_rad) - s.end).norm() >
          kSegmentToleranceM) {
        return bad("end", "does not match start, center and sweep_rad");
      }
      if (std::abs(s.radius_m * std::abs(s.sweep_rad) - s.length_m) > kSegmentToleranceM) {
        return bad("length_m", "does not match radius_m x |sweep_rad|");
      }
    }
    if (i > 0 && (s.start - segments[i - 1].end).norm() > kSegmentToleranceM) {
      return bad("start", "does not join the previous segment's end");
    }
  }
  const double samples = PathSampleCount(segments, step_m);
  if (!(samples <= max_samples)) {
    char figures[96];
    std::snprintf(figures, sizeof figures, "%.3g samples at %g m; the limit is %.0f", samples,
                  step_m, max_samples);
    return Status::OutOfRange(std::string("the path they make has ") + figures);
  }
  return Status::Ok();
}

Status ValidateReverse(const std::vector<Segment>& segments, const RobotParams& robot) {
  if (robot.kinematics == Kinematics::kDifferential || robot.reverse_allowed) return Status::Ok();
  for (size_t i = 0; i < segments.size(); ++i) {
    if (!segments[i].reverse) continue;
    ErrorLocation where;
    where.part = ErrorLocation::Part::kSegment;
    where.index = static_cast<int>(i);
    where.name = "reverse";
    where.detail =
        "is true, but the robot may not drive backwards (robot reverse_allowed is false)";
    return Status::InvalidArgument("segment " + std::to_string(i) + ": reverse " + where.detail)
        .WithLocation(std::move(where));
  }
  return Status::Ok();
}

double PathSampleCount(const std::vector<Segment>& segments, double step_m) {
  double count = 1;
  for (const Segment& seg : segments) {
    if (seg.length_m > kZeroLength_m && std::isfinite(seg.length_m)) {
      count += std::ceil(seg.length_m / step_m) + 1;
    }
  }
  return count;
}

std::vector<PathSample> SamplePath(const std::vector<Segment>& segments, const RobotParams& robot,
                                   double step_m) {
  std::vector<PathSample> path;
  if (segments.empty() || !(step_m > 0) || !std::isfinite(step_m)) return path;

  const double vmax = std::max(0.0, std::min(robot.cruise_speed_mps, robot.max_speed_mps));
  const double wmax = std::max(0.0, robot.max_angular_speed_radps);

  // Clamped so that the conversion is defined; reserve() then throws for an absurd count.
  const size_t count = static_cast<size_t>(
      std::min(PathSampleCount(segments, step_m), static_cast<double>(path.max_size())));
  path.reserve(count);
  AdviseHugePages(path.data(), count * sizeof(PathSample));

  // The first sample: the start of the first segment, limited by the first segment that has a
  // length (a leading zero-length segment says nothing about the speed).
  {
    PathSample first;
    first.position = segments.front().start;
    first.segment = 0;
    for (size_t i = 0; i < segments.size(); ++i) {
      if (segments[i].length_m > kZeroLength_m) {
        first.heading_rad = StartHeading(segments[i]);
        first.curvature_1pm = segments[i].Curvature();
        first.segment = static_cast<int>(i);
        first.reverse = segments[i].reverse;
        break;
      }
    }
    first.speed_mps = 0;  // the mission starts at rest
    path.push_back(first);
  }

  double s_m = 0;
  const Segment* prev = nullptr;  // last segment with a length, for kink detection
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& seg = segments[i];
    if (!(seg.length_m > kZeroLength_m) || !std::isfinite(seg.length_m)) {
      if (seg.length_m > 0 && std::isfinite(seg.length_m)) s_m += seg.length_m;  // keep s exact
      continue;
    }
    const double limit = CurvatureLimit(seg.Curvature(), vmax, wmax);
    // The joint sample (the last one emitted) belongs to both segments: it lies on this one
    // too, so this segment's limit applies to it; a kink stops the robot there.
    PathSample& joint = path.back();
    joint.speed_mps = std::min(joint.speed_mps, limit);
    if (prev != nullptr &&
        (std::abs(WrapAngle(StartHeading(seg) - EndHeading(*prev))) > kKinkAngle_rad ||
         seg.reverse != prev->reverse)) {
      joint.speed_mps = 0;  // a kink or a cusp
    }
    AppendSegmentSamples(seg, static_cast<int>(i), s_m, step_m, limit, &path);
    s_m += seg.length_m;
    prev = &seg;
  }
  path.back().speed_mps = 0;  // the mission ends at rest

  // Acceleration bound in both directions: v_{i+1}^2 <= v_i^2 + 2 a ds and the reverse.
  const double two_a = 2 * std::max(0.0, robot.max_accel_mps2);
  for (size_t i = 1; i < path.size(); ++i) {
    const double ds = path[i].s_m - path[i - 1].s_m;
    const double v = path[i - 1].speed_mps;
    const double reach = std::sqrt(v * v + two_a * ds);
    if (path[i].speed_mps > reach) path[i].speed_mps = reach;
  }
  for (size_t i = path.size() - 1; i > 0; --i) {
    const double ds = path[i].s_m - path[i - 1].s_m;
    const double v = path[i].speed_mps;
    const double reach = std::sqrt(v * v + two_a * ds);
    if (path[i - 1].speed_mps > reach) path[i - 1].speed_mps = reach;
  }
  return path;
}

double PathDuration(const std::vector<PathSample>& path, double max_accel_mps2) {
  double t_s = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double ds = path[i].s_m - path[i - 1].s_m;
    if (!(ds > 0)) continue;
    const double vsum = path[i - 1].speed_mps + path[i].speed_mps;
    if (vsum > 1e-12) {
      t_s += 2 * ds / vsum;  // exact for constant acceleration between the samples
    } else if (max_accel_mps2 > 0) {
      t_s += 2 * std::sqrt(ds / max_accel_mps2);  // rest to rest: accelerate, then brake
    } else {
      return std::numeric_limits<double>::infinity();
    }
  }
  return t_s;
}

}  // namespace furrow
