// The turning-radius sweep's cases, shared by its test (radius_sweep_test.cc) and its bench
// (tests/bench/radius_sweep_bench.cc): the paper field and the farm field with the default robot
// (the paper's car), the farm field also with the 3 m drill, at minimum turning radii from the
// paper robot's to far beyond either field. (The drill on the 24 m paper field, which cannot
// pass between its obstacles, is the bench's alone: its refusal names no parameter.)
#pragma once

#include <vector>

#include "engine/coverage.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/mission.h"

namespace furrow::testing {

constexpr double kSweepRadiiM[] = {0.15, 0.5, 1, 2, 5, 10, 1e6};

struct SweepCase {
  Field field;
  const char* robot_name;  // "paper" (PlanParams{}) or "drill" (DrillParams())
  PlanParams params;

  PlanParams ParamsAt(double min_turn_radius_m) const {
    PlanParams p = params;
    p.robot.min_turn_radius_m = min_turn_radius_m;
    return p;
  }
};

inline std::vector<SweepCase> SweepCases() {
  return {{PaperField(), "paper", PlanParams{}},
          {FarmField(), "paper", PlanParams{}},
          {FarmField(), "drill", DrillParams()}};
}

// What the tool seeds (swaths and headland passes, IsToolDown()) of the field's free area: the
// seeded share and the share of the seeded ground seeded twice.
inline CoverageReport SeededCoverage(const Field& field, const Mission& m) {
  std::vector<Segment> seeded;
  for (const Segment& s : m.segments) {
    if (IsToolDown(s.type)) seeded.push_back(s);
  }
  return MeasureCoverage(ValidateField(field)->free_space, seeded, m.params.swath_width_m / 2);
}

}  // namespace furrow::testing
