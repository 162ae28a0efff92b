#!/usr/bin/env bash
# body_area_check against closed forms: a 0.4 x 0.3 m body (rear axle 0.05 m from its back)
# driven along y = 2 in a 10 x 4 m field whose obstacle's lower edge lies at y = 2.1, forwards
# (the front reaches 0.15 m over the end wall) and backwards (it stays inside); tracked along
# y = 1, 0.65 m short of the end wall.
#
#   tests/bench/body_area_check_test.sh BODY_AREA_CHECK
set -euo pipefail

check="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

mission() {  # $1: reverse (true|false)
  cat <<JSON
{"field": {"boundary": [[0, 0], [10, 0], [10, 4], [0, 4]],
           "obstacles": [[[5, 2.1], [6, 2.1], [6, 4], [5, 4]]]},
 "params": {"robot": {"footprint": [[-0.05, -0.15], [0.35, -0.15], [0.35, 0.15], [-0.05, 0.15]]}},
 "segments": [{"kind": "line", "start": [1, 2], "end": [9.8, 2], "reverse": $1}]}
JSON
}
mission false > "$work/forward.json"
mission true > "$work/reverse.json"
printf 't_s,x_m,y_m,theta_rad,lateral_m\n0,1,1,0,0.01\n10,9,1,0,-0.03\n' > "$work/run.csv"

failures=0
expect() {  # $1: case, $2: the checker's row, $3: expected columns (- for any)
  local got expected
  read -ra got <<< "$2"
  read -ra expected <<< "$3"
  for i in "${!expected[@]}"; do
    [ "${expected[$i]}" = "-" ] && continue
    if ! awk -v a="${got[$i]}" -v b="${expected[$i]}" 'BEGIN { exit !(a - b < 1e-3 && b - a < 1e-3) }'; then
      echo "$1: column $((i + 1)) is ${got[$i]}, expected ${expected[$i]}" >&2
      failures=$((failures + 1))
    fi
  done
}
# Forwards: 0.15 x 0.3 m over the end wall and 1 x 0.05 m in the obstacle, 0.15 m deep at most.
# Tracked: inside, 0.65 m from the end wall; lateral error up to 0.03 m; 8.8 m planned, 10 s.
expect forward "$("$check" "$work/forward.json" "$work/run.csv")" \
  "0.095 0.05 -0.15 0 0 0.65 0.03 8.8 10"
# Backwards the body faces west: 0.35 m behind the travel's start, 0.05 m past its end.
expect reverse "$("$check" "$work/reverse.json" "$work/run.csv")" "0.05 0.05 -0.05 - - - - 8.8 -"
[ "$failures" -eq 0 ] && echo "body_area_check_test: ok"
exit "$((failures > 0))"
