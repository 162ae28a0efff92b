// The report's metrics from stored telemetry (MetricsFromTrack) on long tracks: the first N
// samples of a simulated run over the farm field with a 3 m drill (6.6 h at 1.2 m/s,
// 50 Hz), with the tracker's reference arc length per sample as furrow-agent reports it, and
// without it as rows stored before it was reported.
//
// Run: furrow_bench --benchmark_filter=MetricsFromTrack
// Goal: under 2 s for 1 million samples.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <optional>
#include <vector>

#include "engine/field_generators.h"
#include "engine/metrics.h"
#include "engine/planner.h"
#include "engine/simulation.h"
#include "engine/tracker.h"

namespace furrow {
namespace {

struct LongRun {
  Mission mission;
  std::vector<TrackedPose> track;
};

const LongRun& FarmRun() {
  static const LongRun run = [] {
    PlanParams params = testing::DrillParams();
    params.robot.cruise_speed_mps = 1.2;  // over a million samples at 50 Hz
    LongRun r{*Plan(testing::FarmField(), params), {}};
    SimulationConfig config = ConfigForRobot(SimulationConfig{}, params.robot);
    config.controller = *ParseController("tuned-law+ff-pi");
    const SimulationResult simulated = *Simulate(r.mission, config);
    r.track.reserve(simulated.samples.size());
    for (const SimSample& s : simulated.samples) {
      r.track.push_back({s.t_s, s.pose, s.speed_mps, s.ref_s_m});
    }
    return r;
  }();
  return run;
}

// range(0): samples; range(1): 1 with the reference arc length, 0 without.
void BM_MetricsFromTrack(benchmark::State& state) {
  const LongRun& run = FarmRun();
  const size_t samples = std::min(static_cast<size_t>(state.range(0)), run.track.size());
  std::vector<TrackedPose> track(run.track.begin(), run.track.begin() + samples);
  if (state.range(1) == 0) {
    for (TrackedPose& p : track) p.path_s_m = std::nullopt;
  }
  for (auto _ : state) {
    const RunMetrics metrics = MetricsFromTrack(run.mission, track);
    benchmark::DoNotOptimize(metrics.lateral.rms);
    state.counters["lateral_rms_m"] = metrics.lateral.rms;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * samples));
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_MetricsFromTrack)
    ->ArgsProduct({{8000, 30000, 200000, 1000000}, {1, 0}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace furrow
