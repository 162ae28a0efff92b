#include "engine/planner.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>

#include "clearance.h"
#include "engine/coverage.h"
#include "engine/decomposition.h"
#include "engine/path.h"
#include "engine/route.h"
#include "engine/transit.h"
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

// A route with its real transits (shortest obstacle-free paths, not the GA's straight-line
// estimates) and its real non-working distance.
struct RealizedRoute {
  Route route;
  std::vector<std::vector<Segment>> transits;  // transits[i] leads into position i (empty at 0)
  double non_working_m = 0;
};

}  // namespace

Status ValidatePlanParams(const PlanParams& params) {
  if (Status s = params.robot.Validate(); !s.ok()) return s;
  if (Status s = RequirePositive("swath_width_m", params.swath_width_m); !s.ok()) return s;
  if (params.sweep_angle_deg && !std::isfinite(*params.sweep_angle_deg)) {
    return Status::InvalidArgument("sweep_angle_deg must be finite");
  }
  if (!std::isfinite(params.sample_step_m) || params.sample_step_m <= 0 ||
      params.sample_step_m > PlanParams::kMaxSampleStepM) {
    std::ostringstream message;
    message << "sample_step_m must be in (0, " << PlanParams::kMaxSampleStepM << "] m";
    return Status::InvalidArgument(message.str());
  }
  if (params.ga_population < PlanParams::kMinGaPopulation ||
      params.ga_population > PlanParams::kMaxGaPopulation) {
    return Status::OutOfRange("ga_population must be between " +
                              std::to_string(PlanParams::kMinGaPopulation) + " and " +
                              std::to_string(PlanParams::kMaxGaPopulation));
  }
  if (params.ga_generations < 0 || params.ga_generations > PlanParams::kMaxGaGenerations) {
    return Status::OutOfRange("ga_generations must be between 0 and " +
                              std::to_string(PlanParams::kMaxGaGenerations));
  }
  return Status::Ok();
}

StatusOr<Mission> Plan(const Field& field, const PlanParams& params, const Clock& clock) {
  return Plan(field, params, PlanLimits{}, clock);
}

