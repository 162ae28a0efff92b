// Cell order: the paper's depth-first walk and a genetic algorithm over order and variants.
#include "engine/route.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <unordered_map>
#include <utility>

namespace furrow {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kLocalSearchEvery = 25;  // generations between local searches on the best
constexpr int kStallGenerations = 30;  // stop once the best has not improved for this long

int CellCount(const RoutingProblem& problem) {
  return static_cast<int>(problem.variants.size());
}

double Transit(const RoutingProblem& problem, const Vec2& from, const Vec2& to) {
  // No cost function given: straight-line distance.
  return problem.transit_cost ? problem.transit_cost(from, to) : (to - from).norm();
}

bool ValidRoute(const RoutingProblem& problem, const std::vector<int>& cells,
                const std::vector<int>& variants) {
  const int n = CellCount(problem);
  if (static_cast<int>(cells.size()) != n || variants.size() != cells.size()) return false;
  std::vector<char> seen(n, 0);
  for (int i = 0; i < n; ++i) {
    const int c = cells[i];
    if (c < 0 || c >= n || seen[c]) return false;
    seen[c] = 1;
    if (variants[i] < 0 || variants[i] >= static_cast<int>(problem.variants[c].size())) {
      return false;
    }
  }
  return true;
}

// The one summation used everywhere (RouteCost and the GA's cached fitness), so that a cost
// computed from the cache equals RouteCost bit for bit. `transit(ca, va, cb, vb)` is the cost
// from the exit of cell ca's variant va to the entry of cell cb's variant vb.
template <typename TransitFn>
double SumCost(const RoutingProblem& problem, const std::vector<int>& cells,
               const std::vector<int>& variant_at, TransitFn&& transit) {
  double total = 0;
  for (size_t i = 0; i < cells.size(); ++i) {
    total += problem.variants[cells[i]][variant_at[i]].inner_non_working_m;
    if (i > 0) total += transit(cells[i - 1], variant_at[i - 1], cells[i], variant_at[i]);
  }
  return total;
}

// Portable random draws: std::uniform_int_distribution and friends differ between standard
// libraries, so a seed would give different routes on different machines.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  // Uniform in [0, n) for n >= 1, unbiased (rejects the low 2^64 mod n raw values).
  int Int(int n) {
    const std::uint64_t un = static_cast<std::uint64_t>(n);
    const std::uint64_t threshold = (0 - un) % un;
    for (;;) {
      const std::uint64_t r = gen_();
      if (r >= threshold) return static_cast<int>(r % un);
    }
  }
  // Uniform in [0, 1) with 53 random bits.
  double Real() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 gen_;
};

// Transit costs between variants, each computed once on first use (transit_cost may be a
// shortest-path query, far dearer than the GA's arithmetic). Dense for the usual sizes.
class TransitCache {
 public:
  explicit TransitCache(const RoutingProblem& problem) : problem_(problem) {
    offset_.reserve(problem.variants.size() + 1);
    offset_.push_back(0);
    for (const auto& v : problem.variants) offset_.push_back(offset_.back() + v.size());
    total_ = offset_.back();
    cells_ = problem.variants.size();
    for (const auto& v : problem.variants) max_variants_ = std::max(max_variants_, v.size());
    block_ = max_variants_ * max_variants_;
    // Dense storage in blocks of one (cell, cell) pair, so that the variant DP's V x V look-ups
    // for two successive cells share a few cache lines.
    if (cells_ * cells_ * block_ <= kDenseLimit) {
      dense_.assign(cells_ * cells_ * block_, std::nan(""));
    }
  }

  std::size_t total() const { return total_; }
  std::size_t offset(int cell) const { return offset_[cell]; }
  // The cost from flat variant index a (offset(ca) + va) to b: operator() without the offset
  // look-ups, for the variant DP's inner loop.
  // The block of cell pair (ca, cb) in dense storage (entry va * max_variants + vb), or null
  // when the storage is sparse; At fills an entry on first use.
  double* Block(int ca, int cb) {
    if (dense_.empty()) return nullptr;
    return dense_.data() + (static_cast<std::size_t>(ca) * cells_ + cb) * block_;
  }
  std::size_t max_variants() const { return max_variants_; }
  double At(double* block, int ca, int va, int cb, int vb) {
    if (block == nullptr) return (*this)(ca, va, cb, vb);
    double& slot = block[va * max_variants_ + vb];
    if (std::isnan(slot)) slot = Compute(ca, va, cb, vb);
    return slot;
  }

