#!/usr/bin/env bash
# Soak: furrowd with 10 simulated robots running missions while wrk drives mixed reads and
# writes, then checks for 5xx, lost telemetry and memory growth. Loopback only; bounded.
#
#   tests/bench/soak.sh [BUILD_DIR] [DURATION_S=300]
#
# Starts furrowd on 127.0.0.1 (temporary data dir, --log-level warn) and FURROW_SOAK_ROBOTS (10)
# `furrow-agent --backend sim --time-scale FURROW_SOAK_TIME_SCALE (20)` robots, all on the
# loopback DDS profile and a DDS domain of this run's own (201-232, held by an flock on
# /tmp/furrow-dds-domain-ID.lock like the tests' 1-200). Posts a 20 m x 10 m field whose
# missions (1 m swath) take about 25 s at that scale. For DURATION_S:
#  - tests/bench/soak_fleet.py keeps every robot busy: a robot that is idle gets a new mission
#    planned (POST /v1/missions with an Idempotency-Key) and dispatched;
#  - wrk -t2 -c FURROW_SOAK_CONNECTIONS (16) --timeout 10s runs tests/bench/soak_mixed.lua:
#    GET missions, fields, telemetry, report, robots; POST fields and missions with
#    Idempotency-Keys (every second one a replay);
#  - furrowd's VmRSS is sampled every 5 s.
# Then it lets the missions in flight end and checks, exit 1 if one fails:
#  - zero 5xx answers (counted by status in the Lua script across wrk's threads) and no request
#    without an answer (wrk's socket errors and timeouts);
#  - zero lost telemetry: for every mission an agent logged as ended with N samples, furrowd
#    stored seq 0..N-1 exactly once; every dispatched mission completed;
#  - furrowd's RSS at the end of the load within 10 % of its value after the warm-up
#    (DURATION_S / 5, at least 10 s, after wrk starts); each of the two is the median of three
#    samples.
# It prints wrk's request rate and p50/p90/p99 latency, the RSS series and the load average.
# Every child is stopped on exit (trap). FURROW_SOAK_KEEP=1 keeps the work dir (logs, data).
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" wrk curl python3 flock
duration_s="${2:-300}"
robots="${FURROW_SOAK_ROBOTS:-10}"
time_scale="${FURROW_SOAK_TIME_SCALE:-20}"
connections="${FURROW_SOAK_CONNECTIONS:-16}"
agent="$build/dds/agent/furrow-agent"
[ -x "$agent" ] || { echo "soak: $agent not built" >&2; exit 2; }
bench_keep_work="${FURROW_SOAK_KEEP:-0}"
trap 'exit 130' INT TERM

domain=""
for candidate in $(seq 201 232); do
  exec {lock_fd}>"/tmp/furrow-dds-domain-$candidate.lock"
  if flock -n "$lock_fd"; then domain="$candidate"; break; fi
  exec {lock_fd}>&-
done
[ -n "$domain" ] || { echo "soak: DDS domains 201-232 are all in use" >&2; exit 1; }

echo "soak: ${duration_s}s, $robots robots (sim, ${time_scale}x), wrk -t2 -c$connections," \
  "DDS domain $domain (loopback); $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log" --domain "$domain" \
  --log-level "${FURROW_BENCH_LOG_LEVEL:-warn}"
robot_ids=()
for i in $(seq "$robots"); do
  robot_ids+=("soak-$i")
  "$agent" --robot-id "soak-$i" --backend sim --time-scale "$time_scale" --domain "$domain" \
    --seed "$i" 2>"$work/agent-$i.log" &
  bench_pids+=("$!")
done

field_id="$(curl -fsS "${auth[@]}" -H 'Content-Type: application/json' \
  -d '{"name":"soak","boundary":[[0,0],[20,0],[20,10],[0,10]]}' "$api/v1/fields" | bench_json id)"
online=0
for _ in $(seq 300); do
  online="$(curl -fsS "${auth[@]}" "$api/v1/robots" |
    python3 -c 'import json,sys; print(sum(r["status"] == "online" for r in json.load(sys.stdin)["robots"]))')"
  [ "$online" -ge "$robots" ] && break
  sleep 0.1
done
[ "$online" -ge "$robots" ] || { echo "soak: only $online of $robots robots came online" >&2; exit 1; }

robot_list="$(IFS=,; echo "${robot_ids[*]}")"
python3 "$root/tests/bench/soak_fleet.py" dispatch --api "$api" --token "$token" \
  --field-id "$field_id" --robots "$robot_list" --duration-s "$duration_s" \
  --out "$work/missions.json" >"$work/dispatch.out" 2>"$work/dispatch.err" &
dispatch_pid=$!
bench_pids+=("$dispatch_pid")
first_missions=""
for _ in $(seq 600); do
  first_missions="$(sed -n 's/^first-missions //p' "$work/dispatch.out")"
  [ -n "$first_missions" ] && break
  sleep 0.1
done
[ -n "$first_missions" ] || { echo "soak: no mission was dispatched" >&2; cat "$work/dispatch.err" >&2; exit 1; }

