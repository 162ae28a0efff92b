# shellcheck shell=bash
# Shared pieces of the HTTP bench scripts (http_bench.sh, hostile_bench.sh, soak.sh); sourced,
# not run. Everything binds 127.0.0.1.
#
#   bench_require TOOL...                   exit 2 unless every tool is on PATH
#   bench_free_port                         prints a free loopback TCP port
#   bench_start_furrowd FURROWD DATA_DIR LOG [ARGS...]
#                                           starts furrowd on a free port with ARGS, waits for
#                                           /healthz; sets furrowd_pid, api, token, auth (curl -H)
#   bench_json FIELD                        prints FIELD of the JSON object on stdin
#   bench_wrk_figures                       reads wrk --latency output on stdin, prints
#                                           "REQUESTS_PER_S P50 P99 NON_2XX" (latencies as wrk
#                                           prints them, e.g. 2.30ms)
#   bench_load                              prints the 1-minute load average
# The caller's EXIT trap stops furrowd_pid.

bench_require() {
  local tool
  for tool in "$@"; do
    command -v "$tool" >/dev/null || {
      echo "$(basename "$0"): $tool is not installed" >&2
      exit 2
    }
  done
}

bench_free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

bench_start_furrowd() {
  local binary="$1" data_dir="$2" log="$3"
  shift 3
  local port
  port="$(bench_free_port)"
  # stdout has only the dashboard link with the admin token: not for the terminal
  "$binary" --listen "127.0.0.1:$port" --data-dir "$data_dir" "$@" >/dev/null 2>"$log" &
  furrowd_pid=$!
  api="http://127.0.0.1:$port"
  local _
  for _ in $(seq 100); do
    curl -fsS "$api/healthz" >/dev/null 2>&1 && break
    kill -0 "$furrowd_pid" 2>/dev/null || {
      cat "$log" >&2
      exit 1
    }
    sleep 0.1
  done
  token="$(cat "$data_dir/admin.token")"
  # shellcheck disable=SC2034  # used by the scripts that source this file
  auth=(-H "Authorization: Bearer $token")
}

# Posts the paper's field to the furrowd started above and plans its mission (paper order);
# sets field_id and mission_id.
bench_plan_paper_mission() {
  field_id="$(curl -fsS "${auth[@]}" -H 'Content-Type: application/json' \
    --data-binary @"$root/deploy/examples/paper-field.json" "$api/v1/fields" | bench_json id)"
  # shellcheck disable=SC2034  # used by the scripts that source this file
  mission_id="$(curl -fsS "${auth[@]}" -H 'Content-Type: application/json' \
    -d "{\"field_id\": $field_id, \"order\": \"paper\"}" "$api/v1/missions" | bench_json id)"
}

bench_json() {
  python3 -c 'import json,sys; print(json.load(sys.stdin)[sys.argv[1]])' "$1"
}

bench_wrk_figures() {
  awk '/Requests\/sec/ {rps = $2}
       $1 == "50%" {p50 = $2}
       $1 == "99%" {p99 = $2}
       /Non-2xx/ {bad = $5}
       END {print rps, p50, p99, (bad == "" ? 0 : bad)}'
}

bench_load() {
  cut -d' ' -f1 /proc/loadavg
}
