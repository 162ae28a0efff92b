#!/usr/bin/env bash
# HTTP benchmark of furrowd against nginx on loopback, plus the telemetry insert rate.
#
#   tests/bench/http_bench.sh [BUILD_DIR] [DURATION_S]
#
# Starts furrowd (temporary data dir) and nginx (temporary prefix) on 127.0.0.1 ephemeral-ish
# ports, plans the paper field's mission, then runs wrk with 64 connections against:
#   GET /v1/missions/{id} (furrowd), the same mission JSON as a static file (nginx), and
#   POST /v1/fields (furrowd).
# Prints requests/s and p99 latency for each and the furrowd/nginx ratio, then the telemetry
# benchmark (storage writer vs bare SQLite). Everything stops by itself; nothing leaves 127.0.0.1.
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" wrk nginx curl python3
duration_s="${2:-10}"

bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log" --threads "$(nproc)" \
  --log-level "${FURROW_BENCH_LOG_LEVEL:-info}"

bench_plan_paper_mission
mkdir -p "$work/www"
chmod 755 "$work"  # nginx's workers run as an unprivileged user
curl -fsS "${auth[@]}" "$api/v1/missions/$mission_id" -o "$work/www/mission.json"
chmod 644 "$work/www/mission.json"
mission_bytes="$(stat -c %s "$work/www/mission.json")"

static_port="$(bench_free_port)"
mkdir -p "$work/nginx/logs"
cat >"$work/nginx/nginx.conf" <<EOF
worker_processes $(nproc);
daemon off;
pid $work/nginx/nginx.pid;
error_log $work/nginx/logs/error.log;
events { worker_connections 1024; }
http {
  access_log off;
  client_body_temp_path $work/nginx/body;
  proxy_temp_path $work/nginx/proxy;
  fastcgi_temp_path $work/nginx/fastcgi;
  uwsgi_temp_path $work/nginx/uwsgi;
  scgi_temp_path $work/nginx/scgi;
  default_type application/json;
  server { listen 127.0.0.1:$static_port; root $work/www; }
}
EOF
nginx -p "$work/nginx" -c "$work/nginx/nginx.conf" &
bench_pids+=("$!")  # nginx, stopped on exit
for _ in $(seq 100); do
  curl -fsS "http://127.0.0.1:$static_port/mission.json" -o /dev/null 2>&1 && break
  sleep 0.1
done

cat >"$work/post_field.lua" <<EOF
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.headers["Authorization"] = "Bearer $token"
local file = io.open("$root/deploy/examples/paper-field.json", "rb")
wrk.body = file:read("*a")
file:close()
EOF

# Requests/s, p99 and non-2xx count of one wrk run.
run_wrk() {
  local rps p99 non2xx
  read -r rps _ p99 non2xx < <(wrk -t2 -c64 -d"${duration_s}s" --latency "$@" | bench_wrk_figures)
  echo "$rps $p99 $non2xx"
}

echo "mission $mission_id: $mission_bytes bytes of JSON; wrk -t2 -c64 -d${duration_s}s; $(nproc) cores"
read -r get_rps get_p99 get_bad < <(run_wrk "${auth[@]}" "$api/v1/missions/$mission_id")
read -r static_rps static_p99 static_bad < <(run_wrk "http://127.0.0.1:$static_port/mission.json")
read -r post_rps post_p99 post_bad < <(run_wrk -s "$work/post_field.lua" "$api/v1/fields")
printf '%-34s %12s %10s %8s\n' "target" "requests/s" "p99" "non-2xx"
printf '%-34s %12s %10s %8s\n' "furrowd GET /v1/missions/{id}" "$get_rps" "$get_p99" "$get_bad"
printf '%-34s %12s %10s %8s\n' "nginx static mission.json" "$static_rps" "$static_p99" "$static_bad"
printf '%-34s %12s %10s %8s\n' "furrowd POST /v1/fields" "$post_rps" "$post_p99" "$post_bad"
python3 -c "print('furrowd/nginx GET ratio: %.2f' % ($get_rps / $static_rps))"

if [ -x "$build/tests/furrow_bench" ]; then
  echo
  "$build/tests/furrow_bench" --benchmark_filter='Telemetry' --benchmark_min_time=1
fi
