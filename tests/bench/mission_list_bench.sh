#!/usr/bin/env bash
# What the mission list costs with a big mission in it: its items carry the mission document's
# field_name, params and stats, read out of the stored document (path samples skipped, not
# built). Plans the farm field (deploy/examples/farm-field.geojson, 6.9 ha) with a tool of
# TOOL_M metres, then times GET /v1/missions (the list: one item) against GET /v1/missions/{id}
# (the stored document as it is, no parsing) with one curl each.
#
#   tests/bench/mission_list_bench.sh [BUILD_DIR] [TOOL_M] [RUNS]
#
# Prints the document's size and the median and max time of each request over RUNS (default 5).
# The request has no name, so that a build from before mission names runs it the same way.
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" curl python3
tool_m="${2:-3}"
runs="${3:-5}"

bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log" --log-level warn
field_id="$(curl -fsS "${auth[@]}" -H 'Content-Type: application/geo+json' \
  --data-binary @"$root/deploy/examples/farm-field.geojson" "$api/v1/fields" | bench_json id)"
mission_id="$(curl -fsS --max-time 600 "${auth[@]}" -H 'Content-Type: application/json' \
  -d "{\"field_id\": $field_id, \"swath_width_m\": $tool_m}" \
  "$api/v1/missions" -o "$work/mission.json" -w '%{http_code}' >/dev/null &&
  bench_json id <"$work/mission.json")"

# Median and max of RUNS curl times (s) of one URL.
times() {
  local _
  for _ in $(seq "$runs"); do
    curl -fsS "${auth[@]}" -o /dev/null -w '%{time_total}\n' "$1"
  done | python3 -c 'import statistics,sys; t=[float(x) for x in sys.stdin]; print("%.3f s median, %.3f s max" % (statistics.median(t), max(t)))'
}

echo "farm field, ${tool_m} m tool: mission document $(stat -c %s "$work/mission.json") bytes;" \
  "$(nproc) cores, load $(bench_load); $runs runs each"
echo "  GET /v1/missions           $(times "$api/v1/missions")"
echo "  GET /v1/missions/$mission_id          $(times "$api/v1/missions/$mission_id")"
