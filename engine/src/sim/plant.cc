#include "engine/plant.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace furrow {

const char* PlantKindName(PlantKind kind) {
  return kind == PlantKind::kUnicycle ? "unicycle" : "bicycle";
}

StatusOr<PlantKind> ParsePlantKind(std::string_view name) {
  if (name == "unicycle") return PlantKind::kUnicycle;
  if (name == "bicycle") return PlantKind::kBicycle;
  return Status::InvalidArgument("unknown plant '" + std::string(name) +
                                 "' (expected unicycle or bicycle)");
}

Status PlantParams::Validate() const {
  const std::pair<const char*, double> positive[] = {
      {"wheelbase_m", wheelbase_m},
      {"drive_full_scale_mps", drive_full_scale_mps},
      {"drive_accel_limit_mps2", drive_accel_limit_mps2},
      {"steering_limit_rad", steering_limit_rad},
      {"steering_rate_limit_radps", steering_rate_limit_radps},
      {"turn_full_scale_radps", turn_full_scale_radps},
      {"turn_accel_limit_radps2", turn_accel_limit_radps2},
  };
  for (const auto& [name, value] : positive) {
    if (!std::isfinite(value) || value <= 0) {
      return Status::InvalidArgument(std::string("plant ") + name + " must be positive and finite");
    }
  }
  const std::pair<const char*, double> non_negative[] = {
      {"drive_time_constant_s", drive_time_constant_s},
      {"steering_time_constant_s", steering_time_constant_s},
      {"turn_time_constant_s", turn_time_constant_s},
      {"dead_time_s", dead_time_s},
      {"slip_ratio", slip_ratio},
  };
  for (const auto& [name, value] : non_negative) {
    if (!std::isfinite(value) || value < 0) {
      return Status::InvalidArgument(std::string("plant ") + name +
                                     " must be non-negative and finite");
    }
  }
  if (slip_ratio >= 1) return Status::InvalidArgument("plant slip_ratio must be below 1");
  if (steering_limit_rad >= M_PI / 2) {
    return Status::InvalidArgument("plant steering_limit_rad must be below pi/2");
  }
  if (!drift_mps.allFinite()) return Status::InvalidArgument("plant drift_mps must be finite");
  return Status::Ok();
}

double NormalRng::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Uniforms in (0, 1) from the top 53 bits, offset by half a step so log() never sees 0.
  constexpr double kStep = 1.0 / 9007199254740992.0;  // 2^-53
  const double u1 = (static_cast<double>(engine_() >> 11) + 0.5) * kStep;
  const double u2 = (static_cast<double>(engine_() >> 11) + 0.5) * kStep;
  const double r = std::sqrt(-2 * std::log(u1));
  spare_ = r * std::sin(2 * M_PI * u2);
  has_spare_ = true;
  return r * std::cos(2 * M_PI * u2);
}

namespace {
double Decay(double h_s, double tau_s) {
  return tau_s > 0 ? std::exp(-h_s / tau_s) : 0.0;
}
}  // namespace

StatusOr<Plant> Plant::Create(const PlantParams& params, const Pose2D& start, double period_s,
                              int substeps) {
  if (Status s = params.Validate(); !s.ok()) return s;
  if (!std::isfinite(period_s) || period_s <= 0) {
    return Status::InvalidArgument("control period must be positive and finite");
  }
  if (substeps < 1 || substeps > 1000) {
    return Status::InvalidArgument("plant sub-steps must be in [1, 1000]");
  }
  return Plant(params, start, period_s, substeps);
}

Plant::Plant(const PlantParams& params, const Pose2D& start, double period_s, int substeps)
    : p_(params), period_s_(period_s), substeps_(substeps), h_s_(period_s / substeps) {
  const bool bicycle = p_.kind == PlantKind::kBicycle;
  drive_decay_ = Decay(h_s_, p_.drive_time_constant_s);
  steer_decay_ = Decay(h_s_, bicycle ? p_.steering_time_constant_s : p_.turn_time_constant_s);
  drive_rate_ = p_.drive_accel_limit_mps2 * h_s_;
  steer_rate_ = (bicycle ? p_.steering_rate_limit_radps : p_.turn_accel_limit_radps2) * h_s_;
  steer_full_scale_ = bicycle ? p_.steering_limit_rad : p_.turn_full_scale_radps;
  state_.pose = start;
  pending_.emplace_back(-std::numeric_limits<double>::infinity(), ActuatorCommand{});
}

const ActuatorCommand& Plant::EffectiveCommand(double time_s) {
  // Drop commands superseded by a later one that is already in effect.
  const double due = time_s - p_.dead_time_s + 1e-9 * h_s_;
  while (pending_.size() > 1 && pending_[1].first <= due) pending_.pop_front();
  return pending_.front().second;
}

