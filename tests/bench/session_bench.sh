#!/usr/bin/env bash
# What a browser session costs per request: GET /v1/fields with the bearer token (its role is
# cached in memory) against the same request with the furrow_session cookie (one indexed SQLite
# read per request: the session, joined with its token), and the sign-in itself.
#
#   tests/bench/session_bench.sh [BUILD_DIR] [DURATION_S]
#
# Prints requests/s, p50 and p99 of each (wrk -t1 -c8) and the mean time of a sign-in next to
# that of a bare GET /healthz (both one curl process each).
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" wrk curl python3
duration_s="${2:-5}"

bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log" --log-level warn

sign_in() {
  curl -fsS -o /dev/null -D - -H 'Sec-Fetch-Site: same-origin' \
    --data-urlencode "token=$token" "$api/login" |
    sed -n 's/^[Ss]et-[Cc]ookie: \(furrow_session=[^;]*\).*/\1/p'
}
cookie="$(sign_in)"
[ -n "$cookie" ] || { echo "session_bench: the sign-in set no cookie" >&2; exit 1; }

run_wrk() {
  wrk -t1 -c8 -d"${duration_s}s" --latency "$@" | bench_wrk_figures
}

echo "GET /v1/fields, wrk -t1 -c8 -d${duration_s}s; $(nproc) cores, load $(bench_load)"
printf '%-22s %12s %10s %10s %8s\n' "credential" "requests/s" "p50" "p99" "non-2xx"
read -r rps p50 p99 bad < <(run_wrk "${auth[@]}" "$api/v1/fields")
printf '%-22s %12s %10s %10s %8s\n' "bearer token" "$rps" "$p50" "$p99" "$bad"
read -r rps p50 p99 bad < <(run_wrk -H "Cookie: $cookie" "$api/v1/fields")
printf '%-22s %12s %10s %10s %8s\n' "session cookie" "$rps" "$p50" "$p99" "$bad"

# A curl process per request costs milliseconds of its own: its GET /healthz is the baseline.
mean_ms() {
  local count="$1" start_ns end_ns
  shift
  start_ns="$(date +%s%N)"
  for _ in $(seq "$count"); do "$@" >/dev/null; done
  end_ns="$(date +%s%N)"
  python3 -c "print('%.2f' % (($end_ns - $start_ns) / 1e6 / $count))"
}
runs=200
echo "one curl each, mean of $runs:"
echo "  GET /healthz (baseline)  $(mean_ms "$runs" curl -fsS "$api/healthz") ms"
echo "  POST /login (sign-in)    $(mean_ms "$runs" sign_in) ms"
