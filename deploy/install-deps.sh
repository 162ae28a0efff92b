#!/usr/bin/env bash
# Installs every Debian package that Furrow's build and tests need. Idempotent: packages that
# are already present are skipped, and the package index is refreshed only when one is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache clang-format pkg-config
  libboost-all-dev nlohmann-json3-dev libeigen3-dev
  libsqlite3-dev sqlite3 libproj-dev proj-data
  libgdal-dev      # field files in: Shapefile, KML/KMZ, GeoPackage (api/src/field_files.cc)
  libzip-dev       # zips in (field files) and out (the ISOXML export's TASKDATA zip)
  libgtest-dev libgmock-dev libbenchmark-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libcli11-dev libssl-dev curl python3
  libompl-dev      # the reference for the Dubins curves of car-like joins (tests/engine/dubins_test.cc)
  openssl          # deploy/dds-security/make-certs.sh and its tests
  wrk nginx-light  # HTTP benchmark (tests/bench/http_bench.sh)
  chromium         # the dashboard's browser test (tests/web)
  # deploy/run-sanitizers.sh: clang, its sanitizer runtimes, libFuzzer (tests/fuzz)
  clang-14 libclang-rt-14-dev libfuzzer-14-dev
)
# Node.js and npm run the browser test; a Node.js already installed (e.g. a newer one from
# NodeSource, which bundles npm) is kept.
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
