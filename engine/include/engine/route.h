// Route stage: the order in which cells are worked, and how each is entered.
//
// Contract: a RoutingProblem lists, per cell (0-based index), the ways to work it (variants: an
// entry point, an exit point and the non-working distance inside the cell), the cells' adjacency,
// and a transit cost between two points. A Route visits every cell exactly once with one variant
// each; its non-working distance is the sum of the variants' inner non-working distances plus the
// transit costs from each exit to the next entry.
//   RouteCost: that sum, or +infinity when `cells`/`variants` is not a route (not a permutation
//     of all cells, or a variant index out of range).
//   PaperWalk: the paper's walk: start at `start_cell` (0 if out of range), then repeatedly the
//     lowest-numbered unvisited neighbour of the current cell, back-tracking along the walk when
//     there is none (a depth-first walk; if the adjacency is disconnected the walk resumes at the
//     lowest-numbered unvisited cell); each cell takes the variant whose entry is cheapest to
//     reach from the previous exit (the first cell: the variant with the cheapest inner
//     distance); ties go to the lower index.
//   GeneticRoute: a genetic algorithm over the order and the variants (order crossover, swap and
//     inversion mutations, variant mutations, tournament selection, elitism), with an exact
//     variant choice (dynamic programming) for each child and a 2-opt/or-opt polish of the
//     leader, seeded with `seed_route` (the paper walk if `seed_route` is not a valid route) so
//     that its result is never worse than it; deterministic for a seed on every machine. It
//     calls `transit_cost` at most once per (exit, entry) pair and caches the result. It stops
//     after `generations`, or earlier once the best has not improved for 30 generations.
// `transit_cost` should return +infinity for an impossible transit; if it is empty, the
// straight-line distance is used.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "engine/geometry.h"

namespace furrow {

struct CellVariant {
  Vec2 entry = Vec2::Zero();
  Vec2 exit = Vec2::Zero();
  double inner_non_working_m = 0;
};

using TransitCost = std::function<double(const Vec2& from, const Vec2& to)>;

struct RoutingProblem {
  std::vector<std::vector<CellVariant>> variants;  // per cell, at least one
  std::vector<std::vector<int>> adjacency;         // per cell, neighbour indices
  TransitCost transit_cost;
};

struct Route {
  std::vector<int> cells;     // visit order, cell indices
  std::vector<int> variants;  // variant index per visited position
  double non_working_m = 0;
};

struct GaParams {
  int population = 48;
  int generations = 200;
  double mutation_rate = 0.2;
  std::uint64_t seed = 1;
  // Asked once per generation; true ends the search early with the best order so far.
  std::function<bool()> stop;
};

double RouteCost(const RoutingProblem& problem, const std::vector<int>& cells,
                 const std::vector<int>& variants);

Route PaperWalk(const RoutingProblem& problem, int start_cell = 0);

Route GeneticRoute(const RoutingProblem& problem, const GaParams& params, const Route& seed_route);

}  // namespace furrow
