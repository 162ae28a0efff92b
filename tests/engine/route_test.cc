#include "engine/route.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace furrow {
namespace {

double Euclid(const Vec2& a, const Vec2& b) {
  return (b - a).norm();
}

// A cell with one variant whose entry and exit are the same point.
std::vector<CellVariant> At(double x, double y, double inner = 0) {
  return {{Vec2(x, y), Vec2(x, y), inner}};
}

bool IsPermutation(const std::vector<int>& cells, int n) {
  std::vector<int> sorted = cells;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> expected(n);
  std::iota(expected.begin(), expected.end(), 0);
  return sorted == expected;
}

// Random problem shaped like the planner's: cells are boxes on a jittered grid, each worked from
// one of four corners (entry corner, exit at the opposite side after an odd or even number of
// swaths), adjacency between grid neighbours. Euclidean transit.
RoutingProblem RandomProblem(std::uint64_t seed, int cells_x, int cells_y) {
  std::mt19937_64 rng(seed);
  auto real = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  RoutingProblem problem;
  problem.transit_cost = Euclid;
  for (int j = 0; j < cells_y; ++j) {
    for (int i = 0; i < cells_x; ++i) {
      const double x0 = 30 * i + 5 * real(), y0 = 30 * j + 5 * real();
      const double w = 10 + 15 * real(), h = 10 + 15 * real();
      const double inner = 5 + 20 * real();
      const bool odd = rng() % 2 == 0;
      std::vector<CellVariant> v;
      for (int corner = 0; corner < 4; ++corner) {
        const bool right = corner & 1, top = corner & 2;
        const Vec2 entry(right ? x0 + w : x0, top ? y0 + h : y0);
        const Vec2 exit(odd ? (right ? x0 : x0 + w) : entry.x(), top ? y0 : y0 + h);
        v.push_back({entry, exit, inner + corner * 0.5});
      }
      problem.variants.push_back(v);
      std::vector<int> adj;
      const int k = j * cells_x + i;
      if (i > 0) adj.push_back(k - 1);
      if (i + 1 < cells_x) adj.push_back(k + 1);
      if (j > 0) adj.push_back(k - cells_x);
      if (j + 1 < cells_y) adj.push_back(k + cells_x);
      problem.adjacency.push_back(adj);
    }
  }
  return problem;
}

TEST(RouteTest, RouteCostAddsInnerDistancesAndTransits) {
  RoutingProblem problem;
  problem.transit_cost = Euclid;
  problem.variants = {
      {{Vec2(0, 0), Vec2(0, 10), 4.0}},
      {{Vec2(3, 14), Vec2(3, 20), 2.5}, {Vec2(10, 10), Vec2(20, 10), 1.0}},
      {{Vec2(6, 20), Vec2(6, 0), 7.0}},
  };
  problem.adjacency = {{1}, {0, 2}, {1}};
  // 4 + |(0,10)-(3,14)| = 5 -> + 2.5 + |(3,20)-(6,20)| = 3 -> + 7.
  EXPECT_DOUBLE_EQ(RouteCost(problem, {0, 1, 2}, {0, 0, 0}), 4 + 5 + 2.5 + 3 + 7);
  // 7 + |(6,0)-(10,10)| + 1 + |(20,10)-(0,0)| + 4.
  EXPECT_DOUBLE_EQ(RouteCost(problem, {2, 1, 0}, {0, 1, 0}),
                   7 + std::hypot(4.0, 10.0) + 1 + std::hypot(20.0, 10.0) + 4);
  // Not a route: missing cell, repeated cell, bad variant.
  EXPECT_TRUE(std::isinf(RouteCost(problem, {0, 1}, {0, 0})));
  EXPECT_TRUE(std::isinf(RouteCost(problem, {0, 1, 1}, {0, 0, 0})));
  EXPECT_TRUE(std::isinf(RouteCost(problem, {0, 1, 2}, {0, 2, 0})));
}

TEST(RouteTest, PaperWalkIsDepthFirstWithBackTracking) {
  RoutingProblem problem;
  problem.transit_cost = Euclid;
  for (int i = 0; i < 4; ++i) problem.variants.push_back(At(i, 0));
  // A path 0-1-2 with a branch 1-3: after the dead end at 2 the walk backs up to 1, then 3.
  problem.adjacency = {{1}, {3, 2, 0}, {1}, {1}};
  Route route = PaperWalk(problem);
  EXPECT_EQ(route.cells, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(route.variants, (std::vector<int>{0, 0, 0, 0}));
  EXPECT_DOUBLE_EQ(route.non_working_m, RouteCost(problem, route.cells, route.variants));

  // Deeper back-tracking: 0-{1,2}, 1-3, 3-4. From 0: 1, 3, 4, back through 3, 1, 0, then 2.
  for (int i = 4; i < 5; ++i) problem.variants.push_back(At(i, 0));
  problem.adjacency = {{2, 1}, {0, 3}, {0}, {1, 4}, {3}};
  EXPECT_EQ(PaperWalk(problem).cells, (std::vector<int>{0, 1, 3, 4, 2}));
  EXPECT_EQ(PaperWalk(problem, 2).cells, (std::vector<int>{2, 0, 1, 3, 4}));
  // A cell no edge reaches is still visited, after the walk runs out.
  problem.variants.push_back(At(9, 9));
  problem.adjacency.push_back({});
  EXPECT_EQ(PaperWalk(problem, 4).cells, (std::vector<int>{4, 3, 1, 0, 2, 5}));
}

TEST(RouteTest, PaperWalkPicksVariants) {
  RoutingProblem problem;
  problem.transit_cost = Euclid;
  problem.variants = {
      // First cell: the cheapest inner distance (variant 1).
      {{Vec2(0, 0), Vec2(0, 10), 9.0}, {Vec2(0, 0), Vec2(10, 10), 3.0}},
      // Then the entry nearest to the previous exit (10, 10): variant 0.
      {{Vec2(11, 10), Vec2(20, 0), 8.0}, {Vec2(0, 12), Vec2(20, 0), 1.0}},
  };
  problem.adjacency = {{1}, {0}};
  const Route route = PaperWalk(problem);
  EXPECT_EQ(route.cells, (std::vector<int>{0, 1}));
  EXPECT_EQ(route.variants, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(route.non_working_m, 3 + 1 + 8);
}

TEST(RouteTest, GeneticRouteIsDeterministic) {
  const RoutingProblem problem = RandomProblem(11, 5, 4);
  const Route seed = PaperWalk(problem);
  GaParams params;
  params.seed = 42;
  const Route a = GeneticRoute(problem, params, seed);
  const Route b = GeneticRoute(problem, params, seed);
  EXPECT_EQ(a.cells, b.cells);
  EXPECT_EQ(a.variants, b.variants);
  EXPECT_EQ(a.non_working_m, b.non_working_m);
  EXPECT_TRUE(IsPermutation(a.cells, 20));
  EXPECT_EQ(a.non_working_m, RouteCost(problem, a.cells, a.variants));  // bit for bit

  params.seed = 43;
  const Route c = GeneticRoute(problem, params, seed);  // may differ, must still be valid
  EXPECT_TRUE(IsPermutation(c.cells, 20));
  EXPECT_EQ(c.non_working_m, RouteCost(problem, c.cells, c.variants));
  EXPECT_LE(c.non_working_m, seed.non_working_m);
}

TEST(RouteTest, GeneticRouteNeverWorseThanPaperWalk) {
  double paper_total = 0, ga_total = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    const RoutingProblem problem = RandomProblem(100 + k, 3 + k % 4, 2 + k % 3);
    const Route paper = PaperWalk(problem);
    GaParams params;
    params.seed = k + 1;
    const Route ga = GeneticRoute(problem, params, paper);
    ASSERT_TRUE(IsPermutation(ga.cells, static_cast<int>(problem.variants.size())));
    EXPECT_EQ(ga.non_working_m, RouteCost(problem, ga.cells, ga.variants));
    EXPECT_LE(ga.non_working_m, paper.non_working_m) << "problem " << k;
    paper_total += paper.non_working_m;
    ga_total += ga.non_working_m;
  }
  RecordProperty("paper_total_m", std::to_string(paper_total));
  RecordProperty("ga_total_m", std::to_string(ga_total));
  EXPECT_LT(ga_total, paper_total);
}

TEST(RouteTest, GeneticRouteFindsBruteForceOptimum) {
  for (std::uint64_t k = 0; k < 4; ++k) {
    // Six cells at random points, two variants each (worked one way or the other).
    std::mt19937_64 rng(500 + k);
    auto real = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    RoutingProblem problem;
    problem.transit_cost = Euclid;
    for (int c = 0; c < 6; ++c) {
      const Vec2 a(100 * real(), 100 * real()), b(100 * real(), 100 * real());
      const double inner = 10 * real();
      problem.variants.push_back({{a, b, inner}, {b, a, inner + 3 * real()}});
      problem.adjacency.push_back({(c + 1) % 6, (c + 5) % 6});
    }
    double optimum = std::numeric_limits<double>::infinity();
    std::vector<int> order(6);
    std::iota(order.begin(), order.end(), 0);
    do {
      for (int mask = 0; mask < 64; ++mask) {
        std::vector<int> variants(6);
        for (int i = 0; i < 6; ++i) variants[i] = (mask >> i) & 1;
        optimum = std::min(optimum, RouteCost(problem, order, variants));
      }
    } while (std::next_permutation(order.begin(), order.end()));

    const Route paper = PaperWalk(problem);
    GaParams params;
    params.seed = 7;
    const Route ga = GeneticRoute(problem, params, paper);
    EXPECT_NEAR(ga.non_working_m, optimum, 1e-9) << "problem " << k;
  }
}

TEST(RouteTest, GeneticRouteEdgeCases) {
  GaParams params;
  EXPECT_TRUE(GeneticRoute(RoutingProblem{}, params, Route{}).cells.empty());
  EXPECT_TRUE(PaperWalk(RoutingProblem{}).cells.empty());

  RoutingProblem one;
  one.variants = {{{Vec2(0, 0), Vec2(1, 0), 5.0}, {Vec2(0, 0), Vec2(1, 0), 2.0}}};
  one.adjacency = {{}};
  const Route r = GeneticRoute(one, params, PaperWalk(one));
  EXPECT_EQ(r.cells, (std::vector<int>{0}));
  EXPECT_EQ(r.variants, (std::vector<int>{1}));
  EXPECT_DOUBLE_EQ(r.non_working_m, 2.0);

  // An invalid seed route falls back to the paper walk as the seed; no generations: the result
  // is the seed improved by the local search only.
  const RoutingProblem problem = RandomProblem(3, 3, 3);
  params.generations = 0;
  const Route g = GeneticRoute(problem, params, Route{{0, 0}, {0, 0}, 0});
  EXPECT_TRUE(IsPermutation(g.cells, 9));
  EXPECT_LE(g.non_working_m, PaperWalk(problem).non_working_m);
}

}  // namespace
}  // namespace furrow
