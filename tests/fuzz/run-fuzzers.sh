#!/usr/bin/env bash
# Runs each libFuzzer target for a bounded time on a scratch copy of its committed seed corpus
# (tests/fuzz/corpus/<target>, never modified), with its dictionary, -timeout (25 s) and
# -rss_limit_mb=2048. Exits non-zero if any target finds a crash, leak, timeout or out-of-memory,
# and prints the saved input (path and a hex dump of its start) and the target's log tail.
#
#   tests/fuzz/run-fuzzers.sh BUILD_DIR SECONDS_PER_TARGET [TARGET...]
#
# BUILD_DIR is configured with -DFURROW_FUZZ=ON (clang) and the targets built. Scratch corpora,
# logs and findings go to $FURROW_FUZZ_WORK (default: a new directory under /tmp), which is
# kept and printed. Each target prints its last coverage line (cov:, ft:, exec/s).
# FURROW_FUZZ_TIMEOUT_S overrides the per-input timeout (default 25 s, wall clock: the slowest
# seed takes about 3 s of CPU under ASan, several times that on a shared 2-core runner).
set -uo pipefail

if [ $# -lt 2 ]; then
  echo "usage: $0 BUILD_DIR SECONDS_PER_TARGET [TARGET...]" >&2
  exit 2
fi
build_dir=$1
seconds=$2
shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] ||
  targets=(fuzz_field_codec fuzz_mission_codec fuzz_plan fuzz_http_handler)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
work=${FURROW_FUZZ_WORK:-$(mktemp -d /tmp/furrow-fuzz.XXXXXX)}
# Wall-clock seconds per input; raise it only on a machine so loaded that CPU time lags far behind.
timeout_s=${FURROW_FUZZ_TIMEOUT_S:-25}
# Deterministic by default: the same mutations on every run (FURROW_FUZZ_SEED=0: libFuzzer picks).
seed=${FURROW_FUZZ_SEED:-1}
mkdir -p "$work"

dict_for() {
  case $1 in
    fuzz_http_handler) cat "$here/json.dict" "$here/http.dict" >"$work/$1.dict" ;;
    fuzz_plan) return 1 ;;  # FuzzedDataProvider bytes: no tokens
    *) cp "$here/json.dict" "$work/$1.dict" ;;
  esac
  echo "$work/$1.dict"
}

failed=0
for target in "${targets[@]}"; do
  binary=$(find "$build_dir/tests/fuzz" -maxdepth 1 -type f -name "$target" -perm -u+x | head -1)
  if [ -z "$binary" ]; then
    echo "run-fuzzers: $target is not built in $build_dir/tests/fuzz" >&2
    failed=1
    continue
  fi
  corpus="$work/$target/corpus"
  findings="$work/$target/findings"
  rm -rf "$corpus" "$findings"
  mkdir -p "$corpus" "$findings"
  cp "$here/corpus/$target/"* "$corpus/"
  args=(-seed="$seed" -max_total_time="$seconds" -timeout="$timeout_s" -rss_limit_mb=2048 -print_final_stats=1
    -artifact_prefix="$findings/")
  if dict=$(dict_for "$target"); then args+=(-dict="$dict"); fi
  log="$work/$target/fuzz.log"
  echo "run-fuzzers: $target for ${seconds}s (log $log)"
  # -fork is not used: one process keeps the http target's store and the libFuzzer stats whole.
  "$binary" "${args[@]}" "$corpus" >"$log" 2>&1
  rc=$?
  grep -E '^#[0-9]+' "$log" | tail -1 | sed "s/^/  $target: /"
  # slow-unit-* are inputs over libFuzzer's -report_slow_units (10 s): noted, not failures.
  for slow in $(find "$findings" -type f -name 'slow-unit-*' | sort); do
    echo "  slow input (kept): $slow"
  done
  artifacts=$(find "$findings" -type f ! -name 'slow-unit-*' | sort)
  if [ $rc -ne 0 ] || [ -n "$artifacts" ]; then
    failed=1
    echo "run-fuzzers: $target FAILED (exit $rc)" >&2
    grep -E 'ERROR: |FUZZ FINDING|SUMMARY|Test unit written' "$log" | head -20 >&2
    for a in $artifacts; do
      echo "  finding: $a ($(stat -c %s "$a") bytes)" >&2
      head -c 512 "$a" | od -A d -c | head -20 >&2
    done
    tail -40 "$log" >&2
  fi
done
echo "run-fuzzers: work directory $work"
exit $failed
