// The as-seeded map (MapAsSeeded) of long tracks: the first N samples of a simulated run over
// the farm field (7.5 ha) with a 3 m drill at 1.2 m/s and 50 Hz, the tool down as furrow-agent's
// segments say, on the report's grid (5 cm asked, along the swaths; the field's cells fit the
// 16 M budget at 7.6 cm) with the mission's path as the intended area.
//
// Run: furrow_bench --benchmark_filter=MapAsSeeded
// Goal: 1 million samples in a few seconds.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/as_seeded.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "engine/simulation.h"
#include "engine/tracker.h"

namespace furrow {
namespace {

struct SeededRun {
  Mission mission;
  MultiPolygon free_area;
  std::vector<SeedingPose> track;
  std::vector<SeedingPose> planned;
};

const SeededRun& FarmRun() {
  static const SeededRun run = [] {
    PlanParams params = testing::DrillParams();
    params.robot.cruise_speed_mps = 1.2;  // over a million samples at 50 Hz
    SeededRun r{*Plan(testing::FarmField(), params),
                ValidateField(testing::FarmField())->free_space,
                {},
                {}};
    SimulationConfig config = ConfigForRobot(SimulationConfig{}, params.robot);
    config.controller = *ParseController("tuned-law+ff-pi");
    const SimulationResult simulated = *Simulate(r.mission, config);
    r.track.reserve(simulated.samples.size());
    for (const SimSample& s : simulated.samples) {
      r.track.push_back({s.pose, IsToolDown(r.mission.segments[s.segment].type)});
    }
    r.planned = PlannedSeedingPoses(r.mission);
    return r;
  }();
  return run;
}

void BM_MapAsSeeded(benchmark::State& state) {
  const SeededRun& run = FarmRun();
  const size_t samples = std::min(static_cast<size_t>(state.range(0)), run.track.size());
  const std::vector<SeedingPose> track(run.track.begin(), run.track.begin() + samples);
  AsSeededParams params;
  params.tool_width_m = run.mission.params.swath_width_m;
  params.grid_angle_rad = run.mission.params.sweep_angle_deg.value_or(0) * M_PI / 180;
  for (auto _ : state) {
    const AsSeededMap map = *MapAsSeeded(track, run.free_area, params, run.planned);
    benchmark::DoNotOptimize(map.seeded_m2);
    state.counters["resolution_m"] = map.resolution_m;
    state.counters["seeded_ha"] = map.seeded_m2 / 1e4;
    state.counters["missed_m2"] = map.missed_m2;
    state.counters["twice_m2"] = map.seeded_twice_m2;
    state.counters["skip_m"] = map.largest_skip ? map.largest_skip->width_m : 0;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * samples));
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_MapAsSeeded)
    ->Arg(30000)
    ->Arg(200000)
    ->Arg(1000000)
    ->Arg(2000000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace furrow
