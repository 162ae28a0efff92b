#!/usr/bin/env bash
# A whole-farm mission through a real furrowd and a real sim agent, on loopback: how long its
# reads and its dispatch take and how much memory furrowd needs to serve them.
#
#   tests/bench/big_mission_bench.sh [BUILD_DIR] [FIELD=deploy/examples/farm-field.geojson]
#
# Starts furrowd (temporary data dir, a DDS domain of its own among 201-232, held by an flock on
# /tmp/furrow-dds-domain-ID.lock like the tests' and the soak's) and one `furrow-agent --backend
# sim`. Posts FIELD (a GeoJSON Feature in lon/lat) and plans it with the default parameters
# (the 0.3 m tool), then times with curl -w, each after resetting furrowd's peak RSS
# (/proc/PID/clear_refs, 5) and printing it afterwards (VmHWM), with furrowd's CPU time meanwhile
# (/proc/PID/stat; wall times on a loaded machine are mostly waiting):
#  - GET /v1/missions/{id} as JSON (every path sample), as JSON with ?path=none (when furrowd
#    has it), as GeoJSON and as CSV: time to first byte, total time, bytes;
#  - POST /v1/missions/{id}/dispatch until GET /v1/missions?field_id= lists it as accepted
#    (polled every 10 ms): dispatch-to-accepted, with the agent's CPU time until then.
# Prints the planned length, then one line per figure. Everything stops by itself; nothing
# leaves 127.0.0.1.
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" curl python3 flock
field_file="${2:-$root/deploy/examples/farm-field.geojson}"
[ -r "$field_file" ] || { echo "$bench_name: no field file $field_file" >&2; exit 2; }
agent="$build/dds/agent/furrow-agent"
[ -x "$agent" ] || { echo "$bench_name: $agent not built" >&2; exit 2; }

domain=""
for candidate in $(seq 201 232); do
  exec {lock_fd}>"/tmp/furrow-dds-domain-$candidate.lock"
  if flock -n "$lock_fd"; then domain="$candidate"; break; fi
  exec {lock_fd}>&-
done
[ -n "$domain" ] || { echo "$bench_name: DDS domains 201-232 are all in use" >&2; exit 1; }

bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log" --domain "$domain" \
  --log-level "${FURROW_BENCH_LOG_LEVEL:-warn}"
"$agent" --robot-id big-1 --backend sim --domain "$domain" 2>"$work/agent.log" &
agent_pid="$!"
bench_pids+=("$agent_pid")

field_id="$(curl -fsS "${auth[@]}" -H 'Content-Type: application/geo+json' \
  --data-binary @"$field_file" "$api/v1/fields" | bench_json id)"
plan_start_s="$(date +%s.%N)"
curl -fsS "${auth[@]}" -H 'Content-Type: application/json' -d "{\"field_id\": $field_id}" \
  -o "$work/mission.json" "$api/v1/missions"
plan_s="$(python3 -c "import time; print('%.1f' % (time.time() - $plan_start_s))")"
python3 - "$work/mission.json" "$plan_s" <<'PY' >"$work/mission.facts"
import json, sys
m = json.load(open(sys.argv[1]))
print(m["id"])
print("mission %d: %.1f km, %d segments, %d path samples, planned in %s s" % (
    m["id"], m["stats"]["path_length_m"] / 1000, len(m["segments"]), len(m["path"]), sys.argv[2]))
PY
mission_id="$(sed -n 1p "$work/mission.facts")"
echo "$bench_name: $(basename "$field_file"), default plan parameters; $(nproc) cores, load $(bench_load)"
sed -n 2p "$work/mission.facts"
rm -f "$work/mission.json"

reset_peak() { echo 5 >"/proc/$furrowd_pid/clear_refs"; }
peak_mib() { echo $(($(bench_rss_kib "$furrowd_pid" VmHWM) / 1024)); }
# furrowd's CPU time so far (user + system) in clock ticks: unlike wall times, it does not grow
# with the machine's load.
cpu_ticks() { awk '{print $14 + $15}' "/proc/$furrowd_pid/stat"; }
cpu_s_since() { python3 -c "print('%.2f' % (($(cpu_ticks) - $1) / $(getconf CLK_TCK)))"; }

# One timed GET: LABEL ACCEPT TARGET.
timed_get() {
  local label="$1" accept="$2" target="$3" figures
  reset_peak
  local cpu_before
  cpu_before="$(cpu_ticks)"
  figures="$(curl -sS -o /dev/null "${auth[@]}" -H "Accept: $accept" \
    -w '%{http_code} %{time_starttransfer} %{time_total} %{size_download}' "$api$target")"
  read -r code first_s total_s bytes <<<"$figures"
  printf '%-24s %s  first byte %6.2f s  total %6.2f s  furrowd CPU %6s s  %6.1f MB  peak RSS %5d MiB\n' \
    "$label" "$code" "$first_s" "$total_s" "$(cpu_s_since "$cpu_before")" \
    "$(python3 -c "print($bytes / 1e6)")" "$(peak_mib)"
}

printf 'furrowd RSS before the reads: %d MiB\n' "$(($(bench_rss_kib "$furrowd_pid") / 1024))"
timed_get "GET mission JSON" application/json "/v1/missions/$mission_id"
timed_get "GET mission ?path=none" application/json "/v1/missions/$mission_id?path=none"
timed_get "GET mission GeoJSON" application/geo+json "/v1/missions/$mission_id"
timed_get "GET mission CSV" text/csv "/v1/missions/$mission_id"

online=""
for _ in $(seq 300); do
  online="$(curl -fsS "${auth[@]}" "$api/v1/robots" |
    python3 -c 'import json,sys; print(any(r["status"] == "online" for r in json.load(sys.stdin)["robots"]))')"
  [ "$online" = True ] && break
  sleep 0.1
done
[ "$online" = True ] || { echo "$bench_name: the agent did not come online" >&2; exit 1; }
reset_peak
cpu_before="$(cpu_ticks)"
python3 - "$api" "$token" "$mission_id" "$field_id" "$agent_pid" <<'PY'
import json, os, sys, time, urllib.request
api, token, mission_id, field_id = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
def agent_cpu_s():  # the agent's user + system time: what it spent before answering
    with open("/proc/%s/stat" % sys.argv[5]) as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
agent_before_s = agent_cpu_s()
def call(method, target, body=None):
    request = urllib.request.Request(api + target, method=method,
                                     data=None if body is None else json.dumps(body).encode(),
                                     headers={"Authorization": "Bearer " + token,
                                              "Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=120) as response:
        return response.status, json.load(response)
start = time.monotonic()
status, _ = call("POST", "/v1/missions/%d/dispatch" % mission_id, {"robot_id": "big-1"})
answered = time.monotonic() - start
state = None
while time.monotonic() - start < 120:
    _, listed = call("GET", "/v1/missions?field_id=%d" % field_id)
    state = next(m["status"] for m in listed["missions"] if m["id"] == mission_id)
    if state not in ("planned", "dispatched"):
        break
    time.sleep(0.01)
print("%-24s %d  answered %6.2f s  %s after %6.2f s  agent CPU by then %5.2f s" % (
    "POST dispatch", status, answered, state, time.monotonic() - start,
    agent_cpu_s() - agent_before_s), end="")
PY
printf '  furrowd CPU %6s s  peak RSS %5d MiB\n' "$(cpu_s_since "$cpu_before")" "$(peak_mib)"
