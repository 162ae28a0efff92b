#include "engine/planner.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "clearance.h"
#include "engine/body_clearance.h"
#include "engine/coverage.h"
#include "engine/decomposition.h"
#include "engine/path.h"
#include "engine/route.h"
#include "engine/transit.h"
#include "joins.h"
#include "swaths.h"

namespace furrow {

namespace {

// A count for a message; counts from absurd inputs (1e300 swaths) stay defined and short.
std::string Figure(double n) {
  if (n < 1e15) return std::to_string(static_cast<long long>(n));
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", n);
  return text;
}

// "<what> needs <needed> <unit> (limit <limit>); <remedy>": the message of every work limit.
Status Exhausted(const std::string& what, double needed, const std::string& unit, double limit,
                 const std::string& remedy) {
  return Status::ResourceExhausted(what + " needs " + Figure(needed) + " " + unit + " (limit " +
                                   Figure(limit) + "); " + remedy);
}

constexpr const char* kPathSamplesRemedy =
    "use a larger sample_step_m, a wider swath or a smaller field";

// kCancelled once the caller has cancelled the plan.
Status CheckCancelled(const PlanLimits& limits) {
  if (limits.cancelled && limits.cancelled()) return Status::Cancelled("the plan was cancelled");
  return Status::Ok();
}

Status RequirePositive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0) {
    return Status::InvalidArgument(std::string(name) + " must be positive and finite");
  }
  return Status::Ok();
}

Segment ToFieldFrame(Segment s, double angle_rad) {
  s.start = Rotate(s.start, angle_rad);
  s.end = Rotate(s.end, angle_rad);
  s.center = Rotate(s.center, angle_rad);
  return s;
}

// A failure located at a plan parameter (dotted for a robot member: "robot.clearance_m").
Status ParameterFailure(Status status, const std::string& name, const std::string& detail) {
  ErrorLocation where;
  where.part = ErrorLocation::Part::kParameter;
  where.name = name;
  where.detail = detail;
  return status.WithLocation(std::move(where));
}

// ---- stage 1: validate ----------------------------------------------------------------------

StatusOr<ValidField> ValidateStage(const Field& field, const PlanParams& params) {
  if (Status s = ValidatePlanParams(params); !s.ok()) return s;
  return ValidateField(field);
}

// ---- stage 2: sweep angle (radians) ---------------------------------------------------------

StatusOr<double> SweepAngleStage(const ValidField& valid, const PlanParams& params,
                                 const PlanLimits& limits) {
  if (params.sweep_angle_deg) return *params.sweep_angle_deg * M_PI / 180;
  return BestSweepAngleBounded(valid, limits.max_angle_search_trapezoids);
}

// ---- stage 3: decompose ---------------------------------------------------------------------

// The robot must fit across the field at the sweep, with its margin; the message names the
// parameter at fault.
Status CheckAcross(const PlanParams& params, double across_m) {
  auto wider = [across_m](const std::string& what, double value_m) {
    return what + " (" + std::to_string(value_m) +
           " m) is wider than the field across the sweep (" + std::to_string(across_m) + " m)";
  };
  if (params.swath_width_m > across_m) {
    const std::string detail = wider("swath_width_m", params.swath_width_m);
    return ParameterFailure(Status::InvalidArgument(detail), "swath_width_m", detail);
  }
  const RobotParams& robot = params.robot;
  if (robot.width_m > across_m) {
    const std::string detail = wider("robot width_m", robot.width_m);
    return ParameterFailure(Status::InvalidArgument(detail), "robot.width_m", detail);
  }
  const double body_m = std::max(robot.width_m, params.swath_width_m);
  if (body_m + 2 * robot.clearance_m > across_m) {
    const std::string detail =
        wider("the robot with its margin (" + std::to_string(body_m) + " m + 2 x clearance_m " +
                  std::to_string(robot.clearance_m) + " m)",
              body_m + 2 * robot.clearance_m);
    return ParameterFailure(Status::InvalidArgument("robot clearance_m: " + detail),
                            "robot.clearance_m", detail);
  }
  return Status::Ok();
}

