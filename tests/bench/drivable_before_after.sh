#!/usr/bin/env bash
# The paper field's mission before and after: for each BUILD_DIR (a build of some commit, e.g.
# one of main before the drivable-missions work and one of this tree), plans
# deploy/examples/paper-field.json with that build's furrow (its default robot: the paper's car),
# drives it with `furrow simulate --plant bicycle --controller tuned-law+ff-pi` and measures the
# planned and the tracked body with GEOS, independently of the engine (body_area_check, from
# CHECK_BUILD_DIR, default this tree's build/).
#
#   tests/bench/drivable_before_after.sh BUILD_DIR...
#
# Prints one row per build: the planned body's area outside the free area (over the boundary or
# into obstacles) and inside obstacles (m²) and its closest approach to a wall (m, negative: how
# deep it reaches beyond one); the same for the tracked body; the run's largest lateral
# excursion (m), the planned path length (m) and the run time (s). Nothing leaves this machine.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
[ $# -ge 1 ] || { echo "usage: drivable_before_after.sh BUILD_DIR..." >&2; exit 2; }
check="${CHECK_BUILD_DIR:-$root/build}/tests/body_area_check"
[ -x "$check" ] || { echo "drivable_before_after: $check not built (target body_area_check)" >&2; exit 2; }
field="$root/deploy/examples/paper-field.json"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

printf '%-28s ' build
"$check" --header
for build in "$@"; do
  furrow="$build/api/furrow"
  [ -x "$furrow" ] || { echo "drivable_before_after: $furrow not built" >&2; exit 2; }
  "$furrow" plan "$field" --out "$work/mission.json" > /dev/null
  "$furrow" simulate "$work/mission.json" --plant bicycle --controller tuned-law+ff-pi \
    --csv "$work/run.csv" > /dev/null
  printf '%-28s ' "$(basename "$(cd "$build/.." && pwd)")/$(basename "$build")"
  "$check" "$work/mission.json" "$work/run.csv"
done
