#!/usr/bin/env bash
# What the curvature-bounded joins change on a field's mission: plans FIELD for a robot that
# turns on the spot (kinematics "differential": the mission as the planner made it before the
# joins, corners and all) and for the default car, and tracks each with the car-like plant.
#
#   tests/bench/joins_bench.sh [BUILD_DIR] [FIELD=deploy/examples/paper-field.json]
#
# Prints per kinematics: the stops inside the mission (samples where the speed profile comes to
# rest, the ends excluded), path length, planned duration, coverage, planning time, and from
# `furrow simulate --plant bicycle --controller tuned-law+ff-pi` the lateral error (max, p95)
# and the run time. Nothing leaves this machine; no furrowd is needed.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
field="${2:-$root/deploy/examples/paper-field.json}"
furrow="$build/api/furrow"
[ -x "$furrow" ] || { echo "joins_bench: $furrow not built" >&2; exit 2; }
command -v python3 >/dev/null || { echo "joins_bench: python3 missing" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

printf '%-13s %6s %9s %11s %9s %9s %12s %12s %10s\n' kinematics stops length_m duration_s \
  coverage plan_ms lat_max_m lat_p95_m run_s
for kinematics in differential car; do
  printf '{"kinematics": "%s"}\n' "$kinematics" > "$work/robot.json"
  "$furrow" plan "$field" --robot "$work/robot.json" --out "$work/$kinematics.json" > /dev/null
  "$furrow" simulate "$work/$kinematics.json" --plant bicycle --controller tuned-law+ff-pi \
    --json > "$work/$kinematics-sim.json"
  python3 - "$kinematics" "$work/$kinematics.json" "$work/$kinematics-sim.json" <<'PY'
import json, sys
name, mission_file, sim_file = sys.argv[1:]
m = json.load(open(mission_file))
sim = json.load(open(sim_file))
speeds = m["speeds_mps"]
stops = sum(1 for v in speeds[1:-1] if v == 0)
s = m["stats"]
print("%-13s %6d %9.1f %11.1f %8.2f%% %9.1f %12.3f %12.3f %10.1f" % (
    name, stops, s["path_length_m"], s["planned_duration_s"], 100 * s["coverage_ratio"],
    s["planning_ms"], sim["lateral_m"]["max"], sim["lateral_m"]["p95"], sim["run_time_s"]))
PY
done
