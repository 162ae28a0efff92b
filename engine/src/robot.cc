#include "engine/robot.h"

#include <cmath>
#include <sstream>
#include <string>

namespace furrow {

namespace {
Status RequirePositive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0) {
    return Status::InvalidArgument(std::string("robot ") + name + " must be positive and finite");
  }
  return Status::Ok();
}

// The plausible-range check: the message states the range.
Status RequireWithin(const char* name, double value, PlausibleRange range, const char* unit) {
  if (value >= range.min && value <= range.max) return Status::Ok();
  std::ostringstream message;
  message << "robot " << name << " must be within [" << range.min << ", " << range.max << "] "
          << unit << ", a field robot's plausible range, not " << value;
  return Status(StatusCode::kOutOfRange, message.str());
}
}  // namespace

RobotParams::Issue RobotParams::Check() const {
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
    if (Status s = RequirePositive(name, value); !s.ok()) return {name, s};
  }
  struct Bounded {
    const char* name;
    double value;
    PlausibleRange range;
    const char* unit;
  };
  const Bounded bounded[] = {
      {"max_speed_mps", max_speed_mps, kSpeedRangeMps, "m/s"},
      {"cruise_speed_mps", cruise_speed_mps, kSpeedRangeMps, "m/s"},
      {"max_angular_speed_radps", max_angular_speed_radps, kAngularSpeedRangeRadps, "rad/s"},
      {"max_accel_mps2", max_accel_mps2, kAccelRangeMps2, "m/s^2"},
  };
  for (const Bounded& b : bounded) {
    if (Status s = RequireWithin(b.name, b.value, b.range, b.unit); !s.ok()) return {b.name, s};
  }
  if (cruise_speed_mps > max_speed_mps) {
    return {"cruise_speed_mps",
            Status::InvalidArgument("robot cruise_speed_mps exceeds max_speed_mps")};
  }
  return {};
}

}  // namespace furrow
