// Seeded field generators shared by the property tests and the benchmarks.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "engine/field.h"
#include "engine/mission.h"

namespace furrow::testing {

// An axis-aligned rectangle, counter-clockwise.
inline Ring Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// The paper's field as deploy/examples/paper-field.json has it (README: the layout we use).
inline Field PaperField() {
  return {
      "paper", Rect(0, 0, 24, 15), {Rect(6, 3, 9, 9), Rect(0, 13.5, 6, 15), Rect(6, 9, 12, 15)}};
}

// The farm field of deploy/examples/farm-field.geojson in its local metres (x east, y north of
// its first corner): about 7.5 ha with a pond and a pole.
inline Field FarmField() {
  return {"farm",
          {{0, 0},
           {180, -12},
           {330, 8},
           {352, 120},
           {300, 228.1},
           {150, 246.1},
           {40, 214.1},
           {-14, 120}},
          {{{120, 90}, {150, 80}, {178, 96}, {182, 124}, {160, 142}, {128, 138}, {112, 116}},
           {{250, 60}, {252, 60}, {252, 62}, {250, 62}}}};
}

// A 3 m seed drill for FarmField(): 1.5 m turning radius, 1.5 m/s, swaths at any angle.
inline PlanParams DrillParams() {
  PlanParams params;
  params.robot.width_m = 3;
  params.robot.length_m = 3;
  params.robot.wheelbase_m = 0.5;
  params.robot.min_turn_radius_m = 1.5;
  params.robot.cruise_speed_mps = 1.5;
  params.swath_width_m = 3;
  params.sweep_angle_deg = std::nullopt;
  return params;
}

// Uniform draw in [a, b) from raw 64-bit output, identical on every standard library.
inline double Uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * static_cast<double>(rng() >> 11) / static_cast<double>(1ull << 53);
}

// Regular-ish convex polygon of `vertices` corners around c.
inline Ring ConvexBlob(std::mt19937_64& rng, const Vec2& c, double radius, int vertices) {
  Ring ring;
  const double phase = Uniform(rng, 0, 2 * M_PI);
  for (int i = 0; i < vertices; ++i) {
    const double a = phase + 2 * M_PI * i / vertices;
    ring.push_back(c + radius * Vec2(std::cos(a), std::sin(a)));
  }
  return ring;
}

// A star-shaped boundary of 5 to 12 vertices, 12 to 25 m across, with up to 4 convex obstacles
// kept 3 m from each other and from the boundary, so that the robot fits everywhere.
inline Field RandomSmallField(std::mt19937_64& rng) {
  Field f;
  const int n = 5 + static_cast<int>(rng() % 8);
  const double radius = Uniform(rng, 12, 25);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * (i + Uniform(rng, -0.3, 0.3)) / n;
    const double r = radius * Uniform(rng, 0.75, 1.0);
    f.boundary.push_back({r * std::cos(a), r * std::sin(a)});
  }
  const int obstacles = static_cast<int>(rng() % 5);
  std::vector<std::pair<Vec2, double>> placed;
  for (int k = 0; k < obstacles * 4 && static_cast<int>(placed.size()) < obstacles; ++k) {
    const Vec2 c(Uniform(rng, -0.5, 0.5) * radius, Uniform(rng, -0.5, 0.5) * radius);
    const double size = Uniform(rng, 1.0, 3.0);
    bool ok = c.norm() + size + 3 < 0.75 * radius * std::cos(M_PI / n);
    for (const auto& [pc, ps] : placed) ok = ok && (pc - c).norm() > ps + size + 3;
    if (!ok) continue;
    placed.push_back({c, size});
    f.obstacles.push_back(ConvexBlob(rng, c, size, 3 + static_cast<int>(rng() % 4)));
  }
  return f;
}

// The plan parameters of the property tests' trial `trial` (after RandomSmallField(rng)): a 1 m
// robot turning at 0.5 m, a random sweep angle, a short GA.
inline PlanParams PropertyParams(std::mt19937_64& rng, int trial) {
  PlanParams p;
  p.swath_width_m = 1.0;
  p.robot.width_m = 1.0;
  p.robot.min_turn_radius_m = 0.5;
  p.sweep_angle_deg = static_cast<double>(rng() % 180);
  p.ga_generations = 30;
  p.seed = static_cast<std::uint64_t>(trial);
  return p;
}

// The seed of the property tests' fields: trial k is the k-th RandomSmallField() drawn from it.
constexpr std::uint64_t kPropertySeed = 2026;

struct PropertyTrialCase {
  Field field;
  PlanParams params;
};

// Trial `trial` of the property tests on its own: its field and plan parameters.
inline PropertyTrialCase PropertyTrial(int trial) {
  std::mt19937_64 rng(kPropertySeed);
  PropertyTrialCase out;
  for (int k = 0; k <= trial; ++k) {
    out.field = RandomSmallField(rng);
    out.params = PropertyParams(rng, k);
  }
  return out;
}

// A non-convex field `side_m` across (a square with a notch cut into one side) with
// `obstacles` polygonal obstacles spread over a grid, none closer than 5% of the side to
// another or to the boundary.
inline Field NotchedField(double side_m, int obstacles, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double s = side_m;
  Field f;
  f.name = "notched";
  f.boundary = {{0, 0}, {s, 0}, {s, s}, {0.6 * s, s}, {0.5 * s, 0.8 * s}, {0.4 * s, s}, {0, s}};
  const int grid = static_cast<int>(std::ceil(std::sqrt(obstacles)));
  const double cell = 0.8 * s / grid;
  for (int k = 0; k < obstacles; ++k) {
    const int gx = k % grid, gy = k / grid;
    const Vec2 c(0.1 * s + (gx + 0.5) * cell + Uniform(rng, -0.15, 0.15) * cell,
                 0.1 * s + (gy + 0.5) * cell * 0.85 + Uniform(rng, -0.1, 0.1) * cell);
    f.obstacles.push_back(
        ConvexBlob(rng, c, Uniform(rng, 0.15, 0.3) * cell, 4 + static_cast<int>(rng() % 4)));
  }
  return f;
}

}  // namespace furrow::testing
