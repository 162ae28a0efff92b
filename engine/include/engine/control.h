// Tracking control: path controllers (pose + reference -> desired velocities) and inner
// velocity loops (desired vs measured velocity -> normalised actuator signal).
//
// Contract: everything here is pure computation with no I/O and no allocation per step.
//  - PathCursor projects a position onto a sampled path near a previous index; references
//    advance with the robot's progress, never with a clock.
//  - A PathController maps the measured state and the current reference to a desired
//    VelocityCommand {v, w}: the paper's tracking law (eq. 2), pure pursuit, Stanley.
//  - A VelocityLoop maps one channel's normalised error (desired - measured) / full_scale to an
//    actuator signal u in [-1, 1], incrementally: u(k) = clamp(u(k-1) + du(k), -1, 1), storing
//    the clamped value (anti-windup). Reset(u, e) seeds the history for a bumpless start.
//  - Gains are continuous-time (kp dimensionless, ti_s and td_s in seconds) and converted to
//    increments at the loop period T by the textbook velocity form
//      du = kp [e(k) - e(k-1)] + kp T/ti e(k) + kp td/T [e(k) - 2 e(k-1) + e(k-2)].
//    The paper prints T = 1, TI = 0.5, TD = 1, i.e. one sample; we bind one paper sample to
//    kPaperSamplePeriod_s = 20 ms, so ti_s = 0.5 * 20 ms and td_s = 1 * 20 ms, and the paper's
//    own increment du = 20 e(k) - 15 e(k-1) + 5 e(k-2) appears at the default 50 Hz loop.
#pragma once

#include <vector>

#include "engine/geometry.h"
#include "engine/mission.h"

namespace furrow {

// The paper's T = 1 read as one sample of our default control loop.
inline constexpr double kPaperSamplePeriod_s = 0.02;

struct Pose2D {
  double x_m = 0;
  double y_m = 0;
  double theta_rad = 0;
  Vec2 position() const { return {x_m, y_m}; }
};

struct VelocityCommand {
  double speed_mps = 0;
  double angular_speed_radps = 0;
};

// What the sensors report to the controller (noisy).
struct Measurement {
  Pose2D pose;
  double speed_mps = 0;
  double angular_speed_radps = 0;
};

// Normalised actuator signals in [-1, 1]: drive (the paper's motor voltage) and steering
// (front-wheel angle for the car-like robot, turn rate for the unicycle).
struct ActuatorCommand {
  double drive = 0;
  double steer = 0;
};

// A point on the sampled path, interpolated between samples `index` and `index + 1`.
struct PathPoint {
  Vec2 position = Vec2::Zero();
  double heading_rad = 0;
  double curvature_1pm = 0;
  double s_m = 0;
  double speed_mps = 0;
  int index = 0;         // sample at or before the point
  int segment = 0;       // Mission::segments index
  bool reverse = false;  // on a piece driven backwards
  // Where the body faces: along heading_rad, or against it on a reverse piece.
  double body_heading_rad() const { return reverse ? WrapAngle(heading_rad + M_PI) : heading_rad; }
};

// Projection of positions onto a sampled path (polyline through the samples).
class PathCursor {
 public:
  // `path` must outlive the cursor and hold at least two samples.
  explicit PathCursor(const std::vector<PathSample>& path) : path_(&path) {}

  // The closest point to `p` on the pieces from the last sample at or before
  // s(from_index) - back_m up to those starting at or before s(from_index) + ahead_m; ties go
  // to the earlier point. Headings interpolate over each piece from its own start tangent
  // (the far sample's heading mirrored about the chord: exact for lines and arcs, and right
  // at kinks, where the near sample carries the previous segment's heading).
  PathPoint Project(const Vec2& p, int from_index, double back_m, double ahead_m) const;
  // The point at arc length s_m (clamped to the path), searching forward from `hint_index`.
  PathPoint At(double s_m, int hint_index) const;
  double length_m() const { return path_->back().s_m; }
  const std::vector<PathSample>& path() const { return *path_; }

