// Tracking-engine benchmarks: one control step per controller, the plant's steps per second,
// and a whole simulated paper mission at 50 Hz.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "engine/metrics.h"
#include "engine/path.h"
#include "engine/planner.h"
#include "engine/simulation.h"

namespace furrow {
namespace {

const std::vector<PathSample>& BenchPath() {
  static const std::vector<PathSample> path =
      SamplePath({Segment::Line(SegmentType::kSwath, 1, Vec2(0, 0), Vec2(6, 0)),
                  Segment::Arc(SegmentType::kTurn, 1, Vec2(6, 0.15), 0.15, -M_PI / 2, M_PI),
                  Segment::Line(SegmentType::kSwath, 1, Vec2(6, 0.3), Vec2(0, 0.3))},
                 RobotParams{}, 0.1);
  return path;
}

// One control period of path controller + both inner loops, as the simulation runs it.
void BM_ControlStep(benchmark::State& state, const char* name) {
  SimulationConfig config;
  config.controller = *ParseController(name);
  const PathCursor cursor(BenchPath());
  std::unique_ptr<PathController> controller = MakePathController(config);
  std::unique_ptr<VelocityLoop> drive = MakeVelocityLoop(config);
  std::unique_ptr<VelocityLoop> steer = MakeVelocityLoop(config);
  int index = 0, k = 0;
  for (auto _ : state) {
    const double x = 0.012 * (k++ % 400);
    Measurement m{{x, 0.02 * std::sin(x), 0.01}, 0.6, 0.01};
    PathPoint ref = cursor.Project(m.pose.position(), index, 0, 0.5);
    index = ref.index % 40;
    ControlReference control_ref{ref, 0.6, 0.6 * ref.curvature_1pm, 6.0, &cursor};
    const ControlOutput out = controller->Compute(m, control_ref);
    double u = out.command.speed_mps;
    if (drive) {
      u = drive->Update((out.command.speed_mps - m.speed_mps) / 3) +
          steer->Update((out.command.angular_speed_radps - m.angular_speed_radps) / 2);
    }
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK_CAPTURE(BM_ControlStep, ideal, "ideal");
BENCHMARK_CAPTURE(BM_ControlStep, pid, "pid");
BENCHMARK_CAPTURE(BM_ControlStep, improved_pid, "improved-pid");
BENCHMARK_CAPTURE(BM_ControlStep, improved_pid_filtered, "improved-pid-filtered");
BENCHMARK_CAPTURE(BM_ControlStep, pure_pursuit, "pure-pursuit");
BENCHMARK_CAPTURE(BM_ControlStep, stanley, "stanley");
BENCHMARK_CAPTURE(BM_ControlStep, tuned_law_ff_pi, "tuned-law+ff-pi");

void BM_PlantStep(benchmark::State& state) {
  PlantParams params;
  params.kind = state.range(0) ? PlantKind::kBicycle : PlantKind::kUnicycle;
  Plant plant = *Plant::Create(params, Pose2D{}, 0.02, 4);
  NormalRng rng(1);
  int k = 0;
  for (auto _ : state) {
    plant.Step({0.2, 0.3 * std::sin(0.01 * k++)});
    benchmark::DoNotOptimize(plant.Measure(SensorParams{}, rng));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlantStep)->Arg(0)->Arg(1);

// The paper's field as in deploy/examples/paper-field.json, planned once.
const Mission& PaperMission() {
  static const Mission mission = [] {
    Field field;
    field.name = "paper-field";
    field.boundary = {{0, 0}, {24, 0}, {24, 15}, {0, 15}};
    field.obstacles = {{{6, 3}, {9, 3}, {9, 9}, {6, 9}},
                       {{0, 13.5}, {6, 13.5}, {6, 15}, {0, 15}},
                       {{6, 9}, {12, 9}, {12, 15}, {6, 15}}};
    return *Plan(field, PlanParams{});
  }();
  return mission;
}

// A whole paper mission at 50 Hz (closed loop, recording every sample, plus the metrics).
void BM_SimulatePaperMission(benchmark::State& state, const char* name) {
  const Mission& mission = PaperMission();
  SimulationConfig config;
  config.controller = *ParseController(name);
  config.plant.kind = PlantKind::kUnicycle;
  size_t steps = 0;
  for (auto _ : state) {
    const StatusOr<SimulationResult> run = Simulate(mission, config);
    const RunMetrics metrics = ComputeMetrics(mission, *run);
    steps += run->samples.size();
    benchmark::DoNotOptimize(metrics.lateral.rms);
    state.counters["sim_minutes"] = run->run_time_s / 60;
  }
  state.SetItemsProcessed(static_cast<int64_t>(steps));
  state.counters["planned_m"] = mission.path.back().s_m;
}
BENCHMARK_CAPTURE(BM_SimulatePaperMission, pid, "pid")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulatePaperMission, improved_pid_filtered, "improved-pid-filtered")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulatePaperMission, ideal, "ideal")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulatePaperMission, tuned_law_ff_pi, "tuned-law+ff-pi")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace furrow
