// The body invariant, measured: how close the robot's whole body (robot.Outline(), around its
// reference point) comes to the walls on the planned missions of the paper field and
// of the 200 property-test fields (tests/engine/planner_test.cc), and, with --simulate, on the
// runs the bicycle plant and the agent's default controller drive along them.
//
// Run: build/tests/body_invariant_bench [--simulate] [--fields N]
// Prints per case the planned body's minimum clearance, the fields whose body + margin leaves
// the free area and the area outside; with --simulate the tracked body's, the share of completed
// runs and the lateral errors against the acceptance (max <= 10 cm, RMS <= 2 cm straights and
// <= 5 cm turns).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "engine/body_clearance.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/metrics.h"
#include "engine/planner.h"
#include "engine/simulation.h"

namespace furrow {
namespace {

struct Tally {
  int missions = 0, refused = 0, planned_outside = 0;
  double planned_min_m = 1e9, planned_area_m2 = 0;
  int runs = 0, completed = 0, tracked_outside = 0, error_ok = 0;
  double tracked_min_m = 1e9, tracked_area_m2 = 0, max_lateral_m = 0, rms_straights_m = 0,
         rms_turns_m = 0;
};

constexpr const char* kController = "tuned-law+ff-pi";  // furrow-agent's default

void Measure(const Field& field, const PlanParams& params, bool simulate, Tally* tally,
             const char* label) {
  const StatusOr<Mission> mission = Plan(field, params);
  if (!mission.ok()) {
    ++tally->refused;
    std::printf("%s: refused: %s\n", label, mission.status().ToString().c_str());
    return;
  }
  ++tally->missions;
  const MultiPolygon free = ValidateField(field)->free_space;
  const Ring body = params.robot.Outline();
  const BodyClearance planned = MeasureBodyClearance(free, body, mission->segments);
  tally->planned_min_m = std::min(tally->planned_min_m, planned.min_clearance_m);
  tally->planned_area_m2 += planned.area_outside_m2;
  if (!planned.Holds(RobotParams{}.clearance_m)) {
    ++tally->planned_outside;
    std::printf(
        "%s: planned body %.3f m from a wall at (%.2f, %.2f), segment %d (%s), %.3f m2 "
        "outside\n",
        label, planned.min_clearance_m, planned.where.x(), planned.where.y(), planned.segment,
        SegmentTypeName(mission->segments[planned.segment].type), planned.area_outside_m2);
  }
  if (!simulate) return;
  SimulationConfig config;
  config.controller = *ParseController(kController);
  config.plant.kind = PlantKind::kBicycle;
  config.seed = 1;
  const StatusOr<SimulationResult> run = Simulate(*mission, config);
  if (!run.ok()) return;
  ++tally->runs;
  const RunMetrics m = ComputeMetrics(*mission, *run);
  const BodyClearance tracked = MeasureBodyClearance(free, body, BodyPosesOfRun(*run));
  tally->completed += run->outcome == RunOutcome::kReachedEnd;
  tally->tracked_outside += tracked.min_clearance_m < 0;
  tally->tracked_min_m = std::min(tally->tracked_min_m, tracked.min_clearance_m);
  tally->tracked_area_m2 += tracked.area_outside_m2;
  tally->max_lateral_m = std::max(tally->max_lateral_m, m.lateral.max);
  tally->rms_straights_m = std::max(tally->rms_straights_m, m.lateral_straights.rms);
  tally->rms_turns_m = std::max(tally->rms_turns_m, m.lateral_turns.rms);
  tally->error_ok +=
      m.lateral.max <= 0.10 && m.lateral_straights.rms <= 0.02 && m.lateral_turns.rms <= 0.05;
  std::printf(
      "%s: %s, tracked body %.3f m (t %.1f s, at %.2f, %.2f), %.3f m2 outside, lateral "
      "max %.3f m, RMS straights %.3f m, turns %.3f m\n",
      label, RunOutcomeName(run->outcome), tracked.min_clearance_m, tracked.t_s, tracked.where.x(),
      tracked.where.y(), tracked.area_outside_m2, m.lateral.max, m.lateral_straights.rms,
      m.lateral_turns.rms);
}

void Print(const char* name, const Tally& t, bool simulate) {
  std::printf(
      "== %s: %d missions (%d refused); planned body + %.2f m margin outside on %d; "
      "min planned clearance %.3f m; planned area outside %.3f m2\n",
      name, t.missions, t.refused, RobotParams{}.clearance_m, t.planned_outside, t.planned_min_m,
      t.planned_area_m2);
  if (!simulate) return;
  std::printf(
      "== %s, bicycle + %s: %d runs, %d completed, tracked body outside on %d, min "
      "tracked clearance %.3f m, area outside %.3f m2; worst lateral max %.3f m, worst "
      "RMS straights %.3f m, turns %.3f m; %d runs within the error targets\n",
      name, kController, t.runs, t.completed, t.tracked_outside, t.tracked_min_m, t.tracked_area_m2,
      t.max_lateral_m, t.rms_straights_m, t.rms_turns_m, t.error_ok);
}

}  // namespace
}  // namespace furrow

int main(int argc, char** argv) {
  using namespace furrow;
  bool simulate = false;
  int fields = 200;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--simulate") == 0) simulate = true;
    if (std::strcmp(argv[i], "--fields") == 0 && i + 1 < argc) fields = std::atoi(argv[++i]);
  }
  Tally paper;
  Measure(testing::PaperField(), PlanParams{}, simulate, &paper, "paper");
  Print("paper field", paper, simulate);

  // The property test's fields and parameters, drawn in the same order.
  std::mt19937_64 rng(2026);
  Tally property;
  for (int trial = 0; trial < fields; ++trial) {
    const Field field = testing::RandomSmallField(rng);
    const PlanParams p = testing::PropertyParams(rng, trial);
    Measure(field, p, simulate, &property, ("field " + std::to_string(trial)).c_str());
  }
  Print("property fields", property, simulate);
  return 0;
}
