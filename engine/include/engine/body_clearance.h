// The body invariant: how close the robot's whole body comes to the walls of the free space (the
// field boundary and the obstacles) while it moves along a path, planned or tracked.
//
// Contract: the body is a polygon in the robot frame (x forward, y left) around the reference
// point that the poses give (robot.Outline()); a concave one is measured by its convex hull,
// which only makes the clearance smaller. Between two consecutive poses the body sweeps the
// convex hull of its two placements; that is exact for a straight step at one heading and misses at
// most rho (1 - cos(dtheta / 2)) of the true sweep on a turning step (rho: the farthest body
// point from the turn's centre, dtheta: the heading change). That bound, per step, is subtracted
// from the step's clearance, so the reported clearance never exceeds the true one; the segment
// form below steps arcs and in-place turns finely enough to keep the bound within its tolerance.
// The clearance is the smallest distance from the swept body to a wall, negative when the body
// crosses one (then minus the depth: how far the deepest body corner lies beyond the wall, or a
// wall corner inside the body), with the pose, place and arc length where it occurs, and the area
// of the swept body outside the free space. Pure and deterministic.
#pragma once

#include <limits>
#include <vector>

#include "engine/geometry.h"
#include "engine/metrics.h"
#include "engine/mission.h"
#include "engine/robot.h"
#include "engine/simulation.h"

namespace furrow {

// A pose of the reference point with where it lies along the mission.
struct BodyPose {
  Vec2 position = Vec2::Zero();
  double heading_rad = 0;
  int segment = -1;  // index into the mission's segments; -1 when unknown
  double s_m = 0;    // arc length along the mission
  double t_s = 0;    // time (tracked poses); 0 for planned ones
};

// The segment form's hulls stay within this of the true sweep.
constexpr double kSweepToleranceM = 0.1e-3;
// How far short of the margin a planned body may come: the transit planner keeps its paths
// within about 1.1 mm of its clearance (see planner.cc), the hulls add kSweepToleranceM.
constexpr double kBodyClearanceToleranceM = 1.5e-3;

struct BodyClearance {
  // Smallest distance from the swept body to a wall, m; negative: depth of the incursion.
  // Infinity for no steps or no walls.
  double min_clearance_m = std::numeric_limits<double>::infinity();
  Vec2 where = Vec2::Zero();  // the body point nearest to (or deepest beyond) the wall
  int pose = -1;              // index of the first pose of the step where it occurs
  int segment = -1;
  double s_m = 0;
  double t_s = 0;
  double area_outside_m2 = 0;  // of the swept body, outside the free space
  double sweep_error_m = 0;    // the largest per-step bound subtracted (see above)
  // True when body + margin stays inside: min_clearance_m >= margin_m (within tolerance_m).
  bool Holds(double margin_m, double tolerance_m = kBodyClearanceToleranceM) const {
    return min_clearance_m >= margin_m - tolerance_m;
  }
};

// A length x width box centred on the reference point.
Ring BoxBody(double length_m, double width_m);

// The distance from the reference point to the farthest body point: the radius of the disc the
// body covers at any heading.
double BodyRadius(const Ring& body);

// How far the planner keeps the reference point from every wall: the disc that holds the body
// (robot.Outline()) at any heading (or half the tool, if wider), plus the robot's clearance_m.
double CentreClearance(const RobotParams& robot, double tool_width_m);

// How far the body reaches ahead of or behind the reference point (the largest |x| of its
// outline).
double BodyReach(const Ring& body);

// How far a row keeps the reference point from the walls beside it when the body is driven
// straight along the row: the body's (or, if wider, the tool's) half-width plus clearance_m.
double LaneClearance(const RobotParams& robot, double tool_width_m);

// The workable area: the free space less the band along every wall that the tool cannot reach
// while the body keeps CentreClearance() (the free space eroded by CentreClearance() less half
// the tool width). Coverage of the free space cannot exceed this area's share of it.
MultiPolygon WorkableArea(const MultiPolygon& free_space, const RobotParams& robot,
                          double tool_width_m);

// The clearance of the body swept along consecutive poses.
BodyClearance MeasureBodyClearance(const MultiPolygon& free_space, const Ring& body,
                                   const std::vector<BodyPose>& poses);

// The clearance along mission segments: lines in one step, arcs and the in-place turns at joints
// whose headings differ in steps whose bound stays within tolerance_m.
BodyClearance MeasureBodyClearance(const MultiPolygon& free_space, const Ring& body,
                                   const std::vector<Segment>& segments,
                                   double tolerance_m = kSweepToleranceM);

// The poses MeasureBodyClearance(segments) checks.
std::vector<BodyPose> BodyPosesOfSegments(const std::vector<Segment>& segments,
                                          double body_radius_m, double tolerance_m);

// The poses of a tracked run (its reported poses; segment unknown, s_m from path_s_m when
// reported) and of a simulated one (true poses, with the closest path point's segment).
std::vector<BodyPose> BodyPosesOfTrack(const std::vector<TrackedPose>& track);
std::vector<BodyPose> BodyPosesOfRun(const SimulationResult& run);

}  // namespace furrow
