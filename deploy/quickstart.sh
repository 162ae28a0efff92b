#!/usr/bin/env bash
# The main job: installs dependencies, builds, plans the paper's field and shows the result.
# Outputs go to out/ (mission JSON and an SVG drawing).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
build_dir=${FURROW_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j"$(nproc)" --target furrow
mkdir -p out
"$build_dir/api/furrow" plan deploy/examples/paper-field.json \
  --out out/paper-mission.json --svg out/paper-mission.svg
echo "mission: out/paper-mission.json   drawing: out/paper-mission.svg"
