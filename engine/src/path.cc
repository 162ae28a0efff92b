#include "engine/path.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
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

// A car steers its front wheels to angle atan(wheelbase * curvature) at a bounded rate, so where
// the curvature jumps it drives a while on the old curvature: the speed at the joint is bounded
// so that this stretch stays short enough to leave the path by at most kSteeringLagErrorM (a
// curvature error falling linearly to zero over d leaves the path by about jump * d^2 / 6).
constexpr double kSteeringLagErrorM = 0.01;

double SteeringJointLimit(double curvature_before_1pm, double curvature_after_1pm,
                          const RobotParams& robot) {
  const double jump_1pm = std::abs(curvature_after_1pm - curvature_before_1pm);
  if (robot.kinematics != Kinematics::kCar || jump_1pm <= 0 ||
      !(robot.max_steering_rate_radps > 0)) {
    return std::numeric_limits<double>::infinity();
  }
  const double steer_change_rad = std::abs(std::atan(robot.wheelbase_m * curvature_after_1pm) -
                                           std::atan(robot.wheelbase_m * curvature_before_1pm));
  const double lag_distance_m = std::sqrt(6 * kSteeringLagErrorM / jump_1pm);
  return robot.max_steering_rate_radps * lag_distance_m / steer_change_rad;
}

