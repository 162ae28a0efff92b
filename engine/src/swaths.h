// Private: the swath stage, the work pattern inside one cell (sweep frame).
//
// A pattern is the fold-back: rows parallel to +X, spaced by at most the working width, the
// outermost max(width/2, robot half-width) inside the cell's bottom and top; each row runs as far
// as the robot's centre keeps its clearance from the walls; consecutive rows are joined by a turn
// (its shape from the TurnPlanner, turns.h: today the paper's semicircle when the spacing is at
// least twice the minimum turning radius, else a bulb turn of that radius), moved inward until
// it fits, or by a transit where no turn fits. Then
// headland passes along the cell's left and right walls, at the clearance, cover what the turns
// leave near the walls. Each cell offers eight patterns: four start corners, each also reversed.
#pragma once

#include <vector>

#include "clearance.h"
#include "engine/decomposition.h"
#include "engine/mission.h"
#include "engine/status.h"
#include "engine/transit.h"
#include "turns.h"

namespace furrow {

// Rows may end this far inside the robot's half-width from a wall: tangency, not incursion
// (the missions' tolerance is 1 mm).
constexpr double kTangencySlackM = 0.1e-3;

struct CellPattern {
  std::vector<Segment> segments;
  double inner_non_working_m = 0;  // turns and transits inside the cell
  // A lane: one row where the body fits only driven straight along it (Rows::lane).
  bool lane = false;
  Vec2 entry() const { return segments.front().start; }
  Vec2 exit() const { return segments.back().end; }
};

class CellPlanner {
 public:
  CellPlanner(const Clearance& clearance, const TransitPlanner& transit, const TurnPlanner& turns,
              const PlanParams& params);

  // A stretch of a row (sweep frame, at height y) where the robot's centre may run.
  struct Span {
    double y = 0, lo = 0, hi = 0;
    bool ok = false;
  };
  // Where the turn between fold-back rows k and k+1 on one side starts, if one fits.
  struct Turn {
    bool ok = false;
    double x = 0;
  };
  // A cell's rows, bottom to top: the fold-back takes each row's longest piece; the pieces cut
  // off by a wall poking in from outside the cell are worked on their own after the headlands.
  // turns[0] (left wall) and turns[1] (right wall) hold the turn between rows k and k+1.
  struct Rows {
    std::vector<Span> fold_back, extra_pieces;
    std::vector<Turn> turns[2];
    // One row in a cell where the body fits at no heading but along the rows: it keeps its
    // clearance driven straight (LaneOf), but its ends are no place to turn or start a transit.
    bool lane = false;
    // A lower bound of the swath length of every pattern: each row is driven once, from its
    // end or from where one of the turns beside it starts.
    double min_swath_length_m() const;
  };
  // The first stage, cheap next to the patterns: the planner checks its limits on the bound
  // between the two.
  Rows RowsOf(const SweepCell& cell) const;
  Rows LaneOf(const SweepCell& cell) const;
  // The points that the headland passes of Patterns(cell, rows) test against the walls (each
  // pass's samples, over as many passes as the turns reach across), counted without building
  // them, and only until the count exceeds `budget`: the planner checks its limit on it before
  // the patterns.
  double HeadlandSamples(const SweepCell& cell, const Rows& rows, double budget) const;
  // The cell's patterns over `rows`; empty when no row has room for the robot.
  StatusOr<std::vector<CellPattern>> Patterns(const SweepCell& cell, const Rows& rows) const;

  // Appends the transit from a to b (line segments of type kTransit) and returns its length.
  StatusOr<double> AppendTransit(const Vec2& a, const Vec2& b, int cell,
                                 std::vector<Segment>* out) const;

 private:
  // The stretches of the row at height y inside the cell where the centre keeps `clearance_m`
  // from every wall, left to right, and `reach_m` farther along the row (the body's reach ahead
  // and behind); FreeSpan() is the longest of them.
  std::vector<Span> FreeSpans(const SweepCell& cell, double y, double clearance_m,
                              double reach_m = 0) const;
  Span FreeSpan(const SweepCell& cell, double y, double clearance_m) const;
  // Row pieces between two neighbouring rows (their spans, at their heights) that cover what a
  // wall blocking one of them leaves out beside the other.
  std::vector<Span> ShadowRows(const SweepCell& cell, const std::vector<Span>& lower,
                               const std::vector<Span>& upper) const;
  bool FitTurn(const Span& from, const Span& to, int side, double* x_turn) const;
  std::vector<Segment> TurnSegments(const Span& from, const Span& to, int side, double x_turn,
                                    int cell) const;
  // Polylines along the cell's left (side -1) or right (+1) wall at `offset_m` from it.
  std::vector<std::vector<Vec2>> Headland(const SweepCell& cell, int side, double offset_m) const;
  // The cell's left (side -1) or right (+1) wall, bottom to top.
  static Ring WallChain(const SweepCell& cell, int side);
  // Into how many pieces a headland pass cuts a wall edge of `length_m` (one sample per end).
  int EdgePieces(double length_m) const;
  // The distance between headland passes.
  double HeadlandBand() const;
  // How many headland passes the wall on `side` gets: enough to cover what the turns reach,
  // none without headlands or with fewer than two rows.
  double HeadlandPasses(const SweepCell& cell, const Rows& rows, int side) const;
  // How far beyond a swath's end a turn's footprint reaches, which headlands must cover.
  double TurnReach() const;

  const Clearance& clearance_;
  const TransitPlanner& transit_;
  const TurnPlanner& turns_;
  double width_m_;           // swath spacing
  double clearance_m_;       // CentreClearance() less the tangency slack
  double lane_clearance_m_;  // LaneClearance() less the tangency slack
  double lane_reach_m_;      // BodyReach() of the outline
  bool headlands_;
};

// Reverses a segment list: the same path driven the other way.
std::vector<Segment> Reversed(const std::vector<Segment>& segments);

}  // namespace furrow
