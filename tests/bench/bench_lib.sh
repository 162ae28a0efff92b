# shellcheck shell=bash
# Shared pieces of the bench scripts (tests/bench/*.sh); sourced, not run. Sourcing it sets root
# (the repository) and bench_name (the script's name without .sh). Everything binds 127.0.0.1.
#
#   bench_require TOOL...                   exit 2 unless every tool is on PATH
#   bench_setup BUILD_DIR TOOL...           bench_require TOOL...; sets build and furrowd
#                                           (BUILD_DIR/server/furrowd), exit 2 unless it is built;
#                                           makes the temporary work dir $work and installs the
#                                           EXIT trap bench_cleanup
#   bench_cleanup                           stops every pid in bench_pids and furrowd_pid, then
#                                           removes $work (keeps it and says so when
#                                           bench_keep_work=1)
#   bench_free_port                         prints a free loopback TCP port
#   bench_start_furrowd FURROWD DATA_DIR LOG [ARGS...]
#                                           starts furrowd on a free port with ARGS, waits for
#                                           /healthz; sets furrowd_pid, api, token, auth (curl -H)
#   bench_plan_paper_mission                posts the paper field, plans its mission; sets
#                                           field_id and mission_id
#   bench_json FIELD                        prints FIELD of the JSON object on stdin
#   bench_wrk_figures                       reads wrk --latency output on stdin, prints
#                                           "REQUESTS_PER_S P50 P99 NON_2XX" (latencies as wrk
#                                           prints them, e.g. 2.30ms)
#   bench_compare_row FORMAT KEY LABEL FIGURES FIGURES
#                                           prints KEY and the requests/s, p50 and p99 of two
#                                           bench_wrk_figures lines (quiet, then LABEL) with the
#                                           printf FORMAT, and their non-2xx counts unless both 0
#   bench_rss_kib PID [FIELD=VmRSS]         prints FIELD of /proc/PID/status in KiB (VmHWM: peak)
#   bench_load                              prints the 1-minute load average

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bench_name="$(basename "$0" .sh)"
bench_keep_work=0
bench_pids=()
furrowd_pid=""

bench_require() {
  local tool
  for tool in "$@"; do
    command -v "$tool" >/dev/null || {
      echo "$(basename "$0"): $tool is not installed" >&2
      exit 2
    }
  done
}

bench_setup() {
  build="$1"
  shift
  bench_require "$@"
  furrowd="$build/server/furrowd"
  [ -x "$furrowd" ] || { echo "$bench_name: $furrowd not built" >&2; exit 2; }
  work="$(mktemp -d)"
  trap bench_cleanup EXIT
}

bench_cleanup() {
  local pid
  for pid in "${bench_pids[@]}" ${furrowd_pid:+"$furrowd_pid"}; do kill "$pid" 2>/dev/null || true; done
  for pid in "${bench_pids[@]}" ${furrowd_pid:+"$furrowd_pid"}; do wait "$pid" 2>/dev/null || true; done
  if [ "$bench_keep_work" = 1 ]; then echo "$bench_name: work dir kept: $work"; else rm -rf "$work"; fi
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

# The paper's field, its mission planned in paper order, on the furrowd started above.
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

bench_compare_row() {
  local format="$1" key="$2" label="$3" q_rps q_p50 q_p99 q_bad o_rps o_p50 o_p99 o_bad
  read -r q_rps q_p50 q_p99 q_bad <<<"$4"
  read -r o_rps o_p50 o_p99 o_bad <<<"$5"
  # shellcheck disable=SC2059  # the caller's format, one for the header and the rows
  printf "$format" "$key" "$q_rps" "$q_p50" "$q_p99" "$o_rps" "$o_p50" "$o_p99"
  [ "$q_bad" = 0 ] && [ "$o_bad" = 0 ] || echo "  non-2xx answers: quiet $q_bad, $label $o_bad"
}

bench_rss_kib() {
  awk -v key="${2:-VmRSS}:" '$1 == key {print $2}' "/proc/$1/status"
}

bench_load() {
  cut -d' ' -f1 /proc/loadavg
}