// The profile's top speed: no sample's limit is above it.
double TopSpeed(const RobotParams& robot) {
  return std::max(0.0, std::min(robot.cruise_speed_mps, robot.max_speed_mps));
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

namespace detail {

// The samples of a path in order with their speed limits (curvature, kinks, the ends), before
// the acceleration passes: the first sample, then one segment's samples per AppendNext().
class LimitedSamples {
 public:
  LimitedSamples(const std::vector<Segment>& segments, const RobotParams& robot, double step_m)
      : segments_(segments),
        robot_(robot),
        step_m_(step_m),
        vmax_mps_(TopSpeed(robot)),
        wmax_radps_(std::max(0.0, robot.max_angular_speed_radps)) {}

  // Appends the next samples to *out, whose last sample must be the last one appended before
  // (its limit changes with the segment that follows it); false once everything was appended,
  // the last sample's limit then being zero (the mission ends at rest).
  bool AppendNext(std::vector<PathSample>* out) {
    if (!started_) {
      started_ = true;
      out->push_back(FirstSample());
      return true;
    }
    for (; next_ < segments_.size(); ++next_) {
      const Segment& seg = segments_[next_];
      if (!(seg.length_m > kZeroLength_m) || !std::isfinite(seg.length_m)) {
        if (seg.length_m > 0 && std::isfinite(seg.length_m)) s_m_ += seg.length_m;  // keep s exact
        continue;
      }
      const double limit = CurvatureLimit(seg.Curvature(), vmax_mps_, wmax_radps_);
      // The joint sample (the last one emitted) belongs to both segments: it lies on this one
      // too, so this segment's limit applies to it; a kink stops the robot there.
      PathSample& joint = out->back();
      joint.speed_mps = std::min(joint.speed_mps, limit);
      if (prev_ != nullptr) {
        joint.speed_mps = std::min(joint.speed_mps,
                                   SteeringJointLimit(prev_->Curvature(), seg.Curvature(), robot_));
      }
      if (prev_ != nullptr &&
          (std::abs(WrapAngle(StartHeading(seg) - EndHeading(*prev_))) > kKinkAngle_rad ||
           seg.reverse != prev_->reverse)) {
        joint.speed_mps = 0;  // a kink or a cusp
      }
      AppendSegmentSamples(seg, static_cast<int>(next_), s_m_, step_m_, limit, out);
      s_m_ += seg.length_m;
      prev_ = &seg;
      ++next_;
      return true;
    }
    if (!finished_) out->back().speed_mps = 0;  // the mission ends at rest
    finished_ = true;
    return false;
  }

 private:
  // The start of the first segment, limited by the first segment that has a length (a leading
  // zero-length segment says nothing about the speed); the mission starts at rest.
  PathSample FirstSample() const {
    PathSample first;
    first.position = segments_.front().start;
    first.segment = 0;
    for (size_t i = 0; i < segments_.size(); ++i) {
      if (segments_[i].length_m > kZeroLength_m) {
        first.heading_rad = StartHeading(segments_[i]);
        first.curvature_1pm = segments_[i].Curvature();
        first.segment = static_cast<int>(i);
        first.reverse = segments_[i].reverse;
        break;
      }
    }
    first.speed_mps = 0;
    return first;
  }

  const std::vector<Segment>& segments_;
  const RobotParams robot_;
  const double step_m_;
  const double vmax_mps_;
  const double wmax_radps_;
  bool started_ = false;
  bool finished_ = false;
  size_t next_ = 0;                // the next segment to sample
  double s_m_ = 0;                 // arc length at that segment's start
  const Segment* prev_ = nullptr;  // last segment with a length, for kink detection
};

}  // namespace detail

namespace {

// The acceleration bound between two neighbouring samples: the fastest the far one may be when
// the near one has speed v and they are ds apart (v_far^2 <= v^2 + 2 a ds).
double Reach(double v_mps, double two_a_mps2, double ds_m) {
  return std::sqrt(v_mps * v_mps + two_a_mps2 * ds_m);
}

double TwoA(const RobotParams& robot) {
  return 2 * std::max(0.0, robot.max_accel_mps2);
}

// Whether SamplePath() gives any sample.
bool HasSamples(const std::vector<Segment>& segments, double step_m) {
  return !segments.empty() && step_m > 0 && std::isfinite(step_m);
}

// The time from sample a to the next sample b (see PathDuration).
double PieceDuration(const PathSample& a, const PathSample& b, double max_accel_mps2) {
  const double ds = b.s_m - a.s_m;
  if (!(ds > 0)) return 0;
  const double vsum = a.speed_mps + b.speed_mps;
  if (vsum > 1e-12) return 2 * ds / vsum;  // exact for constant acceleration between the samples
  if (max_accel_mps2 > 0) return 2 * std::sqrt(ds / max_accel_mps2);  // rest to rest
  return std::numeric_limits<double>::infinity();
}

}  // namespace

std::vector<PathSample> SamplePath(const std::vector<Segment>& segments, const RobotParams& robot,
                                   double step_m) {
  std::vector<PathSample> path;
  if (!HasSamples(segments, step_m)) return path;

  // Clamped so that the conversion is defined; reserve() then throws for an absurd count.
  const size_t count = static_cast<size_t>(
      std::min(PathSampleCount(segments, step_m), static_cast<double>(path.max_size())));
  path.reserve(count);
  AdviseHugePages(path.data(), count * sizeof(PathSample));
  detail::LimitedSamples limited(segments, robot, step_m);
  while (limited.AppendNext(&path)) {
  }

  // Acceleration bound in both directions: v_{i+1}^2 <= v_i^2 + 2 a ds and the reverse.
  const double two_a = TwoA(robot);
  for (size_t i = 1; i < path.size(); ++i) {
    const double reach = Reach(path[i - 1].speed_mps, two_a, path[i].s_m - path[i - 1].s_m);
    if (path[i].speed_mps > reach) path[i].speed_mps = reach;
  }
  for (size_t i = path.size() - 1; i > 0; --i) {
    const double reach = Reach(path[i].speed_mps, two_a, path[i].s_m - path[i - 1].s_m);
    if (path[i - 1].speed_mps > reach) path[i - 1].speed_mps = reach;
  }
  return path;
}

// Why a window is exact. Let L_i be the samples' limits, f_i the forward pass's speeds
// (f_i = min(L_i, reach(f_{i-1}))) and b_i the backward pass's (b_i = min(f_i, reach(b_{i+1}))).
// The forward pass looks only back, so carrying f over from window to window gives the same
// doubles. For the backward pass, take a sample i with b_i < f_i and the first p > i with
// b_p = f_p: b_i is b_p pushed back through the reach steps p-1 .. i, so b_i^2 is 2 a (s_p - s_i)
// plus b_p^2, up to a few roundings per step. As b_i < f_i <= vmax, s_p - s_i is less than the
// braking distance D = vmax^2 / (2 a), give or take roundings far below a step. So a backward
// pass started at any sample e with s_e - s_i > D + step_m, from b'_e = f_e (at least b_e, so
// b' >= b everywhere), meets b'_p = f_p = b_p at that same p (b' never exceeds f) and from there
// repeats the full pass's arithmetic exactly down to i; and where b_i = f_i, b'_i is squeezed to
// f_i as well. Without acceleration (a = 0) every f is zero, and so every b.
PathWindowSampler::PathWindowSampler(const std::vector<Segment>& segments, const RobotParams& robot,
                                     double step_m)
    : limited_(HasSamples(segments, step_m)
                   ? std::make_unique<detail::LimitedSamples>(segments, robot, step_m)
                   : nullptr),
      two_a_mps2_(TwoA(robot)),
      lookahead_m_(LookaheadM(robot, step_m)) {}

PathWindowSampler::~PathWindowSampler() = default;

double PathWindowSampler::LookaheadM(const RobotParams& robot, double step_m) {
  const double two_a = TwoA(robot);
  if (!(two_a > 0)) return 0;
  const double vmax = TopSpeed(robot);
  const double lookahead_m = vmax * vmax / two_a + step_m;
  // A limit that is not a number would end no window early: the whole path is one window.
  return std::isfinite(lookahead_m) ? lookahead_m : std::numeric_limits<double>::infinity();
}

bool PathWindowSampler::Next(size_t max_samples, std::vector<PathSample>* window) {
  window->clear();
  if (limited_ == nullptr || max_samples == 0) return false;
  // Samples up to `settled` have their final limits: the last one's changes with the next
  // segment until there is none.
  auto settled = [this] { return done_ ? buffer_.size() : buffer_.size() - 1; };
  auto far_enough = [&] {
    const size_t n = settled();
    return n > max_samples && buffer_[n - 1].s_m - buffer_[max_samples - 1].s_m > lookahead_m_;
  };
  while (!done_ && (buffer_.empty() || !far_enough())) done_ = !limited_->AppendNext(&buffer_);
  const size_t limited_end = settled();
  for (; forwarded_ < limited_end; ++forwarded_) {
    PathSample& p = buffer_[forwarded_];
    if (given_ + forwarded_ > 0) {
      const double reach = Reach(last_forward_mps_, two_a_mps2_, p.s_m - last_forward_s_m_);
      if (p.speed_mps > reach) p.speed_mps = reach;
    }
    last_forward_mps_ = p.speed_mps;
    last_forward_s_m_ = p.s_m;
  }
  const size_t count = std::min(max_samples, limited_end);
  if (count == 0) return false;
  // The backward pass starts at the first settled sample beyond the lookahead (or the last).
  size_t start = count - 1;
  while (start + 1 < limited_end && !(buffer_[start].s_m - buffer_[count - 1].s_m > lookahead_m_))
    ++start;
  backward_mps_.resize(start + 1);
  backward_mps_[start] = buffer_[start].speed_mps;
  for (size_t i = start; i > 0; --i) {
    const double reach = Reach(backward_mps_[i], two_a_mps2_, buffer_[i].s_m - buffer_[i - 1].s_m);
    backward_mps_[i - 1] = std::min(buffer_[i - 1].speed_mps, reach);
  }
  window->assign(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(count));
  for (size_t i = 0; i < count; ++i) (*window)[i].speed_mps = backward_mps_[i];
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(count));
  forwarded_ -= count;
  given_ += count;
  return true;
}

double PathDuration(const std::vector<Segment>& segments, const RobotParams& robot, double step_m,
                    double max_accel_mps2) {
  PathWindowSampler sampler(segments, robot, step_m);
  std::vector<PathSample> window;
  std::optional<PathSample> previous;  // the last sample of the window before
  double t_s = 0;
  while (sampler.Next(PathWindowSampler::kDefaultWindowSamples, &window)) {
    for (const PathSample& sample : window) {
      if (previous) t_s += PieceDuration(*previous, sample, max_accel_mps2);
      previous = sample;
    }
  }
  return t_s;
}

double PathDuration(const std::vector<PathSample>& path, double max_accel_mps2) {
  double t_s = 0;
  for (size_t i = 1; i < path.size(); ++i)
    t_s += PieceDuration(path[i - 1], path[i], max_accel_mps2);
  return t_s;
}

}  // namespace furrow