StatusOr<Decomposition> DecomposeStage(const ValidField& valid, double angle_rad,
                                       const PlanParams& params, const PlanLimits& limits) {
  StatusOr<Decomposition> decomposed = DecomposeBounded(valid, angle_rad, limits.max_trapezoids);
  if (!decomposed.ok()) return decomposed.status();
  const Decomposition& dec = *decomposed;
  if (static_cast<double>(dec.cells.size()) > limits.max_cells) {
    return Exhausted("the decomposition", static_cast<double>(dec.cells.size()), "cells",
                     limits.max_cells, "simplify the obstacles or try another sweep_angle_deg");
  }
  double y_min = std::numeric_limits<double>::max(), y_max = -y_min, rows = 0;
  for (const SweepCell& c : dec.cells) {
    y_min = std::min(y_min, c.y_bottom);
    y_max = std::max(y_max, c.y_top);
    rows += (c.y_top - c.y_bottom) / params.swath_width_m + 1;
  }
  if (Status s = CheckAcross(params, y_max - y_min); !s.ok()) return s;
  if (rows > limits.max_swaths) {
    return Exhausted("the plan", rows, "swaths", limits.max_swaths,
                     "use a wider swath or a smaller field");
  }
  std::size_t vertices = 0;
  for (const Polygon& part : valid.free_space) {
    vertices += part.outer.size();
    for (const Ring& hole : part.holes) vertices += hole.size();
  }
  if (static_cast<double>(vertices) > limits.max_free_space_vertices) {
    return Exhausted("the transit planner", static_cast<double>(vertices),
                     "free-space vertices (boundary and merged obstacles)",
                     limits.max_free_space_vertices, "simplify the boundary or the obstacles");
  }
  return decomposed;
}

// ---- stage 4: cell patterns -----------------------------------------------------------------

// How far inside the robot's clearance the transit planner's paths may run (its tolerance).
constexpr double kTransitToleranceM = 0.25e-3;

// The cell stage's tools, built once per plan: the walls' distance field, the transits through
// the space the robot's centre may use, the row-end turn shapes and the cell planner on them.
class CellStage {
 public:
  static StatusOr<std::unique_ptr<CellStage>> Create(const Decomposition& dec,
                                                     const PlanParams& params,
                                                     const PlanLimits& limits) {
    // The reference point keeps the body (at any heading) and the margin clear of every wall.
    // Swath ends may sit kTangencySlackM inside that clearance; the transit planner accepts them
    // (its tolerance) and keeps its own paths within about four tolerances of its clearance: a
    // straight transit grazing a wall was seen 1.1 mm in with a 0.5 mm tolerance, so use 0.25 mm.
    StatusOr<TransitPlanner> transit = TransitPlanner::Create(
        dec.free_space_sweep, CentreClearance(params.robot, params.swath_width_m) - kTangencySlackM,
        kTransitToleranceM);
    if (!transit.ok()) return transit.status();
    if (static_cast<double>(transit->graph_nodes()) > limits.max_transit_nodes) {
      return Exhausted("the transit graph", static_cast<double>(transit->graph_nodes()),
                       "nodes (corners of the space the robot's centre may use)",
                       limits.max_transit_nodes, "use fewer or simpler obstacles");
    }
    return std::unique_ptr<CellStage>(new CellStage(dec, std::move(*transit), params));
  }
  const CellPlanner& planner() const { return planner_; }
  const Clearance& clearance() const { return clearance_; }

 private:
  CellStage(const Decomposition& dec, TransitPlanner transit, const PlanParams& params)
      : clearance_(dec.free_space_sweep),
        transit_(std::move(transit)),
        turns_(MakeTurnPlanner(params.robot)),
        planner_(clearance_, transit_, *turns_, params) {}

  Clearance clearance_;
  TransitPlanner transit_;
  std::unique_ptr<TurnPlanner> turns_;
  CellPlanner planner_;
};

