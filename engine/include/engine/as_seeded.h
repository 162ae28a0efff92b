// The as-seeded map: the ground a run's tool actually worked, from its tracked poses.
//
// Contract: MapAsSeeded() is pure. The tool is a straight bar of `tool_width_m` across the
// robot's heading, centred on its pose. The piece of ground between two consecutive poses is
// swept when the later pose has the tool down (the state the robot drove to it with): it is
// the quadrilateral between the bar's end points at the two poses (their convex hull, so a
// pivot or a tight turn still gives one convex piece). A step longer than max_step_m is a gap
// in the telemetry and sweeps nothing, as does a pose with a non-finite coordinate. A stretch
// is a maximal run of swept pieces (the tool down throughout).
//
// Areas are counted on a square grid of resolution_m cells, its rows along grid_angle_rad
// (give the swath direction: strip edges then run along cell edges). A cell is in an area
// when its centre is: free when the centre lies in `free_area`; swept by a stretch when in one
// of its pieces, where the pieces of one stretch that follow each other count once (so a
// pivot, a curve or the shared edge of two pieces is not "seeded twice") and a stretch coming
// back over its own ground later counts again. Seeded = free cells swept at least once,
// seeded twice = at least twice, missed = intended cells swept by nothing (skips). Intended:
// with `planned` poses (the mission's path, PlannedSeedingPoses()) the free cells that the
// planned stretches sweep, the ground the mission meant to seed; without them the whole free
// area. Each area is off by at most the cells its boundary crosses (about 1.5 x boundary length
// x resolution_m, and far less in practice as the errors of a boundary's cells cancel). A grid
// of more than max_cells cells over free_area's bounding box is made coarser until it fits: the
// map states the resolution it used.
//
// Skips: the width of a skip at a missed cell is the shorter of the two runs of missed cells
// through it, along the grid's rows and along its columns, times the resolution (exact for a
// strip along or across the swaths; up to 1.41 times the true width at 45 degrees to them); the
// largest skip is the missed cell with the largest width (the first in row order on a tie),
// placed in the middle of that shorter run (on the skip's centre line). The polygons are the
// areas' cells merged (outer rings counter-clockwise, holes clockwise; cells touching only at a
// corner are separate polygons), simplified within half a cell; their areas are not the
// reported ones (those count cells).
//
// Errors: kInvalidArgument for a tool width, resolution, maximum step or cell budget that is
// not a positive finite number, a non-finite grid angle, or an empty free area.
// Cost: linear in the poses and in the grid's cells (one byte per cell, three while skips are
// measured): 1 M poses of a 3 m drill on a 7.5 ha field take about 1.5 s of CPU.
#pragma once

#include <optional>
#include <vector>

#include "engine/control.h"
#include "engine/geometry.h"
#include "engine/mission.h"
#include "engine/status.h"

namespace furrow {

struct SeedingPose {
  Pose2D pose;
  bool tool_down = false;
};

struct AsSeededParams {
  double tool_width_m = 0;
  double resolution_m = 0.05;
  double grid_angle_rad = 0;
  double max_step_m = 1.0;
  double max_cells = 16e6;
};

struct Skip {
  double width_m = 0;
  Vec2 place = Vec2::Zero();
};

struct AsSeededMap {
  double resolution_m = 0;  // as used (coarser than asked when the grid would be too big)
  double free_area_m2 = 0;
  double intended_area_m2 = 0;
  double seeded_m2 = 0;
  double missed_m2 = 0;
  double seeded_twice_m2 = 0;
  MultiPolygon seeded, missed, seeded_twice;
  std::optional<Skip> largest_skip;  // nullopt when nothing was missed
};

StatusOr<AsSeededMap> MapAsSeeded(const std::vector<SeedingPose>& poses,
                                  const MultiPolygon& free_area, const AsSeededParams& params,
                                  const std::vector<SeedingPose>& planned = {});

// The mission's sampled path as poses, the tool down on the samples of tool-down segments
// (IsToolDown); empty for a path whose samples name no segment of the mission.
std::vector<SeedingPose> PlannedSeedingPoses(const Mission& mission);

}  // namespace furrow
