// Decomposition stage: the field's free space split into cells that fold-back swaths cover.
//
// Contract: Decompose() works in the sweep frame (the field rotated by -sweep_angle so swaths
// run along +X) and returns cells in the field frame. It applies the paper's rule generalised to
// polygons: the free space is cut by horizontal lines through every vertex, and adjacent slabs
// are merged back into one cell while the slice stays one interval and no cut source lies on the
// shared line. Cut sources are each obstacle's lowest and highest vertices (the paper's lines
// through min and max Y, which run until the boundary or an obstacle). Split and merge events of
// the boustrophedon (Choset) decomposition separate cells by themselves. Every cell is therefore
// monotone along the sweep normal: each horizontal line meets it in one interval. Cells are
// numbered from 1 in sweep order (lowest bottom first, then leftmost), and two cells are
// neighbours when they share a piece of cut line of positive length.
#pragma once

#include <vector>

#include "engine/field.h"
#include "engine/mission.h"

namespace furrow {

// A cell in the sweep frame: a stack of trapezoids between y_bottom and y_top.
struct SweepCell {
  int number = 0;
  double y_bottom = 0, y_top = 0;
  // Slice breakpoints bottom to top: at each y, the cell spans [x_left, x_right].
  struct Slice {
    double y, x_left, x_right;
  };
  std::vector<Slice> left_right;  // at least two (bottom and top)
  std::vector<int> neighbours;

  double XLeftAt(double y) const;
  double XRightAt(double y) const;
  double Area() const;
  Ring Outline() const;  // counter-clockwise, sweep frame
};

struct Decomposition {
  double sweep_angle_rad = 0;
  std::vector<SweepCell> cells;
  MultiPolygon free_space_sweep;  // free space in the sweep frame
};

Decomposition Decompose(const ValidField& field, double sweep_angle_rad);
// Decompose() with its work bounded: kResourceExhausted, before the sweep goes further, once the
// free space between consecutive slab lines makes more than `max_trapezoids` trapezoids (time
// and memory grow with them: a comb-shaped field makes about vertices^2 / 4).
StatusOr<Decomposition> DecomposeBounded(const ValidField& field, double sweep_angle_rad,
                                         double max_trapezoids);

// Cells in the field frame, for the mission.
std::vector<Cell> CellsInFieldFrame(const Decomposition& decomposition);

// The sweep angle that minimises the sum of cell altitudes across the sweep (Huang 2001: the
// number of turns is about that sum over the swath width), searched over the directions of the
// free space's edges and a 1-degree grid. Radians in [0, pi).
double BestSweepAngle(const ValidField& field);
// BestSweepAngle() with its work bounded: kResourceExhausted once the candidates' decompositions
// together need more than `max_trapezoids` trapezoids.
StatusOr<double> BestSweepAngleBounded(const ValidField& field, double max_trapezoids);

}  // namespace furrow