 private:
  PathPoint Interpolate(int index, double t) const;
  const std::vector<PathSample>* path_;
};

// Signed lateral offset of p from the tangent line at `ref` (positive: left of the path).
double LateralError(const PathPoint& ref, const Vec2& p);

// ---------------------------------------------------------------------------------------------
// Path controllers.

struct ControlOutput {
  VelocityCommand command;
  bool saturated = false;  // a limit of the law clipped the command
};

// The reference handed to a path controller each step: the projection of the measured
// position, its reference speed (with the creep floor applied) and the path for look-ahead.
struct ControlReference {
  PathPoint point;
  double speed_mps = 0;
  double angular_speed_radps = 0;  // speed_mps * curvature
  // Arc length of the next stop ahead (a kink or the path's end): look-ahead must not cross it.
  double next_stop_s_m = 0;
  const PathCursor* cursor = nullptr;
};

class PathController {
 public:
  virtual ~PathController() = default;
  virtual ControlOutput Compute(const Measurement& measured, const ControlReference& ref) = 0;
};

// Eq. 2 with the paper's k1, k3, eps_w. k2 = 2 1/s (ours: the paper leaves it open; it only
// acts on the along-track error, which the projected reference keeps near zero).
struct TrackingLawParams {
  double k1_1ps = 8;
  double k2_1ps = 2;
  double k3 = 4;
  double eps_w_radps = 2;
  double max_speed_mps = 3;
  double max_angular_speed_radps = 2;
  // Feedforward preview (ours; 0 = the paper's law): the reference turn rate wr is taken this
  // many seconds of travel ahead of the reference point, so that it leads the actuators' lag.
  double preview_s = 0;
};

struct TrackingLawOutput {
  VelocityCommand command;
  bool angular_saturated = false;  // |k1 thbar| >= eps_w or |w| hit w_max
  bool linear_saturated = false;   // |v| hit v_max
};

// Robot-frame error (xe, ye, the) of `pose` against the reference pose, then eq. 2:
//   thbar = k3 the + ye / sqrt(1 + xe^2 + ye^2)
//   w = clamp(wr + clamp(k1 thbar, -eps_w, eps_w), -w_max, w_max)
//   v = clamp(vr cos(the) + k2 xe, -v_max, v_max)
TrackingLawOutput TrackingLaw(const TrackingLawParams& params, const Pose2D& pose,
                              const Vec2& ref_position, double ref_heading_rad,
                              double ref_speed_mps, double ref_angular_speed_radps);

class TrackingLawController : public PathController {
 public:
  explicit TrackingLawController(const TrackingLawParams& params) : params_(params) {}
  ControlOutput Compute(const Measurement& measured, const ControlReference& ref) override;

 private:
  TrackingLawParams params_;
};

// Pure pursuit: goal point at arc length lookahead ahead of the projection (but not past the
// next stop), with lookahead = clamp(lookahead_time_s * |v_measured|, min, max);
// w = v * 2 sin(alpha) / d, d the distance to the goal point; a goal behind the robot turns it
// at max_angular_speed toward the goal's side.
struct PurePursuitParams {
  double lookahead_time_s = 0.5;
  double min_lookahead_m = 0.25;
  double max_lookahead_m = 2.0;
  double max_angular_speed_radps = 2;
};

class PurePursuitController : public PathController {
 public:
  explicit PurePursuitController(const PurePursuitParams& params) : params_(params) {}
  ControlOutput Compute(const Measurement& measured, const ControlReference& ref) override;

 private:
  PurePursuitParams params_;
};

// Stanley (front axle): delta = heading error + atan(gain * (-e_front) / (softening + |v|)),
// clamped to the steering limit; w = v tan(delta) / wheelbase.
struct StanleyParams {
  double gain_1ps = 2.5;
  double softening_mps = 0.1;
  double wheelbase_m = 0.3;
  double steering_limit_rad = 1.2;
  double max_angular_speed_radps = 2;
};

class StanleyController : public PathController {
 public:
  explicit StanleyController(const StanleyParams& params) : params_(params) {}
  ControlOutput Compute(const Measurement& measured, const ControlReference& ref) override;

