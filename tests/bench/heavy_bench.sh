#!/usr/bin/env bash
# Latency of /healthz and a small GET while heavy requests (planning) keep furrowd's worker pool
# busy, on loopback.
#
#   tests/bench/heavy_bench.sh [BUILD_DIR] [DURATION_S=10] [HEAVY=8]
#
# Starts furrowd (temporary data dir, default --threads, --worker-threads, --heavy-queue and
# --heavy-per-token), posts the paper field and a 400 m square with 64 obstacles (planning it at
# 0.3 m swaths takes seconds). Runs `wrk -t1 -c4 -dDURATION_S --latency` on GET /healthz and on
# GET /v1/fields/{id} (the paper field, 1 KB), then a probe asking every 10 ms on one kept-alive
# connection for DURATION_S, first alone, then while HEAVY clients (two operator tokens, HEAVY/2
# each) each keep one plan of the square in flight, posting the next when one is answered.
# Prints requests/s, p50 and p99 of each wrk run, p50, p99 and max of each probe, the pool's
# gauges, the plans' answers by status, and the load average. Everything stops by itself; nothing leaves 127.0.0.1.
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" wrk curl python3
duration_s="${2:-10}"
heavy="${3:-8}"

bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log" \
  --log-level "${FURROW_BENCH_LOG_LEVEL:-warn}"
bench_plan_paper_mission

new_operator_token() {
  curl -fsS "${auth[@]}" -H 'Content-Type: application/json' -d '{"role":"operator"}' \
    "$api/v1/tokens" | bench_json token
}
tokens=("$(new_operator_token)" "$(new_operator_token)")

python3 - >"$work/square.json" <<'EOF'
import json
obstacles = [[[20 + 47 * i, 20 + 47 * j], [24 + 47 * i, 20 + 47 * j], [24 + 47 * i, 23 + 47 * j],
              [20 + 47 * i, 23 + 47 * j]] for i in range(8) for j in range(8)]
print(json.dumps({"name": "square-400m", "boundary": [[0, 0], [400, 0], [400, 400], [0, 400]],
                  "obstacles": obstacles}))
EOF
square_id="$(curl -fsS "${auth[@]}" -H 'Content-Type: application/json' \
  --data-binary @"$work/square.json" "$api/v1/fields" | bench_json id)"

# One client: plans the square again and again, logging each answer's status.
plan_forever() {
  local token="$1" log="$2"
  while true; do
    curl -s -o /dev/null -w '%{http_code}\n' -H "Authorization: Bearer $token" \
      -H 'Content-Type: application/json' -d "{\"field_id\": $square_id, \"order\": \"paper\"}" \
      "$api/v1/missions" >>"$log" || true
  done
}

run_wrk() {  # TARGET
  wrk -t1 -c4 -d"${duration_s}s" --latency "${auth[@]}" "$api$1" | bench_wrk_figures
}

# A client that asks every 10 ms on one kept-alive connection (a monitor, a dashboard), for
# DURATION_S: prints "P50 P99 MAX".
run_probe() {  # TARGET
  python3 - "${api#http://}" "$token" "$1" "$duration_s" <<'PY'
import http.client, sys, time
host, token, target, duration_s = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
conn = http.client.HTTPConnection(host, timeout=30)
times_ms = []
end = time.monotonic() + duration_s
while time.monotonic() < end:
    start = time.monotonic()
    conn.request("GET", target, headers={"Authorization": "Bearer " + token})
    response = conn.getresponse()
    response.read()
    assert response.status == 200, response.status
    times_ms.append((time.monotonic() - start) * 1000)
    time.sleep(max(0.0, 0.01 - (time.monotonic() - start)))
times_ms.sort()
pick = lambda q: times_ms[min(len(times_ms) - 1, int(q * len(times_ms)))]
print("%.2fms %.2fms %.2fms" % (pick(0.5), pick(0.99), times_ms[-1]))
PY
}

echo "furrowd, $(nproc) cores, load $(bench_load); wrk -t1 -c4 -d${duration_s}s, a probe every 10 ms; $heavy heavy clients"
declare -A quiet loaded quiet_probe loaded_probe
for target in /healthz "/v1/fields/$field_id"; do
  quiet[$target]="$(run_wrk "$target")"
  quiet_probe[$target]="$(run_probe "$target")"
done
for i in $(seq "$heavy"); do
  plan_forever "${tokens[$((i % 2))]}" "$work/plans.log" &
  bench_pids+=("$!")  # the heavy clients, stopped on exit
done
sleep 2  # every client's first plan is in
for target in /healthz "/v1/fields/$field_id"; do
  loaded[$target]="$(run_wrk "$target")"
  loaded_probe[$target]="$(run_probe "$target")"
done
running="$(curl -fsS "${auth[@]}" "$api/metrics" | grep '^furrow_heavy_requests' | tr '\n' ' ')"
load_after="$(bench_load)"

row='%-20s %12s %10s %10s %14s %10s %10s\n'
# shellcheck disable=SC2059  # one format for the header and the rows
printf "$row" target "quiet req/s" p50 p99 "loaded req/s" p50 p99
for target in /healthz "/v1/fields/$field_id"; do
  bench_compare_row "$row" "$target" loaded "${quiet[$target]}" "${loaded[$target]}"
done
printf '%-20s %30s %30s\n' "probe every 10 ms" "quiet p50 p99 max" "loaded p50 p99 max"
for target in /healthz "/v1/fields/$field_id"; do
  printf '%-20s %30s %30s\n' "$target" "${quiet_probe[$target]}" "${loaded_probe[$target]}"
done
echo "pool at the end of the loaded runs: $running"
echo "plans answered, by status: $(sort "$work/plans.log" | uniq -c | tr -s ' \n' ' ')"
echo "load average at the end: $load_after"