StatusOr<Mission> Plan(const Field& field, const PlanParams& params, const PlanLimits& limits,
                       const Clock& clock) {
  const double t0 = clock.NowSeconds();
  if (Status s = ValidatePlanParams(params); !s.ok()) return s;
  StatusOr<ValidField> valid = ValidateField(field);
  if (!valid.ok()) return valid.status();

  double angle = 0;
  if (params.sweep_angle_deg) {
    angle = *params.sweep_angle_deg * M_PI / 180;
  } else {
    StatusOr<double> best = BestSweepAngleBounded(*valid, limits.max_angle_search_trapezoids);
    if (!best.ok()) return best.status();
    angle = *best;
  }
  if (Status s = CheckCancelled(limits); !s.ok()) return s;
  StatusOr<Decomposition> decomposed = DecomposeBounded(*valid, angle, limits.max_trapezoids);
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
  const double across_m = y_max - y_min;
  if (params.swath_width_m > across_m) {
    return Status::InvalidArgument("swath_width_m (" + std::to_string(params.swath_width_m) +
                                   " m) is wider than the field across the sweep (" +
                                   std::to_string(across_m) + " m)");
  }
  if (params.robot.width_m > across_m) {
    return Status::InvalidArgument("robot width_m (" + std::to_string(params.robot.width_m) +
                                   " m) is wider than the field across the sweep (" +
                                   std::to_string(across_m) + " m)");
  }
  if (rows > limits.max_swaths) {
    return Exhausted("the plan", rows, "swaths", limits.max_swaths,
                     "use a wider swath or a smaller field");
  }

  std::size_t vertices = 0;
  for (const Polygon& part : valid->free_space) {
    vertices += part.outer.size();
    for (const Ring& hole : part.holes) vertices += hole.size();
  }
  if (static_cast<double>(vertices) > limits.max_free_space_vertices) {
    return Exhausted("the transit planner", static_cast<double>(vertices),
                     "free-space vertices (boundary and merged obstacles)",
                     limits.max_free_space_vertices, "simplify the boundary or the obstacles");
  }
  // The footprint is the wider of the robot's body and its implement.
  const double half_width = std::max(params.robot.width_m, params.swath_width_m) / 2;
  const Clearance clearance(dec.free_space_sweep);
  // Swath ends may sit kTangencySlackM inside the half-width; the transit planner accepts them
  // (its tolerance) and keeps its own paths within about four tolerances of its clearance: a
  // straight transit grazing a wall was seen 1.1 mm in with a 0.5 mm tolerance, so use 0.25 mm.
  StatusOr<TransitPlanner> transit =
      TransitPlanner::Create(dec.free_space_sweep, half_width - kTangencySlackM, 0.25e-3);
  if (!transit.ok()) return transit.status();
  if (static_cast<double>(transit->graph_nodes()) > limits.max_transit_nodes) {
    return Exhausted("the transit graph", static_cast<double>(transit->graph_nodes()),
                     "nodes (corners of the space the robot's centre may use)",
                     limits.max_transit_nodes, "use fewer or simpler obstacles");
  }
  const CellPlanner cell_planner(clearance, *transit, params);
  if (Status s = CheckCancelled(limits); !s.ok()) return s;

  // Patterns of every cell that has room for the robot; the route works on those.
  std::vector<std::vector<CellPattern>> patterns;
  std::vector<int> cell_of;                             // routing index -> index in dec.cells
  std::vector<int> index_of(dec.cells.size() + 1, -1);  // cell number -> routing index
  // The rows of every cell first, cheap next to the patterns: the swaths are part of the path,
  // so their length bounds the sampled path from below, and the headland passes' samples are
  // bounded too; a plan over either limit stops here, before any (eightfold) pattern is built.
  std::vector<CellPlanner::Rows> cell_rows;
  cell_rows.reserve(dec.cells.size());
  double swaths_m = 0, headland_samples = 0;
  for (const SweepCell& cell : dec.cells) {
    if (Status s = CheckCancelled(limits); !s.ok()) return s;
    cell_rows.push_back(cell_planner.RowsOf(cell));
    swaths_m += cell_rows.back().min_swath_length_m();
    if (swaths_m / params.sample_step_m > limits.max_path_samples) {
      return Exhausted("the sampled path", swaths_m / params.sample_step_m, "samples or more",
                       limits.max_path_samples, kPathSamplesRemedy);
    }
    headland_samples += cell_planner.HeadlandSamples(
        cell, cell_rows.back(), limits.max_headland_samples - headland_samples);
    if (headland_samples > limits.max_headland_samples) {
      return Exhausted("headland coverage", headland_samples, "samples or more",
                       limits.max_headland_samples,
                       "use a smaller min_turn_radius_m (the headland passes cover what the "
                       "turns reach), a wider swath or headlands false");
    }
  }
  for (size_t i = 0; i < dec.cells.size(); ++i) {
    if (Status s = CheckCancelled(limits); !s.ok()) return s;
    StatusOr<std::vector<CellPattern>> p = cell_planner.Patterns(dec.cells[i], cell_rows[i]);
    if (!p.ok()) {
      return Status(p.status().code(),
                    "cell " + std::to_string(dec.cells[i].number) + ": " + p.status().message());
    }
    if (p->empty()) continue;
    index_of[dec.cells[i].number] = static_cast<int>(patterns.size());
    cell_of.push_back(static_cast<int>(i));
    patterns.push_back(std::move(*p));
  }
  if (patterns.empty()) {
    return Status::InvalidArgument("no part of the field is wide enough for the robot");
  }
  if (params.order == CellOrderMethod::kGa) {
    const double evaluations = static_cast<double>(params.ga_population) * params.ga_generations *
                               static_cast<double>(patterns.size());
    if (evaluations > limits.max_ga_cell_evaluations) {
      return Exhausted("the cell-order GA (ga_population x ga_generations x " +
                           std::to_string(patterns.size()) + " cells)",
                       evaluations, "cell evaluations", limits.max_ga_cell_evaluations,
                       "lower ga_population or ga_generations, or use order \"paper\"");
    }
  }

  RoutingProblem problem;
  for (size_t k = 0; k < patterns.size(); ++k) {
    std::vector<CellVariant> variants;
    for (const CellPattern& p : patterns[k]) {
      variants.push_back({p.entry(), p.exit(), p.inner_non_working_m});
    }
    problem.variants.push_back(std::move(variants));
    std::vector<int> adjacent;
    for (int n : dec.cells[cell_of[k]].neighbours) {
      if (index_of[n] >= 0) adjacent.push_back(index_of[n]);
    }
    problem.adjacency.push_back(std::move(adjacent));
  }
  // No transit_cost: the GA compares many orders, so it estimates transits by straight lines
  // (route.h's default). Real transits are planned for the finalists below.

  auto realize = [&](const Route& route) -> StatusOr<RealizedRoute> {
    RealizedRoute out;
    out.route = route;
    out.transits.resize(route.cells.size());
    for (size_t i = 0; i < route.cells.size(); ++i) {
      if (Status s = CheckCancelled(limits); !s.ok()) return s;
      const CellPattern& p = patterns[route.cells[i]][route.variants[i]];
      out.non_working_m += p.inner_non_working_m;
      if (i == 0) continue;
      const CellPattern& prev = patterns[route.cells[i - 1]][route.variants[i - 1]];
      StatusOr<double> length =
          cell_planner.AppendTransit(prev.exit(), p.entry(), 0, &out.transits[i]);
      if (!length.ok()) {
        return Status(length.status().code(),
                      "cell " + std::to_string(dec.cells[cell_of[route.cells[i]]].number) +
                          " cannot be reached: " + length.status().message());
      }
      out.non_working_m += *length;
    }
    return out;
  };

  StatusOr<RealizedRoute> paper = realize(PaperWalk(problem, 0));
  if (!paper.ok()) return paper.status();
  RealizedRoute chosen = *paper;
  double ga_non_working = 0;
  if (params.order == CellOrderMethod::kGa) {
    GaParams ga;
    ga.population = params.ga_population;
    ga.generations = params.ga_generations;
    ga.seed = params.seed;
    ga.stop = limits.cancelled;
    const Route genetic_route = GeneticRoute(problem, ga, paper->route);
    if (Status s = CheckCancelled(limits); !s.ok()) return s;
    StatusOr<RealizedRoute> genetic = realize(genetic_route);
    if (!genetic.ok()) return genetic.status();
    // The GA's straight-line estimates can mislead it around obstacles; the walk stays a
    // candidate so the GA's answer is never worse than the paper's.
    if (genetic->non_working_m < paper->non_working_m) chosen = std::move(*genetic);
    ga_non_working = chosen.non_working_m;
  }

  Mission mission;
  mission.field_name = valid->field.name;
  mission.params = params;
  mission.params.sweep_angle_deg = angle * 180 / M_PI;
  mission.cells = CellsInFieldFrame(dec);
  for (size_t i = 0; i < chosen.route.cells.size(); ++i) {
    const CellPattern& p = patterns[chosen.route.cells[i]][chosen.route.variants[i]];
    mission.order.push_back(dec.cells[cell_of[chosen.route.cells[i]]].number);
    for (const Segment& s : chosen.transits[i]) mission.segments.push_back(ToFieldFrame(s, angle));
    for (const Segment& s : p.segments) mission.segments.push_back(ToFieldFrame(s, angle));
  }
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
  if (Status s = CheckCancelled(limits); !s.ok()) return s;
  mission.path = SamplePath(mission.segments, params.robot, params.sample_step_m);

  MissionStats& stats = mission.stats;
  stats = SummarizeSegments(mission.segments);
  stats.cells = static_cast<int>(dec.cells.size());
  if (Status s = CheckCancelled(limits); !s.ok()) return s;
  if (params.measure_coverage) {
    const CoverageReport coverage =
        MeasureCoverage(valid->free_space, mission.segments, half_width);
    stats.coverage_ratio = coverage.coverage_ratio;
    stats.overlap_ratio = coverage.overlap_ratio;
  }
  stats.planned_duration_s = PathDuration(mission.path);
  stats.non_working_paper_m = paper->non_working_m;
  stats.non_working_ga_m = ga_non_working;
  stats.planning_ms = (clock.NowSeconds() - t0) * 1000;
  return mission;
}

}  // namespace furrow
