#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest). The README's test command.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$top/deploy/setup.sh"
"$top/deploy/build.sh" "$@"
build=${RIMP_BUILD_DIR:-$top/build}
# Tests pick their own DDS domains and use the loopback-only profile.
export RIMP_DDS_PROFILE=loopback
cd "$build"
ctest --output-on-failure -j "${RIMP_JOBS:-2}" --timeout 600