// The work estimate: every cell's rows (cheap next to its patterns) and what they imply, made
// before any pattern is built. The swaths are part of the path, so their length bounds the
// sampled path from below; the headland passes' samples are counted. A plan over either limit
// stops here, before any (eightfold) pattern is built.
struct WorkEstimate {
  std::vector<CellPlanner::Rows> rows;  // per cell of the decomposition
  double swath_m = 0;                   // a lower bound of the swaths' length
  double headland_samples = 0;          // counted until over the limit
  double path_samples() const { return swath_m / sample_step_m; }
  double sample_step_m = 0;
};

StatusOr<WorkEstimate> EstimateWork(const Decomposition& dec, const CellPlanner& cell_planner,
                                    const PlanParams& params, const PlanLimits& limits) {
  WorkEstimate work;
  work.sample_step_m = params.sample_step_m;
  work.rows.reserve(dec.cells.size());
  for (const SweepCell& cell : dec.cells) {
    if (Status s = CheckCancelled(limits); !s.ok()) return s;
    work.rows.push_back(cell_planner.RowsOf(cell));
    work.swath_m += work.rows.back().min_swath_length_m();
    if (work.path_samples() > limits.max_path_samples) {
      return Exhausted("the sampled path", work.path_samples(), "samples or more",
                       limits.max_path_samples, kPathSamplesRemedy);
    }
    work.headland_samples += cell_planner.HeadlandSamples(
        cell, work.rows.back(), limits.max_headland_samples - work.headland_samples);
    if (work.headland_samples > limits.max_headland_samples) {
      // The turning radius sets how far the passes reach: the 422 points at it.
      const Status exhausted = Exhausted(
          "headland coverage", work.headland_samples, "samples or more",
          limits.max_headland_samples,
          "use a smaller min_turn_radius_m (the headland passes cover what the turns reach), a "
          "wider swath or headlands false");
      return ParameterFailure(exhausted, "robot.min_turn_radius_m", exhausted.message());
    }
  }
  return work;
}

// The patterns of every cell that has room for the robot, which the route works on.
struct CellPatterns {
  std::vector<std::vector<CellPattern>> patterns;  // per routing index
  std::vector<int> cell_of;                        // routing index -> index in dec.cells
  std::vector<int> index_of;                       // cell number -> routing index, -1 for none
};

StatusOr<CellPatterns> CellPatternsStage(const Decomposition& dec, const CellPlanner& cell_planner,
                                         const WorkEstimate& work, const PlanLimits& limits) {
  CellPatterns out;
  out.index_of.assign(dec.cells.size() + 1, -1);
  for (size_t i = 0; i < dec.cells.size(); ++i) {
    if (Status s = CheckCancelled(limits); !s.ok()) return s;
    StatusOr<std::vector<CellPattern>> p = cell_planner.Patterns(dec.cells[i], work.rows[i]);
    if (!p.ok()) {
      return Status(p.status().code(),
                    "cell " + std::to_string(dec.cells[i].number) + ": " + p.status().message());
    }
    if (p->empty()) continue;
    out.index_of[dec.cells[i].number] = static_cast<int>(out.patterns.size());
    out.cell_of.push_back(static_cast<int>(i));
    out.patterns.push_back(std::move(*p));
  }
  if (out.patterns.empty()) {
    return Status::InvalidArgument("no part of the field is wide enough for the robot");
  }
  // A lane's ends are no place to start a transit: with other cells to reach, lanes are left
  // out (their area is not worked).
  if (out.patterns.size() > 1) {
    CellPatterns joined;
    joined.index_of.assign(out.index_of.size(), -1);
    for (size_t k = 0; k < out.patterns.size(); ++k) {
      if (out.patterns[k].front().lane) continue;
      joined.index_of[dec.cells[out.cell_of[k]].number] = static_cast<int>(joined.patterns.size());
      joined.cell_of.push_back(out.cell_of[k]);
      joined.patterns.push_back(std::move(out.patterns[k]));
    }
    if (!joined.patterns.empty()) return joined;
  }
  return out;
}

