#include "engine/robot.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "engine/field.h"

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

// A winding-number test that counts the boundary as inside: the reference point may sit on the
// outline (a robot without rear overhang has its rear axle on the rear edge).
bool CoversPoint(const Ring& ring, const Vec2& p) {
  constexpr double kOnEdgeM = 1e-9;
  int winding = 0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[(i + 1) % ring.size()];
    const Vec2 ab = b - a, ap = p - a;
    const double cross = ab.x() * ap.y() - ab.y() * ap.x();
    if (std::abs(cross) <= kOnEdgeM * ab.norm() && ap.dot(ab) >= 0 && ap.dot(ab) <= ab.dot(ab)) {
      return true;
    }
    if (a.y() <= p.y()) {
      if (b.y() > p.y() && cross > 0) ++winding;
    } else if (b.y() <= p.y() && cross < 0) {
      --winding;
    }
  }
  return winding != 0;
}

// The footprint's own rules: a simple polygon around the reference point, inside the box
// width_m x length_m that the planner and the defaults size by.
Status CheckFootprint(const RobotParams& robot) {
  if (robot.footprint.size() > static_cast<size_t>(RobotParams::kMaxFootprintVertices)) {
    return Status::OutOfRange("robot footprint has " + std::to_string(robot.footprint.size()) +
                              " vertices; the limit is " +
                              std::to_string(RobotParams::kMaxFootprintVertices));
  }
  StatusOr<Ring> ring = ValidateSimpleRing(robot.footprint, "robot footprint");
  if (!ring.ok()) return ring.status();
  if (!CoversPoint(*ring, Vec2::Zero())) {
    return Status::InvalidArgument(
        "robot footprint does not contain the reference point (0, 0), the middle of the rear "
        "axle (car) or of the drive axle (differential)");
  }
  double x_min = 0, x_max = 0, half_width = 0;
  for (const Vec2& p : *ring) {
    x_min = std::min(x_min, p.x());
    x_max = std::max(x_max, p.x());
    half_width = std::max(half_width, std::abs(p.y()));
  }
  constexpr double kSlackM = 1e-6;  // the outline is stated to the nanometre
  if (half_width > robot.width_m / 2 + kSlackM) {
    std::ostringstream message;
    message << "robot footprint reaches " << half_width << " m to the side, beyond width_m / 2 ("
            << robot.width_m / 2 << " m), which the planner keeps clear";
    return Status::InvalidArgument(message.str());
  }
  if (x_max - x_min > robot.length_m + kSlackM) {
    std::ostringstream message;
    message << "robot footprint is " << x_max - x_min << " m long, more than length_m ("
            << robot.length_m << " m)";
    return Status::InvalidArgument(message.str());
  }
  return Status::Ok();
}
}  // namespace

const char* KinematicsName(Kinematics kinematics) {
  return kinematics == Kinematics::kCar ? "car" : "differential";
}

std::optional<Kinematics> ParseKinematics(std::string_view name) {
  for (Kinematics k : {Kinematics::kCar, Kinematics::kDifferential}) {
    if (name == KinematicsName(k)) return k;
  }
  return std::nullopt;
}

Ring RobotParams::Outline() const {
  if (!footprint.empty()) {
    StatusOr<Ring> ring = ValidateSimpleRing(footprint, "robot footprint");
    if (ring.ok()) return *ring;
    return footprint;  // invalid: Check() refuses it; returned as given
  }
  // To the nanometre: the paper's box reads -0.05 m, not (0.3 - 0.4) / 2 = -0.05000000000000002.
  auto nm = [](double m) { return std::round(m * 1e9) / 1e9; };
  const double rear = kinematics == Kinematics::kCar ? (wheelbase_m - length_m) / 2 : -length_m / 2;
  const double front = nm(rear + length_m), side = width_m / 2;
  return {{nm(rear), -side}, {front, -side}, {front, side}, {nm(rear), side}};
}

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
      {"max_steering_rate_radps", max_steering_rate_radps},
  };
  for (const auto& [name, value] : params) {
    if (Status s = RequirePositive(name, value); !s.ok()) return {name, s};
  }
  if (!std::isfinite(clearance_m) || clearance_m < 0) {
    return {"clearance_m",
            Status::InvalidArgument("robot clearance_m must be zero or positive and finite")};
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
      {"max_steering_rate_radps", max_steering_rate_radps, kAngularSpeedRangeRadps, "rad/s"},
  };
  for (const Bounded& b : bounded) {
    if (Status s = RequireWithin(b.name, b.value, b.range, b.unit); !s.ok()) return {b.name, s};
  }
  if (cruise_speed_mps > max_speed_mps) {
    return {"cruise_speed_mps",
            Status::InvalidArgument("robot cruise_speed_mps exceeds max_speed_mps")};
  }
  if (footprint.empty() && kinematics == Kinematics::kCar && wheelbase_m > length_m) {
    return {"wheelbase_m",
            Status::InvalidArgument("robot wheelbase_m exceeds length_m: the body box would not "
                                    "contain the rear axle (give a footprint for such a body)")};
  }
  if (!footprint.empty()) {
    if (Status s = CheckFootprint(*this); !s.ok()) return {"footprint", s};
  }
  return {};
}

}  // namespace furrow
