#include <algorithm>
#include <cmath>

#include "engine/control.h"

namespace furrow {

TrackingLawOutput TrackingLaw(const TrackingLawParams& params, const Pose2D& pose,
                              const Vec2& ref_position, double ref_heading_rad,
                              double ref_speed_mps, double ref_angular_speed_radps) {
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  const double dx = ref_position.x() - pose.x_m, dy = ref_position.y() - pose.y_m;
  const double xe = c * dx + s * dy;
  const double ye = -s * dx + c * dy;
  const double the = WrapAngle(ref_heading_rad - pose.theta_rad);

  TrackingLawOutput out;
  const double thbar = params.k3 * the + ye / std::sqrt(1 + xe * xe + ye * ye);
  const double turn = params.k1_1ps * thbar;
  const double turn_clamped = std::clamp(turn, -params.eps_w_radps, params.eps_w_radps);
  const double w = ref_angular_speed_radps + turn_clamped;
  out.command.angular_speed_radps =
      std::clamp(w, -params.max_angular_speed_radps, params.max_angular_speed_radps);
  out.angular_saturated = turn != turn_clamped || w != out.command.angular_speed_radps;

  const double v = ref_speed_mps * std::cos(the) + params.k2_1ps * xe;
  out.command.speed_mps = std::clamp(v, -params.max_speed_mps, params.max_speed_mps);
  out.linear_saturated = v != out.command.speed_mps;
  return out;
}

ControlOutput TrackingLawController::Compute(const Measurement& measured,
                                             const ControlReference& ref) {
  double wr = ref.angular_speed_radps;
  if (params_.preview_s > 0 && ref.cursor != nullptr) {
    const double ahead =
        std::min(ref.point.s_m + params_.preview_s * std::abs(ref.speed_mps), ref.next_stop_s_m);
    wr = ref.speed_mps * ref.cursor->At(ahead, ref.point.index).curvature_1pm;
  }
  const TrackingLawOutput law = TrackingLaw(params_, measured.pose, ref.point.position,
                                            ref.point.heading_rad, ref.speed_mps, wr);
  return {law.command, law.angular_saturated || law.linear_saturated};
}

ControlOutput PurePursuitController::Compute(const Measurement& measured,
                                             const ControlReference& ref) {
  const double lookahead = std::clamp(params_.lookahead_time_s * std::abs(measured.speed_mps),
                                      params_.min_lookahead_m, params_.max_lookahead_m);
  const PathPoint goal =
      ref.cursor->At(std::min(ref.point.s_m + lookahead, ref.next_stop_s_m), ref.point.index);
  const Pose2D& pose = measured.pose;
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  const double dx = goal.position.x() - pose.x_m, dy = goal.position.y() - pose.y_m;
  const double ahead = c * dx + s * dy;
  const double lateral = -s * dx + c * dy;
  const double d2 = dx * dx + dy * dy;
  ControlOutput out;
  out.command.speed_mps = ref.speed_mps;
  double w;
  if (d2 <= 1e-6) {
    // At a stop or the path's end the goal point meets the robot: follow the path's curvature.
    w = ref.speed_mps * ref.point.curvature_1pm;
  } else if (ahead < 0) {
    // Goal behind (after a reversal kink): the arc law degenerates; turn at the limit toward it.
    w = lateral < 0 ? -params_.max_angular_speed_radps : params_.max_angular_speed_radps;
  } else {
    w = ref.speed_mps * 2 * lateral / d2;
  }
  out.command.angular_speed_radps =
      std::clamp(w, -params_.max_angular_speed_radps, params_.max_angular_speed_radps);
  out.saturated = w != out.command.angular_speed_radps;
  return out;
}

ControlOutput StanleyController::Compute(const Measurement& measured, const ControlReference& ref) {
  const Pose2D& pose = measured.pose;
  const Vec2 front = pose.position() +
                     params_.wheelbase_m * Vec2(std::cos(pose.theta_rad), std::sin(pose.theta_rad));
  // Front-axle projection, not past the next stop (where the path may double back).
  const double ahead =
      std::clamp(ref.next_stop_s_m - ref.point.s_m - 1e-9, 0.0, params_.wheelbase_m + 0.5);
  const PathPoint pf = ref.cursor->Project(front, ref.point.index, 0, ahead);
  const double e = LateralError(pf, front);
  const double heading_error = WrapAngle(pf.heading_rad - pose.theta_rad);
  const double delta =
      heading_error +
      std::atan2(-params_.gain_1ps * e, params_.softening_mps + std::abs(measured.speed_mps));
  const double delta_clamped =
      std::clamp(delta, -params_.steering_limit_rad, params_.steering_limit_rad);
  ControlOutput out;
  out.command.speed_mps = ref.speed_mps;
  const double w = ref.speed_mps * std::tan(delta_clamped) / params_.wheelbase_m;
  out.command.angular_speed_radps =
      std::clamp(w, -params_.max_angular_speed_radps, params_.max_angular_speed_radps);
  out.saturated = delta != delta_clamped || w != out.command.angular_speed_radps;
  return out;
}

}  // namespace furrow
