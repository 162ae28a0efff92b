// Planning time: the paper's field, a 100 ha non-convex field with 40 obstacles at 3 m, and
// scaling over the number of obstacles and the field's size, and how fast a hopeless turning
// radius is refused. Run: build/tests/furrow_bench
// --benchmark_filter=Plan
#include <benchmark/benchmark.h>

#include "engine/field_generators.h"
#include "engine/planner.h"

namespace furrow {
namespace {

using testing::PaperField;

PlanParams ThreeMetre() {
  PlanParams p;
  p.swath_width_m = 3;
  p.robot.width_m = 3;
  p.robot.min_turn_radius_m = 1.5;
  p.robot.cruise_speed_mps = 2;
  return p;
}

void Run(benchmark::State& state, const Field& field, const PlanParams& params,
         const PlanLimits& limits = {}) {
  double swaths = 0, coverage = 0;
  for (auto _ : state) {
    StatusOr<Mission> m = Plan(field, params, limits);
    if (!m.ok()) {
      state.SkipWithError(m.status().ToString().c_str());
      return;
    }
    swaths = 0;
    for (const Segment& s : m->segments) swaths += s.type == SegmentType::kSwath;
    coverage = m->stats.coverage_ratio;
    benchmark::DoNotOptimize(m->path.data());
  }
  state.counters["swaths"] = swaths;
  state.counters["coverage"] = coverage;
}

void BM_PlanPaperField(benchmark::State& state) {
  Run(state, PaperField(), PlanParams{});
}
BENCHMARK(BM_PlanPaperField)->Unit(benchmark::kMillisecond);

void BM_PlanPaperFieldNoCoverage(benchmark::State& state) {
  PlanParams p;
  p.measure_coverage = false;
  Run(state, PaperField(), p);
}
BENCHMARK(BM_PlanPaperFieldNoCoverage)->Unit(benchmark::kMillisecond);

// How long the work estimate takes to refuse a hopeless turning radius on the paper's field
// (min_turn_radius_m 1e4 and 1e6 m: the headland passes the turns would need).
void BM_RefuseHopelessTurningRadius(benchmark::State& state) {
  PlanParams p;
  p.robot.min_turn_radius_m = static_cast<double>(state.range(0));
  for (auto _ : state) {
    StatusOr<Mission> m = Plan(PaperField(), p);
    if (m.ok() || m.status().code() != StatusCode::kResourceExhausted) {
      state.SkipWithError("expected the work estimate to refuse the plan");
      return;
    }
    benchmark::DoNotOptimize(m.status().message().data());
  }
}
BENCHMARK(BM_RefuseHopelessTurningRadius)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMillisecond);

void BM_Plan100haObstacles(benchmark::State& state) {
  Run(state, testing::NotchedField(1000, static_cast<int>(state.range(0)), 7), ThreeMetre());
}
BENCHMARK(BM_Plan100haObstacles)
    ->Arg(0)
    ->Arg(10)
    ->Arg(20)
    ->Arg(40)
    ->Arg(80)
    ->Unit(benchmark::kMillisecond);

void BM_PlanFieldSize(benchmark::State& state) {
  // The 2,000 m square's path is 1,296 km: 13 million samples at 0.1 m, over the default limit.
  PlanLimits limits;
  limits.max_path_samples = 2e7;
  Run(state, testing::NotchedField(static_cast<double>(state.range(0)), 10, 7), ThreeMetre(),
      limits);
}
BENCHMARK(BM_PlanFieldSize)
    ->Arg(250)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace furrow
