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
// When the turn planner needs a jump of k > 1 rows for a semicircle (spacing below twice the
// minimum turning radius), the cell offers eight skip-row patterns as well (SkipRowOrder): rows
// worked k or more apart, joined by semicircles, with the headland passes their reach needs.
#pragma once

#include <functional>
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
  bool skip_rows = false;          // rows worked in SkipRowOrder, not one after the other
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
  // The start positions in [x_lo, x_hi] where the turn from row `from` to row `to` on `side`
  // would come too close to a wall (open intervals, unsorted), and whether it fits at x.
  std::vector<std::pair<double, double>> TurnBlocked(const Span& from, const Span& to, int side,
                                                     double x_lo, double x_hi) const;
  bool TurnFitsAt(const Span& from, const Span& to, int side, double x) const;
  // Where the rows of a fold-back run: over the rows in `order` (indices into rows.fold_back),
  // the first driven in direction `first_dir` (+1 towards +X); connector j (order[j] to
  // order[j+1]) is a turn or, where none fits or it would leave a row no length, a transit.
  struct Placement {
    std::vector<size_t> order;
    int first_dir = 1;
    std::vector<char> turn;
    std::vector<double> start_x, end_x;
    std::vector<double> turn_x;  // where the turn's arcs start; the row ends may lie inward
    int dir(size_t j) const { return j % 2 == 0 ? first_dir : -first_dir; }
  };
  using TurnOf = std::function<Turn(size_t a, size_t b, int side)>;  // between rows a and b
  Placement Place(const Rows& rows, std::vector<size_t> order, int first_dir,
                  const TurnOf& turn_of) const;
  // The headland passes each wall ([0] left, [1] right) needs: as many as seed up to the
  // farthest corner of the tool at a row end at a turn, at least one, at most `max_passes`.
  void PassesNeeded(const SweepCell& cell, const Rows& rows, const Placement& placement,
                    const int max_passes[2], int passes[2]) const;
  // Moves each row end at a turn inward along its row until the farther of its tool's corners
  // reaches the seeded edge of the `passes` headland passes on its wall (where they do not
  // break), so that the rows do not seed what the headland passes seed again; a car's row keeps
  // kCarRowKeepR turning radii. The turn moves to the outer of its two
  // row ends (where it still fits) and the other joins it by a straight along its row with the
  // tool up. Ends without a turn stay: moving them left gaps where the passes break.
  void AlignRowEnds(const SweepCell& cell, const Rows& rows, const int passes[2],
                    Placement* placement) const;
  // How far (at most max_m) a row end at (x0, y) may move in direction `inward` (+1 or -1 in x)
  // before the farther of its tool's corners lies `target_m` from the wall chain; 0 when it
  // already lies farther.
  double InwardToHeadland(const Ring& chain, double x0, int inward, double y, double target_m,
                          double max_m) const;
  // The placed fold-back, then the first `passes[side]` headland passes of `headlands`, walked
  // down first when `walk_down`, and the extra row pieces.
  using Passes = std::vector<std::vector<std::vector<Vec2>>>;  // per pass, its pieces
  StatusOr<CellPattern> FoldBack(const SweepCell& cell, const Rows& rows,
                                 const Placement& placement, const int passes[2], bool walk_down,
                                 const Passes headlands[2]) const;
  std::vector<Segment> TurnSegments(const Span& from, const Span& to, int side, double x_turn,
                                    int cell) const;
  // Polylines along the cell's left (side -1) or right (+1) wall at `offset_m` from it.
  std::vector<std::vector<Vec2>> Headland(const SweepCell& cell, int side, double offset_m) const;
  // The cell's left (side -1) or right (+1) wall, bottom to top.
  static Ring WallChain(const SweepCell& cell, int side);
  // Distance from p to a wall chain (its y non-decreasing).
  static double ChainDistance(const Ring& chain, const Vec2& p);
  // Into how many pieces a headland pass cuts a wall edge of `length_m` (one sample per end).
  int EdgePieces(double length_m) const;
  // The distance between headland passes.
  double HeadlandBand() const;
  // How far from its wall the first `passes` headland passes seed.
  double SeededEdge(double passes) const;
  // The fewest headland passes, at least one, that seed `distance_m` from their wall.
  double PassesReaching(double distance_m) const;
  // How many headland passes the wall on `side` gets: enough to cover what turns reaching
  // `reach_m` beyond the row ends leave, none without headlands or with fewer than two rows.
  double HeadlandPasses(const SweepCell& cell, const Rows& rows, int side, double reach_m) const;
  // How far beyond a swath's end the fold-back's turns reach (their path), and the skip-row
  // patterns' with their extent across the rows beyond one spacing (0 when the cell has none):
  // what bounds the headland passes.
  double FoldBackReach(const Rows& rows) const;
  double SkipRowReach(const Rows& rows) const;
  // The skip-row order over the cell's rows (empty when the turns need no jump or the cell has
  // too few rows).
  std::vector<size_t> SkipRows(const Rows& rows) const;

  const Clearance& clearance_;
  const TransitPlanner& transit_;
  const TurnPlanner& turns_;
  double width_m_;           // swath spacing
  double clearance_m_;       // CentreClearance() less the tangency slack
  double lane_clearance_m_;  // LaneClearance() less the tangency slack
  double lane_reach_m_;      // BodyReach() of the outline
  double row_keep_m_;        // how much of a row AlignRowEnds leaves (a car needs room to join)
  bool headlands_;
};

// The skip-row order of `rows` rows for turns that must jump at least `jump` rows: every row
// once, consecutive rows at least `jump` apart (and at most about 3 x jump), starting near the
// first row and ending near the last. Empty when jump < 2 or rows < 2 x jump (no such order).
std::vector<size_t> SkipRowOrder(size_t rows, size_t jump);

// Reverses a segment list: the same path driven the other way.
std::vector<Segment> Reversed(const std::vector<Segment>& segments);

}  // namespace furrow
