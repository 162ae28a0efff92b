#include "convert.h"

#include <string>

namespace furrow::fleet {
namespace {

// The IDL enums list their values in the order of the plain enums, so a value maps by number;
// `last` (the plain enum's last value) rejects values this build does not know.
template <typename Plain>
Status EnumFromWire(uint32_t wire, Plain last, const char* what, Plain* out) {
  if (wire > static_cast<uint32_t>(last)) {
    return Status::InvalidArgument(std::string("unknown ") + what + " " + std::to_string(wire));
  }
  *out = static_cast<Plain>(wire);
  return Status::Ok();
}

msg::Point2 ToPoint(const Vec2& v) {
  msg::Point2 p;
  p.x(v.x());
  p.y(v.y());
  return p;
}

Vec2 FromPoint(const msg::Point2& p) {
  return Vec2(p.x(), p.y());
}

}  // namespace

msg::MissionOrder ToMsg(const MissionOrder& order) {
  msg::MissionOrder out;
  out.robot_id(order.robot_id);
  out.mission_id(order.mission_id);
  out.run_id(order.run_id);
  out.dispatch_id(order.dispatch_id);
  out.segments().reserve(order.segments.size());
  for (const Segment& s : order.segments) {
    msg::Segment m;
    m.type(static_cast<msg::SegmentType>(s.type));
    m.kind(static_cast<msg::SegmentKind>(s.kind));
    m.start(ToPoint(s.start));
    m.end(ToPoint(s.end));
    m.length_m(s.length_m);
    m.cell(s.cell);
    m.center(ToPoint(s.center));
    m.radius_m(s.radius_m);
    m.sweep_rad(s.sweep_rad);
    m.reverse(s.reverse);
    out.segments().push_back(std::move(m));
  }
  msg::RobotParams& r = out.robot();
  r.width_m(order.robot.width_m);
  r.length_m(order.robot.length_m);
  r.wheelbase_m(order.robot.wheelbase_m);
  r.max_speed_mps(order.robot.max_speed_mps);
  r.max_angular_speed_radps(order.robot.max_angular_speed_radps);
  r.min_turn_radius_m(order.robot.min_turn_radius_m);
  r.cruise_speed_mps(order.robot.cruise_speed_mps);
  r.max_accel_mps2(order.robot.max_accel_mps2);
  r.kinematics(static_cast<msg::Kinematics>(order.robot.kinematics));
  r.reverse_allowed(order.robot.reverse_allowed);
  r.max_steering_rate_radps(order.robot.max_steering_rate_radps);
  for (const Vec2& p : order.robot.footprint) r.footprint().push_back(ToPoint(p));
  r.clearance_m(order.robot.clearance_m);
  out.sample_step_m(order.sample_step_m);
  out.start_s_m(order.start_s_m);
  return out;
}

Status FromMsg(const msg::MissionOrder& in, MissionOrder* out) {
  out->robot_id = in.robot_id();
  out->mission_id = in.mission_id();
  out->run_id = in.run_id();
  out->dispatch_id = in.dispatch_id();
  out->segments.clear();
  out->segments.reserve(in.segments().size());
  for (const msg::Segment& m : in.segments()) {
    Segment s;
    Status st = EnumFromWire(m.type(), SegmentType::kHeadland, "segment type", &s.type);
    if (!st.ok()) return st;
    st = EnumFromWire(m.kind(), SegmentKind::kArc, "segment kind", &s.kind);
    if (!st.ok()) return st;
    s.start = FromPoint(m.start());
    s.end = FromPoint(m.end());
    s.length_m = m.length_m();
    s.cell = m.cell();
    s.center = FromPoint(m.center());
    s.radius_m = m.radius_m();
    s.sweep_rad = m.sweep_rad();
    s.reverse = m.reverse();
    out->segments.push_back(s);
  }
  const msg::RobotParams& r = in.robot();
  out->robot.width_m = r.width_m();
  out->robot.length_m = r.length_m();
  out->robot.wheelbase_m = r.wheelbase_m();
  out->robot.max_speed_mps = r.max_speed_mps();
  out->robot.max_angular_speed_radps = r.max_angular_speed_radps();
  out->robot.min_turn_radius_m = r.min_turn_radius_m();
  out->robot.cruise_speed_mps = r.cruise_speed_mps();
  out->robot.max_accel_mps2 = r.max_accel_mps2();
  if (Status st = EnumFromWire(r.kinematics(), Kinematics::kDifferential, "kinematics",
                               &out->robot.kinematics);
      !st.ok()) {
    return st;
  }
  out->robot.reverse_allowed = r.reverse_allowed();
  out->robot.max_steering_rate_radps = r.max_steering_rate_radps();
  out->robot.footprint.clear();
  for (const msg::Point2& p : r.footprint()) out->robot.footprint.push_back(FromPoint(p));
  out->robot.clearance_m = r.clearance_m();
  out->sample_step_m = in.sample_step_m();
  out->start_s_m = in.start_s_m();
  return Status::Ok();
}

msg::Command ToMsg(const Command& command) {
  msg::Command out;
  out.robot_id(command.robot_id);
  out.command_id(command.command_id);
  out.mission_id(command.mission_id);
  out.kind(static_cast<msg::CommandKind>(command.kind));
  return out;
}

Status FromMsg(const msg::Command& in, Command* out) {
  out->robot_id = in.robot_id();
  out->command_id = in.command_id();
  out->mission_id = in.mission_id();
  return EnumFromWire(in.kind(), CommandKind::kResume, "command kind", &out->kind);
}

msg::RobotState ToMsg(const RobotState& state) {
  msg::RobotState out;
  out.robot_id(state.robot_id);
  out.mission_id(state.mission_id);
  out.run_id(state.run_id);
  out.dispatch_id(state.dispatch_id);
  out.command_id(state.command_id);
  out.mode(static_cast<msg::RobotMode>(state.mode));
  out.x_m(state.x_m);
  out.y_m(state.y_m);
  out.heading_rad(state.heading_rad);
  out.speed_mps(state.speed_mps);
  out.progress(state.progress);
  out.last_seq(state.last_seq);
  out.detail(state.detail);
  out.mission_time_s(state.mission_time_s);
  out.restart_count(state.restart_count);
  out.resumed_at_s_m(state.resumed_at_s_m);
  return out;
}

Status FromMsg(const msg::RobotState& in, RobotState* out) {
  out->robot_id = in.robot_id();
  out->mission_id = in.mission_id();
  out->run_id = in.run_id();
  out->dispatch_id = in.dispatch_id();
  out->command_id = in.command_id();
  out->x_m = in.x_m();
  out->y_m = in.y_m();
  out->heading_rad = in.heading_rad();
  out->speed_mps = in.speed_mps();
  out->progress = in.progress();
  out->last_seq = in.last_seq();
  out->detail = in.detail();
  out->mission_time_s = in.mission_time_s();
  out->restart_count = in.restart_count();
  out->resumed_at_s_m = in.resumed_at_s_m();
  return EnumFromWire(in.mode(), RobotMode::kCancelled, "robot mode", &out->mode);
}

msg::TelemetrySample ToMsg(const TelemetrySample& sample) {
  msg::TelemetrySample m;
  m.seq(sample.seq);
  m.t_s(sample.t_s);
  m.x_m(sample.x_m);
  m.y_m(sample.y_m);
  m.heading_rad(sample.heading_rad);
  m.speed_mps(sample.speed_mps);
  m.lateral_error_m(sample.lateral_error_m);
  m.heading_error_rad(sample.heading_error_rad);
  m.segment(sample.segment);
  m.path_s_m(sample.path_s_m);
  return m;
}

msg::TelemetryBatch ToMsg(const TelemetryBatch& batch) {
  msg::TelemetryBatch out;
  out.robot_id(batch.robot_id);
  out.mission_id(batch.mission_id);
  out.run_id(batch.run_id);
  out.samples().reserve(batch.samples.size());
  for (const TelemetrySample& s : batch.samples) out.samples().push_back(ToMsg(s));
  return out;
}

Status FromMsg(const msg::TelemetryBatch& in, TelemetryBatch* out) {
  out->robot_id = in.robot_id();
  out->mission_id = in.mission_id();
  out->run_id = in.run_id();
  out->samples.clear();
  out->samples.reserve(in.samples().size());
  for (const msg::TelemetrySample& m : in.samples()) {
    TelemetrySample s;
    s.seq = m.seq();
    s.t_s = m.t_s();
    s.x_m = m.x_m();
    s.y_m = m.y_m();
    s.heading_rad = m.heading_rad();
    s.speed_mps = m.speed_mps();
    s.lateral_error_m = m.lateral_error_m();
    s.heading_error_rad = m.heading_error_rad();
    s.segment = m.segment();
    s.path_s_m = m.path_s_m();
    out->samples.push_back(s);
  }
  return Status::Ok();
}

msg::TelemetryAck ToMsg(const TelemetryAck& ack) {
  msg::TelemetryAck out;
  out.robot_id(ack.robot_id);
  out.mission_id(ack.mission_id);
  out.run_id(ack.run_id);
  out.acked_seq(ack.acked_seq);
  return out;
}

Status FromMsg(const msg::TelemetryAck& in, TelemetryAck* out) {
  out->robot_id = in.robot_id();
  out->mission_id = in.mission_id();
  out->run_id = in.run_id();
  out->acked_seq = in.acked_seq();
  return Status::Ok();
}

}  // namespace furrow::fleet