// ---- stage 5: route -------------------------------------------------------------------------

// A route with its real transits (shortest obstacle-free paths, not the GA's straight-line
// estimates) and its real non-working distance.
struct RealizedRoute {
  Route route;
  std::vector<std::vector<Segment>> transits;  // transits[i] leads into position i (empty at 0)
  double non_working_m = 0;
};

// The route chosen: the paper's walk, or the GA's when it is shorter.
struct ChosenRoute {
  RealizedRoute route;
  double paper_non_working_m = 0;
  double ga_non_working_m = 0;  // 0 when the GA did not run
};

RoutingProblem MakeRoutingProblem(const Decomposition& dec, const CellPatterns& cells) {
  RoutingProblem problem;
  for (size_t k = 0; k < cells.patterns.size(); ++k) {
    std::vector<CellVariant> variants;
    for (const CellPattern& p : cells.patterns[k]) {
      variants.push_back({p.entry(), p.exit(), p.inner_non_working_m});
    }
    problem.variants.push_back(std::move(variants));
    std::vector<int> adjacent;
    for (int n : dec.cells[cells.cell_of[k]].neighbours) {
      if (cells.index_of[n] >= 0) adjacent.push_back(cells.index_of[n]);
    }
    problem.adjacency.push_back(std::move(adjacent));
  }
  // No transit_cost: the GA compares many orders, so it estimates transits by straight lines
  // (route.h's default). Real transits are planned for the finalists.
  return problem;
}

StatusOr<RealizedRoute> Realize(const Route& route, const Decomposition& dec,
                                const CellPatterns& cells, const CellPlanner& cell_planner,
                                const PlanLimits& limits) {
  RealizedRoute out;
  out.route = route;
  out.transits.resize(route.cells.size());
  for (size_t i = 0; i < route.cells.size(); ++i) {
    if (Status s = CheckCancelled(limits); !s.ok()) return s;
    const CellPattern& p = cells.patterns[route.cells[i]][route.variants[i]];
    out.non_working_m += p.inner_non_working_m;
    if (i == 0) continue;
    const CellPattern& prev = cells.patterns[route.cells[i - 1]][route.variants[i - 1]];
    StatusOr<double> length =
        cell_planner.AppendTransit(prev.exit(), p.entry(), 0, &out.transits[i]);
    if (!length.ok()) {
      // The transit planner's message names sweep-frame points: the refusal names the field's.
      const Vec2 from = Rotate(prev.exit(), dec.sweep_angle_rad);
      const Vec2 to = Rotate(p.entry(), dec.sweep_angle_rad);
      char text[320];
      std::snprintf(text, sizeof text,
                    "cell %d cannot be reached: the robot's body and clearance_m find no way from "
                    "the previous cell's exit at (%.2f, %.2f) to its entry at (%.2f, %.2f)",
                    dec.cells[cells.cell_of[route.cells[i]]].number, from.x(), from.y(), to.x(),
                    to.y());
      return Status(length.status().code(), text);
    }
    out.non_working_m += *length;
  }
  return out;
}

