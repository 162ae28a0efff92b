// The turning-radius sweep: Plan() on the paper field and on the farm field (a pond and a pole),
// with the default robot (the paper's car) and with the 3 m drill, at each minimum turning
// radius of kSweepRadiiM (tests/engine/radius_sweep.h). Each plan either returns a mission or is
// refused; a refusal is meant to take milliseconds (target 100 ms), a plan any time.
//
// The test's cases and, beyond them, the drill on the paper field.
//
// Run: build/tests/radius_sweep_bench [--runs N]
// Prints one line per (field, robot, radius): planned or refused, the planning time (median of
// N runs, default 3; ms), the growth of the process's peak resident memory during the first run
// (MB), and for a mission its path length, turns, workable coverage and minimum body clearance,
// for a refusal its code, location and message. Then the drill on the farm field at 3 m: the
// seeded share of the free and the workable area, the share seeded twice, length and turns.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "engine/radius_sweep.h"
#include "engine/workable_coverage.h"

namespace furrow {
namespace {

double PeakResidentMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in kB on Linux
}

struct Timed {
  StatusOr<Mission> mission = Status::Internal("not run");
  double median_ms = 0;
  double peak_growth_mb = 0;
};

Timed PlanTimed(const Field& field, const PlanParams& params, int runs) {
  Timed timed;
  std::vector<double> ms;
  for (int run = 0; run < runs; ++run) {
    const double peak_before_mb = PeakResidentMb();
    const auto start = std::chrono::steady_clock::now();
    StatusOr<Mission> m = Plan(field, params);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
    if (run == 0) {
      timed.peak_growth_mb = PeakResidentMb() - peak_before_mb;
      timed.mission = std::move(m);
    }
  }
  std::sort(ms.begin(), ms.end());
  timed.median_ms = ms[ms.size() / 2];
  return timed;
}

std::string Where(const Status& status) {
  const ErrorLocation* at = status.location();
  if (at == nullptr) return "no location";
  return at->part == ErrorLocation::Part::kParameter ? at->name : "a field or segment location";
}

void PrintCase(const testing::SweepCase& c, double radius_m, int runs) {
  const PlanParams params = c.ParamsAt(radius_m);
  const Timed t = PlanTimed(c.field, params, runs);
  std::printf("%-6s %-5s r %-8g ", c.field.name.c_str(), c.robot_name, radius_m);
  if (!t.mission.ok()) {
    const Status& s = t.mission.status();
    std::printf("refused %8.1f ms %+7.1f MB%s  %s at %s: %s\n", t.median_ms, t.peak_growth_mb,
                t.median_ms > 100 ? " (OVER 100 ms)" : "", StatusCodeName(s.code()),
                Where(s).c_str(), s.message().c_str());
    return;
  }
  const Mission& m = *t.mission;
  std::printf(
      "planned %8.1f ms %+7.1f MB  length %.1f m, %d turns, workable coverage %.2f %%, "
      "body clearance %.3f m\n",
      t.median_ms, t.peak_growth_mb, m.stats.path_length_m, m.stats.turns,
      100 * testing::WorkableCoverage(c.field, m), m.stats.min_clearance_m);
}

void PrintDrill() {
  PlanParams params = testing::DrillParams();
  params.robot.min_turn_radius_m = 3;
  const Field field = testing::FarmField();
  const StatusOr<Mission> m = Plan(field, params);
  if (!m.ok()) {
    std::printf("farm drill, 3 m radius: refused: %s\n", m.status().ToString().c_str());
    return;
  }
  const CoverageReport seeded = testing::SeededCoverage(field, *m);
  std::printf(
      "farm drill, 3 m tool, 3 m radius: seeded %.2f %% of the free area, %.2f %% of the "
      "workable area, seeded twice %.2f %% (target 5 %%), path %.1f m, %d turns\n",
      100 * seeded.coverage_ratio, 100 * testing::WorkableCoverage(field, *m),
      100 * seeded.overlap_ratio, m->stats.path_length_m, m->stats.turns);
}

}  // namespace
}  // namespace furrow

int main(int argc, char** argv) {
  using namespace furrow;
  int runs = 3;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
  }
  std::vector<testing::SweepCase> cases = testing::SweepCases();
  cases.push_back({testing::PaperField(), "drill", testing::DrillParams()});
  for (const testing::SweepCase& c : cases) {
    for (double radius_m : testing::kSweepRadiiM) PrintCase(c, radius_m, runs);
  }
  PrintDrill();
  return 0;
}
