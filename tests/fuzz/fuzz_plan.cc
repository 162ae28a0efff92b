// libFuzzer target: bytes -> a field and plan parameters (FuzzedDataProvider) -> Plan() (which
// validates the field first) with the default PlanLimits. Property: a valid field plans or fails
// cleanly with a Status (never kInternal), never crashes, hangs (-timeout) or exhausts memory
// (-rss_limit_mb); a planned mission is non-empty and its document decodes again (MissionFromJson's
// contiguity and geometry checks).
//
// Three field shapes, chosen by the first byte: a star-shaped boundary with regular obstacles
// (mostly valid, reaches the planner's stages), raw vertices (mostly invalid, reaches
// validation), and a comb boundary with a grid of square obstacles, whose sizes reach the work
// limits (thousands of vertices and up to 1000 obstacles from a few bytes).
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "api/codec.h"
#include "engine/planner.h"
#include "fuzz/fuzz_check.h"

namespace furrow::fuzz {
namespace {

Ring Regular(const Vec2& centre, double radius, int corners, double phase) {
  Ring ring;
  for (int i = 0; i < corners; ++i) {
    const double a = phase + 2 * M_PI * i / corners;
    ring.push_back(centre + radius * Vec2(std::cos(a), std::sin(a)));
  }
  return ring;
}

Field StarField(FuzzedDataProvider& in) {
  Field field;
  const double radius = in.ConsumeFloatingPointInRange(1.0, 10000.0);
  const int n = in.ConsumeIntegralInRange(3, 64);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * (i + in.ConsumeFloatingPointInRange(0.0, 0.95)) / n;
    const double r = radius * in.ConsumeFloatingPointInRange(0.2, 1.0);
    field.boundary.push_back({r * std::cos(a), r * std::sin(a)});
  }
  const int obstacles = in.ConsumeIntegralInRange(0, 16);
  for (int k = 0; k < obstacles; ++k) {
    const Vec2 centre(radius * in.ConsumeFloatingPointInRange(-0.6, 0.6),
                      radius * in.ConsumeFloatingPointInRange(-0.6, 0.6));
    const double size = radius * in.ConsumeFloatingPointInRange(0.001, 0.3);
    field.obstacles.push_back(Regular(centre, size, in.ConsumeIntegralInRange(3, 12),
                                      in.ConsumeFloatingPointInRange(0.0, 2 * M_PI)));
  }
  return field;
}

Ring RawRing(FuzzedDataProvider& in, double scale) {
  Ring ring;
  const int n = in.ConsumeIntegralInRange(0, 24);
  for (int i = 0; i < n; ++i) {
    ring.push_back({in.ConsumeFloatingPointInRange(-scale, scale),
                    in.ConsumeFloatingPointInRange(-scale, scale)});
  }
  return ring;
}

Field RawField(FuzzedDataProvider& in) {
  Field field;
  const double scale = in.ConsumeFloatingPointInRange(1.0, 20000.0);
  field.boundary = RawRing(in, scale);
  const int obstacles = in.ConsumeIntegralInRange(0, 6);
  for (int k = 0; k < obstacles; ++k) field.obstacles.push_back(RawRing(in, scale));
  return field;
}

// A comb: `teeth` slots cut into the top of a rectangle, and a grid of square obstacles below.
Field CombField(FuzzedDataProvider& in) {
  Field field;
  const int teeth = in.ConsumeIntegralInRange(0, 4000);
  const double pitch = in.ConsumeFloatingPointInRange(0.5, 20.0);
  const double depth = in.ConsumeFloatingPointInRange(0.5, 200.0);
  const double width = std::max(1, teeth) * pitch;
  const double height = in.ConsumeFloatingPointInRange(2 * depth, 20000.0);
  field.boundary.push_back({0, 0});
  field.boundary.push_back({width, 0});
  field.boundary.push_back({width, height});
  for (int t = teeth - 1; t >= 0; --t) {
    const double x = t * pitch;
    field.boundary.push_back({x + 0.75 * pitch, height});
    field.boundary.push_back({x + 0.75 * pitch, height - depth});
    field.boundary.push_back({x + 0.25 * pitch, height - depth});
    field.boundary.push_back({x + 0.25 * pitch, height});
  }
  field.boundary.push_back({0, height});
  const int columns = in.ConsumeIntegralInRange(0, 40), rows = in.ConsumeIntegralInRange(0, 25);
  const double cell_w = width / (columns + 1), cell_h = (height - depth) / (rows + 1);
  const double fill = in.ConsumeFloatingPointInRange(0.05, 0.9);
  for (int i = 1; i <= columns; ++i) {
    for (int j = 1; j <= rows; ++j) {
      const Vec2 centre(i * cell_w, j * cell_h);
      const double half_w = 0.5 * fill * cell_w, half_h = 0.5 * fill * cell_h;
      field.obstacles.push_back({centre + Vec2(-half_w, -half_h), centre + Vec2(half_w, -half_h),
                                 centre + Vec2(half_w, half_h), centre + Vec2(-half_w, half_h)});
    }
  }
  return field;
}

PlanParams ConsumeParams(FuzzedDataProvider& in) {
  PlanParams p;
  p.swath_width_m = in.ConsumeFloatingPointInRange(0.01, 50.0);
  p.robot.width_m = p.swath_width_m * in.ConsumeFloatingPointInRange(0.05, 1.5);
  p.robot.min_turn_radius_m = in.ConsumeFloatingPointInRange(0.01, 30.0);
  p.robot.cruise_speed_mps = in.ConsumeFloatingPointInRange(0.05, 5.0);
  p.robot.max_speed_mps =
      std::max(p.robot.cruise_speed_mps, in.ConsumeFloatingPointInRange(0.05, 5.0));
  p.robot.max_angular_speed_radps = in.ConsumeFloatingPointInRange(0.05, 5.0);
  p.robot.max_accel_mps2 = in.ConsumeFloatingPointInRange(0.05, 5.0);
  if (in.ConsumeIntegralInRange(0, 3) == 0) {
    p.sweep_angle_deg.reset();  // "auto"
  } else {
    p.sweep_angle_deg = in.ConsumeFloatingPointInRange(-360.0, 360.0);
  }
  p.order = in.ConsumeBool() ? CellOrderMethod::kGa : CellOrderMethod::kPaper;
  p.seed = in.ConsumeIntegral<std::uint64_t>();
  p.ga_population = in.ConsumeIntegralInRange(2, 10000);
  p.ga_generations = in.ConsumeIntegralInRange(0, 100000);
  p.headlands = in.ConsumeBool();
  p.sample_step_m = in.ConsumeFloatingPointInRange(0.001, 0.1);
  p.measure_coverage = in.ConsumeBool();
  return p;
}

}  // namespace
}  // namespace furrow::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace furrow;
  using namespace furrow::fuzz;
  FuzzedDataProvider in(data, size);
  Field field;
  switch (in.ConsumeIntegralInRange(0, 2)) {
    case 0:
      field = StarField(in);
      break;
    case 1:
      field = RawField(in);
      break;
    default:
      field = CombField(in);
      break;
  }
  const PlanParams params = ConsumeParams(in);
  // Plan() runs ValidateField() first (validating here too would double the slowest stage).
  StatusOr<Mission> mission = Plan(field, params);
  if (!mission.ok()) {
    const StatusCode code = mission.status().code();
    Check(code != StatusCode::kInternal && code != StatusCode::kOk,
          "Plan failed with an internal error: " + mission.status().ToString());
    Check(!mission.status().message().empty(), "Plan failed without a message");
    return 0;
  }
  Check(!mission->segments.empty() && !mission->path.empty(), "Plan returned an empty mission");
  api::ApiResult<Mission> decoded = api::MissionFromJson(api::MissionToJson(*mission));
  Check(decoded.ok(), "a planned mission's document does not decode: " +
                          (decoded.ok() ? "" : decoded.error().ToString()));
  return 0;
}