StatusOr<ChosenRoute> RouteStage(const Decomposition& dec, const CellPatterns& cells,
                                 const CellPlanner& cell_planner, const PlanParams& params,
                                 const PlanLimits& limits) {
  if (params.order == CellOrderMethod::kGa) {
    const double evaluations = static_cast<double>(params.ga_population) * params.ga_generations *
                               static_cast<double>(cells.patterns.size());
    if (evaluations > limits.max_ga_cell_evaluations) {
      return Exhausted("the cell-order GA (ga_population x ga_generations x " +
                           std::to_string(cells.patterns.size()) + " cells)",
                       evaluations, "cell evaluations", limits.max_ga_cell_evaluations,
                       "lower ga_population or ga_generations, or use order \"paper\"");
    }
  }
  const RoutingProblem problem = MakeRoutingProblem(dec, cells);
  StatusOr<RealizedRoute> paper = Realize(PaperWalk(problem, 0), dec, cells, cell_planner, limits);
  if (!paper.ok()) return paper.status();
  ChosenRoute chosen;
  chosen.route = *paper;
  chosen.paper_non_working_m = paper->non_working_m;
  if (params.order == CellOrderMethod::kGa) {
    GaParams ga;
    ga.population = params.ga_population;
    ga.generations = params.ga_generations;
    ga.seed = params.seed;
    ga.stop = limits.cancelled;
    const Route genetic_route = GeneticRoute(problem, ga, paper->route);
    if (Status s = CheckCancelled(limits); !s.ok()) return s;
    StatusOr<RealizedRoute> genetic = Realize(genetic_route, dec, cells, cell_planner, limits);
    if (!genetic.ok()) return genetic.status();
    // The GA's straight-line estimates can mislead it around obstacles; the walk stays a
    // candidate so the GA's answer is never worse than the paper's.
    if (genetic->non_working_m < paper->non_working_m) chosen.route = std::move(*genetic);
    chosen.ga_non_working_m = chosen.route.non_working_m;
  }
  return chosen;
}

// ---- stage 6: assemble ----------------------------------------------------------------------

// The mission's segments in the field frame, in route order, checked against the limits of the
// stages after it (the path's samples, the coverage measurement) before they run.
StatusOr<Mission> AssembleStage(const ValidField& valid, const PlanParams& params, double angle_rad,
                                const Decomposition& dec, const CellPatterns& cells,
                                const ChosenRoute& chosen, const Clearance& walls,
                                const PlanLimits& limits) {
  Mission mission;
  mission.field_name = valid.field.name;
  mission.params = params;
  mission.params.sweep_angle_deg = angle_rad * 180 / M_PI;
  mission.cells = CellsInFieldFrame(dec);
  const Route& route = chosen.route.route;
  std::vector<Segment> sweep_frame;
  for (size_t i = 0; i < route.cells.size(); ++i) {
    const CellPattern& p = cells.patterns[route.cells[i]][route.variants[i]];
    mission.order.push_back(dec.cells[cells.cell_of[route.cells[i]]].number);
    const std::vector<Segment>& transit = chosen.route.transits[i];
    sweep_frame.insert(sweep_frame.end(), transit.begin(), transit.end());
    sweep_frame.insert(sweep_frame.end(), p.segments.begin(), p.segments.end());
  }
  // A car-like robot cannot follow the corners of transits and headland passes: Dubins joins
  // replace them (a differential robot turns on the spot there).
  if (params.robot.kinematics == Kinematics::kCar) {
    // C as the transit planner has it: rows end and paths run up to its tolerance inside the
    // centre's clearance (CellStage::Create).
    const double min_distance_m =
        CentreClearance(params.robot, params.swath_width_m) - kTangencySlackM - kTransitToleranceM;
    // How far a join may stray from the headland pass it replaces scales with the band the tool
    // and body sweep.
    const double half_width = std::max(params.robot.width_m, params.swath_width_m) / 2;
    const Joiner joiner(walls, min_distance_m, params.robot.min_turn_radius_m, half_width,
                        angle_rad);
    StatusOr<std::vector<Segment>> joined = joiner.Join(std::move(sweep_frame));
    if (!joined.ok()) return joined.status();
    sweep_frame = std::move(*joined);
  }
  mission.segments.reserve(sweep_frame.size());
  for (const Segment& s : sweep_frame) mission.segments.push_back(ToFieldFrame(s, angle_rad));
  const double samples = PathSampleCount(mission.segments, params.sample_step_m);
  if (samples > limits.max_path_samples) {
    return Exhausted("the sampled path", samples, "samples", limits.max_path_samples,
                     kPathSamplesRemedy);
  }
  if (params.measure_coverage &&
      static_cast<double>(mission.segments.size()) > limits.max_coverage_segments) {
    return Exhausted("measuring coverage", static_cast<double>(mission.segments.size()), "segments",
                     limits.max_coverage_segments, "set measure_coverage to false");
  }
  return mission;
}

