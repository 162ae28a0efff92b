// Private: the row-end turn seam of the cell-patterns stage. A TurnPlanner chooses the shape of
// the turn between two fold-back rows; the cell planner places it (moving it inward until it
// fits), draws it and sizes the headlands by its reach. ArcTurnPlanner holds today's shapes;
// curvature-bounded ones (Dubins, Reeds-Shepp, K-turns) implement the same interface.
#pragma once

#include <memory>
#include <vector>

#include "engine/geometry.h"
#include "engine/mission.h"
#include "engine/robot.h"

namespace furrow {

// A turn in its local frame: it starts at the origin heading +X and ends at (0, spacing)
// heading -X.
struct TurnShape {
  // A disc that must keep its clearance from the walls: the robot's half-width plus
  // `extra_radius_m` around `center` (a full disc around an arc's centre covers the arc).
  struct Check {
    Vec2 center;
    double extra_radius_m = 0;
  };
  std::vector<Check> checks;
  // The path in driving order (type kTurn, cell 0), each piece starting where the previous ends.
  std::vector<Segment> pieces;
  // How far the path reaches beyond the row end along +X (the headland passes cover it).
  double reach_m = 0;
};

class TurnPlanner {
 public:
  virtual ~TurnPlanner() = default;
  // The turn between rows `spacing_m` apart (positive).
  virtual TurnShape Shape(double spacing_m) const = 0;
  // The fewest rows k that a turn may jump, rows `spacing_m` apart, to turn without a loop
  // (a semicircle): 1 when the spacing allows it. The skip-row patterns work rows k apart.
  virtual int RowJump(double spacing_m) const = 0;
};

// The paper's semicircle when the spacing is at least twice the minimum turning radius, else a
// bulb (omega) turn of that radius: two small arcs turning away from the next row and a large
// one around a centre ahead of the rows.
class ArcTurnPlanner : public TurnPlanner {
 public:
  explicit ArcTurnPlanner(double min_turn_radius_m) : radius_m_(min_turn_radius_m) {}
  TurnShape Shape(double spacing_m) const override;
  int RowJump(double spacing_m) const override;

 private:
  double radius_m_;
};

// The three-point (K) turn of radius R for rows d < 2R apart: a forward arc to the left by
// alpha, a reverse arc (body turning on) by pi - 2 alpha, a forward arc by alpha, with
// cos(alpha) = (2R - d) / (4R); length pi R, reach R sin(alpha) (less than any other shape's),
// two cusps.
TurnShape KTurn(double radius_m, double spacing_m);

// The time a robot takes for a turn shape from and back to `speed_mps` (the row speed): each
// piece at the speed its curvature allows, and at each cusp the stop and the start again at
// max_accel_mps2 (speed / accel more than driving through).
double TurnTime(const TurnShape& shape, const RobotParams& robot);

// For a robot that may back up: the arc planner's shape, or the K-turn where rows are closer
// than twice the radius and it takes less time (TurnTime), its cusps' stops included.
class ReversingTurnPlanner : public TurnPlanner {
 public:
  explicit ReversingTurnPlanner(const RobotParams& robot)
      : arcs_(robot.min_turn_radius_m), robot_(robot) {}
  TurnShape Shape(double spacing_m) const override;
  int RowJump(double spacing_m) const override { return arcs_.RowJump(spacing_m); }

 private:
  ArcTurnPlanner arcs_;
  RobotParams robot_;
};

// The turn planner for a robot: ReversingTurnPlanner for a car with reverse_allowed, else
// ArcTurnPlanner.
std::unique_ptr<TurnPlanner> MakeTurnPlanner(const RobotParams& robot);

}  // namespace furrow
