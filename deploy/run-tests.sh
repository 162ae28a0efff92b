#!/usr/bin/env bash
# Builds Furrow (Release, ccache when present) and runs every test with ctest.
# The README's test command and CI both run exactly this script.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${FURROW_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j"$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)"
