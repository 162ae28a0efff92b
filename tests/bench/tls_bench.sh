#!/usr/bin/env bash
# furrowd's own HTTPS against its plain HTTP on loopback.
#
#   tests/bench/tls_bench.sh [BUILD_DIR] [DURATION_S] [NEW_CONNECTIONS]
#
# Makes a self-signed P-256 certificate, starts furrowd twice (plain, and with --tls-cert and
# --tls-key; temporary data dirs, 127.0.0.1, free ports) and prints for each: GET /healthz
# requests/s and p99 with wrk over 16 kept-alive connections for DURATION_S (10), and the median
# time to the first response byte of NEW_CONNECTIONS (200) curl requests, each on a new
# connection (TCP connect, the TLS handshake, the request). Everything stops by itself.
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" wrk curl openssl python3
duration_s="${2:-10}"
new_connections="${3:-200}"

openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 1 -subj /CN=bench \
  -addext subjectAltName=IP:127.0.0.1 -keyout "$work/key.pem" -out "$work/cert.pem" 2>/dev/null

# start NAME SCHEME [ARGS...]: starts furrowd, waits for /healthz; sets url.
start() {
  local name="$1" scheme="$2" port _
  shift 2
  port="$(bench_free_port)"
  "$furrowd" --listen "127.0.0.1:$port" --data-dir "$work/$name" --log-level warn "$@" \
    >/dev/null 2>"$work/$name.log" &
  bench_pids+=("$!")  # stopped on exit
  url="$scheme://127.0.0.1:$port"
  for _ in $(seq 100); do
    curl -fsS --cacert "$work/cert.pem" "$url/healthz" >/dev/null 2>&1 && return
    sleep 0.1
  done
  cat "$work/$name.log" >&2
  exit 1
}

# measure LABEL: the figures of the furrowd at $url.
measure() {
  local figures first_byte_ms
  figures="$(wrk -t1 -c16 -d"${duration_s}s" --latency "$url/healthz" | bench_wrk_figures)"
  first_byte_ms="$(for _ in $(seq "$new_connections"); do
    curl -fsS -o /dev/null --cacert "$work/cert.pem" -w '%{time_starttransfer}\n' "$url/healthz"
  done | sort -n | awk '{t[NR] = $1} END {printf "%.2f", t[int((NR + 1) / 2)] * 1000}')"
  read -r rps p50 p99 non_2xx <<<"$figures"
  printf '%-6s %12s %10s %10s %8s %22s\n' "$1" "$rps" "$p50" "$p99" "$non_2xx" "$first_byte_ms"
}

echo "load average before: $(bench_load)"
printf '%-6s %12s %10s %10s %8s %22s\n' "" "requests/s" "p50" "p99" "non-2xx" \
  "new connection TTFB ms"
start plain http
measure http
start tls https --tls-cert "$work/cert.pem" --tls-key "$work/key.pem"
measure https
echo "load average after: $(bench_load)"