// ---- stage 7: sample ------------------------------------------------------------------------

// The path's samples with their speed profile, and the statistics of the path and the route.
void SampleStage(const Decomposition& dec, const ChosenRoute& route, Mission* mission) {
  mission->path =
      SamplePath(mission->segments, mission->params.robot, mission->params.sample_step_m);
  MissionStats& stats = mission->stats;
  stats = SummarizeSegments(mission->segments);
  stats.cells = static_cast<int>(dec.cells.size());
  stats.planned_duration_s = PathDuration(mission->path);
  stats.non_working_paper_m = route.paper_non_working_m;
  stats.non_working_ga_m = route.ga_non_working_m;
}

// ---- stage 8: verify ------------------------------------------------------------------------

// The body invariant: the body swept along the whole mission keeps the robot's clearance_m from
// every wall, or the mission is not returned; the message names the place (a planning failure
// of the field, not of a parameter: no location).
Status VerifyBody(const ValidField& valid, Mission* mission) {
  const RobotParams& robot = mission->params.robot;
  const BodyClearance body =
      MeasureBodyClearance(valid.free_space, robot.Outline(), mission->segments);
  MissionStats& stats = mission->stats;
  stats.min_clearance_m = body.min_clearance_m;
  stats.min_clearance_at = body.where;
  stats.min_clearance_segment = body.segment;
  if (body.Holds(robot.clearance_m)) return Status::Ok();
  const Segment& at = mission->segments[body.segment];
  if (at.type == SegmentType::kTurn && robot.kinematics == Kinematics::kCar) {
    // A row-end turn is as wide as the radius makes it: where none fits, the radius is at fault.
    char detail[320];
    std::snprintf(detail, sizeof detail,
                  "no row-end turn of radius %g m fits at (%.2f, %.2f), %.2f m into the mission: "
                  "the robot's body would come %.3f m from a wall there; use a smaller "
                  "min_turn_radius_m",
                  robot.min_turn_radius_m, body.where.x(), body.where.y(), body.s_m,
                  body.min_clearance_m);
    return ParameterFailure(
        Status::InvalidArgument(std::string("robot min_turn_radius_m: ") + detail),
        "robot.min_turn_radius_m", detail);
  }
  char text[320];
  std::snprintf(text, sizeof text,
                "the robot's body would come %.4f m from a wall (clearance_m %.3f m) at (%.2f, "
                "%.2f), on segment %d (%s) %.2f m into the mission: the planner found no "
                "pattern that keeps body and margin inside there",
                body.min_clearance_m, robot.clearance_m, body.where.x(), body.where.y(),
                body.segment, SegmentTypeName(mission->segments[body.segment].type), body.s_m);
  return Status::InvalidArgument(text);
}

// The mission's own checks before it is returned: its segments join into one path (as a mission
// read from outside must, path.h's ValidateSegments), the body invariant (VerifyBody), and the
// coverage it achieves when asked. A mission whose path fails its check is not returned
// (kInternal: a planner defect, not bad input).
Status VerifyStage(const ValidField& valid, const PlanLimits& limits, Mission* mission) {
  const PlanParams& params = mission->params;
  if (Status s = ValidateSegments(mission->segments, params.sample_step_m, limits.max_path_samples);
      !s.ok()) {
    return Status::Internal("the planned path fails its own check: " + s.message());
  }
  if (Status s = CheckCancelled(limits); !s.ok()) return s;
  if (Status s = VerifyBody(valid, mission); !s.ok()) return s;
  if (params.measure_coverage) {
    const double half_width = std::max(params.robot.width_m, params.swath_width_m) / 2;
    const CoverageReport coverage =
        MeasureCoverage(valid.free_space, mission->segments, half_width);
    mission->stats.coverage_ratio = coverage.coverage_ratio;
    mission->stats.overlap_ratio = coverage.overlap_ratio;
  }
  return Status::Ok();
}

}  // namespace

