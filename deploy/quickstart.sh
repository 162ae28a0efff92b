#!/usr/bin/env bash
# The main job: installs dependencies, builds, starts furrowd on 127.0.0.1 with a fresh SQLite
# database, posts the paper's field, plans its mission over the REST API and shows the result.
# Outputs go to out/: the mission as JSON, GeoJSON and CSV, and the daemon's log.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
build_dir=${FURROW_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j"$(nproc)" --target furrow furrowd

mkdir -p out
data_dir=out/furrow-data
rm -rf "$data_dir"
port=${FURROW_QUICKSTART_PORT:-8080}
"$build_dir/server/furrowd" --listen "127.0.0.1:$port" --data-dir "$data_dir" 2>out/furrowd.log &
furrowd_pid=$!
trap 'kill $furrowd_pid 2>/dev/null; wait $furrowd_pid 2>/dev/null || true' EXIT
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
# The mission as stored by furrowd, tracked offline by the engine's simulator (the robot agent
# that runs it over DDS comes with the fleet-link issue).
"$build_dir/api/furrow" simulate out/paper-mission.json --controller tuned-law+ff-pi
echo "outputs: out/paper-mission.{json,geojson}, out/paper-path.csv; daemon log out/furrowd.log"
