#!/usr/bin/env bash
# Builds Furrow (Release, ccache when present) and runs every test with ctest.
# The README's test command and CI both run exactly this script.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${FURROW_BUILD_DIR:-build}
# The browser test's one package (playwright-core, pinned in tests/web/package-lock.json); it
# drives Debian's /usr/bin/chromium, never a downloaded browser. Before cmake: the test is
# registered only when it is installed.
if command -v npm >/dev/null 2>&1 && [ -x /usr/bin/chromium ]; then
  npm ci --prefix tests/web --no-audit --no-fund
else
  echo "run-tests: no npm or /usr/bin/chromium; the web_dashboard test is skipped" >&2
fi
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j"$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)"
