// The mission: what the planner produces and what the tracking engine follows.
//
// Contract: `segments` are contiguous (each starts where the previous ends, within 1 mm) and
// tangent-continuous, with every arc's radius at least the robot's minimum turning radius,
// except at cusps (where a robot allowed to reverse changes between driving forwards and
// backwards); a `differential` robot's missions may have kinks besides (transit corners,
// headland corners). The speed profile comes to rest at cusps and kinks. `path` samples the
// segments every at most
// `params.sample_step_m` metres, first and last point included, with the reference speed at
// each sample: cruise on swaths, speed x |curvature| <= max angular speed, acceleration bounded.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/geometry.h"
#include "engine/robot.h"

namespace furrow {

enum class SegmentType { kSwath, kTurn, kTransit, kHeadland };
enum class SegmentKind { kLine, kArc };

const char* SegmentTypeName(SegmentType type);  // "swath", "turn", "transit", "headland"
const char* SegmentKindName(SegmentKind kind);  // "line", "arc"

// Whether the tool works the ground on a segment of this type: on swaths and headland passes;
// turns and transits only move the robot. The one place that says so (the as-seeded map).
inline bool IsToolDown(SegmentType type) {
  return type == SegmentType::kSwath || type == SegmentType::kHeadland;
}

struct Segment {
  SegmentType type = SegmentType::kSwath;
  SegmentKind kind = SegmentKind::kLine;
  Vec2 start = Vec2::Zero();
  Vec2 end = Vec2::Zero();
  double length_m = 0;
  int cell = 0;  // number of the cell worked in; 0 for transits between cells
  // Arcs only: the circle and the signed sweep (positive counter-clockwise).
  Vec2 center = Vec2::Zero();
  double radius_m = 0;
  double sweep_rad = 0;
  // Driven backwards: the body faces against the direction of travel (HeadingAt + pi). Only a
  // robot that may reverse drives such a segment (ValidateReverse, path.h).
  bool reverse = false;

  static Segment Line(SegmentType type, int cell, const Vec2& a, const Vec2& b);
  static Segment Arc(SegmentType type, int cell, const Vec2& center, double radius_m,
                     double start_angle_rad, double sweep_rad);

  Vec2 PointAt(double s_m) const;      // s_m in [0, length_m]
  double HeadingAt(double s_m) const;  // direction of travel, radians
  double Curvature() const;            // signed, 1/m (0 for lines, +1/r counter-clockwise)
};

struct PathSample {
  Vec2 position = Vec2::Zero();
  double heading_rad = 0;
  double curvature_1pm = 0;
  double s_m = 0;        // arc length from the mission start
  double speed_mps = 0;  // magnitude; the robot drives backwards where `reverse`
  int segment = 0;       // index into Mission::segments
  bool reverse = false;  // the segment's: the body faces heading_rad + pi
};

struct Cell {
  int number = 0;  // 1-based, in sweep order (bottom to top, then left to right)
  Polygon polygon;
  double area_m2 = 0;
  std::vector<int> neighbours;  // numbers of cells sharing a cut line with this one
};

enum class CellOrderMethod { kPaper, kGa };
const char* CellOrderName(CellOrderMethod order);  // "paper", "ga"

struct PlanParams {
  // ValidatePlanParams' bounds: the GA needs two parents; a path sample every 0.1 m at most.
  static constexpr int kMinGaPopulation = 2;
  static constexpr int kMaxGaPopulation = 10000;
  static constexpr int kMaxGaGenerations = 100000;
  static constexpr double kMaxSampleStepM = 0.1;

  RobotParams robot;
  double swath_width_m = 0.3;                 // working width; spacing of the swaths
  std::optional<double> sweep_angle_deg = 0;  // swath direction from +X; nullopt = "auto"
  CellOrderMethod order = CellOrderMethod::kGa;
  std::uint64_t seed = 1;
  int ga_population = 48;
  int ga_generations = 200;
  bool headlands = true;       // passes along cell walls that the turns leave uncovered
  double sample_step_m = 0.1;  // path sampling step, at most 0.1 m
  bool measure_coverage = true;
};

struct MissionStats {
  double path_length_m = 0;
  double working_length_m = 0;  // swaths and headland passes
  double turn_length_m = 0;
  double transit_length_m = 0;
  int turns = 0;
  int cells = 0;
  double coverage_ratio = 0;  // covered share of the free area
  double overlap_ratio = 0;   // area swept more than once, as a share of the covered area
  double planned_duration_s = 0;
  double planning_ms = 0;
  double non_working_paper_m = 0;  // turns + transits with the paper's cell walk
  double non_working_ga_m = 0;     // the same with the GA's order (<= paper), 0 if not run
  // The body invariant (engine/body_clearance.h): the smallest distance from the body swept
  // along the mission to a wall, where the body comes that close and on which segment. At least
  // robot.clearance_m (within kBodyClearanceToleranceM) on every mission Plan() returns.
  double min_clearance_m = 0;
  Vec2 min_clearance_at = Vec2::Zero();
  int min_clearance_segment = 0;
};

// Lengths by segment type and the number of turns (runs of consecutive turn segments: a bulb
// turn's three arcs are one turn); the other stats are left at zero.
MissionStats SummarizeSegments(const std::vector<Segment>& segments);

struct Mission {
  std::string field_name;
  PlanParams params;  // as used: sweep_angle_deg always set, even when "auto" was asked
  std::vector<Cell> cells;
  std::vector<int> order;  // cell numbers in visit order
  std::vector<Segment> segments;
  std::vector<PathSample> path;
  MissionStats stats;
};

}  // namespace furrow