(
  while kill -0 "$furrowd_pid" 2>/dev/null; do
    echo "$(date +%s) $(bench_rss_kib "$furrowd_pid")"
    sleep 5
  done
) >"$work/rss.txt" &
bench_pids+=("$!")
wrk_start="$(date +%s)"
# shellcheck disable=SC2086  # the mission ids are separate arguments
wrk -t2 -c"$connections" -d"${duration_s}s" --timeout 10s -s "$root/tests/bench/soak_mixed.lua" \
  "$api" -- "$token" "$field_id" $first_missions >"$work/wrk.txt"
wrk_end="$(date +%s)"
load_end="$(cut -d' ' -f1-3 /proc/loadavg)"
echo "wrk done; waiting for the missions in flight to end"
wait "$dispatch_pid" || true

failed=0
check() {  # check OK|FAIL TEXT
  echo "  $1 $2"
  [ "$1" = OK ] || failed=1
}
echo
echo "HTTP (wrk, ${duration_s}s, mixed reads and writes):"
sed -n 's/^status /  status /p; s/^replayed /  idempotent replays /p' "$work/wrk.txt"
read -r _ _ p50_us _ p90_us _ p99_us _ max_us < <(grep '^latency_us' "$work/wrk.txt")
read -r _ requests _ _ _ rps _ _ e_connect _ e_read _ e_write _ e_timeout \
  < <(grep '^requests' "$work/wrk.txt")
ms() { awk -v us="$1" 'BEGIN {printf "%.2f", us / 1000}'; }
echo "  $requests requests, $rps req/s; latency p50 $(ms "$p50_us") ms, p90 $(ms "$p90_us") ms," \
  "p99 $(ms "$p99_us") ms, max $(ms "$max_us") ms"
server_errors="$(awk '$1 == "status" && $2 >= 500 {n += $3} END {print n + 0}' "$work/wrk.txt")"
socket_errors=$((e_connect + e_read + e_write + e_timeout))
if [ "$server_errors" = 0 ]; then check OK "zero 5xx"; else check FAIL "$server_errors answers were 5xx"; fi
if [ "$socket_errors" = 0 ]; then
  check OK "every request answered"
else
  check FAIL "socket errors: connect $e_connect, read $e_read, write $e_write, timeout $e_timeout"
fi
logged_5xx="$(grep -c '"level":"error"' "$work/furrowd.log" || true)"
[ "$logged_5xx" = 0 ] || check FAIL "furrowd logged $logged_5xx errors (first: $(grep -m1 '"level":"error"' "$work/furrowd.log"))"

echo
echo "Telemetry:"
if python3 "$root/tests/bench/soak_fleet.py" check --api "$api" --token "$token" \
  --missions "$work/missions.json" "$work"/agent-*.log | sed 's/^/  /'; then
  check OK "zero lost telemetry"
else
  check FAIL "telemetry lost or missions not completed"
fi
[ -s "$work/dispatch.err" ] && { echo "  dispatcher messages:"; sed 's/^/    /' "$work/dispatch.err" | head -20; }

echo
echo "Memory (furrowd VmRSS every 5 s):"
warmup_s=$((duration_s / 5 > 10 ? duration_s / 5 : 10))
python3 - "$work/rss.txt" "$wrk_start" "$wrk_end" "$warmup_s" <<'EOF' || failed=1
import sys
path, start, end, warmup = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
series = [(int(t), int(kb)) for t, kb in (line.split() for line in open(path)) if kb]
during = [(t, kb) for t, kb in series if start <= t <= end]
warm = [(t, kb) for t, kb in during if t >= start + warmup]
if len(warm) < 2:
    print("  FAIL too few RSS samples after the warm-up (%d)" % len(warm))
    sys.exit(1)
mb = lambda kb: kb / 1024
kbs = sorted(kb for _, kb in during)
print("  %d samples during the load: min %.1f MB, median %.1f MB, max %.1f MB" %
      (len(kbs), mb(kbs[0]), mb(kbs[len(kbs) // 2]), mb(kbs[-1])))
print("  series (MB): " + " ".join("%.0f" % mb(kb) for _, kb in during))
# Each point is the median of three samples: single samples jitter by a few MB.
median = lambda points: sorted(kb for _, kb in points)[len(points) // 2]
base, last = median(warm[:3]), median(during[-3:])
growth = (last - base) / base
print("  after warm-up (t+%d..%ds) %.1f MB, at the end (t+%d..%ds) %.1f MB: %+.1f %%" %
      (warm[0][0] - start, warm[:3][-1][0] - start, mb(base), during[-3][0] - start,
       during[-1][0] - start, mb(last), 100 * growth))
ok = growth < 0.10
print("  %s RSS growth under 10 %%" % ("OK" if ok else "FAIL"))
sys.exit(0 if ok else 1)
EOF

echo
echo "load average at the end of wrk: $load_end; now $(cut -d' ' -f1-3 /proc/loadavg)"
if [ "$failed" = 0 ]; then echo "soak: every check passed"; else echo "soak: FAILED"; fi
exit "$failed"