namespace {
// One first-order-lag step toward `target` with exact decay, then the rate limit.
double Follow(double x, double target, double decay, double max_step) {
  const double lagged = target + (x - target) * decay;
  return x + std::clamp(lagged - x, -max_step, max_step);
}
}  // namespace

void Plant::Step(const ActuatorCommand& command) {
  const bool bicycle = p_.kind == PlantKind::kBicycle;
  if (!p_.ideal_actuators) pending_.emplace_back(state_.time_s, command);
  const double t0 = state_.time_s;
  for (int j = 0; j < substeps_; ++j) {
    const ActuatorCommand& u = p_.ideal_actuators ? command : EffectiveCommand(t0 + j * h_s_);
    const double drive_target = std::clamp(u.drive, -1.0, 1.0) * p_.drive_full_scale_mps;
    const double steer_target = std::clamp(u.steer, -1.0, 1.0) * steer_full_scale_;
    const double v0 = state_.wheel_speed_mps, s0 = state_.steer;
    double v1 = drive_target, s1 = steer_target;
    if (!p_.ideal_actuators) {
      v1 = Follow(v0, drive_target, drive_decay_, drive_rate_);
      s1 = Follow(s0, steer_target, steer_decay_, steer_rate_);
    }
    state_.wheel_speed_mps = v1;
    state_.steer = s1;
    // Ideal actuators jump at the sub-step's start; modelled ones move through it.
    const double v_wheel = p_.ideal_actuators ? v1 : 0.5 * (v0 + v1);
    const double steer_mid = p_.ideal_actuators ? s1 : 0.5 * (s0 + s1);
    const double v = (1 - p_.slip_ratio) * v_wheel;
    const double w = bicycle ? v * std::tan(steer_mid) / p_.wheelbase_m : steer_mid;

    Pose2D& pose = state_.pose;
    const double dth = w * h_s_;
    Vec2 step;
    if (std::abs(dth) > 1e-9) {
      const double r = v / w;
      step = {r * (std::sin(pose.theta_rad + dth) - std::sin(pose.theta_rad)),
              -r * (std::cos(pose.theta_rad + dth) - std::cos(pose.theta_rad))};
    } else {
      step = v * h_s_ *
             Vec2(std::cos(pose.theta_rad + 0.5 * dth), std::sin(pose.theta_rad + 0.5 * dth));
    }
    // Distance over ground: the arc length, exactly, when there is no drift.
    const double mid = pose.theta_rad + 0.5 * dth;
    state_.odometer_m += (v * Vec2(std::cos(mid), std::sin(mid)) + p_.drift_mps).norm() * h_s_;
    step += p_.drift_mps * h_s_;
    pose.x_m += step.x();
    pose.y_m += step.y();
    pose.theta_rad = WrapAngle(pose.theta_rad + dth);
    state_.speed_mps = (1 - p_.slip_ratio) * v1;
    state_.angular_speed_radps = bicycle ? state_.speed_mps * std::tan(s1) / p_.wheelbase_m : s1;
  }
  state_.time_s = t0 + period_s_;
}

Measurement Plant::Measure(const SensorParams& sensors, NormalRng& rng) const {
  Measurement m;
  m.pose.x_m = state_.pose.x_m + sensors.position_sd_m * rng.Next();
  m.pose.y_m = state_.pose.y_m + sensors.position_sd_m * rng.Next();
  m.pose.theta_rad = WrapAngle(state_.pose.theta_rad + sensors.heading_sd_rad * rng.Next());
  m.speed_mps = state_.wheel_speed_mps + sensors.speed_sd_mps * rng.Next();
  m.angular_speed_radps = state_.angular_speed_radps + sensors.angular_speed_sd_radps * rng.Next();
  return m;
}

ActuatorCommand Plant::Inverse(const VelocityCommand& cmd) const {
  ActuatorCommand u;
  u.drive = std::clamp(cmd.speed_mps / ((1 - p_.slip_ratio) * p_.drive_full_scale_mps), -1.0, 1.0);
  if (p_.kind == PlantKind::kBicycle) {
    // Below 5 cm/s the wheel angle needed for a turn rate is ill-defined: use 5 cm/s.
    const double v = std::copysign(std::max(std::abs(cmd.speed_mps), 0.05), cmd.speed_mps);
    u.steer = std::atan(cmd.angular_speed_radps * p_.wheelbase_m / v) / p_.steering_limit_rad;
  } else {
    u.steer = cmd.angular_speed_radps / p_.turn_full_scale_radps;
  }
  u.steer = std::clamp(u.steer, -1.0, 1.0);
  return u;
}

}  // namespace furrow