  double operator()(int ca, int va, int cb, int vb) {
    if (!dense_.empty()) {
      double& slot = dense_[DenseIndex(ca, va, cb, vb)];
      if (std::isnan(slot)) slot = Compute(ca, va, cb, vb);
      return slot;
    }
    const std::size_t a = offset_[ca] + va, b = offset_[cb] + vb;
    const std::size_t key = a * total_ + b;
    auto it = sparse_.find(key);
    if (it == sparse_.end()) it = sparse_.emplace(key, Compute(ca, va, cb, vb)).first;
    return it->second;
  }

 private:
  static constexpr std::size_t kDenseLimit = std::size_t{1} << 24;  // 128 MB of doubles

  std::size_t DenseIndex(int ca, int va, int cb, int vb) const {
    return (static_cast<std::size_t>(ca) * cells_ + cb) * block_ + va * max_variants_ + vb;
  }

  double Compute(int ca, int va, int cb, int vb) const {
    return Transit(problem_, problem_.variants[ca][va].exit, problem_.variants[cb][vb].entry);
  }

  const RoutingProblem& problem_;
  std::vector<std::size_t> offset_;
  std::size_t total_ = 0;
  std::size_t cells_ = 0;
  std::size_t max_variants_ = 0;
  std::size_t block_ = 0;
  std::vector<double> dense_;
  std::unordered_map<std::size_t, double> sparse_;
};

// Chromosome: the visit order plus one variant per CELL (not per position), so that a cell
// keeps its variant when crossover or mutation moves it.
struct Individual {
  std::vector<int> order;
  std::vector<int> variant;  // indexed by cell
  double cost = kInf;
};

class Ga {
 public:
  Ga(const RoutingProblem& problem, std::uint64_t seed)
      : problem_(problem), cache_(problem), rng_(seed), n_(CellCount(problem)) {}

  double Evaluate(Individual& ind) {
    at_.resize(n_);
    for (int i = 0; i < n_; ++i) at_[i] = ind.variant[ind.order[i]];
    ind.cost = SumCost(problem_, ind.order, at_, cache_);
    return ind.cost;
  }

  Individual Random() {
    Individual ind;
    ind.order.resize(n_);
    std::iota(ind.order.begin(), ind.order.end(), 0);
    for (int i = n_ - 1; i > 0; --i) std::swap(ind.order[i], ind.order[rng_.Int(i + 1)]);
    ind.variant.resize(n_);
    for (int c = 0; c < n_; ++c) ind.variant[c] = rng_.Int(VariantCount(c));
    Evaluate(ind);
    return ind;
  }

  // Order crossover (OX1): a slice of p1 in place, the other cells in p2's cyclic order after
  // the slice. Cells of the slice keep p1's variant, the others p2's.
  Individual Crossover(const Individual& p1, const Individual& p2) {
    int i = rng_.Int(n_), j = rng_.Int(n_);
    if (i > j) std::swap(i, j);
    Individual child;
    child.order.assign(n_, -1);
    child.variant = p2.variant;
    std::vector<char>& taken = taken_;
    taken.assign(n_, 0);
    for (int k = i; k <= j; ++k) {
      const int c = p1.order[k];
      child.order[k] = c;
      child.variant[c] = p1.variant[c];
      taken[c] = 1;
    }
    int write = (j + 1) % n_;
    for (int k = 0; k < n_; ++k) {
      const int c = p2.order[(j + 1 + k) % n_];
      if (taken[c]) continue;
      child.order[write] = c;
      write = (write + 1) % n_;
    }
    return child;
  }

  void Mutate(Individual& ind, double rate) {
    if (n_ >= 2 && rng_.Real() < rate) {  // swap two positions
      std::swap(ind.order[rng_.Int(n_)], ind.order[rng_.Int(n_)]);
    }
    if (n_ >= 2 && rng_.Real() < rate) {  // invert a slice
      int i = rng_.Int(n_), j = rng_.Int(n_);
      if (i > j) std::swap(i, j);
      std::reverse(ind.order.begin() + i, ind.order.begin() + j + 1);
    }
    if (rng_.Real() < rate) {  // re-draw one cell's variant (a different one when there is one)
      const int c = rng_.Int(n_);
      const int count = VariantCount(c);
      if (count > 1) ind.variant[c] = (ind.variant[c] + 1 + rng_.Int(count - 1)) % count;
    }
  }