 private:
  StanleyParams params_;
};

// ---------------------------------------------------------------------------------------------
// Inner velocity loops.

struct PidGains {
  double kp = 5;
  double ti_s = 0.5 * kPaperSamplePeriod_s;
  double td_s = 1.0 * kPaperSamplePeriod_s;
};

// du = c0 e(k) + c1 e(k-1) + c2 e(k-2) for `gains` at loop period `period_s`.
struct IncrementCoefficients {
  double c0 = 0, c1 = 0, c2 = 0;
};
IncrementCoefficients PidIncrement(const PidGains& gains, double period_s);

class VelocityLoop {
 public:
  virtual ~VelocityLoop() = default;
  // One loop period: normalised error in, actuator signal in [-1, 1] out.
  virtual double Update(double error) = 0;
  // Bumpless start: u(k-1) = u, e(k-1) = e(k-2) = error.
  virtual void Reset(double u, double error) = 0;
  // The increment formula used in the last Update(): 0 = traditional (eq. 3), 1..4 = eq. 4.
  virtual int last_case() const { return 0; }
};

// Eq. 3, the traditional incremental PID.
class IncrementalPid : public VelocityLoop {
 public:
  IncrementalPid(const PidGains& gains, double period_s);
  double Update(double error) override;
  void Reset(double u, double error) override;

 private:
  IncrementCoefficients c_;
  double u_ = 0, e1_ = 0, e2_ = 0;
};

// Eq. 4, the switching incremental PID. Case by the signs of (e, e', e'') with e' and e'' the
// first and second backward differences; a magnitude below zero_band counts as zero, and any
// zero falls back to the traditional increment (case 0) with `fallback` gains.
struct SwitchingPidParams {
  PidGains fallback;
  double kp1 = 5, td1_s = 1.0 * kPaperSamplePeriod_s;  // case 1: growing, accelerating
  double kp2 = 5;                                      // case 2: growing, decelerating
  double kp3 = 3, ti3_s = 0.5 * kPaperSamplePeriod_s;  // case 3: shrinking, slowing
  double kp4 = 5, td4_s = 1.0 * kPaperSamplePeriod_s;  // case 4: shrinking, speeding up
  double zero_band = 1e-6;
  // The defensible variant ("improved-pid-filtered"): the case is chosen on a low-pass
  // filtered error (time constant, 0 = off) and must hold for `hold_samples` consecutive
  // samples before it replaces the current one (1 = switch at once, the paper's rule).
  // The increments themselves always use the raw error.
  double filter_time_constant_s = 0;
  int hold_samples = 1;
  // Also for the variant: add the integral increment kp T/ti e(k) of `fallback` in cases 1, 2
  // and 4, which the printed eq. 4 leaves without one (case 3 has its own).
  bool integral_in_every_case = false;
};

// The case eq. 4 assigns to the sign pattern of (e, de, dde); 0 if any is within zero_band.
int SwitchingCase(double e, double de, double dde, double zero_band);

class SwitchingPid : public VelocityLoop {
 public:
  SwitchingPid(const SwitchingPidParams& params, double period_s);
  double Update(double error) override;
  void Reset(double u, double error) override;
  int last_case() const override { return case_; }

 private:
  SwitchingPidParams p_;
  double period_s_;
  IncrementCoefficients fallback_;
  double filter_alpha_;  // weight of the new sample in the low-pass filter; 1 = no filter
  double u_ = 0, e1_ = 0, e2_ = 0;
  double f1_ = 0, f2_ = 0;  // filtered error history
  int case_ = 0, candidate_ = 0, candidate_count_ = 0;
};

}  // namespace furrow
