#!/usr/bin/env bash
# The main job: installs dependencies, builds, starts furrowd on 127.0.0.1 with a fresh SQLite
# database and a simulated robot (furrow-agent --backend sim) on the loopback-only DDS profile,
# posts the paper's field, plans its mission over the REST API, dispatches it to the robot, waits
# for the run to complete and shows the report computed from the stored telemetry.
# Outputs go to out/: the mission as JSON, GeoJSON and CSV, the telemetry CSV, the report, logs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
build_dir=${FURROW_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j"$(nproc)" --target furrowd furrow-agent

mkdir -p out
data_dir=out/furrow-data
rm -rf "$data_dir"
port=${FURROW_QUICKSTART_PORT:-8080}
domain=${FURROW_QUICKSTART_DOMAIN:-0}
time_scale=${FURROW_QUICKSTART_TIME_SCALE:-50}
"$build_dir/server/furrowd" --listen "127.0.0.1:$port" --data-dir "$data_dir" --domain "$domain" \
  2>out/furrowd.log &
furrowd_pid=$!
"$build_dir/dds/agent/furrow-agent" --robot-id robot-1 --backend sim \
  --controller tuned-law+ff-pi --time-scale "$time_scale" --domain "$domain" 2>out/agent.log &
agent_pid=$!
trap 'kill $agent_pid $furrowd_pid 2>/dev/null; wait $agent_pid $furrowd_pid 2>/dev/null || true' EXIT
api="http://127.0.0.1:$port"
for _ in $(seq 100); do
  curl -fsS "$api/healthz" >/dev/null 2>&1 && break
  kill -0 $furrowd_pid 2>/dev/null || { cat out/furrowd.log >&2; exit 1; }
  sleep 0.1
done
auth="Authorization: Bearer $(cat "$data_dir/admin.token")"

field=$(curl -fsS -H "$auth" -H 'Content-Type: application/json' \
  --data-binary @deploy/examples/paper-field.json "$api/v1/fields")
field_id=$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["id"])' "$field")
echo "POST /v1/fields -> field $field_id"
curl -fsS -H "$auth" -H 'Content-Type: application/json' \
  -d "{\"field_id\": $field_id, \"order\": \"ga\", \"seed\": 1}" "$api/v1/missions" \
  -o out/paper-mission.json
mission_id=$(python3 -c 'import json; print(json.load(open("out/paper-mission.json"))["id"])')
echo "POST /v1/missions -> mission $mission_id"
curl -fsS -H "$auth" -H 'Accept: application/geo+json' "$api/v1/missions/$mission_id" \
  -o out/paper-mission.geojson
curl -fsS -H "$auth" -H 'Accept: text/csv' "$api/v1/missions/$mission_id" -o out/paper-path.csv
python3 - <<'EOF'
import json
m = json.load(open("out/paper-mission.json"))
s = m["stats"]
print("mission %d on field %d (%s): status %s, %d cells, order %s" %
      (m["id"], m["field_id"], m["field_name"], m["status"], s["cells"],
       " ".join(str(c) for c in m["order"])))
print("path %.1f m (working %.1f m, turns %.1f m, transits %.1f m), %d turns" %
      (s["path_length_m"], s["working_length_m"], s["turn_length_m"], s["transit_length_m"],
       s["turns"]))
print("coverage %.2f %%, overlap %.2f %%, planned duration %.1f min" %
      (100 * s["coverage_ratio"], 100 * s["overlap_ratio"], s["planned_duration_s"] / 60))
EOF
echo "waiting for robot-1 to come online"
for _ in $(seq 200); do
  curl -fsS -H "$auth" "$api/v1/robots/robot-1" 2>/dev/null | grep -q '"status":"online"' && break
  sleep 0.1
done
curl -fsS -H "$auth" -H 'Content-Type: application/json' -d '{"robot_id": "robot-1"}' \
  "$api/v1/missions/$mission_id/dispatch" >/dev/null
echo "POST /v1/missions/$mission_id/dispatch -> robot-1 (simulated, ${time_scale}x real time)"
while :; do
  status=$(curl -fsS -H "$auth" "$api/v1/robots/robot-1" |
    python3 -c 'import json,sys; r=json.load(sys.stdin); print(r["mode"], "%.0f" % (100*r["progress"]))')
  printf '\r  robot-1: %-10s %3s %%' $status
  case "$status" in completed*|aborted*|cancelled*) break ;; esac
  sleep 1
done
echo
sleep 1  # the last telemetry batch is stored a moment after the completion state
curl -fsS -H "$auth" "$api/v1/missions/$mission_id/report" -o out/paper-report.json
curl -fsS -H "$auth" -H 'Accept: text/csv' \
  "$api/v1/missions/$mission_id/telemetry?limit=100000" -o out/paper-telemetry.csv
python3 - <<'EOF'
import json
r = json.load(open("out/paper-report.json"))
m = r["metrics"]
print("mission %d %s: %d telemetry samples, seq 0..%d, %d missing" %
      (r["mission_id"], r["status"], r["sample_count"], r["seq"]["max"], r["seq"]["missing"]))
print("planned %.1f m, tracked %.1f m, run time %.1f min" %
      (m["planned_length_m"], m["tracked_length_m"], m["run_time_s"] / 60))
for part in ("straights", "turns"):
    e = m["lateral_%s_m" % part]
    print("lateral error on %-9s RMS %.2f cm, P95 %.2f cm, max %.2f cm" %
          (part + ":", 100 * e["rms"], 100 * e["p95"], 100 * e["max"]))
c = r.get("clearance")
if c:
    print("closest approach of the robot's body to an obstacle or the boundary: %.1f cm at "
          "t %.1f s, (%.2f, %.2f) m%s" %
          (100 * c["min_clearance_m"], c["t_s"], c["at"][0], c["at"][1],
           ", INSIDE: %.3f m2 outside the free area" % c["area_outside_m2"]
           if c["incursion"] else ""))
EOF
echo "outputs: out/paper-mission.{json,geojson}, out/paper-path.csv, out/paper-telemetry.csv,"
echo "         out/paper-report.json; logs out/furrowd.log, out/agent.log"