  // Index of the best of three random members (ties: the lower index).
  int Tournament(const std::vector<Individual>& pop) {
    int best = rng_.Int(static_cast<int>(pop.size()));
    for (int k = 1; k < 3; ++k) {
      const int other = rng_.Int(static_cast<int>(pop.size()));
      if (pop[other].cost < pop[best].cost || (pop[other].cost == pop[best].cost && other < best)) {
        best = other;
      }
    }
    return best;
  }

  // Best variants for a fixed order, by dynamic programming over the positions (exact; ties
  // keep the lower variant index). Replaces ind's variants only when that lowers its cost.
  void OptimiseVariants(Individual& ind) {
    if (n_ == 0) return;
    // Every cell appears once in the order, so the DP writes every entry: no need to clear.
    dp_cost_.resize(cache_.total());
    dp_from_.resize(cache_.total());
    // dp_cost_[offset(c) + v]: cheapest cost of the prefix ending with cell c worked by v.
    for (int i = 0; i < n_; ++i) {
      const int c = ind.order[i];
      const std::size_t base = cache_.offset(c);
      const int vc = VariantCount(c);
      const int pc = i > 0 ? ind.order[i - 1] : -1;
      const int vpc = i > 0 ? VariantCount(pc) : 0;
      const std::size_t pbase = i > 0 ? cache_.offset(pc) : 0;
      if (i == 0) {
        for (int v = 0; v < vc; ++v) {
          dp_cost_[base + v] = problem_.variants[c][v].inner_non_working_m;
          dp_from_[base + v] = 0;
        }
        continue;
      }
      // For each v the minimum over u, u ascending with a strict "<" (ties keep the lower u),
      // as nested loops v-then-u would; u outside walks the cache's rows contiguously.
      double* best = dp_cost_.data() + base;
      int* best_u = dp_from_.data() + base;
      for (int v = 0; v < vc; ++v) {
        best[v] = kInf;
        best_u[v] = 0;
      }
      double* block = cache_.Block(pc, c);
      for (int u = 0; u < vpc; ++u) {
        const double prefix = dp_cost_[pbase + u];
        for (int v = 0; v < vc; ++v) {
          const double total = prefix + cache_.At(block, pc, u, c, v);
          if (total < best[v]) {
            best[v] = total;
            best_u[v] = u;
          }
        }
      }
      for (int v = 0; v < vc; ++v) best[v] += problem_.variants[c][v].inner_non_working_m;
    }
    Individual& out = scratch_;
    out.variant.resize(n_);  // every cell is in the order: the loop below sets them all
    bool changed = false;
    const int last = ind.order[n_ - 1];
    int v = 0;
    for (int u = 1; u < VariantCount(last); ++u) {
      if (dp_cost_[cache_.offset(last) + u] < dp_cost_[cache_.offset(last) + v]) v = u;
    }
    for (int i = n_ - 1; i >= 0; --i) {
      const int c = ind.order[i];
      out.variant[c] = v;
      changed |= ind.variant[c] != v;
      v = dp_from_[cache_.offset(c) + v];
    }
    // Unchanged variants: Evaluate(out) would equal ind.cost (every caller passes an evaluated
    // individual), so nothing would be accepted.
    if (!changed) return;
    out.order = ind.order;
    // The DP sums in another order: confirm with the one summation before accepting.
    if (Evaluate(out) < ind.cost) std::swap(ind, out);
  }

  // First-improvement 2-opt (slice reversal) and or-opt (move a run of 1-3 cells) on a fixed
  // variant choice, alternated with the variant DP, within a fixed work budget (deterministic,
  // unlike a time limit). Moves are screened with O(1) deltas and confirmed with the full cost.
  void LocalSearch(Individual& ind) {
    if (n_ < 3) {
      OptimiseVariants(ind);
      return;
    }
    long long budget = 20'000'000;  // delta evaluations: well under a second
    bool improved = true;
    while (improved && budget > 0) {
      improved = false;
      OptimiseVariants(ind);
      improved |= TwoOpt(ind, budget);
      improved |= OrOpt(ind, budget);
    }
  }

  int VariantCount(int c) const { return static_cast<int>(problem_.variants[c].size()); }

 private:
  double Tr(const Individual& ind, int a, int b) {
    return cache_(a, ind.variant[a], b, ind.variant[b]);
  }

  bool Accept(Individual& ind, Individual& candidate) {
    if (Evaluate(candidate) < ind.cost) {
      ind = std::move(candidate);
      return true;
    }
    return false;
  }

