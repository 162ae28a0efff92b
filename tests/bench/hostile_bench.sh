#!/usr/bin/env bash
# Latency of a well-behaved client while hostile clients attack furrowd, on loopback.
#
#   tests/bench/hostile_bench.sh [BUILD_DIR] [DURATION_S=10] [CONNECTIONS="1 4 16 64"]
#
# Starts furrowd (temporary data dir, --threads $(nproc), default limits and timeouts but
# --max-connections-per-address 1024, as every client is on 127.0.0.1) and plans
# the paper field's mission (order paper, 260 KB of JSON). For each connection count, runs
# `wrk -t2 -cN -dDURATION_S --latency` (-t1 for one connection) on GET /v1/missions/{id}, first alone, then while
# tests/bench/hostile_load.py (started anew for each run) keeps 500 idle connections, 50
# slowloris clients, oversized headers, pipelined garbage and never-reading clients going.
# Prints requests/s, p50 and p99 of both, the hostile clients' counts per run (each got its
# documented answer unless "unexpected" > 0), and the load average. Everything stops by itself;
# nothing leaves 127.0.0.1.
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" wrk curl python3
duration_s="${2:-10}"
read -r -a connections <<<"${3:-1 4 16 64}"

bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log" --threads "$(nproc)" \
  --max-connections-per-address 1024 --log-level "${FURROW_BENCH_LOG_LEVEL:-warn}"
bench_plan_paper_mission
port="${api##*:}"

run_wrk() {  # CONNECTIONS; wrk needs a connection per thread
  wrk -t"$(($1 < 2 ? $1 : 2))" -c"$1" -d"${duration_s}s" --latency "${auth[@]}" \
    "$api/v1/missions/$mission_id" | bench_wrk_figures
}

echo "furrowd GET /v1/missions/$mission_id; wrk -t2 -d${duration_s}s; $(nproc) cores; load $(bench_load)"
# Quiet and hostile runs alternate, so that a change in the machine's load hits both alike.
declare -A quiet hostile
for c in "${connections[@]}"; do
  quiet[$c]="$(run_wrk "$c")"
  # Runs 3 s before wrk (the idle and slowloris connections open) and 3 s after it.
  python3 "$root/tests/bench/hostile_load.py" --port "$port" --token "$token" \
    --mission "$mission_id" --duration-s "$((duration_s + 6))" >>"$work/hostile.json" &
  hostile_pid=$!
  bench_pids=("$hostile_pid")  # stopped on exit while it runs
  sleep 3
  hostile[$c]="$(run_wrk "$c")"
  wait "$hostile_pid" || true
  bench_pids=()
done
load_after="$(bench_load)"

row='%-12s %12s %10s %10s %12s %10s %10s\n'
# shellcheck disable=SC2059  # one format for the header and the rows
printf "$row" connections "quiet req/s" "p50" "p99" "hostile req/s" "p50" "p99"
for c in "${connections[@]}"; do
  bench_compare_row "$row" "$c" hostile "${quiet[$c]}" "${hostile[$c]}"
done
echo "hostile clients, per run:"
sed 's/^/  /' "$work/hostile.json"
echo "load average at the end: $load_after; furrowd 5xx logged: $(grep -c '"status":5' "$work/furrowd.log" || true)"
