// The coverage planner: a field in, a feasible full-coverage mission out.
//
// Contract: Plan() runs a pipeline of stages, each with a typed output and its own limit checks
// (engine/src/planner.cc): validate (the parameters and the field: kInvalidArgument /
// kOutOfRange with a precise message, located at the parameter or the field's ring and vertex,
// status.h's ErrorLocation) -> sweep angle -> decompose the free space (the robot, with its
// clearance_m margin, must fit across it) -> cell patterns (first the work estimate: every
// cell's rows, the path samples they imply and the headland samples, refused before any pattern
// is built; then fold-back swaths in each cell with the row-end turns of a TurnPlanner and
// headland passes along the cell walls) -> route (the paper's walk or the GA, never worse than
// the walk, joined by obstacle-free transits) -> assemble (field frame, route order) -> sample
// (the path with its speed profile, the statistics) -> verify (the mission's own checks and the
// coverage it achieves; a mission that fails is not returned). Every part of the path keeps the
// robot's footprint (half the wider of its body and its swath each side) inside the boundary
// and out of the obstacles, within 1 mm. Pure and deterministic for a given seed. The work is
// bounded by PlanLimits (below), and the caller may cancel it (PlanLimits::cancelled).
#pragma once

#include <functional>

#include "engine/clock.h"
#include "engine/field.h"
#include "engine/mission.h"
#include "engine/status.h"

namespace furrow {

// Work limits: how much one plan may compute, so that any valid field and parameters either plan
// or fail fast with a Status naming the limit (kResourceExhausted, the message quoting the
// figure and the limit) instead of running for minutes or exhausting memory. Each is checked
// before the work it bounds. The defaults keep the benchmarks' 100 ha field with 80 obstacles at
// 3 m (3.3 million path samples) and the paper's field far inside.
struct PlanLimits {
  // Automatic sweep angle (sweep_angle_deg = nullopt): trapezoids summed over the candidate
  // angles' decompositions (about 180 + free-space edges candidates).
  double max_angle_search_trapezoids = 2e6;
  // Decomposition at the chosen angle: trapezoids, i.e. pieces of free space between two
  // consecutive slab lines (see decomposition.h).
  double max_trapezoids = 2e5;
  // Cells of the decomposition (the route's problem size).
  int max_cells = 5000;
  // Swath rows over all cells: the free space's height across the sweep over swath_width_m.
  double max_swaths = 200000;
  // Vertices of the free space (boundary and merged obstacles): building the configuration
  // space buffers every one of them (round joins of up to 720 points; 4,000 vertices took
  // seconds under the sanitizers); checked before that.
  int max_free_space_vertices = 2000;
  // Nodes of the transit visibility graph: reflex vertices of the configuration space.
  int max_transit_nodes = 20000;
  // Cell-order GA: ga_population x ga_generations x routed cells (cell evaluations).
  double max_ga_cell_evaluations = 2e8;
  // Path samples: the mission's length over sample_step_m; checked first on a lower bound of
  // the swaths, before any cell's patterns are built.
  double max_path_samples = 1e7;
  // Coverage measurement (measure_coverage): mission segments measured.
  double max_coverage_segments = 1e6;
  // Headland samples: the points the passes along each cell's walls test against the walls (as
  // many passes as the turns reach across: a minimum turning radius far beyond the field's size
  // asks for tens of thousands, each with arcs that grow with its offset); counted, until the
  // count exceeds the limit, before any cell's patterns are built.
  double max_headland_samples = 5e6;

  // Not a limit: the caller's way to stop a plan whose result nobody waits for any more. Asked
  // between the stages, cell by cell and once per GA generation; when it returns true, Plan()
  // returns kCancelled soon after. Empty: never cancelled.
  std::function<bool()> cancelled;
};

// `clock` only times the planning (stats.planning_ms).
StatusOr<Mission> Plan(const Field& field, const PlanParams& params,
                       const Clock& clock = SteadyClock());
StatusOr<Mission> Plan(const Field& field, const PlanParams& params, const PlanLimits& limits,
                       const Clock& clock = SteadyClock());

Status ValidatePlanParams(const PlanParams& params);

}  // namespace furrow