  bool TwoOpt(Individual& ind, long long& budget) {
    bool any = false;
    const auto& o = ind.order;
    for (int i = 0; i + 1 < n_ && budget > 0; ++i) {
      double forward = 0, backward = 0;  // transits inside the slice, as is and reversed
      for (int j = i + 1; j < n_; ++j) {
        --budget;
        forward += Tr(ind, o[j - 1], o[j]);
        backward += Tr(ind, o[j], o[j - 1]);
        double delta = backward - forward;
        if (i > 0) delta += Tr(ind, o[i - 1], o[j]) - Tr(ind, o[i - 1], o[i]);
        if (j + 1 < n_) delta += Tr(ind, o[i], o[j + 1]) - Tr(ind, o[j], o[j + 1]);
        if (delta < -1e-9) {
          Individual candidate = ind;
          std::reverse(candidate.order.begin() + i, candidate.order.begin() + j + 1);
          if (Accept(ind, candidate)) {
            any = true;
            forward = backward = 0;
            // Restart the inner scan on the new order from the same i.
            j = i;
          }
        }
      }
    }
    return any;
  }

  bool OrOpt(Individual& ind, long long& budget) {
    bool any = false;
    for (int len = 1; len <= 3 && len < n_; ++len) {
      for (int i = 0; i + len <= n_ && budget > 0; ++i) {
        const auto& o = ind.order;
        const int first = o[i], last = o[i + len - 1];
        const int prev = i > 0 ? o[i - 1] : -1, next = i + len < n_ ? o[i + len] : -1;
        double removal = 0;  // saved by taking the run out and joining its neighbours
        if (prev >= 0) removal += Tr(ind, prev, first);
        if (next >= 0) removal += Tr(ind, last, next);
        if (prev >= 0 && next >= 0) removal -= Tr(ind, prev, next);
        // Insert before rest[q] (rest = the order without the run), q != i.
        const int rest_size = n_ - len;
        auto rest = [&](int k) { return k < i ? o[k] : o[k + len]; };
        for (int q = 0; q <= rest_size; ++q) {
          if (q == i) continue;
          --budget;
          const int before = q > 0 ? rest(q - 1) : -1, after = q < rest_size ? rest(q) : -1;
          double insertion = 0;
          if (before >= 0) insertion += Tr(ind, before, first);
          if (after >= 0) insertion += Tr(ind, last, after);
          if (before >= 0 && after >= 0) insertion -= Tr(ind, before, after);
          if (insertion - removal < -1e-9) {
            Individual candidate = ind;
            candidate.order.clear();
            for (int k = 0; k <= rest_size; ++k) {
              if (k == q) {
                for (int r = 0; r < len; ++r) candidate.order.push_back(o[i + r]);
              }
              if (k < rest_size) candidate.order.push_back(rest(k));
            }
            if (Accept(ind, candidate)) {
              any = true;
              break;  // o changed: move on to the next run
            }
          }
        }
      }
    }
    return any;
  }

  const RoutingProblem& problem_;
  TransitCache cache_;
  Rng rng_;
  int n_;
  std::vector<int> at_;  // scratch: variant per position
  std::vector<double> dp_cost_;
  std::vector<int> dp_from_;
  Individual scratch_;
  std::vector<char> taken_;  // Crossover's scratch
};

}  // namespace

double RouteCost(const RoutingProblem& problem, const std::vector<int>& cells,
                 const std::vector<int>& variants) {
  if (!ValidRoute(problem, cells, variants)) return kInf;
  return SumCost(problem, cells, variants, [&](int ca, int va, int cb, int vb) {
    return Transit(problem, problem.variants[ca][va].exit, problem.variants[cb][vb].entry);
  });
}

