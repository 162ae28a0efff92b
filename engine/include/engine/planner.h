// The coverage planner: a field in, a feasible full-coverage mission out.
//
// Contract: Plan() validates the field and the parameters (kInvalidArgument / kOutOfRange with
// a precise message), decomposes the free space, lays fold-back swaths in each cell with
// feasible turns, headland passes along the cell walls, orders the cells (the paper's walk or the
// GA, never worse than the walk), joins them with obstacle-free transits, samples the path with a
// speed profile and measures coverage. Every part of the path keeps the robot's footprint (half
// its width each side) inside the boundary and out of the obstacles, within 1 mm. Pure and
// deterministic for a given seed.
#pragma once

#include "engine/clock.h"
#include "engine/field.h"
#include "engine/mission.h"
#include "engine/status.h"

namespace furrow {

// `clock` only times the planning (stats.planning_ms).
StatusOr<Mission> Plan(const Field& field, const PlanParams& params,
                       const Clock& clock = SteadyClock());

Status ValidatePlanParams(const PlanParams& params);

}  // namespace furrow