Status ValidatePlanParams(const PlanParams& params) {
  // Each failure is located at its parameter; the detail is the message.
  auto at = [](const std::string& name, Status status) {
    const std::string detail = status.message();
    return ParameterFailure(std::move(status), name, detail);
  };
  if (RobotParams::Issue issue = params.robot.Check(); !issue.status.ok()) {
    return at(std::string("robot.") + issue.member, issue.status);
  }
  if (Status s = RequirePositive("swath_width_m", params.swath_width_m); !s.ok()) {
    return at("swath_width_m", s);
  }
  if (params.sweep_angle_deg && !std::isfinite(*params.sweep_angle_deg)) {
    return at("sweep_angle_deg", Status::InvalidArgument("sweep_angle_deg must be finite"));
  }
  if (!std::isfinite(params.sample_step_m) || params.sample_step_m <= 0 ||
      params.sample_step_m > PlanParams::kMaxSampleStepM) {
    std::ostringstream message;
    message << "sample_step_m must be in (0, " << PlanParams::kMaxSampleStepM << "] m";
    return at("sample_step_m", Status::InvalidArgument(message.str()));
  }
  if (params.ga_population < PlanParams::kMinGaPopulation ||
      params.ga_population > PlanParams::kMaxGaPopulation) {
    return at("ga_population",
              Status::OutOfRange("ga_population must be between " +
                                 std::to_string(PlanParams::kMinGaPopulation) + " and " +
                                 std::to_string(PlanParams::kMaxGaPopulation)));
  }
  if (params.ga_generations < 0 || params.ga_generations > PlanParams::kMaxGaGenerations) {
    return at("ga_generations", Status::OutOfRange("ga_generations must be between 0 and " +
                                                   std::to_string(PlanParams::kMaxGaGenerations)));
  }
  return Status::Ok();
}

StatusOr<Mission> Plan(const Field& field, const PlanParams& params, const Clock& clock) {
  return Plan(field, params, PlanLimits{}, clock);
}

// The pipeline: each stage's typed output feeds the next; each checks its own limits (and the
// caller's cancellation) before its work.
StatusOr<Mission> Plan(const Field& field, const PlanParams& params, const PlanLimits& limits,
                       const Clock& clock) {
  const double t0 = clock.NowSeconds();
  StatusOr<ValidField> valid = ValidateStage(field, params);
  if (!valid.ok()) return valid.status();
  StatusOr<double> angle = SweepAngleStage(*valid, params, limits);
  if (!angle.ok()) return angle.status();
  if (Status s = CheckCancelled(limits); !s.ok()) return s;
  StatusOr<Decomposition> dec = DecomposeStage(*valid, *angle, params, limits);
  if (!dec.ok()) return dec.status();
  StatusOr<std::unique_ptr<CellStage>> cell_stage = CellStage::Create(*dec, params, limits);
  if (!cell_stage.ok()) return cell_stage.status();
  const CellPlanner& cell_planner = (*cell_stage)->planner();
  if (Status s = CheckCancelled(limits); !s.ok()) return s;
  StatusOr<WorkEstimate> work = EstimateWork(*dec, cell_planner, params, limits);
  if (!work.ok()) return work.status();
  StatusOr<CellPatterns> cells = CellPatternsStage(*dec, cell_planner, *work, limits);
  if (!cells.ok()) return cells.status();
  StatusOr<ChosenRoute> route = RouteStage(*dec, *cells, cell_planner, params, limits);
  if (!route.ok()) return route.status();
  StatusOr<Mission> mission = AssembleStage(*valid, params, *angle, *dec, *cells, *route,
                                            (*cell_stage)->clearance(), limits);
  if (!mission.ok()) return mission.status();
  if (Status s = CheckCancelled(limits); !s.ok()) return s;
  SampleStage(*dec, *route, &*mission);
  if (Status s = CheckCancelled(limits); !s.ok()) return s;
  if (Status s = VerifyStage(*valid, limits, &*mission); !s.ok()) return s;
  mission->stats.planning_ms = (clock.NowSeconds() - t0) * 1000;
  return mission;
}

}  // namespace furrow