Route PaperWalk(const RoutingProblem& problem, int start_cell) {
  const int n = CellCount(problem);
  Route route;
  if (n == 0) return route;
  if (start_cell < 0 || start_cell >= n) start_cell = 0;
  std::vector<char> visited(n, 0);
  std::vector<int> walk;  // the depth-first stack: back-tracking pops it
  auto visit = [&](int c) {
    visited[c] = 1;
    walk.push_back(c);
    route.cells.push_back(c);
  };
  visit(start_cell);
  while (static_cast<int>(route.cells.size()) < n) {
    if (walk.empty()) {
      // Disconnected adjacency: continue from the lowest-numbered unvisited cell.
      visit(static_cast<int>(std::find(visited.begin(), visited.end(), 0) - visited.begin()));
      continue;
    }
    int next = -1;
    const size_t current = static_cast<size_t>(walk.back());
    if (current < problem.adjacency.size()) {
      for (int nb : problem.adjacency[current]) {
        if (nb >= 0 && nb < n && !visited[nb] && (next < 0 || nb < next)) next = nb;
      }
    }
    if (next >= 0) {
      visit(next);
    } else {
      walk.pop_back();
    }
  }
  // Variants: the cheapest inner distance first, then the cheapest entry from the last exit.
  for (size_t i = 0; i < route.cells.size(); ++i) {
    const auto& options = problem.variants[route.cells[i]];
    int best = 0;
    double best_cost = kInf;
    for (int v = 0; v < static_cast<int>(options.size()); ++v) {
      const double cost =
          i == 0
              ? options[v].inner_non_working_m
              : Transit(problem, problem.variants[route.cells[i - 1]][route.variants[i - 1]].exit,
                        options[v].entry);
      if (cost < best_cost) {
        best_cost = cost;
        best = v;
      }
    }
    route.variants.push_back(best);
  }
  route.non_working_m = RouteCost(problem, route.cells, route.variants);
  return route;
}

Route GeneticRoute(const RoutingProblem& problem, const GaParams& params, const Route& seed_route) {
  const int n = CellCount(problem);
  if (n == 0) return Route{};
  for (const auto& options : problem.variants) {
    if (options.empty()) return seed_route;  // no way to work a cell: nothing to optimise
  }
  const Route seed =
      ValidRoute(problem, seed_route.cells, seed_route.variants) ? seed_route : PaperWalk(problem);
  const int population = std::max(params.population, 4);
  const int elite = 2;
  const double rate = std::clamp(params.mutation_rate, 0.0, 1.0);

  Ga ga(problem, params.seed);
  std::vector<Individual> pop;
  pop.reserve(population);
  Individual seed_ind;
  seed_ind.order = seed.cells;
  seed_ind.variant.assign(n, 0);
  for (int i = 0; i < n; ++i) seed_ind.variant[seed.cells[i]] = seed.variants[i];
  const double seed_cost = ga.Evaluate(seed_ind);
  pop.push_back(seed_ind);
  while (static_cast<int>(pop.size()) < population) pop.push_back(ga.Random());

  std::vector<int> rank(population);
  auto sort_ranks = [&] {
    std::iota(rank.begin(), rank.end(), 0);
    std::sort(rank.begin(), rank.end(), [&](int a, int b) {
      return pop[a].cost < pop[b].cost || (pop[a].cost == pop[b].cost && a < b);
    });
  };
  std::vector<Individual> next;
  next.reserve(population);
  double best_so_far = std::numeric_limits<double>::infinity();
  int stalled = 0;
  for (int gen = 0; gen < params.generations && stalled < kStallGenerations; ++gen) {
    if (params.stop && params.stop()) break;
    sort_ranks();
    if (pop[rank[0]].cost < best_so_far - 1e-9) {
      best_so_far = pop[rank[0]].cost;
      stalled = 0;
    } else {
      ++stalled;
    }
    next.clear();
    for (int e = 0; e < elite; ++e) next.push_back(pop[rank[e]]);  // elitism: never worse
    while (static_cast<int>(next.size()) < population) {
      const Individual& p1 = pop[ga.Tournament(pop)];
      const Individual& p2 = pop[ga.Tournament(pop)];
      Individual child = ga.Crossover(p1, p2);
      ga.Mutate(child, rate);
      ga.Evaluate(child);
      // Memetic step: the best variants for the child's order (exact and cheap, N x V^2). On
      // small problems it lifts the share of runs that reach the optimum from ~1/3 to all.
      ga.OptimiseVariants(child);
      next.push_back(std::move(child));
    }
    pop.swap(next);
    if ((gen + 1) % kLocalSearchEvery == 0) {  // polish the leader now and then
      sort_ranks();
      ga.LocalSearch(pop[rank[0]]);
    }
  }
  sort_ranks();
  Individual best = pop[rank[0]];
  ga.LocalSearch(best);

  Route route;
  route.cells = best.order;
  for (int c : best.order) route.variants.push_back(best.variant[c]);
  route.non_working_m = best.cost;
  // Elitism keeps the seed's cost as an upper bound; guard it anyway.
  if (!(best.cost <= seed_cost)) {
    Route fallback = seed;
    fallback.non_working_m = seed_cost;
    return fallback;
  }
  return route;
}

}  // namespace furrow
