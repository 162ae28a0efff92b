// Path stage: turns a contiguous list of segments into the sampled reference path with its
// speed profile.
//
// Contract: SamplePath() samples every segment at a spacing of at most `step_m` (first and last
// point of the mission included, no duplicate points at segment joints) and assigns each
// sample a reference speed: at most `cruise_speed_mps`, at most max_angular_speed / |curvature|
// on arcs, zero at the mission's ends, at kinks (joints whose heading changes by more than
// 1 degree) and at cusps (joints between a forward and a reverse segment), for a car at most
// what its steering rate allows where the curvature jumps (the wheels turn while it drives on:
// 1 cm off the path at most), and ramps limited by `max_accel_mps2` (v^2 changes by at most
// 2 a ds). Durations integrate ds / v over the samples.
//
// Sampling: segment i contributes ceil(length / step_m) equal pieces; its samples cover
// (start, end], so a joint sample carries the index, heading and curvature of the segment that
// ends there, and the first sample those of the first segment with a length. Segments shorter
// than 1 nm contribute no samples and are ignored by kink detection. A joint sample lies on both
// segments, so its speed limit is the smaller of the two. s_m is cumulative: the last sample's
// s_m is the sum of the segment lengths. A non-positive step or no segments give an empty path.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "engine/mission.h"
#include "engine/status.h"

namespace furrow {

// Segments and their joints may be this far from consistent (ValidateSegments).
constexpr double kSegmentToleranceM = 1e-3;

// Checks segments that come from outside (a mission document, a DDS mission order) before they
// are sampled: at least one; every coordinate finite; lengths non-negative and finite; a line's
// length is its chord; an arc has a positive radius, a sweep with 0 < |sweep| <= 2 pi, its start
// on its circle, its end where start, centre and sweep put it, and length radius x |sweep|; each
// segment starts where the previous one ends (all within kSegmentToleranceM); and the path at
// `step_m` takes at most `max_samples` samples. kInvalidArgument, or kOutOfRange for the sample
// count, with a message "segment K: <member> <what is wrong>" (K from 0; member one of start,
// end, length_m, center, radius_m, sweep_rad; located: kSegment, K, the member and <what is
// wrong>) or, for the count, one that starts "the path".
Status ValidateSegments(const std::vector<Segment>& segments, double step_m, double max_samples);

// Checks that only a robot that may drive backwards (`differential`, or `car` with
// reverse_allowed) gets reverse segments: kInvalidArgument "segment K: reverse ..." located at
// segment K's member "reverse".
Status ValidateReverse(const std::vector<Segment>& segments, const RobotParams& robot);

// How many samples SamplePath(segments, robot, step_m) reserves (an upper bound of its output,
// exact up to the joints), as a double so that absurd lengths do not overflow: callers check it
// against a work limit before sampling.
double PathSampleCount(const std::vector<Segment>& segments, double step_m);

std::vector<PathSample> SamplePath(const std::vector<Segment>& segments, const RobotParams& robot,
                                   double step_m);

namespace detail {
class LimitedSamples;
}

// SamplePath()'s samples a window at a time, so that a consumer of a long path (a whole farm is
// millions of samples) holds a window and not the path. Next() gives the samples that follow
// those given before, at most `max_samples` (at least one), with the same doubles as
// SamplePath(segments, robot, step_m) has at those indices; false (and an empty window) after
// the last. The speed profile's backward pass only looks ahead as far as the braking distance
// cruise^2 / (2 a) plus a step (lookahead_m(), the argument is in path.cc), so the sampler
// holds the window, that lookahead and the rest of the segment it ends in. `segments` must
// outlive the sampler.
class PathWindowSampler {
 public:
  // What the server's readers take at a time: a few hundred kilobytes.
  static constexpr std::size_t kDefaultWindowSamples = 4096;

  PathWindowSampler(const std::vector<Segment>& segments, const RobotParams& robot, double step_m);
  ~PathWindowSampler();
  PathWindowSampler(const PathWindowSampler&) = delete;
  PathWindowSampler& operator=(const PathWindowSampler&) = delete;

  bool Next(std::size_t max_samples, std::vector<PathSample>* window);
  // Samples given so far (the index of the next window's first sample).
  std::size_t given() const { return given_; }
  double lookahead_m() const { return lookahead_m_; }

 private:
  static double LookaheadM(const RobotParams& robot, double step_m);

  const std::unique_ptr<detail::LimitedSamples> limited_;  // null when there is nothing to sample
  const double two_a_mps2_;
  const double lookahead_m_;
  bool done_ = false;  // every sample is in buffer_ or was given
  // The samples not given yet: their limits, after the forward pass for the first forwarded_.
  std::vector<PathSample> buffer_;
  std::size_t forwarded_ = 0;
  double last_forward_mps_ = 0;  // the forward pass's last speed and its arc length
  double last_forward_s_m_ = 0;
  std::vector<double> backward_mps_;
  std::size_t given_ = 0;
};

// Time to drive the sampled path at its speed profile, in seconds. Between two samples the speed
// is taken to change at constant acceleration (which is what the v^2 ramps are), so a piece
// takes exactly t = 2 ds / (v_i + v_{i+1}); a piece with both ends at rest (two kinks closer than
// a step) is driven rest to rest at `max_accel_mps2`: t = 2 sqrt(ds / a).
double PathDuration(const std::vector<PathSample>& path,
                    double max_accel_mps2 = RobotParams().max_accel_mps2);
// The same, PathDuration(SamplePath(segments, robot, step_m), max_accel_mps2) to the bit,
// computed a window at a time.
double PathDuration(const std::vector<Segment>& segments, const RobotParams& robot, double step_m,
                    double max_accel_mps2 = RobotParams().max_accel_mps2);

}  // namespace furrow
