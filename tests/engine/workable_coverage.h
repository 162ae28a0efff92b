// Coverage of the workable area, shared by the planner and swath tests.
#pragma once

#include "engine/body_clearance.h"
#include "engine/coverage.h"
#include "engine/field.h"
#include "engine/mission.h"

namespace furrow::testing {

// The target is 99.5 %; the planner reaches 99.9 % on the paper field and, for a robot turning on
// the spot, at least 99.12 % on each of the 200 property fields built by gcc, 98.95 % (trial 175)
// built by clang for the sanitizer stage: the row placement is that sensitive to rounding
// (docs/planner.md, "The body invariant"; docs/limitations.md).
constexpr double kMinWorkableCoverage = 0.985;

// Coverage of the area the tool can reach with the body and its margin inside (WorkableArea()).
inline double WorkableCoverage(const Field& field, const Mission& m) {
  const MultiPolygon workable =
      WorkableArea(ValidateField(field)->free_space, m.params.robot, m.params.swath_width_m);
  return MeasureCoverage(workable, m.segments, m.params.swath_width_m / 2).coverage_ratio;
}

}  // namespace furrow::testing
