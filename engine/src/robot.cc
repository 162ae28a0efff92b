#include "engine/robot.h"

#include <cmath>

namespace furrow {

namespace {
Status RequirePositive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0) {
    return Status::InvalidArgument(std::string("robot ") + name + " must be positive and finite");
  }
  return Status::Ok();
}
}  // namespace

Status RobotParams::Validate() const {
  const std::pair<const char*, double> params[] = {
      {"width_m", width_m},
      {"length_m", length_m},
      {"wheelbase_m", wheelbase_m},
      {"max_speed_mps", max_speed_mps},
      {"max_angular_speed_radps", max_angular_speed_radps},
      {"min_turn_radius_m", min_turn_radius_m},
      {"cruise_speed_mps", cruise_speed_mps},
      {"max_accel_mps2", max_accel_mps2},
  };
  for (const auto& [name, value] : params) {
    if (Status s = RequirePositive(name, value); !s.ok()) return s;
  }
  if (cruise_speed_mps > max_speed_mps) {
    return Status::InvalidArgument("robot cruise_speed_mps exceeds max_speed_mps");
  }
  return Status::Ok();
}

}  // namespace furrow
