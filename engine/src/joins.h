// Private: the joins stage of a car-like robot's mission (sweep frame). Rows and row-end turns
// are tangent-continuous already; everything between them (transits, headland passes, the hops
// from the rows to the headlands, cell entries and exits) comes as polylines with corners that
// a robot turning no tighter than its minimum radius cannot follow. Join() replaces each such
// run by Dubins curves (dubins.h) through poses along it.
//
// Contract: the result is tangent-continuous at every joint (the mission's ends aside), every
// arc it adds has the minimum turning radius, and every segment it adds keeps the robot's
// centre in the configuration space C (CentreStaysInC, the one check). A run is replaced by the
// fewest Dubins pieces found between poses on it: its corners (bisector heading) and points at
// multiples of the radius before and after each corner. A piece replacing headland keeps within
// half of max(radius, half-width) of the pass it replaces (except near a pass's ends) so
// headlands stay along their walls, and pieces that keep to its straight stretches (away from
// its corners) come first, so that passes do not part; the row before a run may end up to 5
// radii early, and the row after it start as late, when the robot must straighten out there. A
// row the robot cannot turn into from the run before it becomes part of that run (entered
// farther along, or passed by; one row per run); at the mission's ends, rows too short to drive
// and the transits to them are left out. Where no such pieces exist the plan is refused, located
// at robot.min_turn_radius_m: never a kink, never a collision.
#pragma once

#include <vector>

#include "clearance.h"
#include "dubins.h"
#include "engine/mission.h"
#include "engine/status.h"

namespace furrow {

// Whether the robot's centre stays in C along `segment`, which starts in C: it keeps
// `min_distance_m` (the half-width, less the tolerance C's own paths have) from every wall of
// the free space (arcs as chords, each keeping 0.1 mm more). The one check of every join.
bool CentreStaysInC(const Clearance& walls, double min_distance_m, const Segment& segment);

class Joiner {
 public:
  // `walls` and `min_distance_m` define C (CentreStaysInC); `frame_angle_rad` rotates the sweep
  // frame into the field's, for messages.
  Joiner(const Clearance& walls, double min_distance_m, double min_turn_radius_m,
         double half_width_m, double frame_angle_rad);

  StatusOr<std::vector<Segment>> Join(std::vector<Segment> segments) const;

 private:
  struct Edge;
  struct Candidate;
  // A run's lines between the last segment of *out and *next (null at the mission's end), each
  // long line's middle kept as it is.
  Status JoinRunLines(const std::vector<Segment>& lines, Segment* next,
                      std::vector<Segment>* out) const;
  // A run's part between the last segment of *out and *next (null at the mission's end).
  Status JoinPart(std::vector<Segment> run, Segment* next, std::vector<Segment>* out) const;
  // Replaces run (transit and headland lines) between *prev and *next (either may be null; a
  // line there may be trimmed) and appends the result to out.
  Status JoinRun(const std::vector<Segment>& run, Segment* prev, Segment* next,
                 std::vector<Segment>* out) const;
  std::vector<Candidate> Candidates(const std::vector<Edge>& edges, const Pose& start,
                                    const Pose& end, bool trim_start, bool trim_end) const;
  // The Dubins pieces from a to b if they are acceptable, else empty: they may leave out up to
  // `pass_end_m` of a headland pass's ends, and leave its straight stretches by at most
  // `straight_deviation_m` (its corners by at most the headland deviation).
  std::vector<Segment> Piece(const std::vector<Edge>& edges, const Candidate& a, const Candidate& b,
                             double pass_end_m, double straight_deviation_m,
                             std::vector<signed char>* words_clear) const;
  bool FollowsHeadland(const std::vector<Edge>& edges, const Candidate& a, const Candidate& b,
                       const std::vector<Segment>& pieces, double exempt,
                       double straight_deviation_m) const;
  Status Refusal(const Vec2& from, const Vec2& to) const;

  const Clearance& walls_;
  double min_distance_m_;
  DubinsCurves curves_;
  double radius_m_;
  double headland_deviation_m_;
  double straight_deviation_m_;  // on a pass's straight stretches
  double frame_angle_rad_;
};

}  // namespace furrow
