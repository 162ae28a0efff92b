// Coverage stage: how much of the free area the robot's footprint sweeps along a mission.
//
// Contract: the footprint of a segment is the band of half-width `half_width_m` on each side of
// it, with flat ends (a rectangle for a line, an annular sector for an arc), so consecutive
// segments abut without counting the joint twice. MeasureCoverage() returns the covered share of
// the free area (union of footprints intersected with the free space, over the free area) and the
// overlap ratio (sum of the footprint areas inside the free space minus the covered area, over
// the covered area). Arcs are approximated by chords with a sagitta below 1 mm. The areas are
// integrated exactly along the boundary of the union (Green's theorem over convex footprint
// pieces, Boost.Geometry R-trees for the lookups): Boost.Geometry 1.74's polygon union lost up
// to whole rings on these inputs (many near-coincident edges), so no overlay is used. Tests
// check the result against a 2 cm raster count.
#pragma once

#include <vector>

#include "engine/geometry.h"
#include "engine/mission.h"

namespace furrow {

struct CoverageReport {
  double free_area_m2 = 0;
  double covered_area_m2 = 0;
  double coverage_ratio = 0;
  double overlap_ratio = 0;
};

CoverageReport MeasureCoverage(const MultiPolygon& free_space, const std::vector<Segment>& segments,
                               double half_width_m);

// The footprint polygon of one segment (exposed for tests and drawings): counter-clockwise; for an
// arc with radius <= half_width_m the inner edge collapses to the centre (a circular sector of
// radius radius + half_width_m). Empty for zero-length segments.
Polygon SegmentFootprint(const Segment& segment, double half_width_m);

// Smallest distance from any point of the segments to the free space's boundary, negative when a
// point lies outside the free space (minus the deepest excursion found at chord vertices and
// between boundary crossings; 0 for a mere touch). Arcs are chords with a sagitta below 0.1 mm.
// A mission keeps its footprint inside the field when this is at least half_width_m (minus the
// 1 mm tangency tolerance).
double MinClearance(const MultiPolygon& free_space, const std::vector<Segment>& segments);

}  // namespace furrow
