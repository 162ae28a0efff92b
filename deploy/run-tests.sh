#!/usr/bin/env bash
# Builds Furrow (Release, ccache when present) and runs every test with ctest, then the CI part
# of the sanitizer stages (deploy/run-sanitizers.sh ci: ASan+UBSan, the fuzzers, TSan).
# FURROW_SANITIZERS=0 skips those for a quick local run.
# The README's test command and CI both run exactly this script.
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache: paths inside the checkout hash as relative ones, so a fresh clone (CI) reuses the cache.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
build_dir=${FURROW_BUILD_DIR:-build}
# The browser test's one package (playwright-core, pinned in tests/web/package-lock.json); it
# drives Debian's /usr/bin/chromium, never a downloaded browser. Before cmake: the test is
# registered only when it is installed.
node_major=$(node -p 'process.versions.node.split(".")[0]' 2>/dev/null || echo 0)
if command -v npm >/dev/null 2>&1 && [ -x /usr/bin/chromium ] && [ "$node_major" -ge 20 ]; then
  npm ci --prefix tests/web --no-audit --no-fund
else
  # playwright-core 1.64 needs Node.js 20 or newer (Debian 12 ships 18).
  echo "run-tests: no npm, no /usr/bin/chromium or Node.js < 20; the web_dashboard test is" \
    "skipped" >&2
fi
# The API contract test's packages (an OpenAPI 3.1 validator, ajv, ajv-formats; pinned in
# tests/contract/package-lock.json) and the isoxml package that reads the ISOXML export back
# (tests/formats/package-lock.json), on the Node.js that Debian 12 ships too.
if command -v npm >/dev/null 2>&1; then
  npm ci --prefix tests/contract --no-audit --no-fund
  npm ci --prefix tests/formats --no-audit --no-fund
else
  echo "run-tests: no npm; the openapi_valid test and the ISOXML read-back are skipped" >&2
fi
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j"$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)"
if [ "${FURROW_SANITIZERS:-1}" != 0 ]; then
  bash deploy/run-sanitizers.sh ci
fi
