#!/usr/bin/env bash
# Sanitizer stages, clang-14 (deploy/run-tests.sh runs them after the Release tests).
#   asan  AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer) on the unit and
#         integration tests, in a build that also holds the libFuzzer targets; then each fuzz
#         target for FURROW_FUZZ_SECONDS (tests/fuzz/run-fuzzers.sh, when it exists).
#   tsan  ThreadSanitizer on storage_tests and server_tests; the furrowd and furrow-agent
#         processes that server_tests starts are built with TSan too.
#   all   both (the default).
#   ci    what CI runs (deploy/run-tests.sh), to stay within its 25 minutes cold: asan with
#         engine_tests, api_tests, storage_tests, the seed-corpus replays and the fuzzers; the
#         server/dds/agent binaries under ASan and the tsan stage run by hand (`all`).
# Every sanitizer report, in a test or in any child process, fails the stage: reports go to
# files in <build>/sanitizer-logs (log_path), which are printed and counted after ctest.
# Environment: FURROW_ASAN_BUILD_DIR (build-asan), FURROW_TSAN_BUILD_DIR (build-tsan),
# FURROW_FUZZ_SECONDS (20 per target), FURROW_TEST_TIMEOUT_SCALE (tests/support: 3 under ASan,
# 10 under TSan, unless set).
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache: paths inside the checkout hash as relative ones, so a fresh clone (CI) reuses the cache.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
root=$PWD
stage=${1:-all}
case "$stage" in asan | tsan | all | ci) ;; *)
  echo "usage: $0 [asan|tsan|all|ci]" >&2
  exit 2
  ;;
esac
jobs=$(nproc)
supp=$root/tests/sanitizers

# Runs a step and prints its wall-clock time (the split in the README is built on these).
timed() {
  local label=$1 start=$SECONDS rc=0
  shift
  "$@" || rc=$?
  echo "run-sanitizers: $label took $((SECONDS - start)) s (exit $rc)" >&2
  return $rc
}

# Configures DIR with the -fsanitize= list $2 and the cmake option $3, then builds it (build
# arguments $4..., e.g. --target). The build type's -O3 is overridden by the sanitizer section of
# CMakeLists.txt (-O1, line tables). Clang warns about things gcc does not (e.g. unused private
# fields): -Werror stays with the gcc Release build, which gates warnings. No benchmarks.
configure_and_build() {
  local dir=$1 sanitize=$2 option=$3
  shift 3
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 \
    -DFURROW_WERROR=OFF -DFURROW_SANITIZE="$sanitize" "$option" \
    -DCMAKE_DISABLE_FIND_PACKAGE_benchmark=TRUE &&
    cmake --build "$dir" -j"$jobs" "$@"
}

# Runs ctest in DIR on the tests with a label matching $2, with the report files of the
# sanitizer options named in $3... in DIR/sanitizer-logs, then fails if any process wrote a
# report (a child whose exit code its test ignored included).
run_ctest() {
  local dir=$1 labels=$2 logs=$1/sanitizer-logs
  shift 2
  rm -rf "$logs" && mkdir -p "$logs"
  local var assignments=()
  for var in "$@"; do
    assignments+=("$var=${!var}:log_path=$logs/report")  # report.<pid>, one per process
  done
  local rc=0
  env "${assignments[@]}" ctest --test-dir "$dir" --output-on-failure -j"$jobs" -L "$labels" ||
    rc=$?
  local reports
  reports=$(find "$logs" -type f | sort)
  if [ -n "$reports" ]; then
    echo "run-sanitizers: $(echo "$reports" | wc -l) sanitizer report(s) in $logs:" >&2
    for f in $reports; do
      echo "---- $f" >&2
      cat "$f" >&2
    done
    rc=1
  fi
  return $rc
}

# $1: "full" (every GoogleTest binary) or "ci" (the unit-test binaries and the fuzz targets).
asan() {
  local scope=$1 dir
  dir=$(realpath -m "${FURROW_ASAN_BUILD_DIR:-build-asan}")
  # The fuzz targets join this build once tests/fuzz has its CMakeLists.txt.
  local fuzz=OFF
  [ -f tests/fuzz/CMakeLists.txt ] && fuzz=ON
  # Set before the build too: the build lists each binary's tests by running it.
  # new_delete_type_mismatch=0: Fast DDS 2.9 frees its RTPSReader with a sized delete of the
  # wrong size (~RTPSReader, all frames in libfastrtps, when any participant is deleted), and
  # ASan has no per-library suppression for this check (it is off for our code too).
  export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:new_delete_type_mismatch=0"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  export FURROW_TEST_TIMEOUT_SCALE=${FURROW_TEST_TIMEOUT_SCALE:-3}
  # The fuzz targets' seed-corpus replays (label fuzz) run with the tests. Never the browser test
  # (Node.js and Chromium are not instrumented, and the server tests drive the same furrowd).
  local build_args=() labels='^(engine|api|storage|server|dds|agent|fuzz)$'
  if [ "$scope" = ci ]; then
    # The targets of tests/fuzz/CMakeLists.txt.
    build_args=(--target engine_tests api_tests storage_tests)
    [ "$fuzz" = ON ] && build_args+=(fuzz_field_codec fuzz_mission_codec fuzz_plan fuzz_http_handler)
    labels='^(engine|api|storage|fuzz)$'
  fi
  timed "asan build" configure_and_build "$dir" address,undefined -DFURROW_FUZZ=$fuzz \
    "${build_args[@]}"
  timed "asan tests" run_ctest "$dir" "$labels" ASAN_OPTIONS UBSAN_OPTIONS
  if [ -x tests/fuzz/run-fuzzers.sh ] && [ "$fuzz" = ON ]; then
    # A crash, a leak or a UBSan report ends the target with a reproducer (its own artefacts).
    timed "fuzzers" bash tests/fuzz/run-fuzzers.sh "$dir" "${FURROW_FUZZ_SECONDS:-20}"
  fi
}

tsan() {
  local dir
  dir=$(realpath -m "${FURROW_TSAN_BUILD_DIR:-build-tsan}")
  # halt_on_error with exitcode=66: a race ends the process at once, so a furrowd child that
  # races dies and its test fails.
  export TSAN_OPTIONS="halt_on_error=1:exitcode=66:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
  export FURROW_TEST_TIMEOUT_SCALE=${FURROW_TEST_TIMEOUT_SCALE:-10}
  # server_tests depends on furrowd and furrow-agent, so they are built with TSan as well.
  timed "tsan build" configure_and_build "$dir" thread -DFURROW_FUZZ=OFF \
    --target storage_tests server_tests
  timed "tsan tests" run_ctest "$dir" '^(storage|server)$' TSAN_OPTIONS
}

case "$stage" in
  asan) asan full ;;
  tsan) tsan ;;
  all)
    (asan full)
    (tsan)
    ;;
  ci) asan ci ;;
esac
